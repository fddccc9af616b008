"""robot."""

from typing import Any

# IK and collision batches get a thread per this many rows, at most their n_threads; below it a
# batch runs in the calling thread (a parallel region costs ~10 µs)
MIN_ROWS_PER_THREAD = 16

# coal's GJK stops at this tolerance (metres). Its default, 1e-6, lets a boolean query
# (enable_contact off) report no collision for boxes that overlap by up to ~1.2 mm: measured on
# 60 000 hand-over release rows of nextage x ttube at paper scale, 12 rows whose exact signed
# distance is -0.0001 to -1.17 mm passed; at 1e-8 and 1e-9 every one of them is caught, nothing
# else changes, and the result no longer depends on the batch's row order or on the pool kind
# (tests/robot/test_collision.py). No cost measured (13.8 vs 13.8 us per row).
GJK_TOLERANCE = 1e-9


def tight_gjk(req: Any) -> Any:
    """A coal ``CollisionRequest`` with its GJK tolerance set to :data:`GJK_TOLERANCE`
    (every collision query of the planner goes through this). Returns ``req``."""
    req.gjk_tolerance = GJK_TOLERANCE
    return req
