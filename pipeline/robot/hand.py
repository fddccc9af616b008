"""A robot's own parallel-jaw hand as the planner's box gripper (:mod:`pipeline.robot.gripper`).

:func:`hand_gripper` reads the hand from the full pinocchio model and collision geometry of the
URDF: the hand's base link (``flange``) and its prismatic finger joints. It returns the fields of a
``GripperConfig``; the result is a *box approximation* of the hand, conservative where it can be
(the boxes cover the finger geometry rather than cut it). Every length is measured on the
collision geometry's vertices (coal ``Convex``/``BVHModel`` points, box corners, cylinders as
circumscribed 16-gon prisms, other shapes by their local AABB), placed by forward kinematics of
the full model and expressed in the flange frame. Convex pieces are clipped exactly to the slabs
below (their sections are added), so a box crossing a slab boundary counts only its inside part.

=====================  ==========================================================================
field                  derived from
=====================  ==========================================================================
closing axis ``y``     the first finger joint's axis in the flange frame, signed so that the
                       first listed finger is on ``+y`` (the "left" finger); the other finger
                       must move along the same line (two fingers in opposite directions)
approach axis ``z``    from the hand base (centroid of the palm geometry, else the flange origin)
                       towards the fingers' centroid, orthogonal to ``y``; snapped to a flange
                       axis (made orthogonal to ``y``) when within 20 degrees of one
``x``                  ``y × z``
finger tip, root       the fingers' largest and smallest ``z`` (fingers opened)
tip region             the last :data:`TIP_FRACTION` of the finger's length
inner face             per finger, its geometry's innermost ``y`` in the tip region
stroke_max_m           distance between the inner faces with each finger joint at its opening
                       limit (the limit that moves the finger away from the other one)
stroke_min_m           the same at the closing limits, floored at 0
pad_length_m           from the finger tip back to the last tip-region point within
                       :data:`CONTACT_TOL_M` of the inner face (the part that touches an object),
                       at least :data:`MIN_PAD_M`
pad_thickness_m        the gap between the inner face and the finger geometry behind the pads
                       (so the finger box covers that geometry), within
                       [:data:`MIN_PAD_THICKNESS_M`, the pad region's own thickness]
finger_thickness_m     from the pad's back to the finger's outermost ``y``
pad/finger_width_m     twice the largest ``|x|`` of the pad region / of the whole finger
finger_length_m        from the tip back to the palm's front face
palm_size_m            the box, centred on the TCP's ``x``/``y``, with its front face at the
                       fingers' root or at the palm geometry's front if that is further forward
                       (never closer to the tip than the pads), covering the hand base's
                       geometry and any finger geometry behind that face (fingers opened); a
                       thin plate over the fingers when the hand base has no collision geometry
TCP                    midway between the inner faces (fingers opened), ``x`` at the middle of
                       the pads' contact points, ``z`` at the middle of the pad length
flange_T_tcp_xyz/rpy   the TCP frame in the flange frame; rpy as URDF (``Rz Ry Rx``)
clearance_m            ``GripperConfig``'s default
mass_kg                the masses of the hand base's links and of the finger links
=====================  ==========================================================================

The hand base is the flange link and the links fixed to it; a finger is a finger joint's
subtree. A finger joint that is a mimic of one not listed may be left out: the other prismatic
joint on the same link moving along the same axis is taken as its partner.

Limitations: finger geometry that reaches further in than the pads behind them (Baxter's finger
bases) and palm geometry in front of the palm's front face are not covered by the boxes; the
TCP is placed for the opened hand (fingers with unequal travel shift the jaw centre as they
close); revolute fingers are refused (describe such a hand as a mounted gripper).
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from pipeline.errors import ConfigError
from pipeline.robot.gripper import SHAPE_NAMES

TIP_FRACTION = 0.4  # of the finger's length, from its tip: where it can touch an object
CONTACT_TOL_M = 0.002  # a point this close to the inner face is part of the pad
MIN_PAD_M = 0.005
MIN_PAD_THICKNESS_M = 0.0005
MIN_FINGER_THICKNESS_M = 0.001
SNAP_COS = np.cos(np.radians(20.0))
PALM_PLATE_M = 0.005  # depth of the palm box when the hand base has no collision geometry


def hand_gripper(
    model: pin.Model,
    geom: pin.GeometryModel,
    flange: str,
    finger_joints: Sequence[str],
    name: str,
    where: str,
    clearance_m: float = 0.004,
) -> dict[str, Any]:
    """The ``GripperConfig`` fields of the box model of a robot's own hand.

    model, geom: the full model and collision geometry of the URDF (meshes loaded); flange: the
    hand's base link; finger_joints: 1 or 2 prismatic joints; where: the error message prefix;
    clearance_m: the jaw clearance (``GripperConfig.clearance_m``; the hand says nothing of it).
    Lengths in metres, angles in radians, mass in kg. Raises ConfigError for unknown names,
    revolute or non-parallel fingers.
    """
    flange_id = _link(model, flange, where)
    hand = _hand_frames(model, flange_id)
    joints = _fingers(model, hand, finger_joints, where)
    data, gdata = model.createData(), geom.createData()
    q_mid = pin.neutral(model)
    for j in joints:
        lo, hi = _limits(model, j, where)
        q_mid[model.idx_qs[j]] = 0.5 * (lo + hi)
    axes = [_axis(model, data, q_mid, j, flange_id) for j in joints]
    if abs(float(axes[0] @ axes[1])) < 0.999:
        raise ConfigError(
            f"{where}: finger joints '{model.names[joints[0]]}' and '{model.names[joints[1]]}' "
            "do not move along one line; a parallel-jaw hand is needed"
        )
    fingers_mid = _fingers_points(model, data, geom, gdata, q_mid, flange_id, joints, where)
    y = axes[0] * np.sign(axes[0] @ (_centroid(fingers_mid[0]) - _centroid(fingers_mid[1])))
    sides = (1.0, -1.0)
    q_open, q_closed = pin.neutral(model), pin.neutral(model)
    for j, axis, side in zip(joints, axes, sides, strict=True):
        lo, hi = _limits(model, j, where)
        opens_up = side * float(axis @ y) > 0.0
        q_open[model.idx_qs[j]], q_closed[model.idx_qs[j]] = (hi, lo) if opens_up else (lo, hi)
    open_ = _fingers_points(model, data, geom, gdata, q_open, flange_id, joints, where)
    closed = _fingers_points(model, data, geom, gdata, q_closed, flange_id, joints, where)
    palm = [_points(geom, gdata, g, model, data, flange_id) for g in _palm_geoms(geom, hand)]
    base = _centroid(palm) if palm else np.zeros(3)
    z = _approach(y, _centroid(open_[0] + open_[1]) - base)
    flange_R_tcp = np.column_stack([np.cross(y, z), y, z])
    # every point below in the hand axes (x, y, z) from the flange origin; each finger mirrored
    # so that its inner face is its smallest y
    fingers = [
        [p @ flange_R_tcp * (1.0, s, 1.0) for p in f] for f, s in zip(open_, sides, strict=True)
    ]
    shut = [
        [p @ flange_R_tcp * (1.0, s, 1.0) for p in f] for f, s in zip(closed, sides, strict=True)
    ]
    palm = [p @ flange_R_tcp for p in palm]
    return _boxes(fingers, shut, palm, flange_R_tcp, name) | {
        "clearance_m": float(clearance_m),
        "mass_kg": _mass(model, hand, joints),
    }


def _boxes(fingers, shut, palm, flange_R_tcp, name: str) -> dict[str, Any]:
    """The box sizes and TCP from the finger points (opened, closed) and palm points."""
    every = np.concatenate([p for f in fingers for p in f])
    z_tip, z_root = float(every[:, 2].max()), float(every[:, 2].min())
    z_tips = z_tip - TIP_FRACTION * (z_tip - z_root)
    tips = [[_slab(p, 2, z_tips, np.inf) for p in f] for f in fingers]
    inner = [min(float(p[:, 1].min()) for p in f if len(p)) for f in tips]
    contact = np.concatenate(
        [
            p[p[:, 1] <= y_in + CONTACT_TOL_M]
            for f, y_in in zip(tips, inner, strict=True)
            for p in f
            if len(p)
        ]
    )
    pad_length = max(z_tip - float(contact[:, 2].min()), MIN_PAD_M)
    z_pad = z_tip - pad_length
    x_c = 0.5 * float(contact[:, 0].min() + contact[:, 0].max())
    pads = [np.concatenate([_slab(p, 2, z_pad, np.inf) for p in f]) for f in fingers]
    gaps, own = [], []
    for f, y_in, pad in zip(fingers, inner, pads, strict=True):
        own.append(float(pad[:, 1].max()) - y_in)
        for p in f:
            behind = _slab(p, 2, -np.inf, z_pad - 1e-6)
            if len(behind) and behind[:, 1].min() >= y_in - 1e-6:
                gaps.append(float(behind[:, 1].min()) - y_in)
    pad_thickness = float(np.clip(min(gaps, default=min(own)), MIN_PAD_THICKNESS_M, min(own)))
    finger_thickness = max(
        max(
            float(np.concatenate(f)[:, 1].max()) - y_in
            for f, y_in in zip(fingers, inner, strict=True)
        )
        - pad_thickness,
        MIN_FINGER_THICKNESS_M,
    )
    opened, shut_w = inner[0] + inner[1], _inner(shut, z_tips)
    y_c = 0.5 * (inner[0] - inner[1])
    palm_pts = np.concatenate(palm) if palm else np.empty((0, 3))
    z_front = min(max(z_root, float(palm_pts[:, 2].max(initial=-np.inf))), z_pad)
    # finger points behind the palm's front face, in real (unmirrored) y, for the palm box
    roots = np.concatenate(
        [
            np.concatenate([_slab(p, 2, -np.inf, z_front) for p in f]) * (1.0, s, 1.0)
            for f, s in zip(fingers, (1.0, -1.0), strict=True)
        ]
    )
    palm_size = _palm(np.concatenate([palm_pts, roots]), len(palm_pts), x_c, y_c, z_front)
    if palm_size is None:
        width = 2.0 * float(np.abs(every[:, 0] - x_c).max())
        palm_size = [width, opened + 2.0 * (pad_thickness + finger_thickness), PALM_PLATE_M]
    z_c = z_tip - 0.5 * pad_length
    return {
        "name": name,
        "stroke_min_m": max(shut_w, 0.0),
        "stroke_max_m": opened,
        "pad_width_m": 2.0 * float(np.abs(np.concatenate(pads)[:, 0] - x_c).max()),
        "pad_length_m": pad_length,
        "pad_thickness_m": pad_thickness,
        "finger_length_m": z_tip - z_front,
        "finger_thickness_m": finger_thickness,
        "finger_width_m": 2.0 * float(np.abs(every[:, 0] - x_c).max()),
        "palm_size_m": palm_size,
        "flange_T_tcp_xyz": [float(v) for v in flange_R_tcp @ np.array([x_c, y_c, z_c])],
        "flange_T_tcp_rpy": [float(v) for v in pin.rpy.matrixToRpy(flange_R_tcp)],
    }


def _inner(fingers, z_tips: float) -> float:
    """The distance between the fingers' inner faces in the tip region (mirrored points)."""
    tips = [[_slab(p, 2, z_tips, np.inf) for p in f] for f in fingers]
    return sum(min(float(p[:, 1].min()) for p in f if len(p)) for f in tips)


