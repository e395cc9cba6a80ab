"""The sampled loop with law (56): its period-2 orbit (no convergence to the band), and the exact
checker of its ultimate bound (kind ``sampled-feedforward-bound``).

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
(and, unilateral, the force ``K_e y + B_e v``) from below over the interval.

The ultimate bound (the larger set)
-----------------------------------
What is certified instead is that the loop stays near the band. A ``sampled-feedforward-bound``
document states a quadratic ``V(z) = z^T P z`` and rationals ``lambda``, ``mu``, ``tau`` with

    Q = [[lambda P - A^T P A,  Delta A^T P g - tau e_v / 2],
         [        .         ,  mu - Delta^2 g^T P g       ]]  >= 0

for every map ``(A, g)`` of the enclosure. For ``v_k >= 0`` (law (56) holds ``ff_min``) this gives
``lambda V(z) + mu - V(A z - Delta g) >= tau v_k >= 0`` (S-procedure). For ``v_k <= 0`` the map is
the mirror image (odd), and ``v_k = 0`` lies in both half-planes. So ``V_k+1 <= lambda V_k + mu``
at every sample in contact, and ``V_k - level <= lambda^k (V_0 - level)`` with
``level = mu / (1 - lambda)``. On ``V <= level`` the samples have ``|xdot| <= sqrt(level (P^-1)_vv)``
and ``|f - K_e y_mid| <= sqrt(level k^T P^-1 k)``, ``k = (K_e, B_e)``. ``inside_contact`` is true when
the set and the flow of one sample from any of its points (the Gronwall bound above, with either ``ff``)
lie in the contact region: then a trajectory that starts in ``V <= level`` keeps contact and stays in
the set, since the one-sample map applies; the samples alone would not do (between two samples in
contact the flow may leave the surface). :func:`check_sampled_bound`
checks ``Q`` on the enclosure (its center minus the Frobenius norm of its radius, positive definite
by leading minors, exactly) and rebuilds every stated field (:func:`bound_fields`). Such a ``V``
exists only when ``A`` is stable (``A^T P A <= lambda P`` is needed for large ``z``): the scope
asks the Jury test first. The accelerometer noise (49) does not enter law (56), which reads
``v_k`` only. Standard library and :mod:`hybrid.scenario` only (no solver).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from hybrid.model import MassSwitching
from hybrid.scenario import EnvironmentBox, Scenario

from .checking import Collector, Rejected, check_common_fields, differences, float_up, frac, json_equal, sqrt_bounds
from .exact_sampled import Interval, expm_enclosure

__all__ = ["PeriodTwoOrbit", "period_two_orbit", "one_sample_maps", "map_stability", "check_sampled_bound",
           "covers_sampled_bound", "BOUND_KEYS", "BOUND_INFORMATIONAL", "BOUND_COORDINATES", "BOUND_STATEMENT",
           "bound_fields"]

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
                "proofs.certificates.checkers.exact_sampled_band)")


def one_sample_maps(scenario: Scenario) -> tuple[list[list[Scalar]], list[Scalar]]:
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


def map_stability(A: list[list[Scalar]]) -> str:
    """``"attracting"`` when every map of the enclosure has spectral radius < 1 (Jury: ``|det A| < 1``,
    ``|tr A| < 1 + det A``), ``"repelling"`` when every one has it > 1, else ``"undecided"``."""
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
    A, g = one_sample_maps(scenario)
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
    return PeriodTwoOrbit(smp.rate, law.ff_min, law.ff_max, _lohi(zv), _lohi(zy), ke * y_mid, swing,
                          map_stability(A), rho, y_margin, f_margin)


# -- the certificate of the larger set: an ultimate bound (kind ``sampled-feedforward-bound``) ---------
BOUND_COORDINATES = ("z = (x - x_e - y_mid, xdot) at the samples, y_mid = (ff_mid - K_d x_e)/(K_d + K_e), "
                     "ff_mid = (ff_min + ff_max)/2")
"""The coordinates of the bound's quadratic function (about the midpoint rest point, unscaled)."""
BOUND_STATEMENT = ("V(z) = z^T P z satisfies V_(k+1) <= lambda V_k + mu at every sample of the loop in contact "
                   "(S-procedure on the sign of v_k, which law (56) reads: Q >= 0 on the enclosure of the one-sample "
                   "map), so V_k - level <= lambda^k (V_0 - level), level = mu / (1 - lambda): every trajectory that "
                   "stays in contact enters every set V <= c with c > level, and V <= level is invariant; there, at "
                   "the samples, |xdot| <= velocity_bound and |f - force_mid| <= force_deviation_bound "
                   "(f = K_e (x - x_e) + B_e xdot). When inside_contact, V <= level and the flow over one sample from "
                   "it lie in the contact region (a Gronwall bound between the samples), so a trajectory that starts "
                   "in V <= level keeps contact and stays in it. Not convergence to the band: see "
                   "no_convergence_to_band")
