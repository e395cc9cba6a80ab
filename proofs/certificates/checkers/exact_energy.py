"""The energy certificate of both laws, (39) and (56), and of contact loss: its document and its checker.

The argument (:mod:`proofs.certificates.issuers.band` proves the identities symbolically when it issues the document;
this module rebuilds every stated field from the document's scenario and box, re-proves the
identities of steps 1, 3 and 5 from the model as exact polynomials (:func:`energy_identities`) and
re-checks every condition in exact rational arithmetic; standard library only, no solver).

**Contact (eq. 16), both laws.** ``E = M xdot^2/2 + K (x - x_mid)^2/2`` with the *active* mass
``M`` of law (39), ``K = K_d + K_e`` and ``x_mid = (ff_mid + K_e x_e)/K``:

1. Flows. In each of the four modes ``(M, ff)``, ``M xddot = ff + K_e x_e - B xdot - K x`` gives
   ``dE/dt = -B xdot^2 + (ff - ff_mid) xdot = -B xdot^2 - Delta |xdot|`` (law 56:
   ``ff = ff_min`` for ``xdot > 0``, ``ff_max`` for ``xdot < 0``; ``Delta = (ff_max - ff_min)/2``).
2. Jumps of the mass on ``xdot = 0`` leave ``E`` unchanged (the kinetic term vanishes).
3. Jumps on ``xddot = 0`` with ``xdot != 0``: ``g = M xddot`` is continuous across a mass jump
   and ``dg/dt = -B xddot - K xdot = -K xdot`` there, so for ``K >= K_lo > 0`` the crossing is
   transversal and ``xdot xddot`` goes from ``> 0`` to ``< 0``: always ``m_max -> m_min``, and
   ``E`` drops by ``(m_max - m_min) xdot^2/2 >= 0``. The "rise at ``xddot = 0`` in an overdamped
   mode" cannot happen in contact: whatever the damping, ``g`` changes sign from ``sign(xdot)``
   to ``-sign(xdot)``. (Law 56's jumps happen on ``xdot = 0`` only, and a Filippov sliding on
   ``xdot = 0`` is a rest point, ``xdot`` staying 0.)
4. Convergence (Barbalat, no invariance principle needed): ``E`` is non-increasing and radially
   unbounded (``K > 0``, ``M >= m_min > 0``), so the state is bounded, ``xddot`` is bounded and
   ``xdot`` is Lipschitz; ``int (B xdot^2 + Delta |xdot|) dt <= E(0) - inf E`` is finite, so
   ``xdot -> 0``. Then ``x -> x*`` (finite variation if ``Delta > 0``; a level set of a strictly
   convex ``U`` if ``Delta = 0``, ``B > 0``), and ``K x* - K_e x_e`` outside ``[ff_min, ff_max]``
   would keep ``xddot`` of one sign, bounded away from 0, contradicting ``xdot -> 0``. So every
   complete solution converges to a point of the **band** ``{xdot = 0, ff_min <= K_d x +
   K_e (x - x_e) <= ff_max}``. No rate: convergence only (every band point is a rest point).

**Contact loss** (when :func:`proofs.certificates.checkers.scope.contact_loss_conditions` all hold: ``K_d = 0``,
``ff_min > 0``, ``K_e > 0``, dissipation in free flight, ``r < 1``): ``E = M xdot^2/2 + U(x)``
with ``U(x) = -ff_mid x + K_e max(x - x_e, 0)^2/2``:

5. Flows: ``dE/dt = -B xdot^2 - Delta |xdot|`` in contact, ``-B_d xdot^2 - Delta |xdot|`` in free
   motion with ``x < x_e``, and ``-B_d xdot^2 - Delta |xdot| + K_e (x - x_e) xdot`` in the
   unilateral model's free motion with ``x > x_e``, where ``K_e (x - x_e) + B_e xdot < 0`` forces
   ``xdot < 0``: the last term is ``<= 0``. ``E`` is continuous across contact events.
6. Jumps: in free flight ``g = ff - B_d xdot`` (``K_d = 0``) never changes sign within a mode;
   at an impact (``x = x_e``, ``xdot > 0``) ``g`` drops by ``B_e xdot`` (only ``max -> min``);
   at a unilateral separation (force 0) ``g`` is continuous; at a linear separation
   (``x = x_e``, ``xdot < 0``) ``g_free = ff_max - B_d xdot > 0`` keeps ``m_min``. So no
   ``m_min -> m_max`` jump with ``xdot != 0``: ``E`` is non-increasing, bounded below
   (``ff_mid > 0``), and step 4 applies to the rest set ``{xdot = 0, ff_min <= K_e (x - x_e)^+
   <= ff_max}``, the same band (inside the environment).
7. Impacts: between two impacts, with ``phi_c(y) = K_e y^2/2 - c y`` (``y = x - x_e``):
   the energies ``M xdot^2/2 + phi_c(y)`` with ``c = ff_min`` (``xdot > 0``) and ``c = ff_max``
   (``xdot < 0``) are non-increasing on their half-cycles; ``phi_min`` of the peaks of compression
   is non-increasing; the last expansion starts in ``m_max``, drops to ``m_min`` at its one
   ``xddot = 0`` (where the speed is largest), so the exit velocity at ``x = x_e`` has
   ``m_max v_e^2/2 <= phi_max(peak) <= phi_min(first peak) <= m_max v_n^2/2``: ``|v_e| <= v_n``.
   The flight away (``m_min``, ``ff_max``): ``ff_max d <= m_min v_e^2/2``; back from rest
   (``m_max``, ``ff_min``): ``m_max v_{n+1}^2/2 <= ff_min d``. Hence ``v_{n+1} <= r v_n`` with
   ``r = sqrt(m_min ff_min/(m_max ff_max))``: the small-damping limit of section 4's Lambert-W
   closed form (:mod:`proofs.symbolic.rebound`), which bounds it for every ``v0`` and ``B_d``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from fractions import Fraction
from typing import Any

from hybrid.scenario import EnvironmentBox, Scenario

from .checking import Collector, check_common_fields, differences, float_up, frac, json_equal, safe_float, sqrt_bounds
from .exact import check_band_rate, masses
from .polynomial import Poly
from .scope import BAND_DEDT, BAND_ENERGY, BAND_REASON, band_description, contact_loss_conditions

__all__ = ["BAND_KEYS", "check_feedforward_band", "covers_feedforward_band",
           "MFB_KEYS", "MFB_ENERGY", "MFB_DEDT", "MFB_JUMPS", "MFB_REASON", "LOSS_ENERGY",
           "LOSS_STEPS", "energy_fields", "contact_loss_fields", "check_contact_loss",
           "exact_conditions", "check_mass_feedforward_band",
           "covers_mass_feedforward_band", "energy_identities", "identity_claims",
           "mass_times_acceleration", "IDENTITIES", "LOSS_IDENTITIES"]

MFB_ENERGY = ("E = M*v**2/2 + K*(x - x_mid)**2/2, M the active mass of law (39), K = K_d + K_e, "
              "x_mid = (ff_mid + K_e*x_e)/K, ff_mid = (ff_min + ff_max)/2")
MFB_DEDT = {"xdot > 0 (ff = ff_min), M = m_min or m_max": "dE/dt = -B*v**2 - Delta*v",
            "xdot < 0 (ff = ff_max), M = m_min or m_max": "dE/dt = -B*v**2 + Delta*v",
            "where": "B = B_d + B_e, Delta = (ff_max - ff_min)/2, v = xdot"}
MFB_JUMPS = {"xdot = 0": "any mass jump: Delta E = (M+ - M-)*v**2/2 = 0",
             "xddot = 0, xdot != 0": ("g = M*xddot is continuous and dg/dt = -K*v there (K >= K_lo > 0): the "
                                      "crossing is transversal from v*a > 0 to v*a < 0, i.e. m_max -> m_min only; "
                                      "Delta E = (m_min - m_max)*v**2/2 <= 0"),
             "law (56)": "ff jumps on xdot = 0 only (E does not depend on the active ff)"}
MFB_REASON = ("energy with the active mass, E = M xdot^2/2 + K (x - x_mid)^2/2: dE/dt = -B xdot^2 - Delta |xdot| "
              "<= 0 along the four modes, unchanged by mass jumps on xdot = 0, lowered by those on xddot = 0 (only "
              "m_max -> m_min there, since dg/dt = -K xdot with K > 0); E bounded and non-increasing, xdot "
              "Lipschitz and its dissipation integrable, so xdot -> 0 (Barbalat) and x converges to a rest point: "
              "the state converges to the band, a set of rest points, not to one point")
LOSS_ENERGY = ("E = M*v**2/2 + U(x), U(x) = -ff_mid*x + K_e*max(x - x_e, 0)**2/2 (K_d = 0): the feedforward's "
               "potential and the environment's spring where x > x_e")
LOSS_STEPS = (
    "flows: dE/dt = -B*v**2 - Delta*|v| in contact, -B_d*v**2 - Delta*|v| in free motion (x < x_e), and "
    "-B_d*v**2 - Delta*|v| + K_e*(x - x_e)*v <= 0 in unilateral free motion with x > x_e (force < 0 forces v < 0)",
    "mass jumps (law 39, when present): in free flight g = ff - B_d*v never changes sign (K_d = 0); an impact "
    "lowers g by B_e*v (max -> min only); a unilateral separation keeps g; a linear one keeps m_min "
    "(g = ff_max - B_d*v > 0): E non-increasing",
    "convergence: E bounded below (ff_mid > 0), radially unbounded; Barbalat gives xdot -> 0 and x converges to a "
    "rest point, all of which lie in the band inside the environment",
    "impacts: |v_exit| <= v_n (energies M v^2/2 + K_e y^2/2 - ff y per half-cycle, the one m_max -> m_min jump of "
    "the last expansion at its largest speed); flight: ff_max d <= m_min v_exit^2/2 and m_max v_{n+1}^2/2 <= ff_min "
    "d; so v_{n+1} <= r v_n, r = sqrt(m_min ff_min/(m_max ff_max)) (section 4, the B_d -> 0 limit of the Lambert-W "
    "closed form, which it bounds)",
)
MFB_KEYS = {"generator", "covers_contact_loss", "scenario", "environment_box", "solver", "covers", "scope", "kind",
            "status", "reason", "energy", "dEdt", "jumps", "conditions", "band", "rate_to_band", "contact_loss"}
_DIGITS = 17


def _q(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


IDENTITIES = ("contact", "jump_slope", "free", "free_inside", "loss_contact")
"""The identities of the argument that :func:`energy_identities` re-proves from the model:
``contact`` (step 1), ``jump_slope`` (step 3), and, for contact loss, ``free`` and ``free_inside``
(step 5 with ``x < x_e`` and ``x > x_e``) and ``loss_contact`` (step 5 in contact, with ``U``)."""


def mass_times_acceleration(scenario: Scenario, ff: Fraction, contact: bool) -> Poly:
    """``M xddot`` of a mode as a polynomial in ``(x, v, K, B)``, from the model's two facts: the
    impedance (11), ``F = M xddot + B_d v + K_d x - ff``, and the environment (15),
    ``F = -K_e (x - x_e) - B_e v`` in contact (``K_e = K - K_d``, ``B_e = B - B_d``), ``F = 0`` in
    free motion. It does not depend on the active mass ``M``."""
    imp = scenario.impedance
    K_d, B_d, x_e = Fraction(imp.stiffness), Fraction(imp.damping), Fraction(scenario.environment.surface)
    x, v, K, B = (Poly.var(n) for n in ("x", "v", "K", "B"))
    F = -(K - K_d) * (x - x_e) - (B - B_d) * v if contact else Poly.const(0)
    return F + ff - B_d * v - K_d * x


def _along(f: Poly, g: Poly, M: Fraction) -> Poly:
    """``df/dt = f_x v + f_v xddot`` along the flow with ``M xddot = g``."""
    return f.diff("x") * Poly.var("v") + f.diff("v") * g * (1 / M)


def energy_identities(scenario: Scenario, which: tuple[str, ...] = IDENTITIES) -> list[tuple[str, bool, Fraction]]:
    """Re-prove the identities of the energy argument (module docstring) for this scenario, exactly.

    For each active mass ``M`` (``m_min`` and ``m_max`` of law (39), or the constant mass) and each
    side of law (56) (``ff = ff_min`` where ``xdot > 0``, ``ff_max`` where ``xdot < 0``), the
    derivative along the model's flow (:func:`mass_times_acceleration`) and the stated right side
    are built as Laurent polynomials in ``x, v, K, 1/K, B`` with the scenario's numbers as rational
    coefficients (:class:`proofs.certificates.checkers.polynomial.Poly`), expanded, and subtracted: the identity holds
    when
    every coefficient of the difference is 0, for every state and every ``K != 0`` and ``B``, so on
    the whole environment box (``K >= K_lo > 0`` is a condition of its own). No symbolic algebra.

    Parameters
    ----------
    scenario
        Law (56), with or without law (39).
    which
        The identities to re-prove (names of :data:`IDENTITIES`).

    Returns
    -------
    list of (condition, holds, value)
        ``value`` is the largest absolute coefficient of the difference (0 when it holds).
    """
    fl = scenario.feedforward_law
    assert fl is not None
    ff_min, ff_max = Fraction(fl.ff_min), Fraction(fl.ff_max)
    claims = identity_claims(scenario)
    out = []
    for name in which:
        energy, contact, stated, text = claims[name]
        for M in sorted({Fraction(m) for m in masses(scenario)}):
            for ff, side in ((ff_min, 1), (ff_max, -1)):
                g = mass_times_acceleration(scenario, ff, contact)
                lhs = _along(g if energy is None else energy(M), g, M)
                residual = lhs - stated(side, g, M)
                out.append((f"identity {name}: {text} (ff = {'ff_min, xdot > 0' if side > 0 else 'ff_max, xdot < 0'}"
                            f", M = {float(M):g}; every coefficient in x, v, K, 1/K, B of the difference is 0)",
                            residual.is_zero(), residual.largest()))
    return out


Claim = tuple[Callable[[Fraction], Poly] | None, bool, Callable[[int, Poly, Fraction], Poly], str]


def identity_claims(scenario: Scenario) -> dict[str, Claim]:
    """What each identity of :data:`IDENTITIES` states, as polynomials of this scenario's numbers.

    Returns
    -------
    dict
        ``name: (energy, contact, stated, text)``: ``energy(M)`` the function differentiated along
        the flow (``None``: ``M xddot`` itself), ``contact`` whether the flow is the contact one
        (else free motion), ``stated(side, g, M)`` the right side claimed for ``side = sign(xdot)``
        (``g = M xddot``), ``text`` the identity in words.
    """
    fl = scenario.feedforward_law
    assert fl is not None
    ff_min, ff_max = Fraction(fl.ff_min), Fraction(fl.ff_max)
    mid, delta = (ff_min + ff_max) / 2, (ff_max - ff_min) / 2
    imp = scenario.impedance
    K_d, B_d, x_e = Fraction(imp.stiffness), Fraction(imp.damping), Fraction(scenario.environment.surface)
    x, v, K, B = (Poly.var(n) for n in ("x", "v", "K", "B"))
    K_e = K - K_d
    x_mid = (mid + K_e * x_e) * Poly.var("K", -1)
    U_in = -mid * x + K_e * (x - x_e) ** 2 / 2  # U(x) of contact loss where x > x_e (K_d = 0)
    return {
        "contact": (lambda M: M * v ** 2 / 2 + K * (x - x_mid) ** 2 / 2, True,
                    lambda side, g, M: -B * v ** 2 - delta * side * v,
                    "dE/dt = -B v^2 - Delta |v| in contact, E = M v^2/2 + K (x - x_mid)^2/2"),
        "jump_slope": (None, True, lambda side, g, M: -K * v - B * g * (1 / M),
                       "d(M xddot)/dt = -K v - B xddot, so -K v on xddot = 0"),
        "free": (lambda M: M * v ** 2 / 2 - mid * x, False, lambda side, g, M: -B_d * v ** 2 - delta * side * v,
                 "dE/dt = -B_d v^2 - Delta |v| in free motion, x < x_e, E = M v^2/2 - ff_mid x"),
        "free_inside": (lambda M: M * v ** 2 / 2 + U_in, False,
                        lambda side, g, M: -B_d * v ** 2 - delta * side * v + K_e * (x - x_e) * v,
                        "dE/dt = -B_d v^2 - Delta |v| + K_e (x - x_e) v in free motion, x > x_e, E = M v^2/2 + U"),
        "loss_contact": (lambda M: M * v ** 2 / 2 + U_in, True, lambda side, g, M: -B * v ** 2 - delta * side * v,
                         "dE/dt = -B v^2 - Delta |v| in contact, E = M v^2/2 + U"),
    }


LOSS_IDENTITIES = ("free", "free_inside", "loss_contact")
"""The identities that only the extension over contact loss needs."""


def exact_conditions(scenario: Scenario, box: EnvironmentBox) -> list[dict[str, Any]]:
    """Every condition of the argument, evaluated in exact rationals from the scenario and box.

    Parameters
    ----------
    scenario
        Laws (39) and (56) with the ``allow`` policy.
    box
        Intervals of K_e and B_e.

    Returns
    -------
    list of dict
        ``{"condition", "value", "holds"}`` (value a ``"p/q"`` string): the contact conditions, the
        identities of the contact flows (:func:`energy_identities`: ``contact`` and ``jump_slope``,
        re-proved for every ``K`` and ``B``), and the contact-loss preconditions and identities
        (prefixed ``contact loss: ``).
    """
    ml, fl = scenario.mass_law, scenario.feedforward_law
    assert ml is not None and fl is not None
    imp = scenario.impedance
    m_min, m_max = Fraction(ml.m_min), Fraction(ml.m_max)
    ff_min, ff_max = Fraction(fl.ff_min), Fraction(fl.ff_max)
    K_d, B_d = Fraction(imp.stiffness), Fraction(imp.damping)
    K_lo, B_lo = K_d + Fraction(box.stiffness[0]), B_d + Fraction(box.damping[0])
    delta = (ff_max - ff_min) / 2
    out = [
        {"condition": "K_lo = K_d + K_e,lo > 0 (E radially unbounded; xddot = 0 crossings transversal, m_max -> m_min)",
         "value": _q(K_lo), "holds": K_lo > 0},
        {"condition": "m_min > 0 (E positive definite in v)", "value": _q(m_min), "holds": m_min > 0},
        {"condition": "m_max - m_min >= 0 (the jump on xddot = 0 lowers E)", "value": _q(m_max - m_min),
         "holds": m_max >= m_min},
        {"condition": "B_lo > 0 or Delta > 0 (dissipation where xdot != 0)", "value": _q(max(B_lo, delta)),
         "holds": B_lo > 0 or delta > 0},
    ]
    for name, holds, value in energy_identities(scenario, ("contact", "jump_slope")):
        out.append({"condition": name, "value": _q(value), "holds": holds})
    for name, holds, value in _loss_conditions(scenario, box):
        out.append({"condition": "contact loss: " + name, "value": _q(value), "holds": holds})
    return out


def _loss_conditions(scenario: Scenario, box: EnvironmentBox) -> list[tuple[str, bool, Fraction]]:
    """The preconditions of contact loss (:func:`proofs.certificates.checkers.scope.contact_loss_conditions`) and the
    identities of its energy (:data:`LOSS_IDENTITIES`)."""
    return [*contact_loss_conditions(scenario, box), *energy_identities(scenario, LOSS_IDENTITIES)]


def _factor(scenario: Scenario) -> dict[str, Any]:
    ml, fl = scenario.mass_law, scenario.feedforward_law
    assert fl is not None
    m_min, m_max = (ml.m_min, ml.m_max) if ml is not None else (scenario.impedance.mass, scenario.impedance.mass)
    r2 = Fraction(m_min) * Fraction(fl.ff_min) / (Fraction(m_max) * Fraction(fl.ff_max))
    lo, hi = sqrt_bounds(r2, _DIGITS)
    return {"formula": "r = sqrt(m_min*ff_min/(m_max*ff_max)), v_{n+1} <= r*v_n per impact",
            "r_squared": _q(r2), "r_upper": _q(hi), "r_upper_float": float_up(hi),
            "phases": {"away": "m_min, ff_max", "back": "m_max, ff_min"}}



def contact_loss_fields(scenario: Scenario, scope: Any) -> dict[str, Any] | None:
    """The document's ``contact_loss`` field (both band kinds): the energy over free motion, the
    steps, the factor per impact and the rest set, or ``None`` when the scope does not cover it."""
    if not scope.covers_contact_loss:
        return None
    return {"energy": LOSS_ENERGY, "steps": list(LOSS_STEPS), "factor_per_impact": _factor(scenario),
            "rest_set": "xdot = 0 and ff_min <= K_e (x - x_e) <= ff_max (in contact, K_d = 0)",
            "contact_model": scenario.environment.contact}


def check_contact_loss(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                       out: Collector) -> int:
    """Compare the document's ``contact_loss`` with the rebuilt one and, when covered, re-check its
    preconditions and factor exactly; returns the number of exact conditions."""
    loss = contact_loss_fields(scenario, scope)
    if not json_equal(doc.get("contact_loss"), loss):
        out.fail("contact_loss: not what the energy argument gives for this scenario (factor, steps, rest set)")
    if loss is None:
        return 0
    conditions = _loss_conditions(scenario, box)
    for name, holds, value in conditions:
        out.condition("contact loss: " + name, "energy", holds, safe_float(value),
                      f"condition fails exactly: contact loss: {name} (value {_q(value)})")
    f = loss["factor_per_impact"]
    r2, hi = frac(f["r_squared"]), frac(f["r_upper"])
    out.condition("r_upper^2 >= r^2 (the stated factor bounds the proved one)", "factor", hi * hi >= r2,
                  safe_float(hi * hi - r2), "contact_loss.factor_per_impact: r_upper does not bound sqrt(r^2)")
    out.condition("r_upper_float >= r_upper", "factor", Fraction(f["r_upper_float"]) >= hi, 0.0,
                  "contact_loss.factor_per_impact: its float is below the bound")
    return len(conditions) + 2


def energy_fields(scenario: Scenario, box: EnvironmentBox, scope: Any) -> dict[str, Any]:
    """The fields of the document that follow from the scenario and box (the checker rebuilds them)."""
    loss = contact_loss_fields(scenario, scope)
    return {"energy": MFB_ENERGY, "dEdt": dict(MFB_DEDT), "jumps": dict(MFB_JUMPS),
            "conditions": exact_conditions(scenario, box), "band": band_description(scenario, box),
            "contact_loss": loss, "reason": MFB_REASON}


def check_mass_feedforward_band(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                                out: Collector) -> tuple[Fraction | None, int]:
    """Re-check a ``mass-feedforward-band`` document: every stated field rebuilt and compared, every
    condition evaluated again exactly (no rate: returns ``None``)."""
    check_common_fields(doc, MFB_KEYS, scope, out)
    fields = energy_fields(scenario, box, scope)
    for name, expected in fields.items():
        if name in ("conditions", "contact_loss"):
            continue
        if not json_equal(doc.get(name), expected):
            out.fail(f"{name}: not what the energy argument gives for this scenario and box")
    conditions = fields["conditions"]
    if not json_equal(doc.get("conditions"), conditions):
        out.fail("conditions: not the exact conditions of this scenario and box")
    required = [c for c in conditions if not c["condition"].startswith("contact loss: ")]
    for c in required:
        out.condition(c["condition"], "energy", bool(c["holds"]), safe_float(frac(c["value"])),
                      f"condition fails exactly: {c['condition']} (value {c['value']})")
    rate, n = check_band_rate(doc, scenario, box, out)
    return rate, len(required) + n + check_contact_loss(doc, scenario, box, scope, out)


def covers_mass_feedforward_band(doc: Mapping[str, Any], doc_scenario: Scenario, doc_box: EnvironmentBox,
                                 scenario: Scenario, box: EnvironmentBox, out: Collector) -> Fraction | None:
    """Does the band certificate of ``doc_scenario`` cover ``scenario`` (already in scope for the same
    kind; both band kinds)? The same laws (masses of law (39) or the constant mass, and the band),
    ``K_d``, ``B_d`` and contact model, an environment box inside the certificate's, and the same
    coverage of contact loss. Returns the rate toward the band of ``scenario`` (its zeta range inside
    the certificate's), or ``None`` when the document states no rate."""
    from .exact import covers_pwq_function, masses
    from .scope import certificate_scope

    ff_a, ff_b = doc_scenario.feedforward_law, scenario.feedforward_law
    assert ff_a is not None and ff_b is not None
    (m_a, M_a), (m_b, M_b) = masses(doc_scenario), masses(scenario)
    imp, doc_imp = scenario.impedance, doc_scenario.impedance
    differences([("m_min", m_a, m_b, "kg"), ("m_max", M_a, M_b, "kg"),
                 ("ff_min", ff_a.ff_min, ff_b.ff_min, "N"), ("ff_max", ff_a.ff_max, ff_b.ff_max, "N"),
                 ("K_d", doc_imp.stiffness, imp.stiffness, "N/m"), ("B_d", doc_imp.damping, imp.damping, "N s/m"),
                 ("contact model", doc_scenario.environment.contact, scenario.environment.contact, "")], out)
    if not (doc_box.stiffness[0] <= box.stiffness[0] <= box.stiffness[1] <= doc_box.stiffness[1]):
        out.fail(f"SCENARIO: K_e: its box [{box.stiffness[0]:g}, {box.stiffness[1]:g}] N/m is not inside the "
                 f"certificate's [{doc_box.stiffness[0]:g}, {doc_box.stiffness[1]:g}] N/m")
    if not (doc_box.damping[0] <= box.damping[0] <= box.damping[1] <= doc_box.damping[1]):
        out.fail(f"SCENARIO: B_e: its box [{box.damping[0]:g}, {box.damping[1]:g}] N s/m is not inside the "
                 f"certificate's [{doc_box.damping[0]:g}, {doc_box.damping[1]:g}] N s/m")
    if certificate_scope(scenario, box).covers_contact_loss is not doc.get("covers_contact_loss"):
        out.fail("SCENARIO: its coverage of contact loss differs from the certificate's")
    part = doc.get("rate_to_band")
    if out.failures or not isinstance(part, Mapping) or "lyapunov" not in part:
        return None
    return covers_pwq_function(part, scenario, box, out)



BAND_KEYS = {"generator", "covers_contact_loss",
             "scenario", "environment_box", "solver", "covers", "scope", "kind", "status", "reason",
             "energy", "dEdt", "band", "contact_loss", "rate_to_band"}


def check_feedforward_band(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                           out: Collector) -> tuple[Fraction | None, int]:
    """The band certificate rests on the identity ``dE/dt = -B xdot^2 - Delta |xdot|`` (proved by
    sympy with every parameter symbolic in :mod:`proofs.certificates.issuers.band` when it is issued, and re-proved here
    for this scenario's numbers and every ``K``, ``B`` of the box by :func:`energy_identities`) and on
    the preconditions that the scope rebuilds (law (56) alone, policy ``allow``, ideal loop, ``K > 0``,
    ``B > 0`` or a band); its ``contact_loss`` extension is re-checked exactly (:func:`check_contact_loss`).
    Returns the certified rate toward the band (or ``None``) and the number of exact conditions."""
    check_common_fields(doc, BAND_KEYS, scope, out)
    identities = energy_identities(scenario, ("contact",))
    for name, holds, value in identities:
        out.condition(name, "energy", holds, float(value), f"identity fails exactly: {name} (value {_q(value)})")
    if not json_equal(doc.get("band"), band_description(scenario, box)):
        out.fail("band: not the band of this scenario's law (56) and box")
    for name, expected in (("energy", BAND_ENERGY), ("dEdt", BAND_DEDT), ("reason", BAND_REASON)):
        if not json_equal(doc.get(name), expected):
            out.fail(f"{name}: not the energy argument of the band certificate")
    rate, n = check_band_rate(doc, scenario, box, out)
    return rate, len(identities) + n + check_contact_loss(doc, scenario, box, scope, out)


covers_feedforward_band = covers_mass_feedforward_band
"""Law (56) alone: the same coverage test (the masses are the constant ``M_d`` twice)."""
