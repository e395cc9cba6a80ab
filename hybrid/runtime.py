"""How the kernels run, set without importing numba (``impswitch`` sets it before any kernel is
loaded, and a command that runs no kernel never imports numba): the tier chosen by
``IMPSWITCH_TIER``, and who is told when a kernel is about to be compiled. The tiers themselves
are :mod:`hybrid.jit`'s."""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

__all__ = ["set_compile_notice", "fire_compile_notice", "has_callback", "tier_variable",
           "TIER_VARIABLE", "TIERS"]

TIER_VARIABLE = "IMPSWITCH_TIER"
"""The environment variable that fixes the tier: one of :data:`TIERS` (default ``auto``)."""
TIERS = ("auto", "compiled", "interpreted")


def tier_variable() -> str:
    """``IMPSWITCH_TIER``'s tier (``"auto"`` when unset or empty); :class:`ValueError` naming the
    variable, the tiers and the value when it is none of them."""
    mode = os.environ.get(TIER_VARIABLE) or "auto"
    if mode not in TIERS:
        raise ValueError(f"{TIER_VARIABLE}: expected one of {', '.join(TIERS)}, got {mode!r}")
    return mode

_callback: Callable[[Any], None] | None = None


def set_compile_notice(callback: Callable[[Any], None] | None) -> None:
    """Call ``callback(kernel)`` once, just before the first compile of a kernel that numba's cache
    does not hold (``impswitch`` prints its note there); ``None`` removes it."""
    global _callback
    _callback = callback


def has_callback() -> bool:
    """Whether a callback is set."""
    return _callback is not None


def fire_compile_notice(kernel: Any) -> None:
    """Call the callback, if any, and remove it (once per process, or per :func:`set_compile_notice`)."""
    global _callback
    callback, _callback = _callback, None
    if callback is not None:
        callback(kernel)
