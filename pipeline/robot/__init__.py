"""robot."""

# IK and collision batches get a thread per this many rows, at most their n_threads; below it a
# batch runs in the calling thread (a parallel region costs ~10 µs)
MIN_ROWS_PER_THREAD = 16
