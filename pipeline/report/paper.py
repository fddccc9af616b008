"""The paper's numbers (Wan, Harada, Kanehiro; ``preparatory-manipulation-planning.tex``).

Table I ("Time cost", seconds; online cost and # paths are means of 10 executions; Intel Xeon
2.8 GHz, Python 2.7) and Table II ("Performance of different planners", successes out of 10
random tasks over the five objects). ``None`` marks the paper's ×.
"""

from __future__ import annotations

# robot -> column -> value. Online: IK,CD(G_i), IK,CD(G_g), SG, t; offline: gp (grasp planning),
# pp (placement planning), IK,CD(G_x), hp (hand-over planning), IK,CD(G_o), t.
TABLE_I: dict[str, dict[str, float]] = {
    "nextage": {
        "dofs": 12,
        "ikcd_init_s": 8.00,
        "ikcd_goal_s": 13.72,
        "sg_s": 2.29,
        "online_s": 24.01,
        "gp_s": 12.40,
        "pp_s": 7.21,
        "ikcd_gx_s": 1702.11,
        "hp_s": 32.59,
        "ikcd_go_s": 1490.01,
        "offline_s": 3244.32,
        "n_paths": 13.50,
    },
    "hrp5p": {
        "dofs": 18,
        "ikcd_init_s": 20.23,
        "ikcd_goal_s": 38.40,
        "sg_s": 2.07,
        "online_s": 60.70,
        "gp_s": 10.22,
        "pp_s": 12.73,
        "ikcd_gx_s": 3397.10,
        "hp_s": 54.29,
        "ikcd_go_s": 3670.27,
        "offline_s": 7177.20,
        "n_paths": 6.48,
    },
    "hrp2kai": {
        "dofs": 14,
        "ikcd_init_s": 10.65,
        "ikcd_goal_s": 19.88,
        "sg_s": 1.44,
        "online_s": 31.97,
        "gp_s": 18.35,
        "pp_s": 11.36,
        "ikcd_gx_s": 2552.51,
        "hp_s": 26.18,
        "ikcd_go_s": 1901.75,
        "offline_s": 4510.05,
        "n_paths": 2.22,
    },
}

# condition -> planner -> (successes, tasks) or None (×, not applicable)
TABLE_II: dict[str, dict[str, tuple[int, int] | None]] = {
    "ir-gr": {"single": (7, 10), "dual": (8, 10), "auto": (10, 10)},
    "il-gl": {"single": (5, 10), "dual": (8, 10), "auto": (9, 10)},
    "ir-gl": {"single": None, "dual": (10, 10), "auto": (10, 10)},
    "il-gr": {"single": None, "dual": (10, 10), "auto": (10, 10)},
}
