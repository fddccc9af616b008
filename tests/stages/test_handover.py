"""The handover stage: held-object feasibility per arm and collision-free grasp pairs."""

from __future__ import annotations

import numpy as np
import polars as pl
import pytest

from pipeline import catalog, io, schemas
from pipeline.feasibility.handover import gripper_pair_clear
from pipeline.inputs.robot import load_robot
from pipeline.robot.gripper import Gripper
from tests.conftest import make_config, run_stage
from tests.robot.helpers import gripper_config


@pytest.fixture(scope="module")
def handover_data(smoke_data):
    tmp, _ = smoke_data
    cfg = run_stage(
        tmp, "handover", ["robot=nextage", "object=ttube", "scale=smoke", "compute.n_jobs=1"]
    )
    d = catalog.output_dir(cfg, "handover", robot="nextage", object="ttube")
    grasps = io.read_table(
        catalog.path(cfg, "grasps", gripper="robotiq85", object="ttube"), "grasps"
    )
    return (
        cfg,
        io.read_table(d / "handover_poses.parquet", "handover_poses"),
        io.read_table(d / "handover_grasps.parquet", "handover_grasps"),
        io.read_table(d / "handover_pairs.parquet", "handover_pairs"),
        grasps,
    )


def test_pose_count_matches_scale(handover_data):
    cfg, poses, hg, _, grasps = handover_data
    n_dirs = 12  # icosphere level 0
    lattice = int(np.prod(cfg.scale.handover_lattice))
    assert poses.height == lattice * n_dirs * cfg.scale.n_rolls
    assert hg.height == 2 * poses.height * grasps.height


def test_feasible_rows_hold_the_object_and_respect_the_cone(handover_data):
    cfg, poses, hg, _, grasps = handover_data
    robot = load_robot(cfg.robot, cfg.gripper)
    world_T_obj = poses["world_T_obj"].to_numpy().reshape(-1, 4, 4)
    obj_T_grasp = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
    for arm, side in (("right", 1.0), ("left", -1.0)):
        ok = hg.filter((pl.col("arm") == arm) & (pl.col("status") == "ok"))
        assert ok.height > 0
        want = world_T_obj[ok["handover_id"].to_numpy()] @ obj_T_grasp[ok["grasp_id"].to_numpy()]
        got = robot.fk(arm, np.array(ok["q_grasp"].to_list()))
        np.testing.assert_allclose(got[:, :3, 3], want[:, :3, 3], atol=1e-4)
        assert np.all(side * want[:, 1, 2] >= np.cos(np.deg2rad(60.0)) - 1e-9)
    outside = hg.filter(pl.col("status") == "approach_cone")
    assert outside.height > 0 and outside["q_grasp"].null_count() == outside.height


def test_ok_pairs_are_feasible_for_both_arms_and_clear(handover_data):
    cfg, _, hg, pairs, grasps = handover_data
    ok = pairs.filter(pl.col("status") == "ok")
    assert ok.height > 0
    feas = hg.filter(pl.col("status") == "ok").select("arm", "handover_id", "grasp_id")
    left = feas.filter(pl.col("arm") == "left").rename({"grasp_id": "grasp_left"}).drop("arm")
    right = feas.filter(pl.col("arm") == "right").rename({"grasp_id": "grasp_right"}).drop("arm")
    joined = ok.join(left, on=["handover_id", "grasp_left"]).join(
        right, on=["handover_id", "grasp_right"]
    )
    assert joined.height == ok.height
    g = Gripper.from_config(gripper_config("robotiq85"))
    T = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
    jaw = grasps["jaw_width_m"].to_numpy()
    clear = gripper_pair_clear(g, T, jaw, ok["grasp_left"].to_numpy(), ok["grasp_right"].to_numpy())
    assert clear.all()


def _pair_grasps(pairs: pl.DataFrame, hg: pl.DataFrame):  # noqa: ANN202
    """Per arm, each pair's configuration at its grasp (n, dof) and its grasp ids (n,)."""
    q, g = {}, {}
    for arm in ("left", "right"):
        joined = pairs.join(
            hg.filter(pl.col("arm") == arm).rename({"grasp_id": f"grasp_{arm}"}),
            on=["handover_id", f"grasp_{arm}"],
            maintain_order="left",
        )
        assert joined.height == pairs.height
        q[arm], g[arm] = np.array(joined["q_grasp"].to_list()), joined[f"grasp_{arm}"].to_numpy()
    return q, g


