"""One Panda, boxes on a table, 50 joint-space queries: our RRTConnect beside three peers.

    python benchmarks/motion_peers.py [--peers-python P] [--mplib-python P] [--smoke]

Workload (``--seed``, deterministic): example-robot-data's Panda (``panda_description``, base
at the origin, fingers 0.04 m open), a table box (top z 0, centre (0.55, 0), 0.5 x 1.0 x
0.05 m), ``--scenes`` scenes of 2-5 boxes (5-15 cm wide, 10-35 cm tall, any yaw) on it, per
scene ``--per-scene`` start -> goal pairs of arm configurations drawn uniformly in the joint
limits, kept when the TCP is 5-45 cm over the table, the state has 2 cm clearance to all the
fine check tests and the pair's straight joint-space line collides. All planners get the same
queries on one core (``OMP_NUM_THREADS=1``, numba threads 1), each timed by ``perf_counter``
around its call, shortcutting included; scene setup (for the project: its collision scene
and proxy structure, by a start -> start segment) and one warm-up query per planner (numba
compilation) untimed. Certified, here and independent of every planner: each path edge at
0.01 rad max joint step, every state collision-free in coal (pinocchio's GeometryModel of
the URDF: BVH meshes, finger boxes, self pairs less the SRDF's disabled ones) with table and
boxes, waypoints in the joint limits, the path from the query's start to its goal.

Planners: ``project`` / ``project_noproxy`` (``plan_segment``, default ``conf/motion``,
``proxy`` true / false; the dualpanda cell, the left arm 10 m away at home) and, in another
interpreter, ``roboplan`` (RRT-Connect + PathShortcutter, coal on the URDF meshes),
``plainmp`` (OMPL RRTConnect on its spheres + shortcut), ``mplib`` (OMPL RRTConnect +
simplify, FCL on the URDF meshes, no TOPP), which pin their own pinocchio / coal::

    python3 -m venv /tmp/peers-venv && /tmp/peers-venv/bin/pip install roboplan numpy
    apt-get install libompl-dev libeigen3-dev libboost-{serialization,filesystem,system}-dev \\
        libboost-program-options-dev && /tmp/peers-venv/bin/pip install plainmp  # an sdist
    python3 -m venv /tmp/mplib-venv && /tmp/mplib-venv/bin/pip install mplib  # numpy < 2

A peer that does not import is ``{"error": "not installed: ..."}``. Writes
``reports/benchmarks/motion_peers.json``; ``--smoke``: 1 scene, 3 queries, project only.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from importlib.metadata import version
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_v] = "1"  # one core, before numpy (and the planners) start their pools
import numpy as np  # noqa: E402

TABLE = {"center": [0.55, 0.0], "size": [0.5, 1.0], "top": 0.0, "thickness": 0.05}
FINGER_M = 0.04  # each finger: open
CLEARANCE_M, FINE_STEP, TCP_Z = 0.02, 0.01, (0.05, 0.45)
PEERS = ("roboplan", "plainmp", "mplib")
PEERS_VENV = Path("/tmp/peers-venv/bin/python")
MPLIB_VENV = Path("/tmp/mplib-venv/bin/python")  # mplib pins numpy < 2: a venv of its own
T_MAX = 10.0  # s per peer query; the libraries' defaults otherwise, RRT-Connect, shortcutting
ROBOPLAN = {"rrt_connect": True, "max_nodes": 1000, "max_connection_distance": 3.0,
            "collision_check_step_size": 0.05, "max_planning_time": T_MAX,
            "shortcut": {"max_step_size": 0.05, "max_iters": 100}}  # fmt: skip
PLAINMP = {"algorithm": "RRTConnect", "algorithm_range": 2.0, "box_resolution_rad": 0.05,
           "refine": ["SHORTCUT"], "timeout_s": T_MAX}  # fmt: skip
MPLIB = {"rrt_range": 0.1, "simplify": True, "planning_time_s": T_MAX}  # plan_qpos's


def box_pose(xyz, yaw: float) -> np.ndarray:
    T, c, s = np.eye(4), np.cos(yaw), np.sin(yaw)
    T[:3, :3], T[:3, 3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], xyz
    return T


class FineCheck:
    """The URDF's collision geometry (self pairs minus the SRDF's disabled ones) and one
    scene's boxes (table included), in coal via pinocchio."""

    def __init__(self, urdf: str, srdf: str, share: list[str], boxes: list[dict]) -> None:
        import coal
        import pinocchio as pin

        self.pin, m = pin, pin.buildModelFromUrdf(urdf)
        g = pin.buildGeomFromUrdf(m, urdf, pin.COLLISION, package_dirs=share)
        g.addAllCollisionPairs()
        pin.removeCollisionPairs(m, g, srdf)
        n = len(g.geometryObjects)  # the robot's; then the boxes, each paired with all of them
        for b in boxes:
            T = pin.SE3(np.asarray(b["T"]))
            gid = g.addGeometryObject(pin.GeometryObject(b["name"], 0, T, coal.Box(*b["size"])))
            for i in range(n):
                g.addCollisionPair(pin.CollisionPair(i, gid))
        self.m, self.d, self.g, self.gd = m, m.createData(), g, pin.GeometryData(g)
        self.lower, self.upper = m.lowerPositionLimit[:7], m.upperPositionLimit[:7]
        self.tcp, self.fingers = m.getFrameId("panda_hand_tcp"), np.full(m.nq - 7, FINGER_M)

    def q(self, x: np.ndarray) -> np.ndarray:
        return np.r_[x, self.fingers]

    def collides(self, x: np.ndarray) -> bool:
        return bool(self.pin.computeCollisions(self.m, self.d, self.g, self.gd, self.q(x), True))

    def clearance(self, x: np.ndarray) -> float:
        self.pin.computeDistances(self.m, self.d, self.g, self.gd, self.q(x))
        return min(r.min_distance for r in self.gd.distanceResults)

    def over_table(self, x: np.ndarray) -> bool:
        self.pin.framesForwardKinematics(self.m, self.d, self.q(x))
        p = self.d.oMf[self.tcp].translation - [*TABLE["center"], TABLE["top"]]
        (sx, sy), (lo, hi) = TABLE["size"], TCP_Z
        return bool(abs(p[0]) < sx / 2 and abs(p[1]) < sy / 2 and lo <= p[2] <= hi)

    def verdict(self, path: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> str:
        """'ok', or why the path fails the fine check."""
        if len(path) < 2 or not np.allclose(path[[0, -1]], [q0, q1], atol=1e-6):
            return "ends"
        if np.any(path < self.lower - 1e-9) or np.any(path > self.upper + 1e-9):
            return "limits"
        for a, b in zip(path[:-1], path[1:], strict=True):
            k = max(1, int(np.ceil(np.max(np.abs(b - a)) / FINE_STEP)))
            for t in np.arange(k + 1) / k:
                if self.collides(a + t * (b - a)):  # name the first colliding pair
                    k = next(i for i, r in enumerate(self.gd.collisionResults) if r.isCollision())
                    p, names = self.g.collisionPairs[k], self.g.geometryObjects
                    return f"collision:{names[p.first].name}-{names[p.second].name}"
        return "ok"


def make_workload(seed: int, n_scenes: int, per_scene: int, urdf: str, srdf: str, share) -> dict:
    """Scenes of boxes on the table and per scene ``per_scene`` colliding-line queries."""
    scenes, queries = [], []
    x, y, h = *TABLE["center"], TABLE["thickness"]
    table = {"name": "table", "size": [*TABLE["size"], h],
             "T": box_pose((x, y, TABLE["top"] - h / 2), 0.0).tolist()}  # fmt: skip
    for s in range(n_scenes):
        rng, boxes = np.random.default_rng([seed, s]), [table]
        for b in range(int(rng.integers(2, 6))):
            size = rng.uniform([0.05, 0.05, 0.10], [0.15, 0.15, 0.35])
            xy = rng.uniform([0.35, -0.4], [0.75, 0.4])
            T = box_pose((*xy, TABLE["top"] + size[2] / 2), rng.uniform(-np.pi, np.pi))
            boxes.append({"name": f"box{b}", "size": size.tolist(), "T": T.tolist()})
        scenes.append({"boxes": boxes})
        fc, held, got = FineCheck(urdf, srdf, share, boxes), None, 0
        while got < per_scene:
            q = rng.uniform(fc.lower, fc.upper)
            if not fc.over_table(q) or fc.collides(q) or fc.clearance(q) < CLEARANCE_M:
                continue
            if held is not None and fc.verdict(np.stack([held, q]), held, q) != "ok":
                queries.append({"scene": s, "q0": held.tolist(), "q1": q.tolist()})
                got, q = got + 1, None
            held = q
    return {"seed": seed, "urdf": urdf, "srdf": srdf, "share": list(share),
            "scenes": scenes, "queries": queries}  # fmt: skip


def timed(wl: dict, setup, solve) -> dict:
    """``setup(i, scene)`` per scene and one warm-up query (untimed), then each query timed."""
    ctx = {i: setup(i, sc) for i, sc in enumerate(wl["scenes"])}
    args = [(ctx[q["scene"]], np.asarray(q["q0"]), np.asarray(q["q1"])) for q in wl["queries"]]
    solve(*args[0], 0)
    times, paths, errors = [], [], {}
    for k, a in enumerate(args):
        t0 = time.perf_counter()
        try:
            path = solve(*a, k + 1)
        except Exception as e:  # noqa: BLE001 - a planner's refusal is a failed query
            path, msg = None, f"{type(e).__name__}: {e}"[:120]
            errors[msg] = errors.get(msg, 0) + 1
        times.append((time.perf_counter() - t0) * 1e3)
        paths.append(None if path is None else np.asarray(path, dtype=float).tolist())
    return {"times_ms": times, "paths": paths, "causes": errors}


def run_roboplan(wl: dict) -> dict:
    import roboplan.core as rc
    from roboplan.rrt import RRT, RRTOptions

    o = dict(ROBOPLAN)
    cut = o.pop("shortcut")
    opts = RRTOptions(group_name="arm", **o)

    def setup(i: int, sc: dict):
        scene = rc.Scene("panda", rc.loadUrdfSceneDescription(wl["urdf"], wl["share"]))
        scene.importSrdf(Path(wl["srdf"]).read_text())
        scene.setJointPositions(np.r_[np.zeros(7), FINGER_M])  # nq 8: finger 2 mimics 1
        for b in sc["boxes"]:
            T, box = np.asfortranarray(b["T"]), rc.Box(*b["size"])
            scene.addBoxGeometry(b["name"], "universe", box, T, np.ones(4))
        names = [b["name"] for b in sc["boxes"]]  # boxes on the table: obstacle pairs off
        scene.setCollisions([(a, b) for j, a in enumerate(names) for b in names[j + 1 :]], False)
        return scene, RRT(scene, opts)

    def solve(c, q0, q1, k):
        (scene, rrt), start, goal = c, rc.JointConfiguration(), rc.JointConfiguration()
        start.positions, goal.positions = q0, q1
        rrt.setRngSeed(k + 1)
        path = rrt.plan(start, goal)
        if path is None or not len(path.positions):
            return None
        sopt = rc.PathShortcuttingOptions("arm", cut["max_step_size"], cut["max_iters"], k + 1)
        return np.asarray(rc.PathShortcutter(scene, sopt).shortcut(path).positions)

    coll = "coal on the URDF collision meshes (BVH) + finger boxes, SRDF pairs"
    return {**timed(wl, setup, solve), "settings": ROBOPLAN, "collision_model": coll}


def run_plainmp(wl: dict) -> dict:
    from plainmp.ompl_solver import OMPLSolver, OMPLSolverConfig, RefineType, set_random_seed
    from plainmp.problem import Problem
    from plainmp.psdf import BoxSDF, Pose, UnionSDF
    from plainmp.robot_spec import PandaSpec

    class Spec(PandaSpec):  # the same URDF; plainmp's own Panda spheres (its conf/panda.yaml)
        def urdf_path_override(self) -> Path:
            return Path(wl["urdf"])

    o, spec = PLAINMP, Spec()
    (lb, ub), refine = spec.angle_bounds(), [getattr(RefineType, r) for r in o["refine"]]
    cfg = OMPLSolverConfig(algorithm_range=o["algorithm_range"], timeout=o["timeout_s"])
    cfg.refine_seq, solver = refine, OMPLSolver(cfg)

    def setup(i: int, sc: dict):
        cst, sdf = spec.create_collision_const(use_cache=False), []
        for b, T in ((b, np.asarray(b["T"])) for b in sc["boxes"]):
            sdf.append(BoxSDF(np.asarray(b["size"]), Pose(T[:3, 3], T[:3, :3])))
        cst.set_sdf(UnionSDF(sdf))
        return cst

    def solve(cst, q0, q1, k):
        set_random_seed(k + 1)
        res = np.full(7, o["box_resolution_rad"])
        ret = solver.solve(Problem(q0, lb, ub, q1, cst, None, res))
        return None if ret.traj is None else ret.traj.numpy()

    coll = "plainmp's Panda spheres (its conf/panda.yaml) vs box SDFs"
    return {**timed(wl, setup, solve), "settings": o, "collision_model": coll}


def run_mplib(wl: dict) -> dict:
    import mplib
    from mplib.collision_detection.fcl import Box, CollisionObject, FCLObject

    tmp = tempfile.TemporaryDirectory(prefix="mplib-")  # meshes found relative to the URDF
    (Path(tmp.name) / "example-robot-data").symlink_to(Path(wl["share"][0]) / "example-robot-data")
    urdf = Path(tmp.name) / "panda.urdf"
    urdf.write_text(Path(wl["urdf"]).read_text().replace("package://", ""))

    def setup(i: int, sc: dict):
        pl = mplib.Planner(str(urdf), "panda_hand", srdf=wl["srdf"])
        for b in sc["boxes"]:
            T, box = mplib.Pose(np.asarray(b["T"])), CollisionObject(Box(*b["size"]))
            pl.planning_world.add_object(FCLObject(b["name"], T, [box], [mplib.Pose()]))
        return pl

    def solve(pl, q0, q1, k):
        pl.robot.set_qpos(np.r_[q0, FINGER_M, FINGER_M], True)  # joints 1-7, the two fingers
        mplib.set_global_seed(k + 1)
        st, path = pl.planner.plan(q0, [q1], time=T_MAX, range=MPLIB["rrt_range"], simplify=True)
        return np.asarray(path) if st == "Exact solution" and np.asarray(path).size else None

    out = timed(wl, setup, solve)
    tmp.cleanup()
    return {**out, "settings": MPLIB, "collision_model": "FCL on the URDF meshes (BVH), SRDF pairs"}


def worker(planner: str, workload: Path, out: Path) -> None:
    """Run one peer in this interpreter; its result (or ``{"error"}``) to ``out``."""
    try:
        run = {"roboplan": run_roboplan, "plainmp": run_plainmp, "mplib": run_mplib}[planner]
        result = {**run(json.loads(workload.read_text())), "version": version(planner)}
    except ImportError as e:
        result = {"error": f"not installed: {e}"}
    except Exception as e:  # noqa: BLE001 - a peer's failure is a result
        result = {"error": f"{type(e).__name__}: {e}"}
    out.write_text(json.dumps(result))


def run_project(wl: dict, proxy: bool) -> dict:
    """plan_segment on the dualpanda cell: the right Panda at the origin, the left 10 m behind."""
    from dataclasses import asdict, fields, replace

    from harness import compose

    from pipeline.inputs.robot import build_from_config
    from pipeline.motion.planner import plan_segment, segment_seed
    from pipeline.motion.segments import Segment
    from pipeline.robot.collision_scene import TableSpec
    from pipeline.robot.obstacles import Obstacle

    cfg = compose("robot=dualpanda")
    r, params = asdict(cfg.robot), cfg.motion
    r["cell"][0]["xyz"], r["cell"][1]["xyz"] = [0.0, 0.0, 0.0], [-10.0, 0.0, 0.0]
    base = build_from_config(r, asdict(cfg.gripper))
    has_proxy = "proxy" in {f.name for f in fields(params)}
    if not has_proxy and not proxy:
        return {"error": "MotionParams has no proxy field yet: only the default ran"}
    params = replace(params, proxy=proxy) if has_proxy else params
    idx, jaw, cause = base.arm("right").q_idx, (base.grippers["right"].stroke_max_m,) * 2, {}
    table = TableSpec(TABLE["top"], (*TABLE["center"],), (*TABLE["size"],), TABLE["thickness"])

    def segment(robot, q0, q1):
        a, b = robot.full_q({"right": q0})[0], robot.full_q({"right": q1})[0]
        return Segment("transit", 0, ("right",), a, b, jaw, (-1, -1), (None, None), np.eye(4))

    def setup(i: int, sc: dict):
        boxes = sc["boxes"][1:]
        obs = tuple(Obstacle(b["name"], "box", np.asarray(b["T"]), tuple(b["size"])) for b in boxes)
        robot = base.in_scene(table, obs)
        q = next(q["q0"] for q in wl["queries"] if q["scene"] == i)
        plan_segment(robot, None, segment(robot, q, q), params, 1)  # the scene's caches
        return robot

    def solve(robot, q0, q1, k):
        res = plan_segment(robot, None, segment(robot, q0, q1), params, segment_seed(wl["seed"], k))
        cause[k] = res.cause
        return None if not res.ok else res.path[:, idx]

    out = timed(wl, setup, solve)
    for c in (c for k, c in cause.items() if k > 0 and c is not None):  # not the warm-up's
        out["causes"][c] = out["causes"].get(c, 0) + 1
    model = f"coal on the URDF meshes' convex {r['collision']['mesh_mode']}s + box gripper"
    model += ", conservative sphere proxy first" if has_proxy and params.proxy else ""
    keys = ("planner", "resolution_rad", "verify_resolution_rad", "verify_step_m", "proxy",
            "max_motion_checks", "time_limit_s", "shortcut_iters")  # fmt: skip
    settings = {k: getattr(params, k) for k in keys if hasattr(params, k)}
    return {**out, "settings": settings, "collision_model": model}


def summarise(res: dict, wl: dict, checks: dict) -> dict:
    if "error" in res:
        return {"error": res["error"]}
    t, n = np.asarray(res["times_ms"]), len(res["times_ms"])
    solved = [k for k, p in enumerate(res["paths"]) if p is not None]
    bad = {}
    for k, q in ((k, wl["queries"][k]) for k in solved):
        x0, x1 = np.asarray(q["q0"]), np.asarray(q["q1"])
        bad[k] = checks[q["scene"]].verdict(np.asarray(res["paths"][k]), x0, x1)
    bad = {k: v for k, v in bad.items() if v != "ok"}
    out = {"n": n, "median_ms": round(float(np.median(t)), 2),
           "p90_ms": round(float(np.percentile(t, 90)), 2), "success": round(len(solved) / n, 4),
           "solved": len(solved), "certified": len(solved) - len(bad),
           "collision_model": res["collision_model"], "uncertified": bad}  # fmt: skip
    out["median_ms_solved"] = round(float(np.median(t[solved])), 2) if solved else None
    return {**out, **{k: res[k] for k in ("settings", "version", "causes") if k in res}}


def run_peer(py: str, planner: str, wl_path: Path, tmp: Path) -> dict:
    out, env = tmp / f"{planner}.json", {**os.environ, "PYTHONPATH": ""}
    cmd = [py, __file__, "--worker", planner, str(wl_path), str(out)]
    print("$", " ".join(cmd), flush=True)
    try:
        p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=3600)
    except (OSError, subprocess.TimeoutExpired) as e:
        return {"error": f"not run: {e}"}
    if p.returncode != 0 or not out.is_file():
        return {"error": f"worker exit {p.returncode}: {(p.stderr or p.stdout)[-600:]}"}
    return json.loads(out.read_text())


