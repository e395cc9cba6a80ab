"""Contact loss under law (39) alone: the extension of the piecewise-quadratic certificate over free
flight and re-impact, its document field and its exact checker.

The piecewise-quadratic certificate (:mod:`proofs.certificates.checkers.exact`) proves the decay of the contact dynamics
(16). When every condition of :func:`proofs.certificates.checkers.scope.mass_loss_conditions` holds exactly (law (39),
``K_d = 0``, a constant feedforward ``ff > 0``, ``K_e > 0`` over the box, ``r = m_min/m_max < 1``;
the ideal loop; linear or unilateral contact), the document also carries ``contact_loss`` and
``covers_contact_loss: true``, by the following argument (``y = x - x_e``, ``v = xdot``,
``a = xddot``, ``U(x) = -ff y + K_e max(y, 0)^2/2``, ``B = B_d + B_e``).

1. **No fixed-mass energy increases.** For each *constant* ``M`` in ``[m_min, m_max]`` let
   ``E_M = M v^2/2 + U``. Along a mode of active mass ``M'`` (``M' a = ff - B_d v - F``, ``F`` the
   environment's force, eq. 15, 0 in free motion):
   ``dE_M/dt = (M - M') v a - B v^2`` in contact, ``(M - M') v a - B_d v^2`` in free motion with
   ``y < 0``, and ``(M - M') v a - B_d v^2 + K_e y v`` in the unilateral model's free motion with
   ``y > 0`` (there ``K_e y + B_e v < 0`` forces ``v < 0``). Law (39) takes ``M' = m_min`` where
   ``v a < 0`` and ``M' = m_max`` where ``v a > 0``, so ``(M - M') v a <= 0`` in both modes. ``E_M``
   does not contain the active mass, so the jumps of (39) do not change it, and ``U`` and ``v`` are
   continuous at impacts and separations (a compliant contact: no velocity jump). No damping is
   needed (``B_d = B_e = 0`` is covered): the switching itself dissipates.
2. **The jumps with the active mass.** The energy with the *active* mass, ``M' v^2/2 + U``, also
   never rises: on ``v = 0`` a jump changes nothing; with ``v != 0`` the product ``v a`` changes
   sign only where ``g = M' a`` does: in contact at ``a = 0``, where ``dg/dt = -K_e v`` (``K_d =
   0``, ``g`` continuous across the jump) makes it go from ``v a > 0`` to ``v a < 0``; at an impact
   (``y = 0``, ``v > 0``), where ``g`` drops by ``B_e v``; never in free flight (``dg/dt = -B_d g /
   M'``) nor at a separation (``g = ff - B_d v > 0`` for ``v < 0``, or ``g`` continuous where the
   unilateral force reaches 0). So every jump with ``v != 0`` is ``m_max -> m_min`` and lowers the
   kinetic energy by ``(m_max - m_min) v^2/2``: the direction the paper's section 4 (Table 5) uses.
3. **The factor per impact** (``U(x_e) = 0``; ``v_n > 0`` the velocity of the n-th impact, ``v_x < 0``
   that of the next crossing of ``x = x_e`` outward, ``p`` the last ``v = 0`` before it, inside the
   environment, ``q`` the apex of the flight, where ``v = 0`` so ``E_min = E_max = U``)::

       m_min v_n^2/2 = E_min(impact) >= E_min(p) = U(p) = E_max(p) >= E_max(exit) = m_max v_x^2/2
       m_min v_x^2/2 = E_min(exit) >= E_min(q) = U(q) = E_max(q) >= E_max(impact n+1) = m_max v_(n+1)^2/2

   so ``v_(n+1) <= (m_min/m_max) v_n``: the factor is ``r = m_min/m_max``, not ``sqrt(m_min/m_max)``
   (that is the flight alone, Table 5's "away under m_min, back under m_max"; the contact phase
   contributes a second factor ``sqrt(m_min/m_max)``). With ``B_d = B_e = 0`` the flight is exact
   and the contact phase gives ``v_x^2 = (m_min/m_max) v_n^2 - (ff^2/K_e) (1/m_min - m_min/m_max^2)``,
   so the ratio tends to ``r`` as ``ff^2/(K_e m_min v_n^2) -> 0``: the factor is sharp.
4. **Finitely many impacts.** Let ``a`` cross 0 for the last time before the exit at ``s`` (``v_s <
   0``, in contact: ``K_e y_s = ff - B v_s``, so ``U(s) = (B^2 v_s^2 - ff^2)/(2 K_e)``). From
   ``E_max(s) <= m_min v_n^2/2`` and ``E_min(s) >= E_min(exit) >= 0``:
   ``v_n^2 >= ff^2 (m_max - m_min) / (m_min (K_e m_min + B^2))``, smallest at the box's largest
   ``K_e`` and ``B``: an impact below that speed ``V_0`` is the last, and with ``v_1`` the first
   impact velocity there are at most ``2 + max(0, ln(v_1/V_0))/ln(1/r)`` impacts (no accumulation of
   impacts: no Zeno of impacts).
5. **Convergence.** ``E_min + E_max`` is bounded below and its derivative is at most
   ``-(m_max - m_min) |v a| = -(m_max - m_min) |d(v^2/2)/dt|``, so ``v^2`` has bounded variation and
   converges; since ``E_M`` is radially unbounded (``ff > 0``, ``K_e > 0``) the state is bounded,
   so the limit is 0, and ``x`` tends to the only point where ``v = 0`` and ``a = 0``, the rest point
   ``x* = x_e + ff/K_e`` inside the environment. After the last impact the robot stays in
   ``x > x_e``; in the linear model that is the contact dynamics, where the piecewise-quadratic
   function gives the certified rate; in the unilateral model separations inside the surface (the
   force reaching 0 at ``y > 0``) need ``E_min >= -ff^2 B_e^2 / (2 K_e (m_min K_e + B_e^2))``, above
   the rest point's ``-ff^2/(2 K_e)``, so they stop after a finite time, and the rate holds from
   then on.

What it covers: every complete solution (defined for all ``t >= 0``; solutions with infinitely many
mass switches in finite time are not covered) of the ideal loop with law (39) alone, for every
constant environment of the box, with any initial state: finitely many impacts, impact velocities
decreasing at least by ``r`` each, convergence to the rest point in contact, and the certified rate
once the state stays in contact. The identities of step 1 are re-proved here as exact polynomials
(:func:`fixed_mass_identities`), and in sympy with every parameter symbolic when the certificate is
issued (:func:`proofs.certificates.issuers.band.fixed_mass_identities_hold`). The kind's checker in
:data:`proofs.certificates.checkers.verify.CHECKERS` is :func:`check_with_contact_loss` (the
function's checks, then :func:`check_mass_loss`). Standard library and :mod:`hybrid.scenario` only, no
solver.
"""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
from typing import Any

