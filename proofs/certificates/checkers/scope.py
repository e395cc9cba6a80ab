"""What a certificate can cover: the one place that decides it (``certify``, ``verify``, ``sweep``).

A stability certificate of this package is a statement about one system. The system of a
scenario is fixed by its switching laws, the sliding policy of law (56), the loop (ideal
continuous, or sampled with ``simulation.sample_rate``), the contact model and the
environment box. :func:`certificate_scope` names the certificate that covers that system,
or says why none does:

=======================  =========================================================  ==========
scenario                 certificate (kind)                                         verdict
=======================  =========================================================  ==========
no law, or law (39),     piecewise-quadratic Lyapunov function in normalised time   searched
ideal loop               (``piecewise-quadratic``), every constant environment of
                         a box
law (39) alone,          the same, over contact loss (``covers_contact_loss``):     searched
K_d = 0, ff > 0,         fixed-mass energies, r = m_min/m_max per impact
m_min < m_max            (:func:`mass_loss_conditions`, :mod:`.exact_loss`)
law (56) alone, ideal    convergence to the band of rest points, energy argument    proved
loop                     (``feedforward-band``) -- needs the ``allow`` policy, and
                         ``B > 0`` or a band > 0
laws (39) and (56),      convergence to the band, energy argument with the active   proved
ideal loop               mass (``mass-feedforward-band``,
                         :mod:`.exact_energy`), same conditions
sampled-data loop        discrete-time piecewise-quadratic function of the exact    searched
(``sample_rate``)        one-sample maps (``sampled-piecewise-quadratic``): law
                         (39) alone or no law, one environment; over a box
                         (``sampled-piecewise-quadratic-box``): cells, one
                         function each over an enclosure of the cell's maps, no
                         noise
law (56), B = 0 and      none: an undamped oscillator conserves its energy          not stable
ff_min = ff_max
sampled loop with law    an ultimate bound (``sampled-feedforward-bound``): a        searched
(56) alone, one          quadratic V with V_k+1 <= lambda V_k + mu; never
environment, a stable    convergence to the band: the loop has a period-2 orbit
one-sample map (Jury)    (``period_two_orbit``, proved exactly), in the reason
sampled loop with law    none: the orbit (no convergence to the band) and, with an  out of
(56) alone, map not      unstable map, no quadratic bound exists either             scope
proved stable
anything else            none (law (52), the sampled loop with laws (39) and (56),  out of
                         with law (56) on a box, or with noise on a box, the        scope
                         skip/readjust policies, whose ff_max
                         depends on the run's history, both laws with B = 0 and a
                         zero band,
                         K_d + K_e = 0, a rest point outside the contact,
                         x* <= x_e: :func:`rest_point_outside_contact`)
=======================  =========================================================  ==========

The piecewise-quadratic certificates cover the contact dynamics (16): the phases where the
robot is not in contact (free motion, contact loss and re-impact) are named in ``not_covered``,
except that the certificate of law (39) alone extends over them when every condition of
:func:`mass_loss_conditions` holds exactly (law (39), ``K_d = 0``, a constant ``ff > 0``,
``K_e > 0`` over the box, ``r = m_min/m_max < 1``; the argument: :mod:`proofs.certificates.checkers.exact_loss`).
The two band certificates extend over contact loss (``covers_contact_loss``) when every condition
of :func:`contact_loss_conditions` holds exactly (``K_d = 0``, ``ff_min > 0``, ``K_e > 0``,
dissipation in free flight, a factor per impact ``r < 1``); otherwise they too are about the
contact dynamics only. The preconditions the two lists share (``K_d = 0``, ``K_e > 0``) have one
implementation each. This module
imports only :mod:`hybrid.model` and :mod:`hybrid.scenario` (standard library and numpy), and, for
the sampled loop with law (56), the solver-free checker
:mod:`proofs.certificates.checkers.exact_sampled_band` when it is called, so that ``impswitch verify``
can use it without a solver.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from hybrid.model import FeedforwardSwitching, MassSwitching, StiffnessSwitching
from hybrid.scenario import EnvironmentBox, Scenario

__all__ = ["Scope", "certificate_scope", "rest_point_outside_contact", "point_box", "band_description", "BAND_ENERGY",
           "BAND_DEDT", "BAND_REASON", "PIECEWISE_QUADRATIC", "FEEDFORWARD_BAND", "SAMPLED_PIECEWISE_QUADRATIC",
           "MASS_FEEDFORWARD_BAND", "SAMPLED_FEEDFORWARD_BOUND", "SAMPLED_PIECEWISE_QUADRATIC_BOX", "KINDS",
           "contact_loss_conditions", "mass_loss_conditions"]

PIECEWISE_QUADRATIC = "piecewise-quadratic"
"""The ``kind`` of the piecewise-quadratic certificate of law (39) or a constant mass, ideal continuous loop."""
FEEDFORWARD_BAND = "feedforward-band"
"""The ``kind`` of the energy certificate of convergence to the sliding band of law (56)."""
SAMPLED_PIECEWISE_QUADRATIC = "sampled-piecewise-quadratic"
"""The ``kind`` of the piecewise-quadratic certificate of the sampled-data loop in one environment."""
SAMPLED_PIECEWISE_QUADRATIC_BOX = "sampled-piecewise-quadratic-box"
"""The ``kind`` of the piecewise-quadratic certificate of the sampled-data loop over an environment box."""
MASS_FEEDFORWARD_BAND = "mass-feedforward-band"
"""The ``kind`` of the energy certificate of convergence to the band of laws (39) and (56) together."""
SAMPLED_FEEDFORWARD_BOUND = "sampled-feedforward-bound"
"""The ``kind`` of the ultimate bound of the sampled-data loop under law (56) alone, in one environment."""
KINDS = (PIECEWISE_QUADRATIC, FEEDFORWARD_BAND, SAMPLED_PIECEWISE_QUADRATIC, MASS_FEEDFORWARD_BAND,
         SAMPLED_FEEDFORWARD_BOUND, SAMPLED_PIECEWISE_QUADRATIC_BOX, "not-covered")
"""The values of a certificate document's ``kind``."""