def _palm(points: np.ndarray, n_palm: int, x_c: float, y_c: float, z_front: float):
    """Palm box sizes (x, y, z) covering ``points`` behind ``z_front``, or None if no palm."""
    if n_palm == 0:
        return None
    behind = points[points[:, 2] <= z_front + 1e-9]
    if len(behind) == 0 or z_front - behind[:, 2].min() <= 0.0:
        return None
    return [
        2.0 * float(np.abs(behind[:, 0] - x_c).max()),
        2.0 * float(np.abs(behind[:, 1] - y_c).max()),
        z_front - float(behind[:, 2].min()),
    ]


def _slab(points: np.ndarray, axis: int, lo: float, hi: float) -> np.ndarray:
    """The vertices of the convex hull of ``points`` (k, 3) clipped to ``lo <= p[axis] <= hi``:
    the points inside and the sections of the segments between points across each bound."""
    c = points[:, axis]
    out = [points[(c >= lo) & (c <= hi)]]
    if len(points) <= 2000:  # all pairs; bigger meshes: their vertices only
        for bound in (lo, hi):
            if not np.isfinite(bound):
                continue
            a, b = points[c < bound], points[c > bound]
            if len(a) and len(b):
                t = (bound - a[:, None, axis]) / (b[None, :, axis] - a[:, None, axis])
                out.append((a[:, None] + t[..., None] * (b[None] - a[:, None])).reshape(-1, 3))
    return np.concatenate(out)


