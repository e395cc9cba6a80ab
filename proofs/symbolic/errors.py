"""Exceptions of the proofs layer (subclassing built-ins, like :mod:`hybrid.errors`)."""

from __future__ import annotations

__all__ = ["LatexError"]


class LatexError(RuntimeError):
    """``pdflatex`` failed; the message holds the first log line starting with ``!``."""
