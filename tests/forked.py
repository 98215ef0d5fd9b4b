"""One forked child running one call: what the tutorials test and the reliability tests'
launcher both do to skip a fresh interpreter's start (imports, numba's kernels, tables).

POSIX only (``os.fork``); the forking process must have no threads of its own."""

import os
import sys
import traceback
from collections.abc import Callable


def fork_call(body: Callable[[], int]) -> int:
    """Fork; in the child run ``body()`` and exit with the code it returns (1, with the
    traceback on stderr, if it raises), Python's streams flushed first; in the parent return
    the child's pid. The child never returns into the caller's code."""
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid:
        return pid
    code = 1
    try:
        code = body()
    except BaseException:
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
