"""A super-graph path as a readable sequence of manipulation steps.

Step kinds: ``pick`` (first grasp at the initial pose), ``transfer`` (carry the object, same arm
and grasp, to a table pose, a hand-over pose, back to the initial pose or to the goal),
``regrasp-on-table`` (put it down and grasp it again; ``next_arm``/``next_grasp_id`` is the new
grasp), ``hand-over`` (from ``arm`` to ``next_arm`` at ``handover_id``), ``place`` (release at the
goal). Each step lists the compact edge ids it covers, for blocking a failed motion (Alg. 1).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from pipeline.regrasp.blacklist import Transition
from pipeline.regrasp.super_graph import ARM_NAMES, REST_KINDS, EdgeKind, IntArray, NodeKind

WHERE = {
    NodeKind.GRIP: "table",
    NodeKind.HGRIP: "handover",
    NodeKind.START: "initial",
    NodeKind.GOAL: "goal",
}


@dataclass(frozen=True)
class Step:
    """One step. at: ``initial`` | ``goal`` | ``table`` | ``handover``; pose_id is set for
    ``table``, handover_id for ``handover`` (else -1)."""

    kind: str
    arm: int
    grasp_id: int
    at: str
    pose_id: int = -1
    handover_id: int = -1
    next_arm: int = -1
    next_grasp_id: int = -1
    edges: tuple[int, ...] = ()
    block: Transition = field(default_factory=Transition)
    # a transfer onto a table or goal grip: every transfer into that grip
    # (:func:`~pipeline.regrasp.blacklist.arrivals`), what a failed descend onto it blocks
    arrival: Transition = field(default_factory=Transition)
    # a transfer: every transfer out of the grip it starts from
    # (:func:`~pipeline.regrasp.blacklist.departures`), what a failed lift out of it blocks
    departure: Transition = field(default_factory=Transition)

    def describe(self) -> str:
        """One line, e.g. ``hand-over right g12 -> left g40 at handover 311``."""
        where = {"table": f"table pose {self.pose_id}", "handover": f"handover {self.handover_id}"}
        place = where.get(self.at, f"{self.at} pose")
        who = f"{ARM_NAMES[self.arm]} g{self.grasp_id}"
        if self.kind in ("regrasp-on-table", "hand-over"):
            return (
                f"{self.kind} {who} -> {ARM_NAMES[self.next_arm]} g{self.next_grasp_id} at {place}"
            )
        return f"{self.kind} {who} {'to' if self.kind == 'transfer' else 'at'} {place}"


def path_steps(
    info: dict[str, IntArray],
    edges: IntArray,
    edge_kind: IntArray,
    blocks: Sequence[Transition] | None = None,
) -> list[Step]:
    """Steps of a path: node ``info`` from :meth:`SuperGraph.node_info` (k,), ``edges`` and
    ``edge_kind`` (k-1,). The path starts at a START node and ends at a GOAL node.
    blocks: each step's Alg. 1 transition (:func:`~pipeline.regrasp.blacklist.step_transitions`)."""
    kind, arm, grasp = info["kind"], info["arm"], info["grasp"]
    steps = [Step("pick", int(arm[0]), int(grasp[0]), "initial")]
    pending: list[int] = []
    for i, e in enumerate(edges.tolist()):
        pending.append(e)
        v = i + 1
        if kind[v] == NodeKind.HOLD or kind[v] in REST_KINDS:
            continue  # lifted, or put down: the step ends at the next grasp configuration
        at, pose, handover = _where(info, v)
        na, ng = int(arm[v]), int(grasp[v])
        if kind[i] in REST_KINDS:
            step = Step(
                "regrasp-on-table", int(arm[i - 1]), int(grasp[i - 1]), at, pose, -1, na, ng
            )
        elif edge_kind[i] == EdgeKind.HANDOVER:
            step = Step("hand-over", int(arm[i]), int(grasp[i]), at, -1, handover, na, ng)
        else:
            step = Step("transfer", int(arm[v]), int(grasp[v]), at, pose, handover)
        steps.append(replace(step, edges=tuple(pending)))
        pending = []
    steps.append(Step("place", int(arm[-1]), int(grasp[-1]), "goal"))
    if blocks is not None:
        if len(blocks) != len(steps):
            raise ValueError(f"{len(blocks)} transitions for {len(steps)} steps")
        steps = [replace(s, block=b) for s, b in zip(steps, blocks, strict=True)]
    return steps


def format_plan(steps: tuple[Step, ...] | list[Step]) -> str:
    """The plan as numbered lines."""
    return "\n".join(f"{i + 1:2d}. {s.describe()}" for i, s in enumerate(steps))


def _where(info: dict[str, IntArray], i: int) -> tuple[str, int, int]:
    """(at, pose_id, handover_id) of node i of the path."""
    at = WHERE[NodeKind(int(info["kind"][i]))]
    pose = int(info["pose"][i]) if at == "table" else -1
    return at, pose, int(info["handover"][i]) if at == "handover" else -1
