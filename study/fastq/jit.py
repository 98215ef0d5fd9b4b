"""numba when it is installed, plain Python when it is not: the kernel's code is the same.

``njit`` compiles a function with numba (``cache=True``: the machine code is kept on disk next
to this package, or in ``$NUMBA_CACHE_DIR``, so only the first run on a machine pays the
compile time). Without numba, ``njit`` returns the function unchanged and ``prange`` is
``range``: the same kernel then runs as ordinary Python, correct but about as slow as the
reference loop, which is enough for small runs and keeps the package importable everywhere.
"""

from __future__ import annotations

try:
    import numba
except ImportError:  # the "fast" extra is not installed
    numba = None

HAVE_NUMBA = numba is not None
"""Is numba importable (``pip install '.[fast]'``)?"""

if numba is not None:
    prange = numba.prange

    def njit(*, parallel: bool = False, inline: bool = False):
        """Compile with numba in nopython mode, caching the result on disk."""
        return numba.njit(
            cache=True, parallel=parallel, nogil=True, inline="always" if inline else "never"
        )

    def set_threads(n: int | None) -> int:
        """Use ``n`` threads for ``prange`` loops (None: all cores); returns the count used."""
        n = numba.config.NUMBA_NUM_THREADS if n is None else n
        numba.set_num_threads(max(1, min(n, numba.config.NUMBA_NUM_THREADS)))
        return numba.get_num_threads()

else:
    prange = range

    def njit(*, parallel: bool = False, inline: bool = False):
        """numba is missing: leave the function as plain Python."""
        return lambda fn: fn

    def set_threads(n: int | None) -> int:
        return 1