#: what no certificate of this package covers (yet), whatever the scenario
CONTACT_ONLY = ("free motion and contact loss: the certificate is a statement about the contact dynamics "
                "(eq. 16, x > x_e); a trajectory that leaves the surface and re-impacts is not covered")
INCOMPLETE = ("solutions with infinitely many events in finite time (Zeno): the argument is about complete "
              "solutions (defined for all t >= 0), as the hybrid engine computes them")


def _free_flight(scenario: Scenario) -> tuple[str, bool, Fraction]:
    K_d = Fraction(scenario.impedance.stiffness)
    return ("K_d = 0 (free flight M xddot + B_d xdot = ff, eq. 70)", K_d == 0, K_d)


def _spring(box: EnvironmentBox) -> tuple[str, bool, Fraction]:
    K_lo = Fraction(box.stiffness[0])
    return ("K_e > 0 over the box (the environment's spring)", K_lo > 0, K_lo)


def contact_loss_conditions(scenario: Scenario, box: EnvironmentBox) -> list[tuple[str, bool, Fraction]]:
    """The exact preconditions of the contact-loss extension of the band certificates (law (56), alone
    or with law (39); without law (39) ``m_min = m_max = M_d``).

    Each entry is ``(condition, holds, value)`` with the value in exact rationals (the floats of
    the scenario read exactly). Law (56) is assumed present.

    Parameters
    ----------
    scenario
        The scenario (law (39) and law (56) present).
    box
        Intervals of K_e and B_e.

    Returns
    -------
    list of tuple
        ``K_d = 0`` (the free flight of eq. 70), ``ff_min > 0`` (the feedforward brings the robot back),
        ``K_e > 0`` over the box (the environment's spring), dissipation in free flight, and the
        per-impact factor ``r^2 = m_min ff_min / (m_max ff_max) < 1`` of section 4.
    """
    ml, fl = scenario.mass_law, scenario.feedforward_law
    assert fl is not None
    m_min, m_max = (ml.m_min, ml.m_max) if ml is not None else (scenario.impedance.mass, scenario.impedance.mass)
    B_d = Fraction(scenario.impedance.damping)
    ff_min, ff_max = Fraction(fl.ff_min), Fraction(fl.ff_max)
    r2 = Fraction(m_min) * ff_min / (Fraction(m_max) * ff_max) if ff_max > 0 else Fraction(1)
    return [
        _free_flight(scenario),
        ("ff_min > 0 (law 56 brings the robot back to the surface)", ff_min > 0, ff_min),
        _spring(box),
        ("ff_max - ff_min > 0 or B_d > 0 (dissipation in free flight)", ff_max > ff_min or B_d > 0,
         max(ff_max - ff_min, B_d)),
        ("r^2 = m_min ff_min / (m_max ff_max) < 1 (impact velocities decrease geometrically)", r2 < 1, r2),
    ]


