"""Exact re-verification of a piecewise-quadratic certificate, in rational arithmetic.

Works on the certificate *document* only (the dict written as JSON by ``impswitch certify``),
so a reviewer can re-run it with no other code of this package: every matrix is given as
exact rationals (strings ``"p/q"``), and every condition is checked with
:class:`fractions.Fraction`:

* ``positive``   ``P_s - mu_s E_s`` is positive definite (leading minors), ``mu_s >= 0``;
* ``decrease``   ``-(A^T P_s + P_s A + 2 alpha P_s) - lambda E_s`` is positive definite for every
  vertex matrix ``A`` of the sector's mode, ``lambda >= 0``;
* ``boundary``   ``r^T P_before r - (J r)^T P_after (J r) > 0`` on every switching ray;
* ``continuity`` ``r^T P_j r = r^T P_k r`` on every internal ray (exact equality);

where ``E_s = (n1 n2^T + n2 n1^T) / 2`` is the S-procedure matrix of the cone ``s`` between
its rays ``r1, r2`` (``n1 = (-r1_y, r1_x)``, ``n2 = (r2_y, -r2_x)``), so ``z^T E_s z >= 0`` on it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

__all__ = ["Matrix", "frac", "frac_matrix", "cone_matrix", "is_positive_definite", "ExactCheck",
           "verify_certificate"]

Matrix = tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]


def frac(value: Any) -> Fraction:
    """A :class:`Fraction` from ``"p/q"``, an int, or a float (its exact binary value)."""
    if isinstance(value, Fraction):
        return value
    if isinstance(value, bool):
        raise TypeError("a boolean is not a number")
    if isinstance(value, (int, float, str)):
        return Fraction(value)
    raise TypeError(f"expected a rational number, got {type(value).__name__}")


def frac_matrix(rows: Sequence[Sequence[Any]]) -> Matrix:
    (a, b), (c, d) = rows
    return (frac(a), frac(b)), (frac(c), frac(d))


def _mul(A: Matrix, B: Matrix) -> Matrix:
    return tuple(tuple(sum(A[i][k] * B[k][j] for k in range(2)) for j in range(2)) for i in range(2))  # type: ignore[return-value]


def _t(A: Matrix) -> Matrix:
    return (A[0][0], A[1][0]), (A[0][1], A[1][1])


def _add(*ms: tuple[Fraction, Matrix]) -> Matrix:
    return tuple(tuple(sum(c * m[i][j] for c, m in ms) for j in range(2)) for i in range(2))  # type: ignore[return-value]


def _quad(P: Matrix, r: Sequence[Fraction]) -> Fraction:
    return sum(r[i] * P[i][j] * r[j] for i in range(2) for j in range(2))


def cone_matrix(r1: Sequence[Fraction], r2: Sequence[Fraction]) -> Matrix:
    """``E`` with ``z^T E z = (n1 . z)(n2 . z) >= 0`` on the cone from ``r1`` to ``r2``."""
    n1 = (-r1[1], r1[0])
    n2 = (r2[1], -r2[0])
    half = Fraction(1, 2)
    return ((n1[0] * n2[0], half * (n1[0] * n2[1] + n1[1] * n2[0])),
            (half * (n1[0] * n2[1] + n1[1] * n2[0]), n1[1] * n2[1]))


def is_positive_definite(M: Matrix) -> bool:
    """Exact test of a symmetric 2x2 rational matrix (leading principal minors)."""
    return M[0][1] == M[1][0] and M[0][0] > 0 and M[0][0] * M[1][1] - M[0][1] * M[1][0] > 0


def _min_eig(M: Matrix) -> float:
    a, b, d = float(M[0][0]), float(M[0][1]), float(M[1][1])
    return 0.5 * (a + d) - (0.25 * (a - d) ** 2 + b * b) ** 0.5


@dataclass(frozen=True)
class ExactCheck:
    """The outcome of :func:`verify_certificate`: ``ok`` when every condition holds exactly."""

    ok: bool
    checked: int
    failures: tuple[str, ...] = field(default=())
    margins: Mapping[str, float] = field(default_factory=dict)


def verify_certificate(doc: Mapping[str, Any]) -> ExactCheck:
    """Check every condition of a certificate document exactly (see the module docstring).

    Parameters
    ----------
    doc
        The ``"lyapunov"`` part of a certificate: ``alpha``, ``sectors`` (each with
        ``rays``, ``P``, ``mu``, ``vertices`` (its mode's matrices ``A``) and ``lambda`` per
        vertex), ``boundaries`` (``ray``, ``before``, ``after``, ``J``) and ``continuity``
        (``ray``, ``left``, ``right``).
    """
    failures: list[str] = []
    margins = {"positive": float("inf"), "decrease": float("inf"), "boundary": float("inf")}
    checked = 0
    alpha = frac(doc["alpha"])
    if alpha < 0:
        failures.append("alpha < 0")
    sectors = doc["sectors"]
    P = [frac_matrix(s["P"]) for s in sectors]
    for i, s in enumerate(sectors):
        r1, r2 = (tuple(frac(c) for c in r) for r in s["rays"])
        E = cone_matrix(r1, r2)
        mu = frac(s["mu"])
        pos = _add((Fraction(1), P[i]), (-mu, E))
        checked += 1
        if mu < 0 or not is_positive_definite(pos):
            failures.append(f"sector {i}: P - mu E is not positive definite (or mu < 0)")
        margins["positive"] = min(margins["positive"], _min_eig(pos))
        for j, (A_rows, lam_s) in enumerate(zip(s["vertices"], s["lambda"], strict=True)):
            A = frac_matrix(A_rows)
            lam = frac(lam_s)
            lyap = _add((Fraction(1), _mul(_t(A), P[i])), (Fraction(1), _mul(P[i], A)), (2 * alpha, P[i]))
            dec = _add((Fraction(-1), lyap), (-lam, E))
            checked += 1
            if lam < 0 or not is_positive_definite(dec):
                failures.append(f"sector {i}, vertex {j}: -(A^T P + P A + 2 alpha P) - lambda E is not "
                                f"positive definite (or lambda < 0)")
            margins["decrease"] = min(margins["decrease"], _min_eig(dec))
    for b in doc["boundaries"]:
        r = tuple(frac(c) for c in b["ray"])
        J = frac_matrix(b["J"])
        jr = (J[0][0] * r[0] + J[0][1] * r[1], J[1][0] * r[0] + J[1][1] * r[1])
        gap = _quad(P[b["before"]], r) - _quad(P[b["after"]], jr)
        checked += 1
        if not gap > 0:
            failures.append(f"boundary ray {b['ray']}: V does not decrease across the switch ({float(gap):.3g})")
        margins["boundary"] = min(margins["boundary"], float(gap))
    for c in doc["continuity"]:
        r = tuple(frac(x) for x in c["ray"])
        checked += 1
        if _quad(P[c["left"]], r) != _quad(P[c["right"]], r):
            failures.append(f"internal ray {c['ray']}: V is not continuous")
    return ExactCheck(not failures, checked, tuple(failures), margins)
