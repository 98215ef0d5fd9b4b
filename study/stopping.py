"""Stopping a run at a clean point: Ctrl-C (SIGINT) or SIGTERM asks, the run decides when.

A training loop that can only save exactly at certain points (Q-learning: between two episodes)
runs inside ``stop_at_boundary()``. While it runs, the first SIGINT or SIGTERM only sets
``StopRequest.requested`` and prints ``message``; the loop checks the flag at its next clean
point, saves, and stops (``study.q_run`` then raises ``KeyboardInterrupt``, so the command ends
as after any Ctrl-C). A second SIGINT raises ``KeyboardInterrupt`` at once: nothing more is
saved, and the run resumes from its last save.

Outside the main thread (signal handlers cannot be set there), or when SIGINT is ignored (a
background job), the signal handling is left as it is and the flag never rises on its own.
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass
class StopRequest:
    """Set to ``requested = True`` by the first SIGINT or SIGTERM inside ``stop_at_boundary``."""

    requested: bool = False


@contextmanager
def stop_at_boundary(message: str) -> Iterator[StopRequest]:
    """Defer SIGINT and SIGTERM to the caller's next clean point while the block runs."""
    stop = StopRequest()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def on_signal(signum, frame) -> None:
        if stop.requested and signum == signal.SIGINT:
            raise KeyboardInterrupt  # asked twice: stop now
        stop.requested = True
        print(f"\n{message}", file=sys.stderr, flush=True)

    caught = [signal.SIGTERM]
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        caught.append(signal.SIGINT)
    previous = {signum: signal.signal(signum, on_signal) for signum in caught}
    try:
        yield stop
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
