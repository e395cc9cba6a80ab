"""The record of one derived equation, shared by the paper's derivations (:mod:`proofs.symbolic.derivations`)
and the n-DOF ones (:mod:`proofs.symbolic.robot`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

__all__ = ["Derivation"]


@dataclass(frozen=True)
class Derivation:
    """One equation derived from the model.

    Parameters
    ----------
    number
        The paper's equation number.
    expression
        The derived object (``None`` when there is nothing to derive).
    given
        Relations of the model used to evaluate a printed form on the state space (e.g.
        ``xddot -> acceleration(x, xdot)``, or ``f -> K_e (x - x_e)``). Keys are symbols or
        matrix symbols.
    note
        How it was derived, and under which assumptions.
    """

    number: int
    expression: sp.Basic | None
    given: dict = field(default_factory=dict)
    note: str = ""
