"""What the force bounds of every kind share (:mod:`proofs.certificates.checkers.force_bound`,
:mod:`proofs.certificates.checkers.sampled_force`): the initial set a bound is about, its result, and
rational interval arithmetic with outward rounding (interval ends kept to about 64 significant bits, so
that the rationals stay short)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from hybrid.scenario import Scenario

from .checking import Rejected, frac, sqrt_bounds

__all__ = ["Interval", "TOLERANCE", "MAX_STATE", "InitialSet", "ForceBound", "round_down", "round_up", "interval_mul",
           "interval_add", "interval_scale", "interval_inverse", "interval_sqrt", "rational_text", "stiffness_share",
           "rest_force"]

Interval = tuple[Fraction, Fraction]
TOLERANCE = Fraction(1, 1000)
"""The branch and bound stops when the largest enclosure is within this fraction of the largest
point value (or after :data:`BUDGET` sub-boxes): the stated bound is then at most 0.1 % above the
level-set maximum over the box (it is an upper bound of it in any case)."""
_BITS = 64  # outward rounding of interval ends: relative 2^-64, keeps the rationals short


def round_down(x: Fraction) -> Fraction:
    """``x`` rounded down to about 64 significant bits."""
    if x == 0:
        return x
    num, den = x.numerator, x.denominator
    shift = _BITS - (abs(num).bit_length() - den.bit_length())
    if shift >= 0:  # floor(x 2^shift) / 2^shift, in integers
        return Fraction((num << shift) // den, 1 << shift)
    return Fraction((num // (den << -shift)) << -shift)


def round_up(x: Fraction) -> Fraction:
    """``x`` rounded up to about 64 significant bits."""
    return -round_down(-x)


def interval_mul(a: Interval, b: Interval) -> Interval:
    """``a b``, rounded outward."""
    p = (a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1])
    return round_down(min(p)), round_up(max(p))


def interval_add(a: Interval, b: Interval) -> Interval:
    """``a + b`` (exact)."""
    return a[0] + b[0], a[1] + b[1]


def interval_scale(a: Interval, q: Fraction) -> Interval:
    """``q a`` for a rational ``q`` (exact)."""
    return (a[0] * q, a[1] * q) if q >= 0 else (a[1] * q, a[0] * q)


def interval_inverse(a: Interval) -> Interval:
    """``1 / a`` for ``a > 0``, rounded outward."""
    if not a[0] > 0:
        raise ValueError("expected a positive interval")
    return round_down(1 / a[1]), round_up(1 / a[0])


def interval_sqrt(a: Interval) -> Interval:
    """``sqrt(a)`` for ``a >= 0`` (a negative low end read as 0), rounded outward."""
    lo, _ = sqrt_bounds(max(a[0], Fraction(0)))
    _, hi = sqrt_bounds(a[1])
    return round_down(lo), round_up(hi)


def rational_text(x: Fraction) -> str:
    """``x`` as the document writes a rational: ``"p/q"``."""
    return f"{x.numerator}/{x.denominator}"


MAX_STATE = Fraction(10**6)
"""The largest magnitude of an initial set's position [m] and velocity [m/s] (far beyond any robot)."""


def _exact(value: Any, what: str) -> Fraction:
    """A finite number as an exact rational (a float by its binary value, as the scenario's own numbers)."""
    if isinstance(value, bool) or not isinstance(value, int | float | Fraction):
        raise ValueError(f"{what}: expected a number, got {type(value).__name__}")
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{what}: expected a finite number, got {value!r}")
    q = Fraction(value)
    if abs(q) > MAX_STATE:
        raise ValueError(f"{what}: expected a magnitude of at most {MAX_STATE} (m or m/s), got {float(q):g}")
    return q