def main() -> None:
    if sys.argv[1:2] == ["--worker"]:  # --worker PLANNER WORKLOAD RESULT, in a peers' venv
        return worker(sys.argv[2], Path(sys.argv[3]), Path(sys.argv[4]))
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from harness import Bench, parser

    ap = parser(__doc__)
    for name, default in (("--seed", 0), ("--scenes", 5), ("--per-scene", 10)):
        ap.add_argument(name, type=int, default=default)
    py = str(PEERS_VENV) if PEERS_VENV.is_file() else sys.executable
    ap.add_argument("--peers-python", default=py, help="roboplan's and plainmp's interpreter")
    ap.add_argument("--mplib-python", default=str(MPLIB_VENV) if MPLIB_VENV.is_file() else py)
    ap.add_argument("--peers", nargs="*", default=list(PEERS), choices=PEERS)
    args = ap.parse_args()
    if args.smoke:
        args.scenes, args.per_scene, args.peers = 1, 3, []
    bench, t_run = Bench("motion_peers", args), time.perf_counter()
    from pipeline.robot.meshes import installed_share_dirs

    share = [str(s) for s in installed_share_dirs()]
    d = next(Path(s) for s in share if (Path(s) / "example-robot-data").is_dir())
    d = d / "example-robot-data/robots/panda_description"  # its URDF and SRDF, unedited
    urdf, srdf = str(d / "urdf/panda.urdf"), str(d / "srdf/panda.srdf")
    wl = make_workload(args.seed, args.scenes, args.per_scene, urdf, srdf, share)
    checks = {i: FineCheck(urdf, srdf, share, sc["boxes"]) for i, sc in enumerate(wl["scenes"])}
    print(f"{len(wl['queries'])} queries in {time.perf_counter() - t_run:.1f} s", flush=True)
    figures = {}
    for key, proxy in (("project", True), ("project_noproxy", False)):
        figures[key] = f = summarise(run_project(wl, proxy), wl, checks)
        print(key, json.dumps(f)[:600], flush=True)
    with tempfile.TemporaryDirectory(prefix="motion-peers-") as tmp:
        (wl_path := Path(tmp) / "workload.json").write_text(json.dumps(wl))
        for peer in args.peers:
            py = args.mplib_python if peer == "mplib" else args.peers_python
            figures[peer] = summarise(run_peer(py, peer, wl_path, Path(tmp)), wl, checks)
            print(peer, json.dumps(figures[peer])[:600], flush=True)
    figures["workload"] = {"n_queries": len(wl["queries"]), "seed": args.seed,
        "boxes_per_scene": [len(sc["boxes"]) - 1 for sc in wl["scenes"]],
        "run_s": round(time.perf_counter() - t_run, 1), "doc": "the docstring"}  # fmt: skip
    bench.write(figures)


if __name__ == "__main__":
    main()