def _approach(y: np.ndarray, towards: np.ndarray) -> np.ndarray:
    """The unit approach axis: ``towards`` made orthogonal to ``y``, snapped to a flange axis."""
    d = towards - (towards @ y) * y
    if np.linalg.norm(d) < 1e-9:
        d = np.eye(3)[int(np.argmin(np.abs(y)))] - y[int(np.argmin(np.abs(y)))] * y
    d = d / np.linalg.norm(d)
    axes = [e - (e @ y) * y for e in np.eye(3)]
    axes = [e / np.linalg.norm(e) for e in axes if np.linalg.norm(e) > 1e-6]
    best = max((e * np.sign(e @ d) for e in axes), key=lambda e: float(e @ d))
    return best if best @ d >= SNAP_COS else d


def _centroid(pieces: list[np.ndarray]) -> np.ndarray:
    return np.concatenate(pieces).mean(axis=0)


def _link(model: pin.Model, link: str, where: str) -> int:
    links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    if link not in links:
        raise ConfigError(f"{where}: unknown link '{link}'; {_valid('links', links, link)}")
    return model.getFrameId(link, pin.FrameType.BODY)


def _valid(kind: str, names: list[str], wrong: str) -> str:
    """'links are: a, b' for a short list, else the closest ones."""
    if len(names) <= 12:
        return f"{kind} are: {', '.join(names) or '(none)'}"
    close = difflib.get_close_matches(wrong, names, n=6, cutoff=0.3) or names[:6]
    return f"{len(names)} {kind}, e.g. {', '.join(close)}"


