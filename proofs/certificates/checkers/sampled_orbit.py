"""Why no band certificate covers the sampled loop with law (56): its period-2 orbit (exact).

The band certificate of the ideal loop (``feedforward-band``) states that every trajectory
in contact converges to the band of rest points ``xdot = 0``, ``ff_min <= K_d x + K_e (x - x_e)
<= ff_max`` (section 4). The sampled loop (:mod:`hybrid.sampled`: law (56) reads the sign of
the sampled ``v_k`` and the force of eqs. (12), (14) is held over the sample) does not: it has
a **period-2 orbit** on which ``ff`` alternates between ``ff_min`` and ``ff_max`` at every
sample and ``v_k = +-v*`` never vanishes at a sample, so a trajectory on it stays at the
distance ``v*`` (in ``xdot``) from the band for ever.

The orbit in closed form
------------------------
In contact, about the midpoint rest point ``y_mid = (ff_mid - K_d x_e) / (K_d + K_e)``
(``ff_mid = (ff_min + ff_max)/2``, ``y = x - x_e``), the loop with a fixed ``M_d`` is the exact
affine one-sample map (:func:`hybrid.sampled.contact_step`)::

    z_k+1 = A z_k + g (ff_k - ff_mid),    z = (y - y_mid, v),
    A = Phi + Gamma L,    g = Gamma m_r / M_d,

with the ZOH step ``(Phi, Gamma)`` of ``m_r yddot = tau - K_e y - B_e ydot`` and
``L = (K_e - m_r (K_e + K_d)/M_d, B_e - m_r (B_e + B_d)/M_d)``. With ``Delta = (ff_max - ff_min)/2``
the map is odd about ``z = 0`` (``ff_k - ff_mid = -Delta sign(v_k)``), and
``z* = Delta (I + A)^-1 g`` satisfies ``A z* - Delta g = -z*`` and ``A (-z*) + Delta g = z*``:
when ``v* = e_v . z* > 0`` the two points ``+-z*`` are a period-2 orbit of the loop (``v = +v*``
takes ``ff_min``, ``v = -v*`` takes ``ff_max``). To first order in ``T_s``,
``v* = Delta T_s / (2 M_d)``. The orbit is attracting when the spectral radius of ``A`` is
below 1 (the map near it is ``z -> A^2 z``: an open set of initial states converges to the
orbit, not to the band) and repelling when it is above.

What is proved, and how
-----------------------
Everything is decided in exact rational arithmetic from the scenario's floats read exactly: the
enclosure of ``exp`` of the augmented ZOH matrix (:func:`proofs.certificates.checkers.exact_sampled.expm_enclosure`),
interval products for ``A``, ``g``, ``det(I + A)`` and the adjugate; ``v* > 0`` on the whole
enclosure; the stability of ``A`` by the Jury conditions (``|det A| < 1`` and
``|tr A| < 1 + det A``: attracting; ``det A > 1`` or ``|tr A| > 1 + det A``: repelling, every
value of the enclosure); and contact throughout each sample interval: the flow
``s' = F s + c`` of one interval has ``s' (t) = exp(F t) s'(0)``, so in the weighted norm
``max(w |y|, |v|)`` the state moves by at most ``T_s ||s'(0)|| / (1 - theta)``,
``theta = T_s ||F||`` (``e^theta <= 1/(1 - theta)``, ``theta < 1``), which bounds ``y(t)``
(and, unilateral, the force ``K_e y + B_e v``) from below over the interval. Standard library
and :mod:`hybrid.scenario` only (no solver).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from hybrid.model import MassSwitching
from hybrid.scenario import Scenario

from .checking import sqrt_bounds
from .exact_sampled import Interval, expm_enclosure

__all__ = ["PeriodTwoOrbit", "period_two_orbit"]

Scalar = tuple[Fraction, Fraction]
"""A rational interval as ``(center, radius)``."""


def _lohi(x: Scalar) -> tuple[Fraction, Fraction]:
    return x[0] - x[1], x[0] + x[1]


def _sadd(a: Scalar, b: Scalar, sb: int = 1) -> Scalar:
    return a[0] + sb * b[0], a[1] + b[1]


def _smul(a: Scalar, q: Fraction) -> Scalar:
    return a[0] * q, a[1] * abs(q)


def _sprod(a: Scalar, b: Scalar) -> Scalar:
    """``a b`` of two intervals (the products of the 2x2 maps here are written out entry by entry)."""
    return a[0] * b[0], abs(a[0]) * b[1] + a[1] * abs(b[0]) + a[1] * b[1]


def _sdiv(a: Scalar, d: Scalar) -> Scalar | None:
    """``a / d`` over the intervals, ``None`` when ``d`` may vanish."""
    dlo, dhi = _lohi(d)
    if dlo <= 0 <= dhi:
        return None
    alo, ahi = _lohi(a)
    q = [alo / dlo, alo / dhi, ahi / dlo, ahi / dhi]
    lo, hi = min(q), max(q)
    return (lo + hi) / 2, (hi - lo) / 2


def _absmax(x: Scalar) -> Fraction:
    return abs(x[0]) + x[1]


@dataclass(frozen=True)
class PeriodTwoOrbit:
    """The period-2 orbit ``+-z*`` of the sampled loop with law (56), proved exactly.

    Attributes
    ----------
    rate
        The sample rate [Hz].
    ff_min, ff_max
        The two feedforwards of law (56) [N], alternating along the orbit.
    velocity
        Rational bounds ``(lo, hi)`` of ``v* > 0`` [m/s]: the orbit has ``v_k = +-v*`` at the samples.
    offset
        Bounds of ``y* - y_mid`` [m] (the sample with ``v = +v*``; the other has the opposite offset).
    force_mid
        The force ``K_e y_mid`` [N] about which the sampled contact force alternates.
    force_swing
        An upper bound of ``|f_k - K_e y_mid|`` at the samples of the orbit [N].
    stability
        ``"attracting"`` (spectral radius of ``A`` < 1), ``"repelling"`` (> 1) or ``"undecided"``.
    spectral_radius
        The spectral radius of ``A`` (float, for the text; the verdict is the exact Jury test).
    contact_margin
        A lower bound of ``y(t) = x(t) - x_e`` over the orbit [m] (> 0: in contact throughout);
        with unilateral contact, also a lower bound of the force in ``force_margin``.
    force_margin
        A lower bound of the contact force ``K_e y + B_e v`` over the orbit [N].
    """

    rate: float
    ff_min: float
    ff_max: float
    velocity: tuple[Fraction, Fraction]
    offset: tuple[Fraction, Fraction]
    force_mid: Fraction
    force_swing: Fraction
    stability: str
    spectral_radius: float
    contact_margin: Fraction
    force_margin: Fraction

    def reason(self) -> str:
        """The one-line refusal: why no certificate of convergence to the band exists."""
        v = float(self.velocity[0])
        how = {"attracting": f"attracting (spectral radius of the one-sample map {self.spectral_radius:.6g} < 1: the "
                             "states near it converge to it, not to the band)",
               "repelling": f"repelling (spectral radius of the one-sample map {self.spectral_radius:.6g} > 1)",
               "undecided": "of undecided stability"}[self.stability]
        return (f"no certificate of convergence to the band of rest points exists for the sampled loop with law (56): "
                f"at {self.rate:g} Hz it has a period-2 orbit that never rests (ff alternates {self.ff_min:g} / "
                f"{self.ff_max:g} N at every sample, v_k = +-{v:.6g} m/s, contact force "
                f"{float(self.force_mid):.6g} +- {float(self.force_swing):.3g} N at the samples, in contact "
                f"throughout: x - x_e >= {float(self.contact_margin):.3g} m), {how}; proved in rational interval "
                "arithmetic (z* = Delta (I + A)^-1 g of the exact one-sample map, "
                "proofs.certificates.checkers.sampled_orbit)")


def _maps(scenario: Scenario) -> tuple[list[list[Scalar]], list[Scalar]]:
    """Enclosures of ``A`` (2x2) and ``g`` (2) of the loop in contact with the fixed ``M_d``, entry by entry."""
    env, imp, smp = scenario.environment, scenario.impedance, scenario.sampling
    ke, be, mr = Fraction(env.stiffness), Fraction(env.damping), Fraction(smp.robot_mass)
    kd, bd, M = Fraction(imp.stiffness), Fraction(imp.damping), Fraction(imp.mass)
    h = 1 / Fraction(smp.rate)
    zero = Fraction(0)
    E: Interval = expm_enclosure([[zero, h, zero], [-ke / mr * h, -be / mr * h, h / mr], [zero] * 3])
    entry = [[(E[0][i][j], E[1][i][j]) for j in range(3)] for i in range(2)]  # Phi = [:, :2], Gamma = [:, 2]
    L = (ke - mr * (ke + kd) / M, be - mr * (be + bd) / M)
    A = [[_sadd(entry[i][j], _smul(entry[i][2], L[j])) for j in range(2)] for i in range(2)]
    return A, [_smul(entry[i][2], mr / M) for i in range(2)]


def _jury(A: list[list[Scalar]]) -> str:
    tr = _sadd(A[0][0], A[1][1])
    det = _sadd(_sprod(A[0][0], A[1][1]), _sprod(A[0][1], A[1][0]), -1)
    dlo, dhi = _lohi(det)
    tlo, thi = _lohi(tr)
    t_abs_hi, t_abs_lo = max(abs(tlo), abs(thi)), (Fraction(0) if tlo <= 0 <= thi else min(abs(tlo), abs(thi)))
    if -1 < dlo and dhi < 1 and t_abs_hi < 1 + dlo:
        return "attracting"
    if dlo > 1 or t_abs_lo > 1 + dhi:
        return "repelling"
    return "undecided"


def _interval_drift(scenario: Scenario, y: Scalar, v: Scalar, ff: Fraction) -> tuple[Fraction, Fraction] | None:
    """Lower bounds of ``y(t)`` and of the force over the sample interval from ``(y, v)`` with ``ff``
    held, or ``None`` when ``theta >= 1`` (module docstring)."""
    env, imp, smp = scenario.environment, scenario.impedance, scenario.sampling
    ke, be, mr = Fraction(env.stiffness), Fraction(env.damping), Fraction(smp.robot_mass)
    kd, bd, M, xe = Fraction(imp.stiffness), Fraction(imp.damping), Fraction(imp.mass), Fraction(env.surface)
    h = 1 / Fraction(smp.rate)
    w = sqrt_bounds(ke / mr, 6)[0] if ke > 0 else Fraction(1)
    theta = h * max(w, ke / (mr * w) + be / mr)
    if theta >= 1:
        return None
    f = _sadd(_smul(y, ke), _smul(v, be))
    # u_k of eq. (12) is the acceleration at the start of the interval: tau - f = m_r u (eq. 14)
    u = _smul(_sadd(_sadd((ff - kd * xe, Fraction(0)), f, -1), _sadd(_smul(v, bd), _smul(y, kd)), -1), 1 / M)
    move = h * max(w * _absmax(v), _absmax(u)) / (1 - theta)  # bound of max(w |dy|, |dv|) over the interval
    y_lo = _lohi(y)[0] - move / w
    f_lo = ke * y_lo - abs(be) * (_absmax(v) + move)
    return y_lo, f_lo


def period_two_orbit(scenario: Scenario) -> PeriodTwoOrbit | None:
    """The exact period-2 orbit of the sampled loop with law (56) alone, or ``None`` when it is not proved.

    Parameters
    ----------
    scenario
        A scenario with ``simulation.sample_rate`` and law (56) (its nominal environment).

    Returns
    -------
    PeriodTwoOrbit or None
        ``None`` when the scenario has no sampling, no law (56), law (39) too (``M_d`` switches),
        ``K_d + K_e <= 0``, or when ``v* > 0``, ``det(I + A) != 0`` or the contact throughout
        the orbit is not proved on the whole enclosure.
    """
    law, smp = scenario.feedforward_law, scenario.sampling
    if law is None or smp is None or any(isinstance(m, MassSwitching) for m in scenario.switching):
        return None
    env, imp = scenario.environment, scenario.impedance
    ke, kd, xe = Fraction(env.stiffness), Fraction(imp.stiffness), Fraction(env.surface)
    if not kd + ke > 0:
        return None
    ff_lo, ff_hi = Fraction(law.ff_min), Fraction(law.ff_max)
    delta, mid = (ff_hi - ff_lo) / 2, (ff_hi + ff_lo) / 2
    if not delta > 0:
        return None
    A, g = _maps(scenario)
    one = (Fraction(1), Fraction(0))
    n00, n01 = _sadd(one, A[0][0]), A[0][1]
    n10, n11 = A[1][0], _sadd(one, A[1][1])
    g0, g1 = g
    det = _sadd(_sprod(n00, n11), _sprod(n01, n10), -1)
    zy = _sdiv(_smul(_sadd(_sprod(n11, g0), _sprod(n01, g1), -1), delta), det)
    zv = _sdiv(_smul(_sadd(_sprod(n00, g1), _sprod(n10, g0), -1), delta), det)
    if zy is None or zv is None or not _lohi(zv)[0] > 0:
        return None
    y_mid = (mid - kd * xe) / (kd + ke)
    margins = []
    for sign, ff in ((1, ff_lo), (-1, ff_hi)):  # +z* (v > 0, ff_min) and -z* (v < 0, ff_max)
        drift = _interval_drift(scenario, _sadd((y_mid, Fraction(0)), _smul(zy, Fraction(sign))),
                                _smul(zv, Fraction(sign)), ff)
        if drift is None:
            return None
        margins.append(drift)
    y_margin, f_margin = min(m[0] for m in margins), min(m[1] for m in margins)
    if not y_margin > 0 or (env.contact == "unilateral" and not f_margin > 0):
        return None
    import numpy as np  # the spectral radius is for the text only

    rho = float(max(abs(np.linalg.eigvals(np.array([[float(x[0]) for x in r] for r in A])))))
    swing = ke * _absmax(zy) + abs(Fraction(env.damping)) * _absmax(zv)
    return PeriodTwoOrbit(smp.rate, law.ff_min, law.ff_max, _lohi(zv), _lohi(zy), ke * y_mid, swing, _jury(A), rho,
                          y_margin, f_margin)
