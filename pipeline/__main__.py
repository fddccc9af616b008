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

    runner.run(cfg)


def entry() -> None:
    try:
        check_argv(sys.argv[1:])
        main()
    except PipelineError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(exc.exit_code)


if __name__ == "__main__":
    entry()
