"""The heavy stages' map: a run that fails mid-way resumes from its kept chunks to the same
result, chunks of other inputs are not picked up, a run that will not fit stops early, and a
result with nothing feasible stops with one line."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import ConfigError, ResourceError
from pipeline.resumable import Budget, require_feasible, resumable_map, resume_folder
from tests.conftest import make_config, section

CALLS: list[int] = []  # chunk starts computed in this process (n_jobs=1: no workers)


def _work(lo: int, hi: int, seed: int, scale: float, fail_at: int | None) -> dict[str, np.ndarray]:
    if fail_at is not None and lo <= fail_at < hi:
        raise RuntimeError(f"killed at item {fail_at}")
    CALLS.append(lo)
    rng = np.random.default_rng(seed)
    return {"x": np.arange(lo, hi) * scale + rng.random(hi - lo), "lo": np.array([lo])}


def _map(partial, *, fail_at=None, key=("inputs", 1), **kw):  # noqa: ANN001, ANN202
    return resumable_map(
        _work,
        100,
        compute=kw.pop("compute", section("compute", n_jobs=1)),
        seed=7,
        chunk_size=10,
        args=(2.0, fail_at),
        resume=partial,
        key=key,
        **kw,
    )


def _same(a: list[dict[str, np.ndarray]], b: list[dict[str, np.ndarray]]) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert x.keys() == y.keys()
        for k in x:
            np.testing.assert_array_equal(x[k], y[k])


def test_a_run_that_fails_mid_way_resumes_to_the_same_result(tmp_path):
    fresh = _map(None)
    CALLS.clear()
    with pytest.raises(RuntimeError, match="killed at item 43"), resume_folder(tmp_path) as p:
        _map(p, fail_at=43)
    assert CALLS == [0, 10, 20, 30]  # chunk 4 failed, the rest never ran
    kept = sorted(f.name for f in (tmp_path / ".partial").rglob("chunk_*.npz"))
    assert kept == [f"chunk_{i:06d}.npz" for i in range(4)]  # the folder outlives the error
    CALLS.clear()
    with resume_folder(tmp_path) as p:
        resumed = _map(p)
    assert CALLS == list(range(40, 100, 10))  # only the chunks that were not done
    _same(resumed, fresh)
    assert not (tmp_path / ".partial").exists()  # removed once the block ends


def test_chunks_of_other_inputs_are_not_reused(tmp_path):
    partial = tmp_path / ".partial"
    with pytest.raises(RuntimeError):
        _map(partial, fail_at=55, label="left")
    CALLS.clear()
    _map(partial, key=("inputs", 2), label="left")  # another run: its own folder
    assert len(CALLS) == 10
    CALLS.clear()
    _map(partial, label="right")  # another label (the other arm): its own folder
    assert len(CALLS) == 10
    assert sorted(p.name.split("-")[0] for p in partial.iterdir()) == ["left", "left", "right"]


def test_two_workers_resume_to_the_bytes_of_one(tmp_path):
    partial = tmp_path / ".partial"
    with pytest.raises(RuntimeError):
        _map(partial, fail_at=71)
    two = _map(partial, compute=section("compute", n_jobs=2))
    _same(two, _map(None))


def test_a_run_that_will_not_fit_stops_early_and_keeps_its_chunks(tmp_path, monkeypatch):
    import pipeline.memory

    monkeypatch.setattr(pipeline.memory, "available_bytes", lambda: 1_000)
    partial = tmp_path / ".partial"
    budget = Budget(3.0, "use a bigger machine")
    CALLS.clear()
    with pytest.raises(ResourceError) as err:
        _map(partial, budget=budget, desc="job a/b")
    msg = str(err.value)
    assert msg.startswith("job a/b: needs about ") and msg.endswith("; use a bigger machine")
    assert "projected from 1 of 10 chunks" in msg and "\n" not in msg
    assert CALLS == [0] and len(list(partial.rglob("chunk_*.npz"))) == 1
    # compute.memory_check=false: the same run goes on from the kept chunk
    off = section("compute", n_jobs=1, memory_check=False)
    _same(_map(partial, budget=budget, compute=off), _map(None))


def test_nothing_feasible_is_one_line_naming_the_cause_and_the_switch(tmp_path):
    from pipeline.inputs.robot import load_robot

    cfg = make_config(tmp_path, ["robot=nextage", "object=ttube"])
    robot = load_robot(cfg.robot, cfg.gripper)
    args = dict(robot=robot, desc="ikcd nextage/ttube", what="(pose, grasp)")
    switch = "ikcd.allow_empty=true writes the empty table"
    with pytest.raises(ConfigError) as err:
        counts = {"ik_fail": 3, "out_of_reach": 9}
        require_feasible(counts, allow_empty=False, switch=switch, **args)
    assert str(err.value) == (
        "ikcd nextage/ttube: no feasible (pose, grasp) for either arm: 75 % out_of_reach "
        "(9 of 12 rows): the targets are farther than the arms reach: move robot.table (or "
        "handover_box) closer (ikcd.allow_empty=true writes the empty table)"
    )
    require_feasible({"out_of_reach": 9}, allow_empty=True, switch=switch, **args)
    require_feasible({"ok": 1, "out_of_reach": 9}, allow_empty=False, switch=switch, **args)
    require_feasible({}, allow_empty=False, switch=switch, **args)  # nothing checked: no error
