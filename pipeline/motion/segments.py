"""A plan's key configurations and the motion segments between them (pure, no planning).

Input: the plan as :class:`KeyStep` records, one per :class:`~pipeline.regrasp.steps.Step`, each
carrying the :class:`Grip` (arm, grasp, object pose and its IK configurations) that the step
moves to. The queries stage has every grip's configurations: ``ikcd`` (table poses),
``handover_grasps`` (hand-over poses) and the online G_i / G_g (initial and goal poses, from
:func:`pipeline.feasibility.grips.table_feasibility`). :func:`key_steps` builds the records
from the search's steps and a lookup function.

Output of :func:`expand`: the :class:`Segment` list of the whole plan, in order:

========== ====================================================================================
transit    an empty gripper moves in joint space; the object rests on the table (an obstacle)
           or is held by the other arm
transfer   the holding arm carries the object in joint space (the object attached to its TCP)
handover   both arms in joint space: the giver carries the object to the hand-over pose while
           the receiver moves to its pre-grasp (``dual_arm_handover``)
approach   straight TCP line pre-grasp -> grasp (empty gripper, open jaw)
retreat    straight TCP line grasp -> pre-grasp after a release
lift       straight line grasp -> lift (world z) holding the object; held object vs table off
descend    straight line lift -> grasp holding the object; held object vs table off
grasp      event: the jaw closes and the arm holds the object (no motion)
release    event: the jaw opens and the arm lets go (no motion)
preshape   event: an empty gripper changes its opening for its next grasp (no motion), at rest
           (an arm that regrasps at another width goes home for it)
========== ====================================================================================

Conventions: ``q`` is always the full robot configuration (nq,) rad; per-arm tuples (``jaw_m``,
``grasp``, ``tcp_T_obj``) follow ``robot.arm_names``. An arm that releases the object and is not
the next to act goes back to its start posture, so the idle arm never blocks the other.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from pipeline.motion.validator.trajectory import NONE, Trajectory
from pipeline.regrasp.blacklist import Transition, handover_carry
from pipeline.regrasp.steps import Step
from pipeline.vocab import ARM_NAMES

JOINT_KINDS = ("transit", "transfer", "handover")
CARTESIAN_KINDS = ("approach", "retreat", "lift", "descend")
EVENT_KINDS = ("grasp", "release", "preshape")
STEP_KINDS = ("pick", "transfer", "regrasp-on-table", "hand-over", "place")


class _Arm(Protocol):
    @property
    def q_idx(self) -> np.ndarray: ...


class Layout(Protocol):
    """What expansion needs of a robot (a :class:`~pipeline.robot.robot.Robot` has it)."""

    @property
    def arm_names(self) -> tuple[str, ...]:
        """The arm names, in the order of the per-arm tuples."""

    @property
    def q_home(self) -> np.ndarray:
        """(nq,) rad: the home configuration."""

    def arm(self, name: str) -> _Arm:
        """The arm ``name`` (its ``q_idx``: indices into the robot's q)."""

    def fk(self, arm: str, q_arm: np.ndarray) -> np.ndarray:
        """world_T_tcp (n, 4, 4) metres of the arm at q_arm (n, dof) rad."""


@dataclass(frozen=True)
class Grip:
    """One grasp of one arm on the object at one object pose (a grip / hgrip / start / goal node).

    world_T_obj, obj_T_grasp: (4, 4) float64, metres (the TCP in the object frame);
    jaw_m: closed width (``grasps.jaw_width_m``); open_jaw_m: width on approach and retreat;
    q_grasp, q_pregrasp: (dof,) rad; q_lift: (dof,) rad at a table pose, None in the air.
    """

    arm: str
    grasp_id: int
    world_T_obj: np.ndarray
    obj_T_grasp: np.ndarray
    jaw_m: float
    open_jaw_m: float
    q_grasp: np.ndarray
    q_pregrasp: np.ndarray
    q_lift: np.ndarray | None = None

    @property
    def on_table(self) -> bool:
        """Whether the grip is at a table pose (it has a lift configuration)."""
        return self.q_lift is not None


@dataclass(frozen=True)
class KeyStep:
    """A plan step with the grip it goes to.

    kind: a Step kind (STEP_KINDS). grip: ``pick`` the grip at the initial pose; ``transfer`` the
    target grip (same arm and grasp, new pose); ``regrasp-on-table`` / ``hand-over`` the new grip
    (next arm and grasp, same pose); ``place`` the goal grip (as the last transfer's).
    block: the step's transition (:class:`~pipeline.regrasp.blacklist.Transition`), what Alg. 1
    blacklists when one of the step's segments fails: the pick's start grip, the literal edge
    from the previous grip to this one, the place's goal grip. arrival: a transfer's every way
    into its grip, what a failed descend onto it blacklists (the descend does not depend on
    where the object comes from); departure: a transfer's every way out of the grip it starts
    from, what a failed lift out of it blacklists (nor does the lift depend on where it goes).
    """

    kind: str
    grip: Grip
    block: Transition = field(default_factory=Transition)
    arrival: Transition = field(default_factory=Transition)  # Step.arrival (transfers)
    departure: Transition = field(default_factory=Transition)  # Step.departure (transfers)


@dataclass(frozen=True)
class Segment:
    """One motion (or event) of the plan; see the module docstring for the kinds.

    arms: the moving arms (() for events). q_start, q_goal: (nq,) rad. jaw_m, grasp,
    tcp_T_obj: per robot arm, during the motion (events: after it); grasp -1 and tcp_T_obj None
    for an arm that does not hold. world_T_obj: (4, 4) the object pose at the segment start.
    object_vs_table: check a held object against the table. block: what Alg. 1 blacklists when
    the segment fails (its step's transition; the dual-arm carry to a hand-over: that pair
    from that predecessor, :func:`~pipeline.regrasp.blacklist.handover_carry`).
    """

    kind: str
    step: int
    arms: tuple[str, ...]
    q_start: np.ndarray
    q_goal: np.ndarray
    jaw_m: tuple[float, ...]
    grasp: tuple[int, ...]
    tcp_T_obj: tuple[np.ndarray | None, ...]
    world_T_obj: np.ndarray
    object_vs_table: bool = True
    block: Transition = field(default_factory=Transition)

    @property
    def cartesian(self) -> bool:
        """Whether the segment is a straight TCP line (approach, retreat, lift, descend)."""
        return self.kind in CARTESIAN_KINDS

    @property
    def event(self) -> bool:
        """Whether the segment is an event without motion (grasp, release, preshape)."""
        return self.kind in EVENT_KINDS

    def holders(self, arm_names: Sequence[str]) -> tuple[str, ...]:
        """Arms holding the object during the segment (after it, for an event)."""
        return tuple(a for a, g in zip(arm_names, self.grasp, strict=True) if g >= 0)


@dataclass
class _State:
    q: np.ndarray  # (nq,)
    jaw: list[float]
    grasp: list[int]
    tcp_T_obj: list[np.ndarray | None]
    world_T_obj: np.ndarray
    grip: dict[str, Grip] = field(default_factory=dict)  # the grip each arm holds (or last held)
    low: bool = False  # the holder is at a table grasp (descended), not lifted


class _Builder:
    def __init__(self, robot: Layout, q0: np.ndarray, jaw0: Sequence[float], obj: np.ndarray):
        self.robot = robot
        self.arms = tuple(robot.arm_names)
        self.q0 = np.asarray(q0, dtype=np.float64).copy()
        n = len(self.arms)
        self.s = _State(self.q0.copy(), list(jaw0), [-1] * n, [None] * n, obj.copy())
        self.out: list[Segment] = []
        self.step = 0

    def _i(self, arm: str) -> int:
        return self.arms.index(arm)

    def _idx(self, arm: str) -> np.ndarray:
        return np.asarray(self.robot.arm(arm).q_idx)

    def _emit(self, kind: str, arms: tuple[str, ...], q_goal: np.ndarray, block, vs_table=True):
        s = self.s
        seg = Segment(
            kind,
            self.step,
            arms,
            s.q.copy(),
            q_goal.copy(),
            tuple(s.jaw),
            tuple(s.grasp),
            tuple(s.tcp_T_obj),
            s.world_T_obj.copy(),
            vs_table,
            block,
        )
        self.out.append(seg)
        s.q = q_goal.copy()

    def move(self, kind: str, targets: dict[str, np.ndarray], block, vs_table=True) -> None:
        """A motion of the arms in ``targets`` (arm -> (dof,) rad); others stay."""
        q = self.s.q.copy()
        for arm, qa in targets.items():
            q[self._idx(arm)] = qa
        self._emit(kind, tuple(a for a in self.arms if a in targets), q, block, vs_table)
        holder = self.holder()
        if holder is not None and holder in targets:  # the object follows the holding TCP
            tcp_T_obj = self.s.tcp_T_obj[self._i(holder)]
            self.s.world_T_obj = self.robot.fk(holder, targets[holder]) @ tcp_T_obj

    def event(self, kind: str, arm: str, jaw: float, grip: Grip | None, block) -> None:
        s, i = self.s, self._i(arm)
        s.jaw[i] = float(jaw)
        if kind == "grasp":
            assert grip is not None
            s.grasp[i] = grip.grasp_id
            s.tcp_T_obj[i] = np.linalg.inv(grip.obj_T_grasp)
            s.grip[arm] = grip
            s.world_T_obj = grip.world_T_obj.copy()
        elif kind == "release":
            s.grasp[i], s.tcp_T_obj[i] = -1, None
            s.world_T_obj = s.grip[arm].world_T_obj.copy()
        self._emit(kind, (), s.q, block)

    def holder(self) -> str | None:
        held = [a for a, g in zip(self.arms, self.s.grasp, strict=True) if g >= 0]
        return held[0] if len(held) == 1 else None

    def others_rest(self, arm: str) -> bool:
        """Every arm but ``arm`` is at its start posture, empty."""
        return all(
            np.array_equal(self.arm_q(a), self.q0[self._idx(a)]) and self.s.grasp[self._i(a)] < 0
            for a in self.arms
            if a != arm
        )

    def arm_q(self, arm: str) -> np.ndarray:
        return self.s.q[self._idx(arm)]

    def preshape(self, grip: Grip, block) -> None:
        if not np.isclose(self.s.jaw[self._i(grip.arm)], grip.open_jaw_m):
            self.event("preshape", grip.arm, grip.open_jaw_m, None, block)


def expand(
    robot: Layout,
    steps: Sequence[KeyStep],
    q_start: np.ndarray | None = None,
    jaw_start: dict[str, float] | None = None,
    return_home: bool = True,
    dual_arm_handover: bool = True,
) -> list[Segment]:
    """The segments of a plan. q_start: (nq,) rad (default home), also each arm's rest posture;
    jaw_start: per arm (default: the open width of the arm's first grip, else 0.085 m).

    Raises ValueError when the steps do not chain (a pick of an object that is held, a transfer
    by an arm that does not hold it, ...).
    """
    if not steps or steps[0].kind != "pick":
        raise ValueError("a plan starts with a 'pick' step")
    q0 = robot.q_home if q_start is None else np.asarray(q_start, dtype=np.float64)
    jaw0 = []
    for arm in robot.arm_names:
        first = next((k.grip for k in steps if k.grip.arm == arm), None)
        default = first.open_jaw_m if first is not None else 0.085
        jaw0.append(float((jaw_start or {}).get(arm, default)))
    b = _Builder(robot, q0, jaw0, steps[0].grip.world_T_obj)
    for i, ks in enumerate(steps):
        if ks.kind not in STEP_KINDS:
            raise ValueError(f"step {i}: unknown kind '{ks.kind}'; kinds are: {STEP_KINDS}")
        b.step = i
        nxt = steps[i + 1] if i + 1 < len(steps) else None
        _HANDLERS[ks.kind](b, ks, nxt, dual_arm_handover)
    if return_home:
        for arm in robot.arm_names:
            home = b.q0[b._idx(arm)]
            if not np.allclose(b.arm_q(arm), home):
                b.move("transit", {arm: home}, steps[-1].block)
    return b.out


def _to_pregrasp(b: _Builder, g: Grip, block) -> None:
    """An empty arm's preshape to ``g``'s open width and its transit to ``g``'s pre-grasp.

    A jaw width is known clear only at the arm's rest posture and at a grip's own pre-grasp
    (the offline stages check it at that grip's open width). So the jaw changes at rest: an arm
    that has just let go of the object, at the old grip's pre-grasp centimetres from it, goes
    home first when the new grip opens to another width. Changing it at the old pre-grasp hit
    the drill on hrp5p at paper scale (il-gl task 13, 21 blacklisted preshapes), and carrying
    the old width into the new pre-grasp hit it as well (task 15): at a pre-grasp a deep grasp
    may already have part of the object between its open fingers."""
    arm = g.arm
    home = b.q0[b._idx(arm)]
    if not np.array_equal(b.arm_q(arm), home) and not np.isclose(b.s.jaw[b._i(arm)], g.open_jaw_m):
        b.move("transit", {arm: home}, block)
    b.preshape(g, block)
    b.move("transit", {arm: g.q_pregrasp}, block)


def _pick(
    b: _Builder,
    ks: KeyStep,
    nxt: KeyStep | None,
    dual: bool,
    lift: bool = True,
    departure: Transition | None = None,
) -> None:
    """Transit to the grip's pre-grasp, approach, grasp and lift (``lift``). ``departure``: a
    regrasp's next transfer's, what the lift blocks when it fails and the other arms rest."""
    g = ks.grip
    if b.holder() is not None or any(x >= 0 for x in b.s.grasp):
        raise ValueError(f"step {b.step}: pick while the object is held")
    if not np.allclose(b.s.world_T_obj, g.world_T_obj, atol=1e-6):
        raise ValueError(f"step {b.step}: the grip's object pose is not where the object rests")
    e = ks.block
    _to_pregrasp(b, g, e)
    b.move("approach", {g.arm: g.q_grasp}, e)
    b.event("grasp", g.arm, g.jaw_m, g, e)
    if not lift:  # the object stays on the table (a regrasp that the place step ends): held low
        b.s.low = True
    elif g.q_lift is not None:
        # grasp -> lift of this grip, the other arms at rest: the same towards any successor
        out_of = departure if departure and b.others_rest(g.arm) else e
        b.move("lift", {g.arm: g.q_lift}, out_of, vs_table=False)


def _transfer(b: _Builder, ks: KeyStep, nxt: KeyStep | None, dual: bool) -> None:
    g = ks.grip
    held = b.s.grip.get(g.arm)
    if b.holder() != g.arm or held is None or held.grasp_id != g.grasp_id:
        raise ValueError(f"step {b.step}: transfer by {g.arm} g{g.grasp_id}, which does not hold")
    e = ks.block
    if b.s.low and held.q_lift is not None:
        # grasp -> lift of the held grip, the other arms at rest: the same towards any successor
        out_of = (ks.departure or e) if b.others_rest(g.arm) else e
        b.move("lift", {g.arm: held.q_lift}, out_of, vs_table=False)
    b.s.low = False
    if g.on_table:
        assert g.q_lift is not None
        b.move("transfer", {g.arm: g.q_lift}, e)
        # lift -> grasp of this grip, the other arms at rest: the same from any predecessor
        into = (ks.arrival or e) if b.others_rest(g.arm) else e
        b.move("descend", {g.arm: g.q_grasp}, into, vs_table=False)
        b.s.low = True
    elif dual and nxt is not None and nxt.kind == "hand-over" and nxt.grip.arm != g.arm:
        r = nxt.grip
        carry = handover_carry(ks.block, nxt.block)
        b.preshape(r, carry)
        b.move("handover", {g.arm: g.q_grasp, r.arm: r.q_pregrasp}, carry)
    else:
        b.move("transfer", {g.arm: g.q_grasp}, e)
    b.s.world_T_obj = g.world_T_obj.copy()
    b.s.grip[g.arm] = g


def _release(b: _Builder, arm: str, block, go_home: bool) -> None:
    held = b.s.grip[arm]
    b.event("release", arm, held.open_jaw_m, None, block)
    b.move("retreat", {arm: held.q_pregrasp}, block)
    if go_home:
        b.move("transit", {arm: b.q0[b._idx(arm)]}, block)


def _regrasp(b: _Builder, ks: KeyStep, nxt: KeyStep | None, dual: bool) -> None:
    a = b.holder()
    held = b.s.grip.get(a) if a is not None else None
    if a is None or held is None or not (b.s.low or held.q_lift is not None):
        raise ValueError(f"step {b.step}: regrasp-on-table needs the object held at a table pose")
    if not b.s.low:  # just picked and lifted here (a replan around a blacklisted pick): put back
        b.move("descend", {a: held.q_grasp}, ks.block, vs_table=False)
    b.s.low = False
    _release(b, a, ks.block, go_home=ks.grip.arm != a)
    # a regrasp at the goal pose, then the place (a replan around a blocked place of the first
    # grasp): the new grasp is released where it was taken, without a lift in between
    then = nxt.departure if nxt is not None and nxt.kind == "transfer" else None
    _pick(b, replace(ks, kind="pick"), nxt, dual, nxt is None or nxt.kind != "place", then)


def _handover(b: _Builder, ks: KeyStep, nxt: KeyStep | None, dual: bool) -> None:
    giver, r = b.holder(), ks.grip
    if giver is None or giver == r.arm:
        raise ValueError(f"step {b.step}: hand-over needs the object held by the other arm")
    e = ks.block
    if not np.allclose(b.arm_q(r.arm), r.q_pregrasp):
        _to_pregrasp(b, r, e)
    b.move("approach", {r.arm: r.q_grasp}, e)
    b.event("grasp", r.arm, r.jaw_m, r, e)
    b.event("release", giver, b.s.grip[giver].open_jaw_m, None, e)
    b.s.world_T_obj = r.world_T_obj.copy()
    b.move("retreat", {giver: b.s.grip[giver].q_pregrasp}, e)
    b.move("transit", {giver: b.q0[b._idx(giver)]}, e)


def _place(b: _Builder, ks: KeyStep, nxt: KeyStep | None, dual: bool) -> None:
    a = b.holder()
    if a is None or a != ks.grip.arm or not b.s.low:
        raise ValueError(f"step {b.step}: place needs the object held by {ks.grip.arm} at the goal")
    b.s.low = False
    _release(b, a, ks.block, go_home=False)


_HANDLERS: dict[str, Callable[[_Builder, KeyStep, KeyStep | None, bool], None]] = {
    "pick": _pick,
    "transfer": _transfer,
    "regrasp-on-table": _regrasp,
    "hand-over": _handover,
    "place": _place,
}

GripLookup = Callable[[str, int, str, int, int], Grip]
"""``grip_of(arm, grasp_id, at, pose_id, handover_id) -> Grip``; at: initial | goal | table |
handover (as :class:`~pipeline.regrasp.steps.Step`)."""


def key_steps(steps: Sequence[Step], grip_of: GripLookup) -> list[KeyStep]:
    """KeyStep records of a searched plan (``PlanResult.steps``), each with its step's
    transition (``Step.block``) for Alg. 1."""
    out = []
    for s in steps:
        if s.kind in ("regrasp-on-table", "hand-over"):
            grip = grip_of(ARM_NAMES[s.next_arm], s.next_grasp_id, s.at, s.pose_id, s.handover_id)
        else:
            grip = grip_of(ARM_NAMES[s.arm], s.grasp_id, s.at, s.pose_id, s.handover_id)
        out.append(KeyStep(s.kind, grip, s.block, s.arrival, s.departure))
    return out


def build_trajectory(
    robot: Layout, segs: Sequence[Segment], paths: Sequence[np.ndarray]
) -> Trajectory:
    """The waypoint rows of planned segments; paths[k]: (m_k, nq) rad. An event gives two rows
    (before, after) at its configuration; a held object follows its holding TCP."""
    names = robot.arm_names
    parts: list[Trajectory] = []
    for k, (seg, q) in enumerate(zip(segs, paths, strict=True)):
        m = len(q)
        grasp = np.repeat(np.asarray(seg.grasp)[None], m, axis=0)
        jaw = np.repeat(np.asarray(seg.jaw_m, dtype=np.float64)[None], m, axis=0)
        T = np.repeat(seg.world_T_obj[None], m, axis=0)
        holders = seg.holders(names)
        if not seg.event and len(holders) == 1:
            h = holders[0]
            tcp = robot.fk(h, q[:, robot.arm(h).q_idx]).reshape(-1, 4, 4)
            T = tcp @ seg.tcp_T_obj[names.index(h)]
        if seg.event and k > 0:  # the first row is the state before the event
            prev = parts[-1]
            grasp[0], jaw[0], T[0] = prev.grasp[-1], prev.jaw_m[-1], prev.world_T_obj[-1]
        arm = "both" if len(seg.arms) > 1 else (seg.arms[0] if seg.arms else NONE)
        if seg.event and k > 0:  # the arm whose jaw opens or closes
            moved = [
                a
                for i, a in enumerate(names)
                if not np.isclose(jaw[0, i], jaw[1, i]) or grasp[0, i] != grasp[1, i]
            ]
            arm = moved[0] if len(moved) == 1 else arm
        parts.append(
            Trajectory(
                names,
                q,
                jaw,
                grasp,
                T,
                np.full(m, seg.step),
                np.full(m, k),
                np.arange(m),
                np.full(m, seg.kind, dtype="<U16"),
                np.full(m, arm, dtype="<U8"),
            )
        )
    return Trajectory.concat(parts)
