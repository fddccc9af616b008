"""Errors the user sees as one line, without a traceback.

Raise a subclass of :class:`PipelineError` for anything that is the user's input or configuration
(a broken mesh, an unknown name, a corrupted table). ``python -m pipeline`` prints
``error: <message>`` and exits with :attr:`PipelineError.exit_code`.
Per-item infeasibility (an IK failure, a collision) is data, never an exception.
"""

from __future__ import annotations


class PipelineError(Exception):
    """Base class: a problem with the user's input, printed as one line."""

    exit_code = 1


class ConfigError(PipelineError):
    """An invalid configuration value or an unknown config name."""

    exit_code = 2


class InputError(PipelineError):
    """An input file that is missing, unreadable or not what it should be (mesh, URDF, ...)."""


class TableError(PipelineError):
    """A Parquet table that is missing, corrupted or does not match its declared schema."""


class RobotModelError(InputError):
    """A robot description that cannot be used (bad URDF, missing joint, broken chain, ...)."""


class ResourceError(PipelineError):
    """The job needs more memory than this machine has (found before the kernel would kill it)."""

    exit_code = 3
