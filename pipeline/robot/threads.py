"""How many numba threads a batch of independent rows gets."""

from __future__ import annotations

# IK and collision batches get a thread per this many rows, at most their n_threads; below it a
# batch runs in the calling thread (a parallel region costs ~10 µs)
MIN_ROWS_PER_THREAD = 16


def numba_threads(n_rows: int, n_threads: int, rows_per_thread: int = MIN_ROWS_PER_THREAD) -> int:
    """Threads for a numba kernel over ``n_rows`` independent rows: at most ``n_threads`` and
    numba's own, one per ``rows_per_thread`` rows; 1 means the calling thread."""
    import numba as nb

    most = int(nb.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    return max(1, min(n_threads, most, n_rows // rows_per_thread))
