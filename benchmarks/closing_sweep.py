"""What the grasps' closing sweep check removes and costs -> reports/benchmarks/closing_sweep.json.

    python benchmarks/closing_sweep.py [--step 0.0005] [--processed DIR] [scale=paper ...]

For every gripper x object of the dataset whose mesh stage has run (``--processed``, default
``data/processed``), plan the grasps twice with the stage's parameters and seed: as the default
does (the fingers checked at the open width only, ``grasps.closing_step_m: null``) and with the
closing sweep (every ``--step`` metres from the open width down to the grasp's jaw width, the
validator's jaw step by default). Records the grasps of each, the candidates the sweep removed
(``n_closing_collision``), how many of the default's grasps the sweep rejects and how many of
those touch the object at the jaw width itself (the rest only on the way), and the seconds of
each plan. The sweep is what a motion's grasp event checks. ``ikcd`` rejects a table grip whose
closed fingers touch the object (``object_collision``) at every pose, but a hand-over grasp is
checked holding the object, so nothing rejected it: at paper scale on hrp5p x connector, 116 of
the 169 segments that Alg. 1 blacklisted over 40 tasks were such grasp events (the receiver's
fingers closing at a hand-over).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

from hydra import compose, initialize_config_dir
from machine import load, machine

from pipeline.config import CONF_DIR, register_configs
from pipeline.geometry.grasps import closing_clear
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.robot.gripper import Gripper, GripperObjectChecker
from pipeline.runner import to_config
from pipeline.seeds import rng
from pipeline.stages import grasps

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "reports/benchmarks/closing_sweep.json"


def measure(cfg, step: float) -> dict:  # noqa: ANN001
    assert cfg.object is not None and cfg.gripper is not None
    data = load_mesh_outputs(cfg, cfg.object.name)
    gripper = Gripper.from_config(cfg.gripper)
    base = grasps.grasp_params(cfg.grasps, cfg.scale, cfg.object.mu, cfg.object.name)
    out: dict = {}
    swept = replace(base, closing_step_m=step)
    for label, params in (("open_width_only", base), ("closing_sweep", swept)):
        generator = rng(cfg, "grasps", cfg.gripper.name, cfg.object.name)
        t0 = time.perf_counter()
        res = grasps.compute(data.mesh, data.parts, data.com_m, gripper, params, generator)
        out[label] = {
            "seconds": round(time.perf_counter() - t0, 3),
            "n_grasps": len(res.grasps),
            "n_closing_collision": int(res.grasps.stats.get("n_closing_collision", 0)),
        }
        if label == "open_width_only":
            default = res.grasps
    # the default's grasps whose closing sweep hits the object (what the sweep would reject)
    checker = GripperObjectChecker(gripper, data.parts)
    open_m = gripper.open_jaw(default.jaw_width_m)
    clear = closing_clear(checker, default.obj_T_grasp, open_m, default.jaw_width_m, step)
    closed = checker.collides(default.obj_T_grasp, default.jaw_width_m)
    out["default_grasps"] = len(default)
    out["default_grasps_hitting_on_the_sweep"] = int((~clear).sum())
    out["of_them_at_the_jaw_width"] = int((~clear & closed).sum())  # the rest only on the way
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=0.0005)
    ap.add_argument("--processed", default="data/processed")
    ap.add_argument("overrides", nargs="*")
    args = ap.parse_args()
    register_configs()
    start = load()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        top = compose(config_name="config", overrides=args.overrides)
        results = {}
        for obj in top.dataset.objects:
            for grip in top.dataset.grippers:
                over = [f"object={obj}", f"gripper={grip}", f"paths.processed={args.processed}"]
                cfg = to_config(compose(config_name="config", overrides=[*args.overrides, *over]))
                if not (Path(args.processed) / "mesh" / obj).exists():
                    continue
                results[f"{grip}/{obj}"] = r = measure(cfg, args.step)
                print(f"{grip}/{obj}: {json.dumps(r)}", flush=True)
    doc = {
        "step_m": args.step,
        "overrides": args.overrides,
        "processed": args.processed,
        "machine": machine(start),
        "pairs": results,
    }
    OUT.write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