def test_the_pairs_need_no_second_self_check(handover_data):
    """The pair check leaves self collision out (each grasp row passed it per arm, with the
    other arm at home): checked again at every arm-checked pair's two configurations, it
    finds nothing, so the statuses are those of the check with it."""
    cfg, _, hg, pairs, grasps = handover_data
    robot = load_robot(cfg.robot, cfg.gripper)
    checked = pairs.filter(pl.col("status").is_in(["ok", "arm_collision", "approach_collision"]))
    assert checked.height > 0
    grasp_jaw = grasps["jaw_width_m"].to_numpy()
    q, g = _pair_grasps(checked, hg)
    jaw = {arm: grasp_jaw[g[arm]] for arm in q}
    one_each = {a: np.arange(checked.height) for a in q}
    st = robot.scene.check_pairs(q, jaw, one_each, categories=("self_collision",))
    assert (st == "ok").all()


def test_grippers_known_apart_leave_the_statuses_unchanged(handover_data, monkeypatch):
    """Pairs whose grippers are more than twice the IK's reach apart in the object frame (an IK
    solution puts each TCP within 0.1 mm and 1 mrad of its grasp) skip the gripper-gripper
    pairs in the arm check's broad phase: fewer rows reach coal, and every output is the one
    without the skip."""
    from pipeline.feasibility.handover import HandoverSpec, ik_gripper_margin_m, solve_poses
    from pipeline.inputs.feasibility import key_pose_params
    from pipeline.inputs.mesh import load_mesh_outputs
    from pipeline.inputs.robot import robot_with_object
    from pipeline.robot import collision
    from pipeline.stages.handover import pair_clearance

    cfg, poses, _, _, grasps = handover_data
    parts = load_mesh_outputs(cfg, "ttube").parts
    robot = robot_with_object(cfg.robot, cfg.gripper, "ttube", parts)
    g = Gripper.from_config(cfg.gripper)
    T = grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4)
    jaw = grasps["jaw_width_m"].to_numpy()
    params = key_pose_params(cfg)
    margin = ik_gripper_margin_m(g, params.ik)
    assert 1e-4 < margin < 5e-4  # 0.1 mm + 1 mrad x the gripper's reach from its TCP
    ok, apart = pair_clearance(g, T, jaw, cfg, margin)
    assert apart.any() and not (apart & ~ok).any()
    base = dict(
        world_T_obj=poses["world_T_obj"].to_numpy().reshape(-1, 4, 4),
        obj_T_grasp=T,
        jaw_m=jaw,
        open_jaw_m=g.open_jaw(jaw),
        pair_ok=ok,
        params=params,
        cone_deg=cfg.handover.approach_cone_deg,
        max_pairs_per_pose=None,
    )
    coal_rows: list[int] = []
    run = collision.CollisionScene._run

    def counted(self, pool, Q):  # noqa: ANN001, ANN202
        coal_rows.append(len(Q))
        return run(self, pool, Q)

    monkeypatch.setattr(collision.CollisionScene, "_run", counted)
    outs, n_coal = [], []
    for known in (None, apart):
        coal_rows.clear()
        spec = HandoverSpec(**base, pair_apart=known, apart_margin_m=margin)
        outs.append(solve_poses(robot, "ttube", spec, 0, poses.height))
        n_coal.append(sum(coal_rows))
    assert outs[0].keys() == outs[1].keys()
    for key in outs[0]:
        np.testing.assert_array_equal(outs[0][key], outs[1][key], err_msg=key)
    assert (outs[0]["pair_status"] == 0).sum() > 0  # some pairs reach the arm checks as ok
    assert n_coal[1] < n_coal[0]


