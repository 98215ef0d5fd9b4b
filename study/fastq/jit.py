"""numba when it is installed, plain Python when it is not: the kernel's code is the same.

``njit`` compiles a function with numba in nopython mode, releasing the GIL (the trainer runs
learners on threads) and caching the machine code on disk (``cache=True``: next to this
package, or in ``$NUMBA_CACHE_DIR``), so only the first run on a machine pays the compile
time. ``inline=True`` inlines a small helper into its callers. Without numba, ``njit`` returns
the function unchanged: the same kernel then runs as ordinary Python, correct but about as slow
as the reference loop, which is enough for small runs and keeps the package importable
everywhere.
"""

from __future__ import annotations

try:
    import numba
except ImportError:  # the "fast" extra is not installed
    numba = None

HAVE_NUMBA = numba is not None
"""Is numba importable (``pip install '.[fast]'``)?"""


def njit(*, inline: bool = False):
    """Compile with numba (if installed), caching the result on disk."""
    if numba is None:
        return lambda fn: fn
    return numba.njit(cache=True, nogil=True, inline="always" if inline else "never")