from hybrid.scenario import EnvironmentBox, Scenario

from .checking import Collector, float_toward_zero, float_up, frac, json_equal, safe_float, sqrt_bounds
from .exact import check_piecewise_quadratic, covers_piecewise_quadratic, masses
from .exact_energy import mass_times_acceleration
from .polynomial import Poly
from .scope import mass_loss_conditions

__all__ = ["MASS_LOSS_ENERGY", "MASS_LOSS_STEPS", "MASS_LOSS_FLOWS", "fixed_mass_identities", "no_loss_speed_squared",
           "mass_loss_fields", "check_mass_loss", "check_with_contact_loss", "covers_with_contact_loss"]

MASS_LOSS_ENERGY = ("E_M = M*v**2/2 + U(x) for every constant M in [m_min, m_max], U(x) = -ff*(x - x_e) + "
                    "K_e*max(x - x_e, 0)**2/2 (K_d = 0): the feedforward's potential and the environment's spring")
MASS_LOSS_FLOWS = {
    "contact": "dE_M/dt = (M - M')*v*a - B*v**2, B = B_d + B_e",
    "free": "dE_M/dt = (M - M')*v*a - B_d*v**2 (x < x_e)",
    "free_inside": "dE_M/dt = (M - M')*v*a - B_d*v**2 + K_e*(x - x_e)*v (unilateral, x > x_e, force < 0: v < 0)",
    "where": ("M' the active mass of law (39): m_min where v*a < 0, m_max where v*a > 0, so (M - M')*v*a <= 0 for "
              "every M in [m_min, m_max]; E_M does not contain M', so the jumps of (39) leave it unchanged"),
}
"""The derivative of every fixed-mass energy along the modes (re-proved by :func:`fixed_mass_identities`)."""
MASS_LOSS_STEPS = (
    "jumps with the active mass: with v != 0, v*a changes sign only from > 0 to < 0 (at a = 0 in contact, "
    "d(M a)/dt = -K_e v; at an impact M a drops by B_e v; never in free flight, d(M a)/dt = -B_d a; at a separation "
    "M a = ff - B_d v > 0 or continuous): every such jump is m_max -> m_min and lowers M v^2/2 by "
    "(m_max - m_min) v^2/2; jumps on v = 0 change nothing",
    "contact phase: m_min v_n^2/2 = E_min(impact) >= E_min(last v = 0) = E_max(last v = 0) >= E_max(exit) = "
    "m_max v_exit^2/2, so |v_exit| <= sqrt(m_min/m_max) v_n",
    "flight (eq. 70): m_min v_exit^2/2 = E_min(exit) >= E_min(apex) = E_max(apex) >= E_max(impact) = "
    "m_max v_(n+1)^2/2, so v_(n+1) <= sqrt(m_min/m_max) |v_exit| (equality when B_d = 0)",
    "factor: v_(n+1) <= r v_n with r = m_min/m_max (sharp: with B_d = B_e = 0 the ratio tends to r as "
    "ff^2/(K_e m_min v_n^2) -> 0)",
    "finitely many impacts: an impact with v_n^2 < V_0^2 = ff^2 (m_max - m_min)/(m_min (K_e m_min + B^2)) (K_e, B "
    "the box's largest) is the last; at most 2 + max(0, ln(v_1/V_0))/ln(1/r) impacts, v_1 the first",
    "convergence: E_min + E_max decreases at least by (m_max - m_min)|d(v^2/2)/dt|, so v^2 has bounded variation, "
    "v -> 0 (the state is bounded) and x -> x* = x_e + ff/K_e, in contact; after the last impact the certified rate "
    "holds in contact (unilateral: separations inside the surface need E_min >= -ff^2 B_e^2/(2 K_e (m_min K_e + "
    "B_e^2)) > E_min(x*) and stop after a finite time)",
)
"""The steps of the argument (module docstring), as the document states them."""