def test_the_release_check_rejects_pairs_whose_open_fingers_hit_the_other_arm(
    smoke_data, handover_data, tmp_path
):
    """``handover.release_check`` (on by default): against a run without it, the same pairs,
    the same statuses but for ``ok`` pairs whose hand events collide (an arm open at its grasp,
    the other closed at its grasp, either way round), which become ``release_collision``;
    checked configuration by configuration with :meth:`Robot.check` (not the stage's pooled
    :meth:`CollisionScene.check_pairs`)."""
    tmp, _ = smoke_data
    for stage in ("mesh", "grasps", "placements", "poses", "ikcd"):
        (tmp_path / "processed").mkdir(exist_ok=True)
        (tmp_path / "processed" / stage).symlink_to(tmp / "processed" / stage)
    common = ["robot=nextage", "object=ttube", "scale=smoke", "compute.n_jobs=1"]
    off = run_stage(tmp_path, "handover", [*common, "handover.release_check=false"])
    d = catalog.output_dir(off, "handover", robot="nextage", object="ttube")
    before = io.read_table(d / "handover_pairs.parquet", "handover_pairs")
    cfg, _, hg, got, grasps = handover_data
    assert cfg.handover.release_check
    keys = ["handover_id", "grasp_left", "grasp_right"]
    both = before.join(got, on=keys, suffix="_release", maintain_order="left")
    assert both.height == before.height == got.height
    changed = both.filter(pl.col("status") != pl.col("status_release"))
    assert changed.height > 0  # 46 of 2122 ok pairs at smoke scale
    assert set(changed["status"]) == {"ok"} and set(changed["status_release"]) == {
        "release_collision"
    }
    robot = load_robot(cfg.robot, cfg.gripper)
    jaw = grasps["jaw_width_m"].to_numpy()
    open_jaw = robot.grippers["left"].open_jaw(jaw)
    for rows, want_clear in ((changed, False), (got.filter(pl.col("status") == "ok"), True)):
        q, g = _pair_grasps(rows, hg)
        clear = np.ones(rows.height, dtype=bool)
        for opener, holder in (("left", "right"), ("right", "left")):
            st = robot.check(
                robot.full_q(q),
                jaw_m={opener: open_jaw[g[opener]], holder: jaw[g[holder]]},
                categories=("self_collision", "arm_collision"),
            )
            clear &= st == "ok"
        assert (clear == want_clear).all()


def test_the_release_check_of_the_fingers_alone_equals_the_whole_check(handover_data):
    """The stage's release check looks only at the opener's fingers and pads (the pairs it
    gets passed the arm check with both jaws closed, and each arm its self check): on every
    pair that reached it, the statuses are those of the check of every pair."""
    from pipeline.feasibility.handover import pair_release_status

    cfg, _, hg, pairs, grasps = handover_data
    robot = load_robot(cfg.robot, cfg.gripper)
    reached = pairs.filter(pl.col("status").is_in(["ok", "release_collision"]))
    q, g = _pair_grasps(reached, hg)
    jaw = grasps["jaw_width_m"].to_numpy()
    closed = {a: jaw[g[a]] for a in q}
    opened = {a: robot.grippers[a].open_jaw(jaw[g[a]]) for a in q}
    fingers = pair_release_status(robot, q, closed, opened, checked_closed=True)
    whole = pair_release_status(robot, q, closed, opened)
    np.testing.assert_array_equal(fingers, whole)
    # both outcomes, and the stage's own release statuses
    assert "ok" in whole and (whole != "ok").any()
    assert (whole != "ok").sum() == (reached["status"] == "release_collision").sum()


def test_same_grasp_for_both_hands_collides():
    g = Gripper.from_config(gripper_config("robotiq85"))
    T = np.stack([np.eye(4), np.eye(4)])
    T[1, :3, 3] = [0.0, 0.0, 0.5]  # far apart along the approach
    out = gripper_pair_clear(g, T, np.array([0.03, 0.03]), np.array([0, 0]), np.array([0, 1]))
    assert out.tolist() == [False, True]


