"""The study's two Q-learning figures, drawn with matplotlib (imported only here, lazily).

Implements: the study, Q-Learning results figures (average reward per 100 training episodes;
reward per episode over the test episodes).
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from qlearn.fileio import atomic_write_bytes


class Returns(Protocol):
    """What the plots read from a ``qlearn.History``."""

    returns: list[float]

    def __len__(self) -> int: ...

    def window_means(self, window: int = 100) -> tuple[np.ndarray, np.ndarray]: ...


def _figure() -> tuple[Any, Any]:
    """A figure and its axes, without pyplot (no GUI backend, no global figure state)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4.5))
    return fig, fig.add_subplot()


def _save(fig: Any, path: str | os.PathLike) -> Path:
    fmt = Path(path).suffix.lstrip(".") or "png"
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, dpi=120)
    return atomic_write_bytes(path, buffer.getvalue())


def plot_training(
    history: Returns, path: str | os.PathLike, window: int = 100, title: str = ""
) -> Path:
    """Average reward per ``window`` training episodes, against the episode number."""
    fig, ax = _figure()
    ends, means = history.window_means(window)
    ax.plot(ends, means, marker="o" if len(ends) < 50 else None, lw=1.5)
    ax.set_xlabel("episode")
    ax.set_ylabel(f"average reward per {window} episodes")
    ax.set_title(title or "Q-learning: training")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_inference(history: Returns, path: str | os.PathLike, title: str = "") -> Path:
    """Reward of each test episode, with the mean as a dashed line."""
    fig, ax = _figure()
    episodes = range(1, len(history) + 1)
    ax.plot(episodes, history.returns, marker=".", lw=1)
    if len(history):
        mean = sum(history.returns) / len(history)
        ax.axhline(mean, ls="--", color="gray", label=f"mean {mean:.2f}")
        ax.legend()
    ax.set_xlabel("test episode")
    ax.set_ylabel("reward")
    ax.set_title(title or "Q-learning: inference")
    ax.grid(alpha=0.3)
    return _save(fig, path)