def hand_base_links(model: pin.Model, flange: str) -> list[str]:
    """The links of a hand's base: the flange link and the links fixed to it (no moving joint
    in between), whose collision geometry the palm box covers."""
    hand = _hand_frames(model, _link(model, flange, flange))
    return sorted({model.frames[f].name for f in hand if model.frames[f].type == pin.BODY})


def box_exemptions(
    palm_links: Sequence[str], finger_links: Sequence[str], disabled: set[frozenset[str]]
) -> dict[str, frozenset[str]]:
    """Per box of a hand's box model (:data:`~pipeline.robot.gripper.SHAPE_NAMES`), the robot
    links it is not checked against: those that ``disabled`` (the maker's SRDF pairs) exempts
    from every link the box stands for, the palm for the hand's base links, the fingers and
    pads for the finger links. The boxes model those links; the maker's word on them holds for
    their model (Panda's SRDF disables its hand against link 5, which the palm box always
    nears), and a link the maker pairs with only some of them stays checked."""
    links = {n for p in disabled for n in p}
    out = {}
    for shape in SHAPE_NAMES:
        stands = palm_links if shape == "palm" else finger_links
        out[shape] = frozenset(
            n
            for n in links - set(stands)
            if stands and all(frozenset((s, n)) in disabled for s in stands)
        )
    return out


def _hand_frames(model: pin.Model, flange_id: int) -> set[int]:
    """The flange frame and the frames fixed to it (no moving joint in between)."""
    hand = {flange_id}
    for i in range(len(model.frames)):
        chain, k = [], i
        while k not in hand and model.frames[k].type in (pin.BODY, pin.FIXED_JOINT) and k != 0:
            chain.append(k)
            k = model.frames[k].parentFrame
        if k in hand:
            hand.update(chain)
    return hand


def _fingers(model: pin.Model, hand: set[int], names: Sequence[str], where: str) -> list[int]:
    """The two finger joints' ids (the first listed one first; a mimic partner found)."""
    prismatic = [n for n in model.names[1:] if _kind(model, model.getJointId(n)) == "prismatic"]
    if not 1 <= len(names) <= 2:
        raise ConfigError(f"{where}: need 1 or 2 finger joints, got {len(names)}")
    ids = []
    for n in names:
        if not model.existJointName(n):
            raise ConfigError(
                f"{where}: unknown finger joint '{n}'; {_valid('prismatic joints', prismatic, n)}"
            )
        j = model.getJointId(n)
        kind = _kind(model, j)
        if kind == "revolute":
            raise ConfigError(
                f"{where}: finger joint '{n}' is revolute; describe this hand as a mounted "
                "gripper (arms.<arm>.mount and robot.drop_links)"
            )
        if kind != "prismatic":
            raise ConfigError(f"{where}: finger joint '{n}' is {kind}; it must be prismatic")
        if _joint_frame_parent(model, j) not in hand:
            raise ConfigError(
                f"{where}: finger joint '{n}' is not on the hand (it moves link "
                f"'{model.frames[_joint_frame_parent(model, j)].name}')"
            )
        ids.append(j)
    if len(ids) == 1:
        partners = [
            j
            for j in range(1, model.njoints)
            if j != ids[0]
            and _kind(model, j) == "prismatic"
            and _joint_frame_parent(model, j) == _joint_frame_parent(model, ids[0])
        ]
        if len(partners) != 1:
            raise ConfigError(
                f"{where}: one finger joint '{names[0]}' given and no single other finger on its "
                f"link; list both finger joints ({', '.join(prismatic) or 'no prismatic joints'})"
            )
        ids += partners
    if ids[0] == ids[1]:
        raise ConfigError(f"{where}: finger joint '{names[0]}' listed twice")
    return ids