def mass_loss_conditions(scenario: Scenario, box: EnvironmentBox) -> list[tuple[str, bool, Fraction]]:
    """The exact preconditions of the contact-loss extension of the piecewise-quadratic certificate:
    law (39) alone with a constant feedforward (the sibling of :func:`contact_loss_conditions`; the
    argument is in :mod:`proofs.certificates.checkers.exact_loss`).

    Parameters
    ----------
    scenario
        A scenario of the ideal loop without law (56) or (52) (law (39) or no switching).
    box
        Intervals of K_e and B_e.

    Returns
    -------
    list of tuple
        ``(condition, holds, value)``, values exact rationals: law (39) present, ``K_d = 0``
        (eq. 70), the constant feedforward ``ff > 0`` (it brings the robot back), ``K_e > 0`` over
        the box, and the factor per impact ``r = m_min / m_max < 1`` (no damping is needed: the
        switching of (39) dissipates on its own). Without law (39) ``m_min = m_max = M_d`` and the
        factor is 1.
    """
    ml = scenario.mass_law
    m_min, m_max = (ml.m_min, ml.m_max) if ml is not None else (scenario.impedance.mass, scenario.impedance.mass)
    ff = Fraction(scenario.impedance.feedforward)
    r = Fraction(m_min) / Fraction(m_max)
    return [
        ("law (39) switches the mass (the argument is about its two masses)", ml is not None,
         Fraction(int(ml is not None))),
        _free_flight(scenario),
        ("ff > 0 (the constant feedforward brings the robot back to the surface)", ff > 0, ff),
        _spring(box),
        ("r = m_min / m_max < 1 (impact velocities decrease geometrically, v_(n+1) <= r v_n)", r < 1, r),
    ]


@dataclass(frozen=True)
class Scope:
    """The certificate that covers a scenario's system, or why none does.

    Attributes
    ----------
    kind
        ``"piecewise-quadratic"``, ``"feedforward-band"``, or ``None`` when no certificate covers it.
    verdict
        ``"covered"`` (a certificate of ``kind`` may be searched or proved), ``"out-of-scope"``
        (cannot decide: exit 3) or ``"not-stable"`` (proved not to converge: exit 1).
    reason
        One sentence: why.
    covers
        The system the certificate is about (laws, policy, loop, contact model, environment box).
    not_covered
        What the certificate does not cover, in words.
    covers_contact_loss
        Whether the certificate's argument covers free motion, contact loss and re-impact (the
        document's ``covers_contact_loss``); otherwise it is about the contact dynamics only.
    """

    kind: str | None
    verdict: str
    reason: str
    covers: dict[str, Any] = field(default_factory=dict)
    not_covered: tuple[str, ...] = ()
    covers_contact_loss: bool = False

    @property
    def covered(self) -> bool:
        """A certificate of ``kind`` covers the system (``verdict == "covered"``)."""
        return self.verdict == "covered"

    def to_dict(self) -> dict[str, Any]:
        """What the certificate covers, as JSON: the ``covers`` fields and ``not_covered``."""
        return {**self.covers, "not_covered": list(self.not_covered)}


