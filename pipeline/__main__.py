"""``python -m pipeline stage=<name> [robot=<r>] [object=<o>] [overrides]``.

Composes the Hydra config, checks the group names, dispatches to the stage. Nothing else.
"""

from __future__ import annotations

import sys

import hydra
from omegaconf import DictConfig

from pipeline.cli import check_argv, check_stage_given, own_hand_overrides
from pipeline.config import CONF_DIR, register_configs
from pipeline.errors import PipelineError

register_configs()


@hydra.main(version_base=None, config_path=str(CONF_DIR), config_name="config")
def main(cfg: DictConfig) -> None:
    from pipeline import runner

    try:
        runner.run(cfg)
    except PipelineError as exc:
        _fail(exc)


def _fail(exc: PipelineError) -> None:
    print(f"error: {exc}", file=sys.stderr)
    sys.exit(exc.exit_code)


EXAMPLES = """\
examples:
  python -m pipeline stage=mesh object=ttube                     # one stage, one object
  python -m pipeline stage=ikcd robot=nextage ikcd.lift_m=0.07    # any parameter of a stage
  python -m pipeline stage=plan robot=nextage object=ttube 'task.init=[3,0.40,-0.10,0.0]' \\
      'task.goal=[2,0.45,0.12,1.57]'                              # plan one task
  python -m pipeline --cfg job stage=ikcd robot=nextage           # print the composed config
  dvc repro                                                       # rebuild everything"""


def usage() -> str:
    """``--help``: the stages and tools, the config groups with their choices, examples."""
    from pipeline.cli import config_groups
    from pipeline.config import group_options
    from pipeline.registry import STAGES, TOOLS

    width = max(len(n) for n in (*STAGES, *TOOLS))
    lines = ["usage: python -m pipeline stage=<name> [group=<choice> ...] [key=value ...]", ""]
    for title, commands in (("stages (dvc.yaml)", STAGES), ("tools", TOOLS)):
        lines.append(f"{title}:")
        for name, c in commands.items():
            axes = f"  [{', '.join(c.axes)}]" if c.axes else ""
            lines.append(f"  {name:<{width}}  {c.doc}{axes}")
        lines.append("")
    lines.append("config groups (conf/<group>/<choice>.yaml):")
    for group in config_groups():
        choices = "the stages and tools above" if group == "stage" else group_options(group)
        lines.append(f"  {group:<8} {choices if isinstance(choices, str) else ', '.join(choices)}")
    lines += [
        "",
        "stage= is required. A stage without object= (robot=, gripper=) runs for every name of",
        "dataset.* in conf/config.yaml. Parameters of a stage: <stage>.<key>=value",
        "(conf/stage/<stage>.yaml).",
        "",
        EXAMPLES,
    ]
    return "\n".join(lines)


def entry() -> None:
    if any(a in ("--help", "-h") for a in sys.argv[1:]):
        print(usage())
        return
    try:
        check_argv(sys.argv[1:])
        check_stage_given(sys.argv[1:])
        sys.argv += own_hand_overrides(sys.argv[1:])
    except PipelineError as exc:
        _fail(exc)
    main()


if __name__ == "__main__":
    entry()
