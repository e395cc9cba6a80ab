"""Convergence of the feedforward law (56) to its sliding band, by an energy argument.

With a constant mass, law (56) reads ``ff = ff_mid - Delta sign(xdot)`` with
``ff_mid = (ff_max + ff_min)/2`` and ``Delta = (ff_max - ff_min)/2``: the contact dynamics (16)
is a spring-mass-damper with **Coulomb friction** ``Delta``::

    M xddot + B xdot + K (x - x_mid) = -Delta sign(xdot),   K x_mid = ff_mid + K_e x_e - ...

The energy ``E = M xdot^2 / 2 + K (x - x_mid)^2 / 2`` satisfies, in each mode (exactly, by
the algebra below, checked in sympy)::

    dE/dt = -B xdot^2 - Delta |xdot| <= 0.

By the invariance principle for Filippov systems (Shevitz & Paden 1994), every trajectory
converges to the largest weakly invariant set in ``{dE/dt = 0} = {xdot = 0}``, which is the
band ``{xdot = 0, |K (x - x_mid)| <= Delta}``: the contact force at rest lies between
``ff_min - K_d x`` and ``ff_max - K_d x``. Outside the band on ``xdot = 0`` the state leaves
the axis. Every point of the band is a rest point (a Filippov sliding equilibrium), so no
function can certify convergence to a single point: a Lyapunov function for a point ``p``
would have to decrease along the constant solutions at the other band points.

Both laws together, (39) with (56), and the extension over contact loss and re-impact (section 4,
``K_d = 0``): the energy with the *active* mass, whose argument, document fields and exact checker
are in :mod:`proofs.certificates.checkers.exact_energy`; this module proves its identities symbolically
(:func:`energy_identities_hold`) and issues it (:func:`certify_mass_feedforward_band`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import sympy as sp

from hybrid import EnvironmentBox, Scenario

from ..checkers.scope import BAND_DEDT, BAND_ENERGY, BAND_REASON, band_description

__all__ = ["BandCertificate", "certify_feedforward_band", "certify_mass_feedforward_band", "energy_identities_hold",
           "fixed_mass_identities_hold"]


@dataclass(frozen=True)
class BandCertificate:
    """The energy certificate of convergence to the sliding band of law (56)."""

    status: str
    reason: str
    energy: str
    derivative: dict[str, str]
    band: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """The certificate as JSON (``derivative`` under the key ``dEdt``)."""
        return {"status": self.status, "reason": self.reason, "energy": self.energy,
                "dEdt": self.derivative, "band": self.band}


def certify_feedforward_band(scenario: Scenario, box: EnvironmentBox | None = None) -> BandCertificate:
    """Check ``dE/dt = -B xdot^2 - Delta |xdot|`` symbolically in both modes (any K, B >= 0 of
    the box: the identity is exact in K and B) and describe the band.

    See Also
    --------
    proofs.certify : Issues this certificate for the feedforward law.
    proofs.certify_mass_feedforward_band : Both laws (39) and (56).

    Examples
    --------
    >>> from hybrid import load_scenario
    >>> from proofs import certify_feedforward_band
    >>> band = certify_feedforward_band(load_scenario("example:fig09b_ffmax1200"))
    >>> band.status
    'certified'
    >>> band.band["force_interval_when_Kd_is_0"]  # [N]: the rest points of law (56)
    [1000.0, 1200.0]
    """
    law = scenario.feedforward_law
    if law is None:
        raise ValueError("switching.feedforward: expected a feedforward law for a band certificate")
    env = scenario.environment
    box = box or EnvironmentBox((env.stiffness, env.stiffness), (env.damping, env.damping))
    M, B, K, x, v, xe, Ke = sp.symbols("M B K x v x_e K_e", real=True)
    ffmin, ffmax = sp.symbols("ff_min ff_max", real=True)  # symbolic: the identity is parameter-free
    mid, delta = (ffmax + ffmin) / 2, (ffmax - ffmin) / 2
    # total stiffness K = K_d + K_e; c = ff + K_e x_e; x_mid = (ff_mid + K_e x_e) / K (BAND_ENERGY)
    x_mid = (mid + Ke * xe) / K
    energy = M * v**2 / 2 + K * (x - x_mid) ** 2 / 2
    ok = True
    for ff, sign in ((ffmin, 1), (ffmax, -1)):  # the two lines of BAND_DEDT
        a = (ff + Ke * xe - B * v - K * x) / M  # eq. (34)
        dEdt = sp.diff(energy, v) * a + sp.diff(energy, x) * v
        expected = -B * v**2 - delta * sign * v  # -B v^2 - Delta |v| on that side
        ok &= sp.simplify(dEdt - expected) == 0
    band = band_description(scenario, box)
    if not ok:
        return BandCertificate("inconclusive", "the energy identity did not simplify to -B v^2 - Delta |v|",
                               BAND_ENERGY, dict(BAND_DEDT), band)
    return BandCertificate("certified", BAND_REASON, BAND_ENERGY, dict(BAND_DEDT), band)


def energy_identities_hold() -> dict[str, bool]:
    """The identities of the energy certificate of both laws (:mod:`proofs.certificates.checkers.exact_energy`), in
    sympy
    with every parameter symbolic (the mass ``M`` included: they hold for ``m_min`` and ``m_max``).

    Returns
    -------
    dict
        ``contact``: ``dE/dt = -B v^2 - Delta |v|`` in the four modes of laws (39) x (56) (eq. 16);
        ``free``: ``dE/dt = -B_d v^2 - Delta |v|`` in free flight with ``K_d = 0`` (eq. 70, ``x < x_e``);
        ``free_inside``: ``dE/dt = -B_d v^2 - Delta |v| + K_e (x - x_e) v`` in unilateral free motion
        with ``x > x_e`` (environment spring counted in ``U``, no force);
        ``jump_slope``: ``d(M xddot)/dt = -K xdot`` on ``xddot = 0`` (the direction of the mass jumps).
    """
    M, B, Bd, K, x, v, xe, Ke = sp.symbols("M B B_d K x v x_e K_e", real=True)
    ffmin, ffmax = sp.symbols("ff_min ff_max", real=True)
    mid, delta = (ffmax + ffmin) / 2, (ffmax - ffmin) / 2
    energy = M * v**2 / 2 + K * (x - (mid + Ke * xe) / K) ** 2 / 2
    loss_energy = M * v**2 / 2 - mid * x + Ke * (x - xe) ** 2 / 2  # x > x_e branch of U
    ok = {"contact": True, "free": True, "free_inside": True, "jump_slope": True}
    for ff, sign in ((ffmin, 1), (ffmax, -1)):
        a = (ff + Ke * xe - B * v - K * x) / M  # eq. (16)
        ok["contact"] &= sp.simplify(sp.diff(energy, v) * a + sp.diff(energy, x) * v + B * v**2 + delta * sign * v) == 0
        a_free = (ff - Bd * v) / M  # eq. (70)
        free_U = M * v**2 / 2 - mid * x
        ok["free"] &= sp.simplify(sp.diff(free_U, v) * a_free + sp.diff(free_U, x) * v + Bd * v**2
                                  + delta * sign * v) == 0
        ok["free_inside"] &= sp.simplify(sp.diff(loss_energy, v) * a_free + sp.diff(loss_energy, x) * v + Bd * v**2
                                         + delta * sign * v - Ke * (x - xe) * v) == 0
        g = ff + Ke * xe - B * v - K * x  # M xddot, continuous across a mass jump
        gdot = sp.diff(g, x) * v + sp.diff(g, v) * (g / M)
        ok["jump_slope"] &= sp.simplify(gdot.subs(g, 0) + K * v) == 0 and sp.simplify(
            gdot.subs(x, (ff + Ke * xe - B * v) / K) + K * v) == 0
    return ok


def fixed_mass_identities_hold() -> dict[str, bool]:
    """The identities of the contact-loss argument of law (39) alone
    (:mod:`proofs.certificates.checkers.exact_loss`, step 1),
    in sympy with every parameter symbolic: for a constant ``M`` and the active mass ``M'``,
    ``E_M = M v^2/2 - ff y + K_e max(y, 0)^2/2`` (``y = x - x_e``, ``K_d = 0``) has, along
    ``M' xddot = ff - B_d v - F`` (eqs. 11, 15, 70),

    Returns
    -------
    dict
        ``contact``: ``dE_M/dt = (M - M') v a - B v^2`` (``F = K_e y + B_e v``, ``B = B_d + B_e``);
        ``free``: ``(M - M') v a - B_d v^2`` (``F = 0``, ``y < 0``);
        ``free_inside``: ``(M - M') v a - B_d v^2 + K_e y v`` (``F = 0``, ``y > 0``, unilateral);
        ``jump_slope``: ``d(M' a)/dt = -K_e v`` on ``a = 0`` in contact (the direction of the jumps).
    """
    M, Ma, Bd, Be, x, v, xe, Ke, ff = sp.symbols("M M' B_d B_e x v x_e K_e ff", real=True)
    y = x - xe
    out = {}
    for name, force, spring, rest in (("contact", Ke * y + Be * v, Ke * y**2 / 2, -(Bd + Be) * v**2),
                                      ("free", 0, 0, -Bd * v**2),
                                      ("free_inside", 0, Ke * y**2 / 2, -Bd * v**2 + Ke * y * v)):
        a = (ff - Bd * v - force) / Ma
        energy = M * v**2 / 2 - ff * y + spring
        residual = sp.diff(energy, v) * a + sp.diff(energy, x) * v - ((M - Ma) * v * a + rest)
        out[name] = sp.expand(residual * Ma) == 0  # a polynomial once cleared of 1/M': expanded, not simplified
    g = ff - Bd * v - Ke * y - Be * v  # M' a in contact, continuous across a mass jump
    gdot = sp.diff(g, x) * v + sp.diff(g, v) * g / Ma
    out["jump_slope"] = sp.expand((gdot.subs(x, sp.solve(g, x)[0]) + Ke * v) * Ma) == 0
    return out


def certify_mass_feedforward_band(scenario: Scenario, box: EnvironmentBox, scope: Any) -> tuple[str, dict[str, Any]]:
    """Both laws (39) and (56): the energy certificate of convergence to the band, extended over
    contact loss when ``scope.covers_contact_loss`` (:mod:`proofs.certificates.checkers.exact_energy` has the argument).

    Returns
    -------
    tuple
        The status (``"certified"`` when the symbolic identities and every exact condition hold,
        else ``"inconclusive"``) and the document's fields of this kind.
    """
    from ..checkers.exact_energy import energy_fields

    fields = energy_fields(scenario, box, scope)
    identities = energy_identities_hold()
    needed = ["contact", "jump_slope"] + (["free", "free_inside"] if scope.covers_contact_loss else [])
    required = [c for c in fields["conditions"]
                if not c["condition"].startswith("contact loss: ") or scope.covers_contact_loss]
    if not all(identities[k] for k in needed) or not all(c["holds"] for c in required):
        failed = [k for k in needed if not identities[k]] + [c["condition"] for c in required if not c["holds"]]
        fields["reason"] = "inconclusive: " + "; ".join(failed)
        return "inconclusive", fields
    return "certified", fields