def point_box(scenario: Scenario) -> EnvironmentBox:
    """The box of the scenario's own environment (a point)."""
    env = scenario.environment
    return EnvironmentBox((env.stiffness, env.stiffness), (env.damping, env.damping))


def _laws_text(scenario: Scenario) -> list[str]:
    out = []
    order = (MassSwitching, FeedforwardSwitching, StiffnessSwitching)  # as a scenario file orders them
    for law in sorted(scenario.switching, key=lambda law: order.index(type(law))):
        if isinstance(law, MassSwitching):
            out.append(f"mass law (39): m_min = {law.m_min:g}, m_max = {law.m_max:g} kg")
        elif isinstance(law, FeedforwardSwitching):
            out.append(f"feedforward law (56): ff_min = {law.ff_min:g}, ff_max = {law.ff_max:g} N, "
                       f"policy '{law.sliding}'")
        elif isinstance(law, StiffnessSwitching):
            out.append(f"stiffness law (52): k_min = {law.k_min:g}, k_max = {law.k_max:g} N/m")
    return out or [f"no switching: constant mass {scenario.impedance.mass:g} kg, feedforward "
                   f"{scenario.impedance.feedforward:g} N"]


def rest_point_outside_contact(scenario: Scenario) -> str | None:
    """Why the set a certificate would name lies (partly) outside the contact region, or ``None``.

    In contact (eq. 16) a rest point with the feedforward ``ff`` has ``K_d x* + K_e (x* - x_e) = ff``,
    so ``x* - x_e = (ff - K_d x_e) / (K_d + K_e)``: with ``K_d + K_e > 0`` (checked before) it lies
    inside the contact region ``x > x_e`` exactly when ``ff - K_d x_e > 0``, for every ``K_e`` of a box.
    The band of law (56) (rest forces in ``[ff_min, ff_max]``) lies inside when ``ff_min - K_d x_e > 0``.
    Decided exactly (the floats of the scenario read as rationals).

    Parameters
    ----------
    scenario
        The scenario; its feedforward is that of law (56) (``ff_min``) when it has one.

    Returns
    -------
    str or None
        The reason (naming ``x* < x_e`` or ``x* = x_e``), or ``None`` when the set is inside the contact.
    """
    law = scenario.feedforward_law
    ff, what = ((law.ff_min, "the band's lowest rest force ff_min") if law is not None
                else (scenario.impedance.feedforward, "the feedforward ff"))
    K_d, x_e = scenario.impedance.stiffness, scenario.environment.surface
    gap = Fraction(ff) - Fraction(K_d) * Fraction(x_e)  # the sign of x* - x_e
    if gap > 0:
        return None
    where = ("x* < x_e: the rest point lies outside the contact region" if gap < 0 else
             "x* = x_e: the rest point lies on the surface, with zero contact force, not inside the contact region")
    partly = law is not None and Fraction(law.ff_max) - Fraction(K_d) * Fraction(x_e) > 0
    subject = "some rest points of the band lie" if partly else "the rest point lies"
    return (f"{where} ({what} = {ff:g} N, ff - K_d x_e = {float(gap):g} N <= 0, so x* - x_e = (ff - K_d x_e)/(K_d + "
            f"K_e) <= 0: {subject} at x <= x_e = {x_e:g} m); the robot leaves the surface, and a certificate of the "
            "contact dynamics (eq. 16, x > x_e) says nothing about it")