_DIGITS = 17


def _q(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


def fixed_mass_identities(scenario: Scenario) -> list[tuple[str, bool, Fraction]]:
    """Re-prove the identities of step 1 for this scenario's numbers, exactly.

    For each energy mass ``M`` and each active mass ``M'`` (both in ``{m_min, m_max}``: the
    identities are affine in ``M``, so they hold on the whole interval) and each flow (contact,
    free motion with ``x < x_e``, the unilateral free motion with ``x > x_e``), ``dE_M/dt`` along
    ``M' xddot = g`` (:func:`proofs.certificates.checkers.exact_energy.mass_times_acceleration`, from
    eqs. 11 and 15) and
    the stated right side of :data:`MASS_LOSS_FLOWS` are expanded as Laurent polynomials in
    ``x, v, K, B`` with rational coefficients and subtracted.

    Returns
    -------
    list of (condition, holds, value)
        ``value`` is the largest absolute coefficient of the difference (0 when it holds).
    """
    imp = scenario.impedance
    ff, B_d, x_e = Fraction(imp.feedforward), Fraction(imp.damping), Fraction(scenario.environment.surface)
    x, v, K, B = (Poly.var(n) for n in ("x", "v", "K", "B"))
    y = x - x_e
    K_e = K - Fraction(imp.stiffness)
    flows = (("contact", True, K_e * y ** 2 / 2, lambda: -B * v ** 2),
             ("free", False, Poly.const(0), lambda: -B_d * v ** 2),
             ("free_inside", False, K_e * y ** 2 / 2, lambda: -B_d * v ** 2 + K_e * y * v))
    ms = sorted({Fraction(m) for m in masses(scenario)})
    out = []
    for name, contact, spring, rest in flows:
        g = mass_times_acceleration(scenario, ff, contact)
        for M in ms:
            energy = M * v ** 2 / 2 - ff * y + spring
            for active in ms:
                a = g * (1 / active)
                lhs = energy.diff("x") * v + energy.diff("v") * a
                residual = lhs - ((M - active) * v * a + rest())
                out.append((f"identity {name}: {MASS_LOSS_FLOWS[name]} (M = {float(M):g}, M' = {float(active):g}; "
                            "every coefficient in x, v, K, B of the difference is 0)",
                            residual.is_zero(), residual.largest()))
    return out


def no_loss_speed_squared(scenario: Scenario, box: EnvironmentBox) -> Fraction:
    """``V_0^2 = ff^2 (m_max - m_min) / (m_min (K_e m_min + B^2))`` at the box's largest ``K_e`` and
    ``B = B_d + B_e`` (step 4): after an impact slower than ``V_0`` the robot never leaves the surface."""
    m_min, m_max = (Fraction(m) for m in masses(scenario))
    ff = Fraction(scenario.impedance.feedforward)
    K_hi = Fraction(box.stiffness[1])
    B_hi = Fraction(scenario.impedance.damping) + Fraction(box.damping[1])
    return ff * ff * (m_max - m_min) / (m_min * (K_hi * m_min + B_hi * B_hi))


def mass_loss_fields(scenario: Scenario, box: EnvironmentBox, scope: Any) -> dict[str, Any] | None:
    """The ``contact_loss`` field of a ``piecewise-quadratic`` document, rebuilt from the scenario and
    box: ``None`` unless ``scope.covers_contact_loss`` (every
    :func:`proofs.certificates.checkers.scope.mass_loss_conditions` holds)."""
    if not scope.covers_contact_loss:
        return None
    m_min, m_max = (Fraction(m) for m in masses(scenario))
    r = m_min / m_max
    v0 = no_loss_speed_squared(scenario, box)
    ff = Fraction(scenario.impedance.feedforward)
    v0_lo = sqrt_bounds(v0, _DIGITS)[0]
    return {
        "energy": MASS_LOSS_ENERGY, "dEdt": dict(MASS_LOSS_FLOWS), "steps": list(MASS_LOSS_STEPS),
        "preconditions": [{"condition": name, "value": _q(value), "holds": holds}
                          for name, holds, value in mass_loss_conditions(scenario, box)],
        "factor_per_impact": {"formula": "r = m_min/m_max, v_(n+1) <= r*v_n per impact",
                              "r": _q(r), "r_squared": _q(r * r), "r_float": float_up(r),
                              "phases": {"contact": "|v_exit| <= sqrt(m_min/m_max) v_n",
                                         "away": "m_min (v < 0, a > 0)", "back": "m_max (v > 0, a > 0)",
                                         "flight": "v_(n+1) <= sqrt(m_min/m_max) |v_exit|"}},
        "no_loss_below": {"statement": ("an impact with v_n^2 < V_0^2 is the last: the robot then never leaves "
                                        "the surface again, for every environment of the box"),
                          "V0_squared": _q(v0), "V0_float": float_toward_zero(v0_lo)},
        "rest_point": {"statement": "xdot = 0, x = x_e + ff/K_e (inside the environment)",
                       "x_minus_x_e": [_q(ff / Fraction(box.stiffness[1])), _q(ff / Fraction(box.stiffness[0]))]},
        "covers": ("every complete solution (no accumulation of mass switches), any initial state, every "
                   "environment of the box: finitely many impacts, impact velocities decreasing at least by r "
                   "each, convergence to the rest point in contact, the certified rate once in contact for good"),
        "contact_model": scenario.environment.contact,
    }


def check_mass_loss(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                    out: Collector) -> int:
    """Re-check the ``contact_loss`` field of a ``piecewise-quadratic`` document: rebuilt from the
    scenario and box and compared whole (the factor, its float, the threshold, the preconditions),
    and, when covered, every precondition and identity evaluated again exactly. Returns the number
    of exact conditions."""
    loss = mass_loss_fields(scenario, box, scope)
    if not json_equal(doc.get("contact_loss"), loss):
        out.fail("contact_loss: not what the contact-loss argument of law (39) gives for this scenario and box "
                 "(factor, threshold, preconditions, steps)")
    if loss is None:
        return 0
    conditions = [*mass_loss_conditions(scenario, box), *fixed_mass_identities(scenario)]
    for name, holds, value in conditions:
        out.condition("contact loss: " + name, "energy", holds, safe_float(value),
                      f"condition fails exactly: contact loss: {name} (value {_q(value)})")
    f = loss["factor_per_impact"]
    r = frac(f["r"])
    out.condition("r_float >= r (the stated float bounds the proved factor)", "factor", Fraction(f["r_float"]) >= r,
                  0.0, "contact_loss.factor_per_impact: its float is below the factor")
    v0 = loss["no_loss_below"]
    out.condition("V0_float^2 <= V0^2 (the stated float does not exceed the proved threshold)", "factor",
                  Fraction(v0["V0_float"]) ** 2 <= frac(v0["V0_squared"]), 0.0,
                  "contact_loss.no_loss_below: its float exceeds the threshold")
    return len(conditions) + 2


def check_with_contact_loss(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                            out: Collector) -> tuple[Fraction | None, int]:
    """The checker of the ``piecewise-quadratic`` kind (:data:`proofs.certificates.checkers.verify.CHECKERS`):
    the function, rates and verdicts (:func:`proofs.certificates.checkers.exact.check_piecewise_quadratic`)
    and its ``contact_loss`` (:func:`check_mass_loss`). Returns the rate and the number of exact conditions."""
    rate, checked = check_piecewise_quadratic(doc, scenario, box, scope, out)
    return rate, checked + check_mass_loss(doc, scenario, box, scope, out)


def covers_with_contact_loss(doc: Mapping[str, Any], doc_scenario: Scenario, doc_box: EnvironmentBox,
                             scenario: Scenario, box: EnvironmentBox, out: Collector) -> Fraction | None:
    """Does the ``piecewise-quadratic`` certificate of ``doc_scenario`` cover ``scenario`` over ``box``?
    The function's test (:func:`proofs.certificates.checkers.exact.covers_piecewise_quadratic`), and a
    document that claims contact loss covers only a scenario whose own scope covers it too (the factor
    ``m_min/m_max`` is then the same: the masses are); one that claims less covers any in scope."""
    from .scope import certificate_scope

    rate = covers_piecewise_quadratic(doc, doc_scenario, doc_box, scenario, box, out)
    if doc.get("covers_contact_loss") is True and not certificate_scope(scenario, box).covers_contact_loss:
        out.fail("SCENARIO: the certificate covers contact loss, the scenario does not meet its preconditions "
                 "(proofs.certificates.checkers.scope.mass_loss_conditions)")
        return None
    return rate
