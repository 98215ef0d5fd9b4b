"""Where the independent runs of a study execute: one interface, local processes or a Ray cluster.

A study (``study compare``) is a list of independent jobs: one learner, one training map (or
rotating list), one seed. Each job is a plain dict, and ``study.compare.run_one(job)`` trains and
tests it into the folder ``job["out"]``, ending with ``result.json``. An executor only decides
where ``run_one`` runs:

* ``LocalExecutor(workers)``: in this process (``workers=1``) or in a pool of local processes;
* ``RayExecutor(address)``: as Ray tasks, on a local Ray instance or on a cluster
  (``ray.init(address=...)``; the address comes from ``--ray-address`` or ``RAY_ADDRESS``).

Either way, results land in the run folders of the machine that launched the study: a Ray task
runs its job in a temporary folder on its worker and sends back the folder's files, which the
launcher writes (atomically) into ``job["out"]``. Jobs are idempotent: a job whose folder holds
``result.json`` is not submitted again, so a resumed study, or one that lost a worker, re-runs
only the jobs that did not finish.

``Executor.run(fn, jobs)`` yields ``(index, result)`` pairs as jobs finish, in any order.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any, Protocol

from study.runs import write_atomic

Job = dict[str, Any]
RunFn = Callable[[Job], dict[str, Any]]

EXECUTORS = ("local", "ray")
"""The names ``--executor`` accepts."""


class Executor(Protocol):
    """Runs independent jobs; ``run`` yields ``(index in jobs, result)`` as each finishes."""

    workers: int

    def run(self, fn: RunFn, jobs: list[Job]) -> Iterator[tuple[int, dict[str, Any]]]: ...


def finished_result(job: Job) -> dict[str, Any] | None:
    """The saved result of a job that already finished (its folder holds ``result.json``)."""
    done = Path(job["out"]) / "result.json"
    return json.loads(done.read_text()) if done.is_file() else None


class LocalExecutor:
    """Jobs in this process (``workers == 1``) or in ``workers`` local processes."""

    def __init__(self, workers: int = 1):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers

    def run(self, fn: RunFn, jobs: list[Job]) -> Iterator[tuple[int, dict[str, Any]]]:
        if self.workers == 1:
            for i, job in enumerate(jobs):
                yield i, fn(job)
            return
        pool = ProcessPoolExecutor(max_workers=self.workers)
        try:
            pending = {pool.submit(fn, job): i for i, job in enumerate(jobs)}
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield pending.pop(future), future.result()
        except BaseException:  # Ctrl-C or a failed job: stop now, not after the queued jobs
            stop_pool(pool)
            raise
        pool.shutdown()


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel a pool's queued jobs and end the running ones at once. Their run folders hold no
    ``result.json`` yet, so a ``--resume`` runs those jobs again from the start."""
    workers = list(getattr(pool, "_processes", {}).values())  # no public handle on them
    pool.shutdown(wait=False, cancel_futures=True)
    for process in workers:
        process.terminate()
    for process in workers:
        process.join(timeout=5)


def run_in_scratch(fn: RunFn, job: Job) -> tuple[dict[str, Any], dict[str, bytes]]:
    """Run ``fn(job)`` with its folder moved to a temporary one on this machine; return the
    result and the folder's files (relative path -> bytes) for the launcher to write."""
    with tempfile.TemporaryDirectory(prefix="study-job-") as scratch:
        out = Path(scratch) / "run"
        result = fn({**job, "out": str(out)})
        files = {
            str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()
        }
    return result, files


def land_files(out: str | Path, files: dict[str, bytes]) -> None:
    """Write a job's files into its run folder; ``result.json`` last, so that a folder with a
    result is always complete."""
    out = Path(out).resolve()
    for name in sorted(files, key=lambda n: n == "result.json"):
        target = (out / name).resolve()
        if out not in target.parents:
            raise ValueError(f"a job sent back a file outside its run folder: {name!r}")
        target.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(target, files[name])


class RayExecutor:
    """Jobs as Ray tasks (``pip install '.[ray]'``), one CPU each.

    ``address``: a running cluster's address (``ray://host:10001`` or ``host:6379``), else
    ``RAY_ADDRESS``, else a local Ray instance with ``num_cpus`` CPUs. Every node needs this
    project installed (``pip install '.[study,ray]'``), or pass a ``runtime_env``.
    """

    def __init__(self, address: str | None = None, num_cpus: int | None = None,
                 runtime_env: dict | None = None):  # fmt: skip
        try:
            import ray
        except ImportError as error:
            raise ImportError(
                "--executor ray needs Ray: pip install 'neat-vs-qlearning[ray]'"
            ) from error
        self._ray = ray
        address = address or os.environ.get("RAY_ADDRESS") or None
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"runtime_env": runtime_env} if runtime_env else {}
            if address is None:
                kwargs["num_cpus"] = num_cpus
            ray.init(address=address, include_dashboard=False, log_to_driver=False, **kwargs)
        self.workers = int(ray.cluster_resources().get("CPU", 1))

    def run(self, fn: RunFn, jobs: list[Job]) -> Iterator[tuple[int, dict[str, Any]]]:
        ray = self._ray
        task = ray.remote(num_cpus=1, max_retries=2)(run_in_scratch)
        pending = {}
        for i, job in enumerate(jobs):
            saved = finished_result(job)
            if saved is not None:
                yield i, saved
            else:
                pending[task.remote(fn, job)] = i
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                i = pending.pop(ref)
                result, files = ray.get(ref)
                land_files(jobs[i]["out"], files)
                yield i, result


def default_workers() -> int:
    """The local worker processes a study uses unless told: up to 2 (one per core of a small
    machine; ``--jobs`` sets more)."""
    return min(2, os.cpu_count() or 1)


def make_executor(name: str = "local", workers: int = 1, address: str | None = None) -> Executor:
    """The executor called ``name`` (``EXECUTORS``): ``workers`` local processes, or Ray at
    ``address`` (a local instance with ``workers`` CPUs when there is no address)."""
    if name == "local":
        return LocalExecutor(workers)
    if name == "ray":
        return RayExecutor(address, num_cpus=workers)
    raise ValueError(f"unknown executor {name!r}; use one of: {', '.join(EXECUTORS)}")