def certificate_scope(scenario: Scenario, box: EnvironmentBox | None = None) -> Scope:
    """Decide which certificate covers ``scenario``'s system over the environment ``box``.

    Parameters
    ----------
    scenario
        The scenario (its environment is the nominal point of the box).
    box
        Intervals of K_e and B_e; default the scenario's point.

    Returns
    -------
    Scope
        The certificate kind and what it covers, or the reason why there is none.
    """
    box = box or point_box(scenario)
    imp = scenario.impedance
    covers = {
        "laws": _laws_text(scenario),
        "loop": "ideal continuous impedance (eq. 11), no sampling",
        "contact_model": scenario.environment.contact,
        "phase": "contact dynamics (eq. 16)",
        "environment_box": box.to_dict(),
        "K_d": imp.stiffness, "B_d": imp.damping,
    }
    not_covered = (CONTACT_ONLY,)

    def refuse(reason: str, verdict: str = "out-of-scope") -> Scope:
        return Scope(None, verdict, reason, covers, not_covered)

    laws = {type(law) for law in scenario.switching}
    if scenario.sampling is not None:
        covers["loop"] = (f"sampled-data loop at {scenario.sampling.rate:g} Hz, robot mass "
                          f"{scenario.sampling.robot_mass:g} kg (zero-order hold, modes decided from the samples)")
        if laws - {MassSwitching}:
            return _sampled_feedforward_scope(scenario, box, covers, not_covered)
        if not imp.stiffness + box.stiffness[0] > 0:
            return refuse("K_d + K_e = 0: the sampled-data certificate needs a positive contact stiffness")
        if (outside := rest_point_outside_contact(scenario)) is not None:
            return refuse(outside)
        if not box.is_point:
            if scenario.noise is not None:
                return refuse("the sampled-data certificate over an environment box is noise-free: the ultimate "
                              "bound of the accelerometer noise (49) is certified for one environment only")
            if not box.stiffness[0] > 0 and box.stiffness[0] < box.stiffness[1]:
                return refuse("K_e = 0 at the end of an interval of K_e: the box certificate measures its cells in "
                              "log K_e (give K_e > 0)")
            return Scope(SAMPLED_PIECEWISE_QUADRATIC_BOX, "covered", "the sampled-data loop in contact, law (39) "
                         "alone or no switching, every constant environment of the box (cells, each over an "
                         "enclosure of its one-sample maps)", covers, not_covered)
        return Scope(SAMPLED_PIECEWISE_QUADRATIC, "covered", "the sampled-data loop in contact, law (39) alone or "
                     "no switching, one environment", covers, not_covered)
    if StiffnessSwitching in laws:
        return refuse("the stiffness law (52) is analysis only (it needs K_e) and is not covered")
    K_lo = imp.stiffness + box.stiffness[0]
    B_lo, B_hi = imp.damping + box.damping[0], imp.damping + box.damping[1]
    if not K_lo > 0:  # no spring: no equilibrium in contact, the robot drifts at ff / B (no energy function)
        return refuse("K_d + K_e = 0 somewhere in the box: both certificates need a positive contact stiffness")
    if (outside := rest_point_outside_contact(scenario)) is not None:
        return refuse(outside)
    if laws == {FeedforwardSwitching}:
        law = scenario.feedforward_law
        assert law is not None
        if law.sliding != "allow":
            return refuse(f"the band certificate covers the 'allow' policy of law (56) only; policy "
                          f"'{law.sliding}' changes ff_max at run time from the history of the run (eq. 69; "
                          "'readjust-paper' can even make it smaller than ff_min), which the energy argument does "
                          "not cover")
        if not (B_lo > 0 or law.ff_max > law.ff_min):
            where = "everywhere in the box" if B_hi == 0 else "at B_e = " + f"{box.damping[0]:g} N s/m in the box"
            return refuse(f"B_d + B_e = 0 {where} and ff_min = ff_max: an undamped oscillator conserves its energy "
                          "and never converges", verdict="not-stable")
        loss, left = _contact_loss(scenario, box, covers)
        return Scope(FEEDFORWARD_BAND, "covered", "law (56) alone with the 'allow' policy, and B > 0 or a band > 0",
                     covers, left, covers_contact_loss=loss)
    if laws == {MassSwitching, FeedforwardSwitching}:
        law = scenario.feedforward_law
        assert law is not None
        if law.sliding != "allow":
            return refuse(f"the band certificate of both laws covers the 'allow' policy of law (56) only; policy "
                          f"'{law.sliding}' changes ff_max at run time from the history of the run (eq. 69), "
                          "which the energy argument does not cover")
        if not (B_lo > 0 or law.ff_max > law.ff_min):
            return refuse("both laws with B_d + B_e = 0 and ff_min = ff_max are never certified: law (56) is then a "
                          "constant feedforward and its band a point (certify law (39) alone instead)")
        loss, left = _contact_loss(scenario, box, covers)
        return Scope(MASS_FEEDFORWARD_BAND, "covered", "laws (39) and (56) together with the 'allow' policy, and "
                     "B > 0 or a band > 0", covers, left, covers_contact_loss=loss)
    loss, left = _contact_loss(scenario, box, covers, mass_loss_conditions)
    return Scope(PIECEWISE_QUADRATIC, "covered", "law (39) alone, or no switching, in contact", covers, left,
                 covers_contact_loss=loss)