"""What a ``sampled-feedforward-bound`` document proves (its ``statement``)."""
BOUND_INFORMATIONAL = ("generator", "solver", "solver_status", "seconds")
"""The fields that record how the bound was found and decide nothing."""
BOUND_KEYS = {"kind", "status", "reason", "scenario", "environment_box", "solver", "covers", "covers_contact_loss",
              "scope", "generator", "coordinates", "statement", "sample_rate", "robot_mass", "M_d", "P", "lambda",
              "mu", "tau", "level", "velocity_bound", "force_mid", "force_deviation_bound", "inside_contact",
              "no_convergence_to_band", "informational", "solver_status", "seconds", "exact_check"}
"""The fields of a ``sampled-feedforward-bound`` document (``format`` besides)."""


def _q(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


def _bound_matrix(scenario: Scenario, P: list[list[Fraction]], lam: Fraction, mu: Fraction,
                  tau: Fraction) -> tuple[list[list[Fraction]], list[list[Fraction]]]:
    """Center and radius of ``Q = [[lam P - A^T P A, Delta A^T P g - tau e_v / 2], [., mu - Delta^2 g^T P g]]``
    over the enclosure of ``(A, g)`` (3x3, symmetric)."""
    law = scenario.feedforward_law
    assert law is not None
    delta = (Fraction(law.ff_max) - Fraction(law.ff_min)) / 2
    A, g = one_sample_maps(scenario)
    zero: Scalar = (Fraction(0), Fraction(0))
    PA = [[_sadd(_smul(A[0][j], P[i][0]), _smul(A[1][j], P[i][1])) for j in range(2)] for i in range(2)]
    APA = [[_sadd(_sprod(A[0][i], PA[0][j]), _sprod(A[1][i], PA[1][j])) for j in range(2)] for i in range(2)]
    Pg = [_sadd(_smul(g[0], P[i][0]), _smul(g[1], P[i][1])) for i in range(2)]
    APg = [_sadd(_sprod(A[0][i], Pg[0]), _sprod(A[1][i], Pg[1])) for i in range(2)]
    gPg = _sadd(_sprod(g[0], Pg[0]), _sprod(g[1], Pg[1]))
    Q: list[list[Scalar]] = [[zero] * 3 for _ in range(3)]
    for i in range(2):
        for j in range(2):
            Q[i][j] = _sadd((lam * P[i][j], Fraction(0)), APA[min(i, j)][max(i, j)], -1)
        Q[i][2] = Q[2][i] = _sadd(_smul(APg[i], delta), (tau / 2 if i == 1 else Fraction(0), Fraction(0)), -1)
    Q[2][2] = _sadd((mu, Fraction(0)), _smul(gPg, delta * delta), -1)
    return [[q[0] for q in row] for row in Q], [[q[1] for q in row] for row in Q]


def _minors_positive(M: list[list[Fraction]]) -> tuple[bool, float]:
    """Whether the symmetric 3x3 ``M`` is positive definite (leading principal minors, exactly), and
    the smallest minor scaled by its order as a margin (information)."""
    m1 = M[0][0]
    m2 = M[0][0] * M[1][1] - M[0][1] * M[1][0]
    m3 = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0])
          + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]))
    return m1 > 0 and m2 > 0 and m3 > 0, float(min(m1, m2 / max(abs(m1), Fraction(1)), m3 / max(abs(m2), Fraction(1))))