def test_pairs_are_complete_by_default(handover_data):
    """Every (left, right) pair of grasps feasible at a pose is in the table, and every pair
    whose grippers clear each other was arm-checked (no cap by default)."""
    cfg, _, hg, pairs, grasps = handover_data
    assert cfg.handover.max_pairs_per_pose is None
    ok = hg.filter(pl.col("status") == "ok").select("arm", "handover_id", "grasp_id")
    left = ok.filter(pl.col("arm") == "left").rename({"grasp_id": "grasp_left"}).drop("arm")
    right = ok.filter(pl.col("arm") == "right").rename({"grasp_id": "grasp_right"}).drop("arm")
    want = left.join(right, on="handover_id").sort("handover_id", "grasp_left", "grasp_right")
    got = pairs.select("handover_id", "grasp_left", "grasp_right")
    assert got.sort("handover_id", "grasp_left", "grasp_right").equals(want)
    assert set(pairs["status"].unique()) <= {
        "ok",
        "gripper_collision",
        "arm_collision",
        "approach_collision",
        "release_collision",
    }


def _block_poses() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Two hand-over poses of the motion tests' block, mirror images of each other in the
    robot's xz plane, and :func:`solve_poses` on them (every grasp of ``grasp_table``, no cone).

    Pose 0 (y = -0.1, on the right arm's side): the left hand's top-down grasps 0-3, the right
    hand's side grasps 4, 5 are feasible; pose 1 (y = +0.1) is its mirror image."""
    from pipeline.feasibility.handover import HandoverSpec, solve_poses
    from pipeline.geometry.poses import handover_orientations
    from tests.motion.conftest import JAW, KEY, grasp_table, scene

    robot, _ = scene()
    G = grasp_table()
    k = len(G)
    jaw = np.full(k, JAW)
    gl, gr = np.repeat(np.arange(k), k), np.tile(np.arange(k), k)
    pair_ok = gripper_pair_clear(robot.grippers["left"], G, jaw, gl, gr).reshape(k, k)
    ori = handover_orientations(0, 4)
    world_T_obj = np.tile(np.eye(4), (2, 1, 1))
    world_T_obj[0, :3, :3], world_T_obj[0, :3, 3] = ori[1], (0.4, -0.1, 0.4)
    world_T_obj[1, :3, :3], world_T_obj[1, :3, 3] = ori[11], (0.4, 0.1, 0.4)
    spec = HandoverSpec(world_T_obj, G, jaw, jaw + 0.004, pair_ok, KEY, None, None)
    return world_T_obj, solve_poses(robot, "block", spec, 0, 2)


def test_a_pair_whose_receiver_approach_hits_the_giver_arm_is_rejected():
    """At pose 0 the left hand's top-down grasps 1 and 3 (fingers closing along the world y)
    hold the block together with the right hand's side grasps, but when the right hand holds
    the block, the left gripper opened at its pre-grasp 5 cm above hits the right arm. The
    grasp-grasp configuration is clear, so only the approach check rejects those pairs; the
    mirrored pose rejects the mirrored pairs (there the left arm gives). Grasps 0 and 2 (fingers
    closing along the world x) are clear in both directions and stay ``ok``."""
    from pipeline.feasibility.grips import pair_arm_status
    from pipeline.feasibility.handover import PAIR_STATUSES
    from tests.motion.conftest import JAW, scene

    robot, _ = scene()
    _, out = _block_poses()
    got = {
        (int(h), int(gl), int(gr)): PAIR_STATUSES[s]
        for h, gl, gr, s in zip(
            out["pair_handover_id"],
            out["pair_left"],
            out["pair_right"],
            out["pair_status"],
            strict=True,
        )
    }
    want = {}
    for top in range(4):
        for side in (4, 5):
            status = "ok" if top in (0, 2) else "approach_collision"
            want[(0, top, side)] = want[(1, side, top)] = status
    assert got == want
    # the old check (both arms at their grasps) accepts every one of them
    k = 8
    h = np.array([key[0] for key in got])
    il = h * k + np.array([key[1] for key in got])
    ir = h * k + np.array([key[2] for key in got])
    st = pair_arm_status(
        robot, out["left_q_grasp"][il], out["right_q_grasp"][ir], np.full(len(h), JAW), JAW
    )
    assert (st == "ok").all()
    # what it hits: the receiver's open gripper against the giver's arm, the object aside
    bad = np.array([s != "ok" for s in got.values()])
    giver = np.where(h == 0, "right", "left")[bad]
    for g, i_l, i_r in zip(giver, il[bad], ir[bad], strict=True):
        r = "left" if g == "right" else "right"
        q_g = out[f"{g}_q_grasp"][i_l if g == "left" else i_r]
        q_r = out[f"{r}_q_pregrasp"][i_l if r == "left" else i_r]
        q = robot.full_q({g: q_g[None], r: q_r[None]})
        assert robot.check(q, jaw_m={g: JAW, r: JAW + 0.004})[0] == "arm_collision"


def test_the_held_object_is_checked_against_the_receiver():
    """:func:`pair_approach_status` attaches the object to the giver: a receiver whose closed
    fingers are inside the held block collides with it, the same arms with the fingers open
    around it (the grasp-grasp configuration of an ``ok`` pair) do not."""
    from pipeline.feasibility.handover import pair_approach_status
    from tests.motion.conftest import JAW, grasp_table, scene

    robot, _ = scene()
    _, out = _block_poses()
    G = grasp_table()
    gl, gr = 0, 4  # an ok pair at pose 0
    q = {"left": out["left_q_grasp"][[gl]], "right": out["right_q_grasp"][[gr]]}
    one = {a: np.array([JAW]) for a in ("left", "right")}
    grasps = {"left": G[[gl]], "right": G[[gr]]}
    for fingers, want in ((0.0, "object_collision"), (JAW, "ok")):
        closed = {a: np.array([fingers]) for a in ("left", "right")}
        st = pair_approach_status(robot, "block", q, q, one, closed, grasps, with_object=True)
        assert st.tolist() == [want]


def _fewest(graphs, inputs, tasks) -> list[tuple[str, bool, int | None]]:
    from pipeline.online.search import search_task as solve

    out = []
    for gi, gg in tasks:
        for planner in ("auto", "dual"):
            r = solve(graphs, gi, gg, planner, None).result
            out.append((planner, r.success, r.n_regrasp + r.n_handover if r.success else None))
    return out


def test_a_cap_keeps_the_fewest_regrasps_on_99_percent_of_tasks(smoke_data):
    """The completeness check of ``handover.max_pairs_per_pose``: a graph built with a cap (here
    a quarter of the median gripper-clear pairs per pose) against the uncapped graph, on the
    same tasks: the minimal regrasp + hand-over count of auto and dual must agree on >= 99 %."""
    from pipeline.feasibility.handover import capped
    from pipeline.inputs.online import load_online
    from pipeline.online.tasks import sample_feasible
    from pipeline.regrasp.kinds import HandoverPairs
    from pipeline.regrasp.search import build_search_graphs
    from pipeline.stages.graph import ok_grips
    from tests.conftest import ensure_graph

    tmp, _ = smoke_data
    cfg = ensure_graph(tmp)
    inputs = load_online(cfg)
    hg, pairs = catalog.read(cfg, "handover_grasps"), catalog.read(cfg, "handover_pairs")
    k = catalog.read(cfg, "grasps").height
    clear = pairs.filter(pl.col("status") != "gripper_collision")
    cap = max(1, int(clear.group_by("handover_id").len()["len"].median() // 4))
    h, gl, gr = (clear[c].to_numpy() for c in ("handover_id", "grasp_left", "grasp_right"))
    kept = clear.filter(pl.Series(capped(h, gl, gr, cap)) & (pl.col("status") == "ok"))
    n_ok = clear.filter(pl.col("status") == "ok").height
    assert 0 < kept.height < n_ok, "the cap must drop feasible pairs for the test to mean much"

    def graphs(p: pl.DataFrame):
        hp = HandoverPairs(*(p[c].to_numpy() for c in ("handover_id", "grasp_left", "grasp_right")))
        ikcd = catalog.read(cfg, "ikcd")
        return build_search_graphs(
            ok_grips(ikcd, "pose_id"), ok_grips(hg, "handover_id"), hp, n_grasps=k
        )

    gen = np.random.default_rng(0)
    tasks = [
        (sample_feasible(gen, inputs, 0.06, 50)[0], sample_feasible(gen, inputs, 0.06, 50)[0])
        for _ in range(40)
    ]
    full = _fewest(graphs(clear.filter(pl.col("status") == "ok")), inputs, tasks)
    part = _fewest(graphs(kept), inputs, tasks)
    assert any(f[1] and f[2] for f in full), "some task must need a regrasp or a hand-over"
    agree = np.mean([f == p for f, p in zip(full, part, strict=True)])
    print(f"cap {cap}: {kept.height}/{n_ok} ok pairs kept; fewest counts agree on {agree:.1%}")
    assert agree >= 0.99, f"capped at {cap} pairs per pose: fewest counts agree on {agree:.0%}"


def test_a_run_that_will_not_fit_in_memory_stops_early_with_one_line(smoke_data, monkeypatch):
    """With (pretend) 1 MB available the stage stops after its first chunks, names the job,
    the projection and the fix, writes no table, and keeps the finished chunks to resume."""
    import pipeline.memory as common
    from pipeline.errors import ResourceError

    tmp, _ = smoke_data
    args = ["robot=nextage", "object=ttube", "scale=smoke", "compute.n_jobs=1"]
    own = tmp / "memory" / "processed"  # the session's upstream, a handover folder of its own
    own.mkdir(parents=True)
    for stage in ("mesh", "grasps"):
        (own / stage).symlink_to(tmp / "processed" / stage)
    cfg = make_config(tmp / "memory", ["stage=handover", *args])
    monkeypatch.setattr(common, "available_bytes", lambda: 1_000_000)
    with pytest.raises(ResourceError) as err:
        run_stage(tmp / "memory", "handover", [*args, "handover.poses_per_chunk=8"])
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith("handover nextage/ttube: needs about ")
    assert "GB is available" in msg and "compute.memory_check=false" in msg
    d = catalog.output_dir(cfg, "handover", robot="nextage", object="ttube")
    assert not list(d.glob("*.parquet"))  # nothing half-written
    assert list((d / ".partial").rglob("*")), "the finished chunks are kept for resuming"
    # the check can be turned off: the same run then completes from the kept chunks
    run_stage(
        tmp / "memory",
        "handover",
        [*args, "handover.poses_per_chunk=8", "compute.memory_check=false"],
    )
    assert (d / "handover_pairs.parquet").is_file() and not (d / ".partial").exists()


def test_the_memory_budget_projects_from_the_chunks_done() -> None:
    from pipeline.errors import ResourceError
    from pipeline.memory import MemoryBudget

    have = {"bytes": 10_000}
    b = MemoryBudget("job", 20, 2.0, "fix it", min_fraction=0.2, available=lambda: have["bytes"])
    for _ in range(3):
        b.add(1_000)  # fewer than 4 chunks in: no projection yet
    b2 = MemoryBudget("job", 20, 2.0, "fix it", min_fraction=0.2, available=lambda: 1e12)
    for _ in range(20):
        b2.add(1_000)  # plenty available: never raises
    with pytest.raises(
        ResourceError,
        match=r"job: needs about 0\.0 GB more memory \(projected "
        r"from 4 of 20 chunks\), and 0\.0 GB is available; fix it",
    ):
        b.add(1_000)  # 4 of 20 chunks: 20 kB projected, 2 x 20 kB - 4 kB > 10 kB
    off = MemoryBudget("job", 20, 0.0, "fix it", available=lambda: 0)
    for _ in range(20):
        off.add(10**9)  # peak_per_held 0 (compute.memory_check=false): never raises


def test_compute_alone_gives_the_stages_tables_with_any_chunks(handover_data, smoke_data):
    """``compute`` without files or a resume folder, with other chunks (3 hand-over poses
    each, the stage ran with its default): the three tables the stage wrote."""
    import dataclasses

    from pipeline.inputs.mesh import load_mesh_outputs
    from pipeline.stages.handover import compute

    cfg, poses, hg, pairs, grasps = handover_data
    mesh = load_mesh_outputs(cfg, "ttube")
    other = dataclasses.replace(cfg, handover=dataclasses.replace(cfg.handover, poses_per_chunk=3))
    assert other.handover.poses_per_chunk != cfg.handover.poses_per_chunk
    got = compute(other, grasps, mesh.com_m, mesh.parts)
    names = ("handover_poses", "handover_grasps", "handover_pairs")
    for table, want, name in zip(got, (poses, hg, pairs), names, strict=True):
        assert table.sort(list(schemas.TABLES[name].key)).equals(want), name
