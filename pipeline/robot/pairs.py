"""Disabled collision pairs, made as MoveIt's setup assistant makes them.

A link pair is never checked for self-collision when it is

* ``adjacent``: parent and child in the URDF tree (links without collision geometry skipped);
* ``always`` in collision: in at least ``always_fraction`` of random configurations;
* ``never`` in collision: in none of ``n_samples`` random configurations;
* ``srdf``: listed as ``<disable_collisions link1= link2=/>`` in the robot's SRDF.

Samples are uniform in the joint limits of the full URDF model (every joint moves, continuous
ones over a full turn), seeded. Per sample, pinocchio places every shape once; a bounding sphere
per shape rules out most pairs in numpy, and coal's narrow phase runs only on the pairs whose
spheres overlap and that are still undecided (a pair seen free too often to be ``always`` and
seen colliding at least once is ``sometimes``: checked by the planner, no longer sampled).

The file format (``data/raw/robots/<name>/disabled_pairs.txt``): one pair per line,
``<link_a> <link_b>  # reason``; blank lines and ``#`` comments are ignored.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.errors import RobotModelError
from pipeline.robot.gjk import tight_gjk
from pipeline.robot.model import urdf_adjacent_links


def parse_pairs(text: str, links: set[str], where: str) -> set[frozenset[str]]:
    """Link pairs from a disabled-pairs text; RobotModelError on a malformed line or link."""
    out: set[frozenset[str]] = set()
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) != 2:
            raise RobotModelError(f"{where}:{n}: expected '<link_a> <link_b>', got '{raw.strip()}'")
        for p in parts:
            if p not in links:
                raise RobotModelError(f"{where}:{n}: link '{p}' not in the robot")
        out.add(frozenset(parts))
    return out


@dataclass
class PairCounts:
    """Sampled collision counts per link pair."""

    pairs: list[tuple[str, str]]  # sorted link names
    hits: np.ndarray  # (p,) int: samples in collision
    free: np.ndarray  # (p,) int: samples checked free
    n_samples: int


def random_configurations(model: pin.Model, n: int, seed: int) -> np.ndarray:
    """(n, nq) configurations uniform in the joint limits (continuous joints: any angle)."""
    gen = np.random.default_rng(seed)
    q = np.tile(pin.neutral(model), (n, 1))
    for j in range(1, model.njoints):
        jm = model.joints[j]
        i = jm.idx_q
        if jm.nq == 1:
            lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
            lo = max(lo, -np.pi) if np.isfinite(lo) else -np.pi
            hi = min(hi, np.pi) if np.isfinite(hi) else np.pi
            q[:, i] = gen.uniform(lo, hi, n)
        elif jm.nq == 2:  # continuous: (cos, sin)
            a = gen.uniform(-np.pi, np.pi, n)
            q[:, i], q[:, i + 1] = np.cos(a), np.sin(a)
    return q


def sample_pairs(
    model: pin.Model,
    geom: pin.GeometryModel,
    skip: set[frozenset[str]],
    n_samples: int,
    always_fraction: float,
    seed: int,
) -> PairCounts:
    """Collision counts of every link pair not in ``skip`` over random configurations.

    model, geom: the full URDF model and its collision geometry (one link per shape).
    """
    links = [model.frames[g.parentFrame].name for g in geom.geometryObjects]
    pair_index: dict[frozenset[str], int] = {}
    gp_a, gp_b, gp_link = [], [], []
    gm = geom.clone()
    for i in range(len(links)):
        for j in range(i + 1, len(links)):
            key = frozenset((links[i], links[j]))
            if links[i] == links[j] or key in skip:
                continue
            gp_link.append(pair_index.setdefault(key, len(pair_index)))
            gp_a.append(i)
            gp_b.append(j)
            gm.addCollisionPair(pin.CollisionPair(i, j))
    a, b, link_of = np.array(gp_a, int), np.array(gp_b, int), np.array(gp_link, int)
    n_pairs = len(pair_index)
    hits, free = np.zeros(n_pairs, np.int64), np.zeros(n_pairs, np.int64)
    centre, radius = _spheres(geom)
    gd, data = gm.createData(), model.createData()
    for req in gd.collisionRequests:
        req.enable_contact = False
        tight_gjk(req)
    max_free = int(np.floor((1.0 - always_fraction) * n_samples))
    for q in random_configurations(model, n_samples, seed):
        pin.updateGeometryPlacements(model, data, gm, gd, q)
        c = np.array([m.act(cl) for m, cl in zip(gd.oMg, centre, strict=True)])
        if len(c) == 0:
            break
        near = np.linalg.norm(c[a] - c[b], axis=1) <= radius[a] + radius[b]
        undecided = (hits == 0) | (free <= max_free)
        hit = np.zeros(n_pairs, bool)
        for k in np.flatnonzero(near & undecided[link_of]):
            if not hit[link_of[k]] and pin.computeCollision(gm, gd, int(k)):
                hit[link_of[k]] = True
        hits += hit
        free += ~hit
    names = [tuple(sorted(k)) for k in pair_index]
    return PairCounts(names, hits, free, n_samples)  # type: ignore[arg-type]


def _spheres(geom: pin.GeometryModel) -> tuple[list[np.ndarray], np.ndarray]:
    """Per shape a bounding sphere in its own frame: centres (3,) and radii (g,) metres."""
    centres, radii = [], []
    for go in geom.geometryObjects:
        go.geometry.computeLocalAABB()
        box = go.geometry.aabb_local
        centres.append(np.asarray(box.center(), dtype=np.float64))
        radii.append(0.5 * float(np.linalg.norm(np.asarray(box.max_) - np.asarray(box.min_))))
    return centres, np.asarray(radii) + 1e-9


def srdf_pairs(
    srdf_xml: str, links: set[str], where: str, prefix: str = ""
) -> list[tuple[str, str, str]]:
    """(link_a, link_b, reason) of an SRDF's ``<disable_collisions>`` between known links
    (``prefix`` prepended to the SRDF's link names: a cell part's)."""
    try:
        root = ET.fromstring(srdf_xml)
    except ET.ParseError as exc:
        raise RobotModelError(f"{where}: not valid XML ({exc})") from None
    out = set()
    for e in root.iter("disable_collisions"):
        la, lb = prefix + e.get("link1", ""), prefix + e.get("link2", "")
        if la in links and lb in links and la != lb:
            out.add((*sorted((la, lb)), e.get("reason", "") or "srdf"))
    return sorted(out)  # type: ignore[arg-type]


@dataclass
class Filter:
    """The disabled pairs of a robot, by reason (sorted link-name pairs)."""

    adjacent: list[tuple[str, str]]
    srdf: list[tuple[str, str, str]]
    always: list[tuple[str, str, float]]
    never: list[tuple[str, str]]
    n_checked: int  # link pairs the sampler saw
    n_samples: int

    def text(self, always_fraction: float) -> str:
        """The disabled-pairs file: a comment header, then one ``link_a link_b  # reason`` line per
        pair."""
        lines = [
            "# Link pairs never checked for self-collision (python -m pipeline stage=robot_setup).",
            "# adjacent: parent/child links (links without collision geometry skipped);",
            "# srdf: <disable_collisions> of the robot's SRDF;",
            f"# always: in collision in >= {always_fraction:.0%} of {self.n_samples} random "
            "configurations;",
            f"# never: in collision in none of {self.n_samples} random configurations.",
        ]
        lines += [f"{a} {b}  # adjacent" for a, b in self.adjacent]
        lines += [f"{a} {b}  # srdf ({r})" for a, b, r in self.srdf]
        lines += [f"{a} {b}  # always ({f:.1%})" for a, b, f in self.always]
        lines += [f"{a} {b}  # never" for a, b in self.never]
        return "\n".join(lines) + "\n"


def collision_filter(
    model: pin.Model,
    geom: pin.GeometryModel,
    urdf_xml: str,
    srdf: list[tuple[str, str, str]],
    n_samples: int,
    always_fraction: float,
    seed: int,
) -> Filter:
    """Adjacent, SRDF, always- and never-colliding link pairs of a URDF (see module doc)."""
    adjacent = urdf_adjacent_links(urdf_xml)
    skip = {frozenset(p) for p in adjacent} | {frozenset(p[:2]) for p in srdf}
    srdf = [p for p in srdf if frozenset(p[:2]) not in {frozenset(x) for x in adjacent}]
    counts = sample_pairs(model, geom, skip, n_samples, always_fraction, seed)
    max_free = int(np.floor((1.0 - always_fraction) * n_samples))
    always = [
        (*p, h / n_samples)
        for p, h, fr in zip(counts.pairs, counts.hits, counts.free, strict=True)
        if h > 0 and fr <= max_free
    ]
    never = [p for p, h in zip(counts.pairs, counts.hits, strict=True) if h == 0]
    return Filter(
        adjacent,
        srdf,
        sorted(always),
        sorted(never),
        len(counts.pairs),
        n_samples,  # type: ignore[arg-type]
    )
