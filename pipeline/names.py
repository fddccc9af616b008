"""Check config-group names on the command line before Hydra composes anything.

Hydra's own message for an unknown group option is a screenful; users get one line listing the
valid names instead, and exit code 2.
"""

from __future__ import annotations

from pipeline.config import group_options
from pipeline.errors import ConfigError
from pipeline.registry import COMMANDS


def check_name(group: str, name: str) -> None:
    valid = list(COMMANDS) if group == "stage" else group_options(group)
    if name not in valid:
        raise ConfigError(f"unknown {group} '{name}'; valid {group} names are: {', '.join(valid)}")


def check_argv(argv: list[str]) -> None:
    """Validate ``group=name`` overrides of the groups we own (stage, object, robot, ...)."""
    groups = {"stage", "object", "robot", "gripper", "scale", "compute"}
    for arg in argv:
        if arg.startswith("-") or "=" not in arg:
            continue
        key, value = arg.split("=", 1)
        key = key.lstrip("+~")
        if key in groups and value not in ("", "null"):
            check_name(key, value)
