"""``study.executors``: local processes and Ray run the same jobs to the same results, which land
in the launcher's run folders; finished jobs are not run again."""

import json
import os

import pytest

from study.executors import LocalExecutor, land_files, make_executor, run_in_scratch
from tests.study.budgets import TINY_COMPARE


def write_job(job):
    """A job that writes two files into its folder (picklable: a module-level function)."""
    from pathlib import Path

    out = Path(job["out"])
    out.mkdir(parents=True, exist_ok=True)
    (out / "sub").mkdir(exist_ok=True)
    (out / "sub" / "data.txt").write_text(f"seed {job['seed']}")
    result = {"seed": job["seed"], "pid": os.getpid()}
    (out / "result.json").write_text(json.dumps(result))
    return result


def test_local_processes_run_every_job_once(tmp_path):
    jobs = [{"seed": s, "out": str(tmp_path / f"j{s}")} for s in range(5)]
    seen = dict(LocalExecutor(2).run(write_job, jobs))
    assert sorted(seen) == list(range(5))
    assert [seen[i]["seed"] for i in range(5)] == list(range(5))
    assert len({r["pid"] for r in seen.values()} - {os.getpid()}) >= 1  # in other processes
    assert [r["seed"] for _, r in LocalExecutor(1).run(write_job, jobs)] == list(range(5))


def test_a_scratch_run_sends_back_its_files_and_they_land(tmp_path, read_json):
    result, files = run_in_scratch(write_job, {"seed": 7, "out": str(tmp_path / "never")})
    assert result["seed"] == 7 and not (tmp_path / "never").exists()
    assert files == {"result.json": json.dumps(result).encode(), "sub/data.txt": b"seed 7"}
    land_files(tmp_path / "run", files)
    assert (tmp_path / "run" / "sub" / "data.txt").read_text() == "seed 7"
    assert read_json(tmp_path / "run" / "result.json") == result


def test_landing_refuses_a_file_outside_the_run_folder(tmp_path):
    with pytest.raises(ValueError, match="outside its run folder"):
        land_files(tmp_path / "run", {"../escape.txt": b"x"})
    assert not (tmp_path / "escape.txt").exists()


def test_an_unknown_executor_is_named():
    with pytest.raises(ValueError, match="unknown executor 'dask'"):
        make_executor("dask")


@pytest.mark.slow
def test_ray_runs_a_comparison_like_local_processes(tmp_path, read_json, run_cli):
    """A local Ray instance (2 CPUs) runs a tiny comparison; its results, written into the
    launcher's folder, equal a local run's except for the timings."""
    ray = pytest.importorskip("ray")
    config = tmp_path / "tiny.toml"
    config.write_text(TINY_COMPARE, encoding="utf-8")
    args = ["--config", config]
    assert run_cli(["compare", *args, "--jobs", "1", "--out", tmp_path / "local"]) == 0
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        assert run_cli(["compare", *args, "--executor", "ray", "--out", tmp_path / "ray"]) == 0
    finally:
        ray.shutdown()

    def comparable(folder):
        rows = read_json(folder / "results.json")
        return [{k: v for k, v in r.items() if "seconds" not in k} for r in rows]

    assert comparable(tmp_path / "ray") == comparable(tmp_path / "local")
    for run in (tmp_path / "local" / "runs").iterdir():
        twin = tmp_path / "ray" / "runs" / run.name
        assert sorted(p.name for p in twin.iterdir()) == sorted(p.name for p in run.iterdir())
        assert (twin / "test_episodes.csv").read_bytes() == (run / "test_episodes.csv").read_bytes()
