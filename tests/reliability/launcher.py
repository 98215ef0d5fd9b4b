"""A warm launcher of ``study`` children for the reliability tests.

``python -m tests.reliability.launcher`` imports the libraries and loads what a small run
compiles and builds (numba's kernels from its cache, map1_loop's tables), then forks one child
per request, which runs ``study.cli.main(argv)`` as ``python -m study.cli ARGV`` would: SIGINT
raises KeyboardInterrupt, stdin is empty, stdout and stderr go to files. A fresh interpreter
pays about 1.7 s of CPU for that start; the tests start 17 children.

The children are real processes that get real signals; only their start is shared. Requests
and replies are JSON lines on the launcher's stdin and stdout:

- ``{"run": argv, "stdout": path, "stderr": path}`` -> ``{"pid": pid}``
- ``{"poll": pid}`` -> ``{"code": exit code or null}``
- ``{"wait": pid, "timeout": seconds}`` -> ``{"code": exit code or null (timed out)}``

Exit codes are ``subprocess.Popen``'s: negative for a child ended by a signal. When its stdin
closes, the launcher kills the children still running and ends."""

import json
import os
import signal
import sys
import tempfile
import time

from tests.forked import fork_call


def warm_up() -> None:
    """One tiny run of each command, in a folder that is then removed: every kernel a child
    calls is loaded, and map1_loop's tables are in this process's cache."""
    from study.cli import main

    quiet = ["--max-steps", "20", "--test-episodes", "1", "--no-figures"]
    with tempfile.TemporaryDirectory() as folder, open(os.devnull, "w") as null:
        stdout, stderr = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = null
        try:
            main(["qlearn", "--episodes", "2", *quiet, "--out", f"{folder}/q"])
            main(["neat", "--generations", "1", "--pop", "4", *quiet, "--out", f"{folder}/n"])
        finally:
            sys.stdout, sys.stderr = stdout, stderr


def child(argv: list[str], out: int, err: int) -> int:
    """In the forked child: ``study.cli.main(argv)`` with the given output files; its exit
    code, as the ``python -m study.cli`` process's would be."""
    signal.signal(signal.SIGINT, signal.default_int_handler)  # as a fresh interpreter has
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    os.dup2(os.open(os.devnull, os.O_RDONLY), 0)
    os.dup2(out, 1)
    os.dup2(err, 2)
    from study.cli import main

    try:
        return main(argv)
    except SystemExit as exc:  # argparse's own exits
        return exc.code if isinstance(exc.code, int) else 1
    except KeyboardInterrupt:  # uncaught: a fresh interpreter would end by the signal
        sys.stdout.flush()
        sys.stderr.flush()
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGINT)
        return 130


def serve() -> None:
    codes: dict[int, int] = {}

    def reap(pid: int, block: bool) -> int | None:
        if pid not in codes:
            done, status = os.waitpid(pid, 0 if block else os.WNOHANG)
            if done == pid:
                codes[pid] = os.waitstatus_to_exitcode(status)
        return codes.get(pid)

    def reply(message: dict) -> None:
        sys.stdout.write(json.dumps(message) + "\n")
        sys.stdout.flush()

    warm_up()
    reply({"ready": os.getpid()})
    running: list[int] = []
    for line in sys.stdin:
        request = json.loads(line)
        if "run" in request:
            flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC
            out, err = (os.open(request[k], flags, 0o644) for k in ("stdout", "stderr"))
            argv = [str(a) for a in request["run"]]
            pid = fork_call(lambda: child(argv, out, err))  # noqa: B023 (called at once)
            os.close(out)
            os.close(err)
            running.append(pid)
            reply({"pid": pid})
        elif "poll" in request:
            reply({"code": reap(request["poll"], block=False)})
        else:
            end = time.monotonic() + request["timeout"]
            while reap(request["wait"], block=False) is None and time.monotonic() < end:
                time.sleep(0.005)
            reply({"code": codes.get(request["wait"])})
    for pid in running:
        if pid not in codes:
            os.kill(pid, signal.SIGKILL)
            reap(pid, block=True)


if __name__ == "__main__":
    # a background job starts with SIGINT ignored (FACTS, "SIGINT and background jobs")
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    serve()
