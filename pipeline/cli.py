"""Check the command line before Hydra composes anything: the stage, config-group names and
parameter keys.

Hydra's own message for an unknown group option is a screenful, and ``+section.typo=1`` adds the
typo silently; users get one line listing the valid names instead, and exit code 2. A command
without ``stage=`` is refused the same way (it would otherwise run the config's default stage).
"""

from __future__ import annotations

import dataclasses
import re
from types import UnionType
from typing import Any, Union, get_args, get_origin, get_type_hints

from pipeline.config import CONF_DIR, Config, group_options
from pipeline.errors import ConfigError
from pipeline.registry import COMMANDS

# flags after which Hydra prints something and runs no stage
_NO_RUN_FLAGS = ("--cfg", "-c", "--info", "-i", "--shell-completion", "-sc", "--hydra-help")


def config_groups() -> list[str]:
    """The config groups: every folder of ``conf/`` holding ``<choice>.yaml`` files, ``stage``
    first (read from ``conf/``, so a new group is listed and checked without code changes)."""
    groups = sorted(p.name for p in CONF_DIR.iterdir() if p.is_dir() and any(p.glob("*.yaml")))
    return sorted(groups, key=lambda g: g != "stage")


def check_name(group: str, name: str) -> None:
    valid = list(COMMANDS) if group == "stage" else group_options(group)
    if name not in valid:
        raise ConfigError(f"unknown {group} '{name}'; valid {group} names are: {', '.join(valid)}")


def check_syntax(arg: str) -> None:
    """An override Hydra's grammar cannot read is one line, not Hydra's screenful."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import OverrideParseException

    try:
        OverridesParser.create().parse_overrides([arg])
    except OverrideParseException as exc:
        first = str(exc).splitlines()[0] if str(exc) else "not an override"
        raise ConfigError(
            f"cannot read the override '{arg}' ({first}); quote a value that holds '=', ',', "
            "spaces or brackets, e.g. \"key='a=b'\", or give a list as key=[a,b]"
        ) from None


def check_argv(argv: list[str]) -> None:
    """Validate the overrides' syntax, ``group=name`` overrides of every config group and the
    parameter keys."""
    groups = set(config_groups())
    for arg in argv:
        if arg.startswith("-") or "=" not in arg:
            continue
        check_syntax(arg)
        key, value = arg.split("=", 1)
        key = key.lstrip("+~")
        if key in groups and value not in ("", "null"):
            check_name(key, value)
    check_keys(argv)


def check_stage_given(argv: list[str]) -> None:
    """A run must say which stage: ``python -m pipeline robot=hrp2kai`` is an error, not the
    default stage for every object. ``--cfg``, ``--info`` (print, run nothing) need none."""
    if any(a.split("=", 1)[0] in _NO_RUN_FLAGS for a in argv):
        return
    if not any(a.split("=", 1)[0].lstrip("+") == "stage" for a in argv if "=" in a):
        stages = ", ".join(COMMANDS)
        raise ConfigError(f"no stage given (stage=<name> ...); stages are: {stages}")


_GRIPPER_CHOICE = re.compile(r"override\s+/?gripper@_global_\.gripper\s*:\s*([\w.-]+)")


def own_hand_overrides(argv: list[str]) -> list[str]:
    """The overrides a run needs when ``robot=<r>``'s config selects a gripper file that does not
    exist yet, which is what a robot with its own hand does before ``robot_setup`` writes
    ``conf/gripper/<r>_hand.yaml``: for ``stage=robot_setup``, the first gripper there is (it
    derives the hand from the robot and reads no gripper config for it), so that Hydra can
    compose; for any other stage, a ConfigError saying to run robot_setup first. The choice is
    read from the robot file's defaults line (``override /gripper@_global_.gripper: <name>``),
    as text: Hydra cannot compose the config to tell."""
    args = dict(a.lstrip("+").split("=", 1) for a in argv if "=" in a and not a.startswith("-"))
    robot = args.get("robot")
    path = CONF_DIR / "robot" / f"{robot}.yaml"
    if not robot or args.get("gripper") or not path.is_file():
        return []
    missing = [
        g for g in _GRIPPER_CHOICE.findall(path.read_text()) if g not in group_options("gripper")
    ]
    if not missing:
        return []
    if args.get("stage") == "robot_setup":
        return [f"gripper={group_options('gripper')[0]}"]
    raise ConfigError(
        f"robot '{robot}' selects gripper '{missing[0]}', and conf/gripper/{missing[0]}.yaml does "
        f"not exist yet: run `python -m pipeline stage=robot_setup robot={robot}` first (it "
        "writes that file from the robot's own hand)"
    )


def check_keys(argv: list[str]) -> None:
    """An override of a parameter that does not exist is an error listing the valid ones, with
    or without Hydra's ``+`` (which would otherwise add the typo and ignore it)."""
    for arg in argv:
        if arg.startswith("-") or "=" not in arg:
            continue
        key = arg.split("=", 1)[0].lstrip("+~")
        parts = key.split(".")
        if len(parts) < 2 or parts[0] == "hydra":
            continue
        hints = get_type_hints(Config)
        head = parts[0]
        if head == "stage":  # the chosen stage's parameters, also composed into its section
            stage = next(
                (a.split("=", 1)[1] for a in argv if a.split("=", 1)[0] == "stage"), "mesh"
            )
            head = "task" if stage == "plan" else stage
            if head not in hints:
                continue
        if head not in hints:
            sections = ", ".join(sorted(h for h in hints if not h.startswith("_")))
            hint = (
                f"; a tool's parameters are stage.<key> (conf/stage/{head}.yaml)"
                if head in COMMANDS
                else ""
            )
            raise ConfigError(
                f"unknown parameter '{key}': the config has no section '{head}' (sections: "
                f"{sections}){hint}"
            )
        _check_path(hints[head], parts[1:], head)


def _check_path(tp: Any, parts: list[str], where: str) -> None:
    tp = _unwrap(tp)
    if not parts or not dataclasses.is_dataclass(tp):
        origin = get_origin(tp)
        if parts and origin is dict:
            _check_path(get_args(tp)[1], parts[1:], f"{where}.{parts[0]}")
        return
    hints = get_type_hints(tp)
    name = parts[0]
    if name not in hints:
        valid = ", ".join(hints)
        raise ConfigError(f"unknown parameter '{where}.{name}'; {where} parameters are: {valid}")
    _check_path(hints[name], parts[1:], f"{where}.{name}")


def _unwrap(tp: Any) -> Any:
    """``X | None`` -> ``X``."""
    args = [a for a in get_args(tp) if a is not type(None)]
    if get_origin(tp) in (Union, UnionType) and len(args) == 1:
        return args[0]
    return tp
