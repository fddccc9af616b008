"""``python -m pipeline stage=<name> [robot=<r>] [object=<o>] [overrides]``.

Composes the Hydra config, checks the group names, dispatches to the stage. Nothing else.
"""

from __future__ import annotations

import sys

import hydra
from omegaconf import DictConfig

from pipeline.config import CONF_DIR, register_configs
from pipeline.errors import PipelineError
from pipeline.names import check_argv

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


def entry() -> None:
    try:
        check_argv(sys.argv[1:])
    except PipelineError as exc:
        _fail(exc)
    main()


if __name__ == "__main__":
    entry()
