"""Errors of the command line (both exit 2 with one line)."""

from __future__ import annotations

__all__ = ["UsageError", "OutputError"]


class UsageError(ValueError):
    """Bad command-line arguments."""


class OutputError(UsageError):
    """An output path that the CLI refuses to write."""
