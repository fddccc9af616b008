"""Preparatory manipulation planning: regrasp and hand-over planning for dual-arm robots."""

__version__ = "0.1.0"