@dataclass(frozen=True)
class InitialSet:
    """A box of contact states ``x`` in ``position`` (``x >= x_e``, in contact) and ``xdot`` in
    ``velocity`` [m, m/s]: the runs the force bound is about. Numbers are read exactly (a float by its
    binary value); each interval must have ``lo <= hi`` and magnitudes of at most :data:`MAX_STATE`.

    ``impact`` says that the set is ``x = x_e``, ``xdot in [0, v0]``: every impact at the surface up to
    ``v0``, which contains the later impacts when contact loss is covered (their velocities decrease).
    :meth:`impact_at` builds one; :meth:`for_surface` sets the flag from the surface (``certify`` does)."""

    position: Interval
    velocity: Interval
    impact: bool = False

    def __post_init__(self) -> None:
        for name in ("position", "velocity"):
            pair = getattr(self, name)
            if not (isinstance(pair, tuple | list) and len(pair) == 2):
                raise ValueError(f"initial_set.{name}: expected (lo, hi), got {pair!r}")
            lo, hi = (_exact(v, f"initial_set.{name}") for v in pair)
            if not lo <= hi:
                raise ValueError(f"initial_set.{name}: expected lo <= hi, got [{float(lo):g}, {float(hi):g}]")
            object.__setattr__(self, name, (lo, hi))

    @classmethod
    def impact_at(cls, velocity: float | Fraction, surface: float | Fraction) -> InitialSet:
        """Every impact at the surface ``x_e`` with a velocity in ``[0, velocity]`` [m/s]."""
        v, x = _exact(velocity, "impact velocity"), _exact(surface, "surface")
        if not v >= 0:
            raise ValueError(f"impact velocity: expected a number >= 0 [m/s] (toward the surface), got {float(v)}")
        return cls((x, x), (Fraction(0), v), True)

    def for_surface(self, surface: float) -> InitialSet:
        """The same set with ``impact`` set from the surface ``x_e`` (exactly: the set is ``x = x_e``,
        ``xdot in [0, v0]``); :class:`ValueError` when it leaves the contact region ``x >= x_e``."""
        xe = Fraction(surface)
        if self.position[0] < xe:
            raise ValueError(f"initial_set: expected contact states, x >= x_e = {surface:g} m, got x from "
                             f"{float(self.position[0]):g} m")
        return InitialSet(self.position, self.velocity, self.position == (xe, xe) and self.velocity[0] == 0)

    @classmethod
    def of_scenario(cls, scenario: Scenario) -> InitialSet | None:
        """The scenario's own initial state, or ``None`` when it starts in free motion (``x_0 < x_e``)."""
        x, v, xe = (Fraction(scenario.initial_position), Fraction(scenario.initial_velocity),
                    Fraction(scenario.environment.surface))
        if x < xe:
            return None
        return cls((x, x), (v, v), x == xe and v == 0)

    def to_dict(self) -> dict[str, Any]:
        """The document's ``initial_set``: exact rationals ``"p/q"`` [m, m/s] and the ``impact`` flag."""
        return {"position": [rational_text(self.position[0]), rational_text(self.position[1])],
                "velocity": [rational_text(self.velocity[0]), rational_text(self.velocity[1])], "impact": self.impact}

    @classmethod
    def from_dict(cls, value: Any, surface: float) -> InitialSet:
        """Read and validate a document's ``initial_set`` (:class:`Rejected` names the fault)."""
        if not isinstance(value, Mapping) or set(value) != {"position", "velocity", "impact"}:
            raise Rejected("force_bound_proof.initial_set: expected {position: [lo, hi], velocity: [lo, hi], "
                           "impact: true|false}")
        pair = []
        for key in ("position", "velocity"):
            v = value[key]
            if not (isinstance(v, list) and len(v) == 2):
                raise Rejected(f"force_bound_proof.initial_set.{key}: expected [lo, hi]")
            lo, hi = frac(v[0]), frac(v[1])
            if max(abs(lo), abs(hi)) > MAX_STATE:
                raise Rejected(f"force_bound_proof.initial_set.{key}: expected magnitudes of at most {MAX_STATE}")
            if not lo <= hi:
                raise Rejected(f"force_bound_proof.initial_set.{key}: expected lo <= hi, got "
                               f"[{float(lo)}, {float(hi)}]")
            pair.append((lo, hi))
        if pair[0][0] < Fraction(surface):
            raise Rejected(f"force_bound_proof.initial_set.position: expected states in contact, x >= x_e = "
                           f"{surface:g} m, got x from {float(pair[0][0]):g} m")
        impact = value["impact"] is True and pair[0] == (Fraction(surface), Fraction(surface)) and pair[1][0] == 0
        if value["impact"] is not impact:
            raise Rejected("force_bound_proof.initial_set.impact: true exactly when the set is x = x_e, "
                           "xdot in [0, v0]")
        return cls(pair[0], pair[1], impact)

    def describe(self, unit_surface: float) -> str:
        """The set in words (``unit_surface``: the surface ``x_e`` [m], named beside a box of states)."""
        (x0, x1), (v0, v1) = self.position, self.velocity
        if self.impact:
            return f"an impact at the surface x = x_e with a velocity in [0, {float(v1):.6g}] m/s"
        xs = f"x = {float(x0):.6g}" if x0 == x1 else f"x in [{float(x0):.6g}, {float(x1):.6g}]"
        vs = f"xdot = {float(v0):.6g}" if v0 == v1 else f"xdot in [{float(v0):.6g}, {float(v1):.6g}]"
        return f"the contact states {xs} m, {vs} m/s (x_e = {unit_surface:g} m)"


@dataclass(frozen=True)
class ForceBound:
    """The certified bound [N] (a rational upper bound), the largest value found at a sub-box's centre
    and how many sub-boxes it took."""

    upper: Fraction
    point: Fraction
    pieces: int

    @property
    def converged(self) -> bool:
        """The bound is within :data:`TOLERANCE` of the largest value found (else the budget ran out)."""
        return self.upper - self.point <= TOLERANCE * abs(self.point)


def stiffness_share(Ke: Interval, Kd: Fraction) -> Interval:
    """``K_e / (K_d + K_e)`` over ``K_e`` in ``Ke`` (increasing in ``K_e``; 1 when ``K_d = 0``)."""
    if Kd == 0:
        return Fraction(1), Fraction(1)
    return round_down(Ke[0] / (Kd + Ke[0])), round_up(Ke[1] / (Kd + Ke[1]))


def rest_force(Ke: Interval, Kd: Fraction, p: Fraction) -> Interval:
    """``f* = K_e p / (K_d + K_e)`` (``p = ff - K_d x_e``), the force at the rest point."""
    return interval_scale(stiffness_share(Ke, Kd), p)