def _sampled_feedforward_scope(scenario: Scenario, box: EnvironmentBox, covers: dict[str, Any],
                               not_covered: tuple[str, ...]) -> Scope:
    """The sampled loop with law (56). With law (56) alone, one environment, ``K_d + K_e > 0``, the rest
    points inside the contact and a stable one-sample map (Jury, exactly): an ultimate bound
    (``sampled-feedforward-bound``). Never convergence to the band: the reason gives the loop's
    period-2 orbit (:func:`proofs.certificates.checkers.exact_sampled_band.period_two_orbit`, proved
    exactly) when there is one. Otherwise out of scope, saying why."""
    from .checking import Rejected  # lazy, as the module below: see the module docstring
    from .exact_sampled_band import map_stability, one_sample_maps, period_two_orbit

    def refuse(reason: str) -> Scope:
        return Scope(None, "out-of-scope", reason, covers, not_covered)

    general = ("the sampled-data certificates cover law (39) alone, no switching, or law (56) alone; the sampled loop "
               "with both laws (39) and (56) is not covered")
    if scenario.mass_law is not None:
        return refuse(general + " (M_d switches too: no period-2 orbit of law (56) alone is sought)")
    try:
        orbit = period_two_orbit(scenario)
        stability = map_stability(one_sample_maps(scenario)[0])
    except (Rejected, ArithmeticError, ValueError) as err:  # e.g. exp(X) beyond a reliable enclosure
        return refuse(general.replace("; the sampled loop with both laws (39) and (56) is not covered", "") +
                      f"; the one-sample map of this sampled loop cannot be enclosed reliably ({err}): parameters "
                      "this extreme are out of reach")
    env, law = scenario.environment, scenario.feedforward_law
    band = (orbit.reason() + f" (K_e = {env.stiffness:g} N/m, B_e = {env.damping:g} N s/m)" if orbit is not None else
            "ff_min = ff_max: law (56) is then a constant feedforward, with no switching and no period-2 orbit"
            if law.ff_min == law.ff_max else
            "the sampled loop with the feedforward law (56) is not certified to converge to the band (no period-2 "
            "orbit is proved at this rate either: v* <= 0, det(I + A) may vanish, or the contact throughout it is not "
            "proved)")
    if not box.is_point:
        return refuse(band + "; the ultimate bound of the sampled loop covers one environment: give a point "
                      "environment")
    if not scenario.impedance.stiffness + box.stiffness[0] > 0:
        return refuse(band + "; K_d + K_e = 0: the ultimate bound needs a positive contact stiffness")
    if (outside := rest_point_outside_contact(scenario)) is not None:
        return refuse(band + "; " + outside)
    if stability != "attracting":
        return refuse(band + "; nor is an ultimate bound certified: the one-sample map in contact is not proved stable "
                      f"(Jury test: {stability}), and a quadratic V with V(A z - Delta g) <= lambda V(z) + mu on a "
                      "half-plane needs A^T P A <= lambda P, lambda < 1")
    return Scope(SAMPLED_FEEDFORWARD_BOUND, "covered", "the sampled-data loop in contact with law (56) alone, one "
                 "environment, a stable one-sample map: an ultimate bound, not convergence to the band; " + band,
                 covers, not_covered)