def _kind(model: pin.Model, j: int) -> str:
    short = model.joints[j].shortname()
    if short.startswith(("JointModelR", "JointModelRevolute")):
        return "revolute"
    if short.startswith(("JointModelP", "JointModelPrismatic")) and "Planar" not in short:
        return "prismatic"
    return short.removeprefix("JointModel").lower()


def _joint_frame_parent(model: pin.Model, j: int) -> int:
    """The body frame a joint is attached to."""
    return model.frames[model.getFrameId(model.names[j], pin.FrameType.JOINT)].parentFrame


def _limits(model: pin.Model, j: int, where: str) -> tuple[float, float]:
    i = model.idx_qs[j]
    lo, hi = float(model.lowerPositionLimit[i]), float(model.upperPositionLimit[i])
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ConfigError(f"{where}: finger joint '{model.names[j]}' needs limits, got {lo}, {hi}")
    return lo, hi


def _axis(model: pin.Model, data: pin.Data, q: np.ndarray, j: int, flange_id: int) -> np.ndarray:
    """The prismatic joint's unit axis in the flange frame: (3,)."""
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    jac = pin.computeJointJacobian(model, data, q, j)[:3, model.idx_vs[j]]
    world_R_flange = data.oMf[flange_id].rotation
    axis = world_R_flange.T @ data.oMi[j].rotation @ jac
    return axis / np.linalg.norm(axis)


def _fingers_points(
    model, data, geom, gdata, q, flange_id, joints, where
) -> list[list[np.ndarray]]:
    """Per finger, the points (k, 3) of each collision piece, in the flange frame, metres."""
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    out = []
    for j in joints:
        sub = set(model.subtrees[j])
        ids = [g for g, o in enumerate(geom.geometryObjects) if o.parentJoint in sub]
        if not ids:
            raise ConfigError(
                f"{where}: finger joint '{model.names[j]}' moves no collision geometry"
            )
        out.append([_points(geom, gdata, g, model, data, flange_id) for g in ids])
    return out


def _palm_geoms(geom: pin.GeometryModel, hand: set[int]) -> list[int]:
    return [g for g, o in enumerate(geom.geometryObjects) if o.parentFrame in hand]


def _points(geom, gdata, g: int, model, data, flange_id: int) -> np.ndarray:
    """The collision piece ``g``'s points in the flange frame (placements already updated)."""
    flange_M_g = data.oMf[flange_id].actInv(gdata.oMg[g])
    local = _shape_points(geom.geometryObjects[g].geometry)
    return local @ flange_M_g.rotation.T + flange_M_g.translation


def _shape_points(shape: coal.CollisionGeometry) -> np.ndarray:
    """Points whose convex hull covers the shape, in its own frame: (k, 3) metres."""
    if isinstance(shape, coal.Convex):
        return np.asarray(shape.points(), dtype=np.float64)
    if isinstance(shape, coal.BVHModelBase):
        return np.array([shape.vertices(i) for i in range(shape.num_vertices)], dtype=np.float64)
    if isinstance(shape, coal.Box):
        return np.array(np.meshgrid(*([[-1.0, 1.0]] * 3))).reshape(3, -1).T * shape.halfSide
    if isinstance(shape, coal.Cylinder):
        n = 16
        a = 2.0 * np.pi * np.arange(n) / n
        r = shape.radius / np.cos(np.pi / n)  # the circumscribed polygon
        ring = np.column_stack([r * np.cos(a), r * np.sin(a)])
        h = shape.halfLength
        return np.vstack([np.column_stack([ring, np.full(n, z)]) for z in (-h, h)])
    shape.computeLocalAABB()
    lo, hi = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)
    return np.array([[(lo, hi)[k >> i & 1][i] for i in range(3)] for k in range(8)])


def _mass(model: pin.Model, hand: set[int], joints: list[int]) -> float:
    """The hand base's link masses (held by their fixed joints' frames) and the fingers'."""
    base = sum(
        model.frames[model.frames[f].parentFrame].inertia.mass
        for f in hand
        if model.frames[f].type == pin.BODY
        and model.frames[model.frames[f].parentFrame].type == pin.FIXED_JOINT
    )
    fingers = sum(model.inertias[k].mass for j in joints for k in model.subtrees[j])
    return float(base + fingers)
