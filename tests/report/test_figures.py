"""The report's online-time figure shows Table I's statistic: each stack's total is Table I's
mean t per task (and not the median, which a skewed sample tells apart)."""

from __future__ import annotations

import numpy as np
import polars as pl

from pipeline.report import figures, tables


def _online() -> pl.DataFrame:
    rng = np.random.default_rng(0)
    rows = []
    for robot, obj, n in (("nextage", "ttube", 9), ("nextage", "drill", 5), ("hrp5p", "ttube", 7)):
        parts = rng.lognormal(-3.0, 1.2, size=(n, 4))  # skewed: mean != median
        for p in parts:
            rows.append(
                dict(zip(("ikcd_init_s", "ikcd_goal_s", "sg_s", "search_s"), p, strict=True))
                | {"online_s": float(p.sum()), "n_paths": 3, "robot": robot, "object": obj}
            )
    return pl.DataFrame(rows)


def test_online_figure_totals_are_table_one():
    online = _online()
    table = tables.time_cost(online, pl.DataFrame(), {"nextage": 12, "hrp5p": 18})
    table = table.filter(pl.col("object") != tables.ALL)
    ax = figures.online_figure(online).axes[0]
    labels = [t.get_text() for t in ax.get_xticklabels()]
    totals = np.zeros(len(labels))
    for bar in ax.patches:  # the stacked parts of every bar
        totals[round(bar.get_x() + bar.get_width() / 2)] += bar.get_height()
    want = {f"{r}/{o}": t for r, o, t in table.select("robot", "object", "online_s").rows()}
    assert labels == sorted(want)
    np.testing.assert_allclose(totals, [want[k] for k in labels], rtol=1e-12)
    medians = dict(zip(labels, table.sort("robot", "object")["online_median_s"], strict=True))
    assert all(abs(want[k] - medians[k]) > 1e-3 for k in labels)  # the test tells them apart
    written = [t.get_text() for t in ax.texts]
    assert written == [f"{want[k]:.3f} s" for k in labels]