def bound_fields(scenario: Scenario, P: list[list[Fraction]], lam: Fraction, mu: Fraction) -> dict[str, Any]:
    """The fields a bound document states that follow from ``P``, ``lambda`` and ``mu`` (rebuilt by the
    checker, written by the issuer: one implementation): ``level``, ``velocity_bound``, ``force_mid``,
    ``force_deviation_bound`` (upper bounds rounded up to floats), ``inside_contact`` (the set ``V <= level`` and the
    flow of one sample from it in the contact region: :func:`_interval_drift` with ``ff_min`` and ``ff_max``
    from the box of the set) and ``no_convergence_to_band``."""
    env, imp = scenario.environment, scenario.impedance
    law = scenario.feedforward_law
    assert law is not None
    ke, be, kd, xe = (Fraction(env.stiffness), Fraction(env.damping), Fraction(imp.stiffness),
                      Fraction(env.surface))
    y_mid = ((Fraction(law.ff_min) + Fraction(law.ff_max)) / 2 - kd * xe) / (kd + ke)
    level = mu / (1 - lam)
    det = P[0][0] * P[1][1] - P[0][1] * P[1][0]
    inv_yy, inv_vv, inv_yv = P[1][1] / det, P[0][0] / det, -P[0][1] / det
    kk = ke * ke * inv_yy + 2 * ke * be * inv_yv + be * be * inv_vv  # k^T P^-1 k, k = (K_e, B_e)
    v_hi = sqrt_bounds(level * inv_vv)[1]
    f_hi = sqrt_bounds(level * kk)[1]
    y_hi = sqrt_bounds(level * inv_yy)[1]
    inside = y_mid - y_hi > 0 and (env.contact != "unilateral" or ke * y_mid - f_hi > 0)
    for ff in (Fraction(law.ff_min), Fraction(law.ff_max)) if inside else ():  # and the flow of one sample from it
        drift = _interval_drift(scenario, (y_mid, y_hi), (Fraction(0), v_hi), ff)
        inside = inside and drift is not None and drift[0] > 0 and (env.contact != "unilateral" or drift[1] > 0)
    orbit = period_two_orbit(scenario)
    return {"level": _q(level), "velocity_bound": float_up(v_hi), "force_mid": float(ke * y_mid),
            "force_deviation_bound": float_up(f_hi), "inside_contact": inside,
            "no_convergence_to_band": None if orbit is None else orbit.reason()}