Conditions = Callable[[Scenario, EnvironmentBox], list[tuple[str, bool, Fraction]]]


def _contact_loss(scenario: Scenario, box: EnvironmentBox, covers: dict[str, Any],
                  preconditions: Conditions = contact_loss_conditions) -> tuple[bool, tuple[str, ...]]:
    """Whether the certificate extends over contact loss (all of ``preconditions``: those of the band
    kinds, :func:`contact_loss_conditions`, or of law (39) alone, :func:`mass_loss_conditions`), with
    the phase it covers written into ``covers``, and what it leaves out."""
    conditions = preconditions(scenario, box)
    if all(ok for _, ok, _ in conditions):
        covers["phase"] = ("contact (eq. 16), free motion (eq. 70), contact loss and re-impact, contact model "
                           f"'{scenario.environment.contact}'")
        return True, (INCOMPLETE,)
    failed = [name for name, ok, _ in conditions if not ok]
    return False, (CONTACT_ONLY + " (the contact-loss extension needs: " + "; ".join(failed) + ")",)


def band_description(scenario: Scenario, box: EnvironmentBox) -> dict[str, Any]:
    """The band of rest points of law (56) that the band certificate names (its ``band`` field)."""
    law = scenario.feedforward_law
    if law is None:
        raise ValueError("switching.feedforward: expected a feedforward law for a band certificate")
    return {"set": "xdot = 0 and ff_min <= K_d x + K_e (x - x_e) <= ff_max",
            "force_interval_when_Kd_is_0": [law.ff_min, law.ff_max],
            "K_d": float(scenario.impedance.stiffness), "environment_box": box.to_dict()}


BAND_ENERGY = ("E = M*v**2/2 + K*(x - x_mid)**2/2, K = K_d + K_e, x_mid = (ff_mid + K_e*x_e)/K, "
               "ff_mid = (ff_min + ff_max)/2")
"""The energy of the band certificate (parameter-free: the identity below holds for every parameter)."""
BAND_DEDT = {"xdot > 0 (ff = ff_min)": "dE/dt = -B*v**2 - Delta*v",
             "xdot < 0 (ff = ff_max)": "dE/dt = -B*v**2 + Delta*v",
             "where": "B = B_d + B_e, Delta = (ff_max - ff_min)/2, v = xdot"}
"""Its derivative along each mode of law (56): ``-B xdot^2 - Delta |xdot|`` (proved by sympy in
:func:`proofs.certificates.issuers.band.certify_feedforward_band` for symbolic parameters)."""
BAND_REASON = ("energy E = M xdot^2/2 + K (x - x_mid)^2/2 has dE/dt = -B xdot^2 - Delta |xdot| <= 0 in both modes "
               "(exact, for every parameter); with K > 0 and B > 0 or Delta > 0, by the invariance principle for "
               "Filippov systems the state converges to the band, every point of which is a rest point, so "
               "convergence to a single point cannot be certified")
"""Why the band certificate holds (its ``reason`` field)."""
