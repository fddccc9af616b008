"""Disabled collision pairs: adjacent links and links that touch in (almost) every configuration.

The file format (``data/raw/robots/<name>/disabled_pairs.txt``): one pair per line,
``<link_a> <link_b>  # reason``; blank lines and ``#`` comments are ignored.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.errors import RobotModelError
from pipeline.robot.model import _geometry, parse_urdf, urdf_adjacent_links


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


def always_colliding(
    urdf_xml: str, n_samples: int = 2000, threshold: float = 0.99, seed: int = 0
) -> list[tuple[str, str, float]]:
    """Link pairs in collision in at least ``threshold`` of uniform random configurations.

    Every joint moves (none locked). Returns (link_a, link_b, fraction) sorted by name.
    """
    model, root = parse_urdf(urdf_xml, "urdf")
    geom = _geometry(model, urdf_xml, root, "urdf")
    links = [model.frames[g.parentFrame].name for g in geom.geometryObjects]
    for i in range(len(links)):
        for j in range(i + 1, len(links)):
            if links[i] != links[j]:
                geom.addCollisionPair(pin.CollisionPair(i, j))
    data, gdata = model.createData(), geom.createData()
    gen = np.random.default_rng(seed)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    hits = np.zeros(len(geom.collisionPairs))
    for _ in range(n_samples):
        q = gen.uniform(lo, hi)
        pin.computeCollisions(model, data, geom, gdata, q, False)
        hits += [r.isCollision() for r in gdata.collisionResults]
    frac: dict[tuple[str, str], float] = {}
    for k, cp in enumerate(geom.collisionPairs):
        key = tuple(sorted((links[cp.first], links[cp.second])))
        frac[key] = max(frac.get(key, 0.0), hits[k] / n_samples)  # type: ignore[index]
    return sorted((a, b, f) for (a, b), f in frac.items() if f >= threshold)


def disabled_pairs_text(urdf_xml: str, n_samples: int = 2000, seed: int = 0) -> str:
    """The disabled-pairs file for a URDF: adjacent links, then always-touching links."""
    lines = [
        "# Link pairs never checked for self-collision (written by python -m pipeline.robots).",
        "# adjacent: parent/child links (links without collision geometry skipped);",
        f"# always: in collision in >= 99% of {n_samples} random configurations.",
    ]
    adjacent = urdf_adjacent_links(urdf_xml)
    lines += [f"{a} {b}  # adjacent" for a, b in adjacent]
    seen = {frozenset(p) for p in adjacent}
    for a, b, f in always_colliding(urdf_xml, n_samples, seed=seed):
        if frozenset((a, b)) not in seen:
            lines.append(f"{a} {b}  # always ({f:.0%})")
    return "\n".join(lines) + "\n"