def check_sampled_bound(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                        out: Collector) -> tuple[Fraction | None, int]:
    """Re-check a ``sampled-feedforward-bound`` document against its own scenario.

    Everything is rebuilt: the stated texts, the sample rate, robot mass and ``M_d``; ``P``
    symmetric positive definite, ``0 < lambda < 1``, ``mu >= 0``, ``tau >= 0``; the condition
    ``Q >= 0`` (:func:`_bound_matrix`) for every one-sample map of the enclosure: its center minus
    the Frobenius norm of its radius (Weyl) is positive definite, exactly; and every field of
    :func:`bound_fields`. The document states no rate (``None``: an ultimate bound).
    """
    search_keys = {"certified_sample_rate", "sample_rate_search"} & set(doc)  # written by --find-sample-rate
    check_common_fields(doc, BOUND_KEYS | search_keys, scope, out)
    for key in sorted(search_keys):
        if doc[key] is not None:
            out.fail(f"{key}: expected null (--find-sample-rate searches the rates of sampled-piecewise-quadratic "
                     f"certificates only; this bound is at the document's own rate), got {str(doc[key])[:60]!r}")
    smp, imp = scenario.sampling, scenario.impedance
    stated = {"reason": "certified", "coordinates": BOUND_COORDINATES, "statement": BOUND_STATEMENT,
              "sample_rate": smp.rate, "robot_mass": smp.robot_mass, "M_d": imp.mass,
              "informational": list(BOUND_INFORMATIONAL)}
    for key, value in stated.items():
        if not json_equal(doc.get(key), value):
            out.fail(f"{key}: expected {value!r} (rebuilt from the scenario), got {doc.get(key)!r}")
    rows = doc.get("P")
    if not (isinstance(rows, list) and len(rows) == 2 and all(isinstance(r, list) and len(r) == 2 for r in rows)):
        raise Rejected(f"P: expected a 2x2 matrix of rationals 'p/q', got {str(rows)[:80]!r}")
    P = [[frac(x) for x in r] for r in rows]
    lam, mu, tau = frac(doc.get("lambda")), frac(doc.get("mu")), frac(doc.get("tau"))
    if P[0][1] != P[1][0] or not (P[0][0] > 0 and P[0][0] * P[1][1] - P[0][1] ** 2 > 0):
        raise Rejected("P: expected a symmetric positive definite matrix")
    if not 0 < lam < 1:
        raise Rejected(f"lambda: expected 0 < lambda < 1, got {lam}")
    if mu < 0 or tau < 0:
        raise Rejected(f"mu, tau: expected both >= 0, got {mu}, {tau}")
    C, R = _bound_matrix(scenario, P, lam, mu, tau)
    r = sqrt_bounds(sum((x * x for row in R for x in row), Fraction(0)))[1]
    ok, margin = _minors_positive([[C[i][j] - (r if i == j else 0) for j in range(3)] for i in range(3)])
    out.condition("Q(A, g) >= 0 on the enclosure (V_(k+1) <= lambda V_k + mu, both signs of v_k)", "bound", ok,
                  margin, "Q: not positive definite on the enclosure of the one-sample map (the stated P, lambda, mu "
                  "and tau do not bound V_(k+1) by lambda V_k + mu)")
    for key, value in bound_fields(scenario, P, lam, mu).items():
        if not json_equal(doc.get(key), value):
            out.fail(f"{key}: expected {value!r} (rebuilt from P, lambda, mu and the scenario), got {doc.get(key)!r}")
    check = doc.get("exact_check")
    if check is not None and check != {"ok": not out.failures, "conditions": len(out.conditions),
                                       "failures": list(out.failures)}:
        out.fail(f"exact_check: expected {{'ok': true, 'conditions': {len(out.conditions)}, 'failures': []}} "
                 "(as this check finds it)")
    return None, len(out.conditions)


def covers_sampled_bound(doc: Mapping[str, Any], doc_scenario: Scenario, doc_box: EnvironmentBox,
                         scenario: Scenario, box: EnvironmentBox, out: Collector) -> Fraction | None:
    """The bound covers exactly its own sampled loop: the same maps and band (``M_d``, ``K_d``, ``B_d``,
    ``ff_min``, ``ff_max``, the point environment and surface, the sample rate and the robot mass, the
    contact model). No rate (``None``)."""
    a, b = doc_scenario, scenario
    la, lb = a.feedforward_law, b.feedforward_law
    fields = [("M_d", a.impedance.mass, b.impedance.mass, "kg"),
              ("K_d", a.impedance.stiffness, b.impedance.stiffness, "N/m"),
              ("B_d", a.impedance.damping, b.impedance.damping, "N s/m"),
              ("ff_min", la.ff_min if la else None, lb.ff_min if lb else None, "N"),
              ("ff_max", la.ff_max if la else None, lb.ff_max if lb else None, "N"),
              ("K_e", a.environment.stiffness, b.environment.stiffness, "N/m"),
              ("B_e", a.environment.damping, b.environment.damping, "N s/m"),
              ("x_e", a.environment.surface, b.environment.surface, "m"),
              ("contact", a.environment.contact, b.environment.contact, ""),
              ("sample_rate", a.sampling.rate if a.sampling else None, b.sampling.rate if b.sampling else None, "Hz"),
              ("robot_mass", a.sampling.robot_mass if a.sampling else None,
               b.sampling.robot_mass if b.sampling else None, "kg")]
    differences(fields, out)
    return None
