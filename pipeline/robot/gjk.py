"""coal's collision requests as the planner sets them: GJK's tolerance and initial guess."""

from __future__ import annotations

import warnings
from typing import Any

import coal

# coal's GJK stops at this tolerance (metres). Its default, 1e-6, lets a boolean query
# (enable_contact off) report no collision for boxes that overlap by up to ~1.2 mm: measured on
# 60 000 hand-over release rows of nextage x ttube at paper scale, 12 rows whose exact signed
# distance is -0.0001 to -1.17 mm passed; at 1e-8 and 1e-9 every one of them is caught, nothing
# else changes (tests/robot/test_collision.py). No cost measured (13.8 vs 13.8 us per row).
GJK_TOLERANCE = 1e-9


def tight_gjk(req: Any) -> Any:
    """A coal ``CollisionRequest`` for the planner's queries (every one goes through this):
    GJK to :data:`GJK_TOLERANCE`, and started from coal's default guess, not from the last
    query of the same pair (pinocchio's requests cache it). With the cache, a touching pair
    (|distance| <= ~2 um) was reported colliding or free depending on which row the pool had
    checked before: measured on hrp5p's waist box against a shoulder cylinder, 8 of 2.2 M
    paper-scale hand-over rows flipped with the batch. Returns ``req``."""
    req.gjk_tolerance = GJK_TOLERANCE
    req.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
    with warnings.catch_warnings():  # deprecated in coal 3, still read by its GJK solver
        warnings.simplefilter("ignore", DeprecationWarning)
        req.enable_cached_gjk_guess = False
    return req


def boolean_requests(pool: Any) -> Any:
    """Set every request of a pinocchio pool (``GeometryPool`` or a broad-phase pool) for the
    planner's yes/no queries: no contacts, no security margin, :func:`tight_gjk`. Returns the
    pool."""
    for gd in pool.getGeometryDatas():
        for req in gd.collisionRequests:
            req.enable_contact = False
            req.security_margin = 0.0
            tight_gjk(req)
    return pool
