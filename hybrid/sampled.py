"""The sampled-data impedance loop: a real robot inertia driven by a zero-order-hold force.

Physical model (1 DOF along the contact normal, section 2.2; ``y = x - x_e``)
-----------------------------------------------------------------------------
The robot has its real inertia ``m_r`` (``simulation.robot_mass``) and is driven by the
actuator force ``tau_k``, held constant on ``[t_k, t_k+1)``, ``t_k = k T_s``. The
environment (15) acts continuously::

    m_r xddot = tau_k - K_e (x - x_e) - B_e xdot     in contact
    m_r xddot = tau_k                                in free motion

with contact while ``x > x_e`` (``"linear"``) or while ``x > x_e`` and the force
``K_e (x - x_e) + B_e xdot > 0`` (``"unilateral"``). Each interval is solved in closed form
(:class:`~hybrid.flows.AffineFlow`: ``k = K_e/m_r``, ``beta = B_e/m_r``, ``u = tau_k/m_r``
about the surface, or ``k = beta = 0`` in free motion), and a change of contact inside an
interval is located exactly (the first root of ``x - x_e``, or of the force) and the flow
switched there.

The controller (eqs. 12, 14, 15 at the samples)
-----------------------------------------------
At ``t_k`` it measures ``x_k``, ``v_k``, the contact force ``f_k`` (0 in free motion) and
the acceleration ``a_k = xddot(t_k^-)``, the physical acceleration at the end of the last
interval, plus one draw of the accelerometer noise (:mod:`hybrid.noise`; at ``k = 0`` the
actuator force before the start is taken as 0). It computes the impedance command (12) with
the reaction ``f_ext = -f_k`` (15) and the force-compensated actuator force (14)::

    u_k   = (ff_k - f_k - B_d v_k - K_d x_k) / M_k
    tau_k = m_r u_k + f_k,

so that in contact ``m_r xddot = m_r u_k + f_k - f(t)``: as ``T_s -> 0`` the loop tends to
the ideal impedance ``M_k xddot + B_d xdot + K_d x = ff - f`` (16), (22). The laws read the
samples: mass law (39) ``M_k = m_max`` if ``v_k a_k > 0``, ``m_min`` if ``< 0``, unchanged if
``0``; feedforward law (56) ``ff_max`` if ``v_k < 0``, ``ff_min`` if ``> 0``, unchanged if 0.
``M_0 = m_min``, ``ff_0`` by the sign of ``v_0`` (``ff_min`` if 0). Only the ``"allow"``
sliding policy and no stiffness law are accepted with a sample rate (the policies act on the
continuous model's predictions (63), (68); law (52) needs K_e): a :class:`ScenarioError`.

Stability
---------
In contact and for a fixed ``M_d`` the loop is linear; its exact one-sample map is
``z_k+1 = (Phi + Gamma L) z_k + c`` with the ZOH discretisation ``(Phi, Gamma)`` of the
plant and ``tau = L z + const``. :func:`sampled_stability` gives its spectral radius rho per
mode: ``rho >= 1`` is unstable. Since ``rho -> 1`` as ``T_s -> 0`` for every loop (``rho ~
exp(-T_s (B_d + B_e) / (2 M_d))``), marginality is judged per period of the contact
oscillation, ``rho ** (T_osc / T_s) >= 0.999``, not per sample. With ``M_d = m_r`` the
compensation cancels (``tau = ff - B_d v_k``) and the loop is stable at any practical rate;
with ``r = m_r / M_d > 1`` it overcompensates the force, ``-(r - 1) K_e y`` held over a sample
(half a sample of delay: a negative damping ``(r - 1) K_e T_s / 2``, against the impedance's
``r (B_d + B_e)``), and is unstable below about ``K_e (r - 1) / (2 r (B_d + B_e))`` Hz (first
order in ``w T_s``; 1250 Hz for the paper's set with r = 2).

Monte Carlo
-----------
:func:`noise_monte_carlo` runs many noise seeds at once, vectorised over the seeds, with the
same arithmetic as :func:`simulate_sampled` (so each seed gives the same numbers), for runs
that stay in contact.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.linalg import expm

from .automaton import Mode, Surface, sign_after
from .errors import EventLimitError, HybridModelError, ScenarioError
from .flows import AffineFlow
from .model import Sampling
from .records import DEFAULT_MAX_EVENTS, Event, EventKind, Peak, State

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = [
    "Sampling",
    "SampledDataWarning",
    "SampledTrajectory",
    "Stability",
    "ModeStability",
    "MonteCarlo",
    "simulate_sampled",
    "sampled_stability",
    "contact_step",
    "noise_monte_carlo",
    "MARGINAL_PER_PERIOD",
    "CHATTER_WINDOW",
    "CHATTER_FRACTION",
]

_EPS = float(np.finfo(float).eps)
_ZERO_TOL = 64.0 * _EPS  # as Guard.is_zero_at
_MAX_SUBPIECES = 1000  # contact changes within one sample interval before giving up
MARGINAL_PER_PERIOD = 0.999  # amplitude factor per contact oscillation period at or above which a mode is marginal
CHATTER_WINDOW = 20  # samples
CHATTER_FRACTION = 0.9  # of consecutive samples with a switch


class SampledDataWarning(UserWarning):
    """The sampled loop is unstable or marginally stable in contact at the given sample rate."""


# -- stability of the loop in contact --------------------------------------------------------
class Stability(StrEnum):
    """Verdict on one mode of the sampled loop in contact."""

    STABLE = "stable"
    MARGINAL = "marginal"
    UNSTABLE = "unstable"


@dataclass(frozen=True)
class ModeStability:
    """The exact one-sample closed-loop map of one controller mass, in contact.

    Attributes
    ----------
    mass
        The controller's M_d (m_min, m_max, or the fixed M_d).
    spectral_radius
        rho of ``Phi + Gamma L`` per sample: >= 1 is unstable.
    figure
        ``K_e T_s^2 / M_d``, the sampling figure of the contact oscillation.
    per_period
        ``rho ** (T_osc / T_s)``: the amplitude factor over one period
        ``T_osc = 2 pi sqrt(M_d / (K_d + K_e))`` of the ideal contact oscillation (16) (1 s
        when ``K_d + K_e = 0``). rho itself tends to 1 as ``T_s -> 0`` for every loop, so
        marginality is judged per period: ``>= MARGINAL_PER_PERIOD`` is marginal.
    status
        :class:`Stability`.
    stable_rate
        For a mode that is not stable: the sample rate [Hz] at and above which it is
        (bisection on the rate from the given one); ``None`` when it is stable or no rate up
        to 1e12 Hz is (the ideal impedance itself is then hardly damped).
    """

    mass: float
    spectral_radius: float
    figure: float
    per_period: float
    status: Stability
    stable_rate: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The verdict as JSON (``status`` by its value)."""
        return {"mass": self.mass, "spectral_radius": self.spectral_radius, "figure": self.figure,
                "per_period": self.per_period, "status": self.status.value, "stable_rate": self.stable_rate}


def _transition(ke: float, be: float, mr: float, h: float) -> tuple[float, float, float, float, float, float]:
    """``(p00, p01, p10, p11, g0, g1)``: the exact ZOH step of ``m_r yddot = tau - K_e y - B_e ydot`` over
    ``h``, from the exponential of the augmented matrix ``[[A, b], [0, 0]] h``, ``b = (0, 1/m_r)``."""
    aug = np.array([[0.0, h, 0.0], [-ke / mr * h, -be / mr * h, h / mr], [0.0, 0.0, 0.0]])
    e = expm(aug)
    return float(e[0, 0]), float(e[0, 1]), float(e[1, 0]), float(e[1, 1]), float(e[0, 2]), float(e[1, 2])


def _closed_loop(scenario: Scenario, mass: float, rate: float) -> np.ndarray:
    """``Phi + Gamma L`` of the loop in contact with the controller mass ``mass`` at ``rate``.

    ``tau = m_r (ff - f - B_d v - K_d x)/M + f`` with ``f = K_e y + B_e v`` is
    ``L z + const``, ``L = (K_e - m_r (K_e + K_d)/M, B_e - m_r (B_e + B_d)/M)``.
    """
    env, imp, mr = scenario.environment, scenario.impedance, scenario.sampling.robot_mass
    ke, be = env.stiffness, env.damping
    p00, p01, p10, p11, g0, g1 = _transition(ke, be, mr, 1.0 / rate)
    lx = ke - mr * (ke + imp.stiffness) / mass
    lv = be - mr * (be + imp.damping) / mass
    return np.array([[p00 + g0 * lx, p01 + g0 * lv], [p10 + g1 * lx, p11 + g1 * lv]])


def contact_step(scenario: Scenario, mass: float, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """The exact one-sample map of the loop in contact with the controller mass ``mass``.

    About the rest point ``y* = (ff - K_d x_e) / (K_d + K_e)`` (the same for every mass of law
    (39)), with ``x_k = (y_k - y*, v_k)``::

        x_k+1 = A x_k,    a_k+1 = xddot(t_k+1^-) = c . x_k

    ``A = Phi + Gamma L`` (:func:`_closed_loop`: the ZOH step of eq. (15) under the force of
    eqs. (12), (14)) and ``c = (L - (K_e, B_e) A) / m_r``: the acceleration the next sample
    measures (before noise, eq. 49) is a linear function of the current state and mode.

    Returns
    -------
    tuple of numpy.ndarray
        ``A`` (2x2) and ``c`` (2,).
    """
    env, imp, mr = scenario.environment, scenario.impedance, scenario.sampling.robot_mass
    ke, be = env.stiffness, env.damping
    A = _closed_loop(scenario, mass, rate)
    L = np.array([ke - mr * (ke + imp.stiffness) / mass, be - mr * (be + imp.damping) / mass])
    c = (L - np.array([ke, be]) @ A) / mr
    return A, c


def _mode_verdict(scenario: Scenario, mass: float, rate: float) -> tuple[float, float, float, Stability]:
    rho = float(max(abs(np.linalg.eigvals(_closed_loop(scenario, mass, rate)))))
    ke = scenario.environment.stiffness
    total = ke + scenario.impedance.stiffness
    period = 2.0 * math.pi * math.sqrt(mass / total) if total > 0.0 else 1.0
    per_period = math.exp(min(700.0, math.log(rho) * period * rate)) if rho > 0.0 else 0.0
    if rho >= 1.0:
        status = Stability.UNSTABLE
    elif per_period >= MARGINAL_PER_PERIOD:
        status = Stability.MARGINAL
    else:
        status = Stability.STABLE
    return rho, float(ke / (rate * rate * mass)), float(per_period), status


def _stable_rate(scenario: Scenario, mass: float, rate: float) -> float | None:
    """The rate at and above which the mode is stable, by doubling then bisection (geometric) from ``rate``."""
    hi = rate
    while True:
        hi *= 2.0
        if hi > 1.0e12:
            return None
        if _mode_verdict(scenario, mass, hi)[3] is Stability.STABLE:
            break
    lo = hi / 2.0
    while hi / lo > 1.0 + 1.0e-9:
        mid = math.sqrt(lo * hi)
        if _mode_verdict(scenario, mass, mid)[3] is Stability.STABLE:
            hi = mid
        else:
            lo = mid
    return hi


def _controller_masses(scenario: Scenario) -> tuple[float, ...]:
    law = scenario.mass_law
    if law is None:
        return (scenario.impedance.mass,)
    return tuple(dict.fromkeys((law.m_min, law.m_max)))


def sampled_stability(scenario: Scenario) -> list[ModeStability]:
    """Stability in contact of the sampled loop, one entry per controller mass.

    For each M_d (m_min and m_max of law (39), or the fixed M_d) the exact one-sample map of
    the loop in contact, ``Phi + Gamma L`` (module docstring; the measured acceleration does
    not enter ``u``, only the choice of M_d), and its spectral radius.

    Raises
    ------
    ScenarioError
        When the scenario has no ``simulation.sample_rate``.
    """
    sampling = _require_sampling(scenario)
    out = []
    for mass in _controller_masses(scenario):
        rho, figure, per_period, status = _mode_verdict(scenario, mass, sampling.rate)
        rate = None if status is Stability.STABLE else _stable_rate(scenario, mass, sampling.rate)
        out.append(ModeStability(mass, rho, figure, per_period, status, rate))
    return out


def _warn_stability(scenario: Scenario, stability: Sequence[ModeStability], stacklevel: int = 3) -> None:
    bad = [m for m in stability if m.status is not Stability.STABLE]
    if not bad:
        return
    rate = scenario.sampling.rate
    parts = []
    for m in bad:
        hint = (f"stable at and above about {m.stable_rate:.4g} Hz" if m.stable_rate is not None else
                "no sample rate up to 1e12 Hz makes it well damped (the impedance itself is hardly damped)")
        parts.append(f"mode M_d = {m.mass:g} kg in contact is {m.status.value}: spectral radius "
                     f"{m.spectral_radius:.9g} "
                     f"per sample, amplitude factor {m.per_period:.6g} per contact period, "
                     f"K_e T_s^2/M_d = {m.figure:.4g}; {hint}")
    warnings.warn(SampledDataWarning(f"sampled loop at simulation.sample_rate = {rate:g} Hz: " + "; ".join(parts)),
                  stacklevel=stacklevel)


def _require_sampling(scenario: Scenario) -> Sampling:
    if scenario.sampling is None:
        raise ScenarioError("simulation.sample_rate", "a sample rate (this runs the sampled-data loop)",
                            "nothing (the key is missing)")
    return scenario.sampling


# -- the loop ----------------------------------------------------------------------------------
class _Loop:
    """The constants of one scenario's loop, precomputed for the per-sample work."""

    def __init__(self, sc: Scenario) -> None:
        sampling = _require_sampling(sc)
        env, imp = sc.environment, sc.impedance
        self.sc = sc
        self.ke, self.be, self.xe = env.stiffness, env.damping, env.surface
        self.unilateral = env.contact == "unilateral"
        self.mr, self.rate, self.ts = sampling.robot_mass, sampling.rate, sampling.period
        self.bd, self.kd = imp.damping, imp.stiffness
        ml, fl = sc.mass_law, sc.feedforward_law
        self.mass_law, self.ff_law = ml is not None, fl is not None
        self.m_lo, self.m_hi = (ml.m_min, ml.m_max) if ml else (imp.mass, imp.mass)
        self.ff_lo, self.ff_hi = (fl.ff_min, fl.ff_max) if fl else (imp.feedforward, imp.feedforward)
        self.duration = sc.duration
        n = max(1, math.ceil(sc.duration * self.rate))
        while n > 1 and (n - 1) / self.rate >= sc.duration:
            n -= 1
        while n / self.rate < sc.duration:
            n += 1
        self.n = n
        self.last = sc.duration - (n - 1) / self.rate  # length of the last interval
        self.last_full = abs(self.last - self.ts) <= 1e-9 * self.ts
        self.step = _transition(self.ke, self.be, self.mr, self.ts)
        self.step_last = self.step if self.last_full else _transition(self.ke, self.be, self.mr, self.last)
        k, beta = self.ke / self.mr, self.be / self.mr
        mu2 = 0.25 * beta * beta - k
        # the velocity (and the force slope) are homogeneous solutions: zeros pi/w apart, so at
        # most one in an interval shorter than pi/w, and at most one anyway when not oscillating
        self.half_period = math.pi / math.sqrt(-mu2) if mu2 < 0.0 else math.inf
        self.one_zero = self.ts < self.half_period
        self.guard_cx, self.guard_cv = (self.ke, self.be) if self.unilateral else (1.0, 0.0)
        self.rms = sc.noise.rms if sc.noise is not None else 0.0

    @functools.lru_cache(maxsize=64)  # noqa: B019 - a loop lives as long as its run
    def flow(self, tau: float, contact: bool) -> AffineFlow:
        """The flow of one interval, positions about the surface (``y = x - x_e``)."""
        if contact:
            return AffineFlow(self.ke / self.mr, self.be / self.mr, tau / self.mr,
                              tau / self.ke if self.ke > 0.0 else None)
        return AffineFlow(0.0, 0.0, tau / self.mr)

    def guards(self, contact: bool) -> tuple[tuple[Surface, float, float], ...]:
        """``(surface, cx, cv)`` of the guards ``cx y + cv v`` whose roots may change the contact."""
        if not self.unilateral:
            return ((Surface.CONTACT, 1.0, 0.0),)
        if contact:
            return ((Surface.FORCE, self.ke, self.be),)
        return ((Surface.CONTACT, 1.0, 0.0), (Surface.FORCE, self.ke, self.be))

    def on_surfaces(self, y: float, v: float) -> frozenset:
        """The contact surfaces the state is on (to rounding)."""
        on = set()
        if y == 0.0:
            on.add(Surface.CONTACT)
        if self.unilateral:
            h = self.ke * y + self.be * v
            if abs(h) <= _ZERO_TOL * (abs(self.ke * y) + abs(self.be * v)):
                on.add(Surface.FORCE)
        return frozenset(on)

    def contact_after(self, y: float, v: float, tau: float, on: frozenset) -> bool:
        """Whether the robot is in contact just after the instant, with the actuator force ``tau``.

        Off the surfaces the signs decide; on one, the first non-vanishing time derivative
        along the contact flow (at ``x = x_e`` the contact and free flows agree to the order
        that decides, and at ``f = 0`` they coincide).
        """
        flow = self.flow(tau, True)
        w = y - flow.origin
        sy = sign_after(flow, 1.0, 0.0, 0.0, w, v) if Surface.CONTACT in on else (y > 0.0) - (y < 0.0)
        if not self.unilateral or sy <= 0:
            return sy > 0
        h = self.ke * y + self.be * v
        sf = sign_after(flow, self.ke, self.be, 0.0, w, v) if Surface.FORCE in on else (h > 0.0) - (h < 0.0)
        return sf > 0


def _interval(lp: _Loop, k: int, t0: float, length: float, y: float, v: float, tau: float, contact: bool,
              on: frozenset, fast_end: tuple[float, float] | None, pieces: list, changes: list,
              ) -> tuple[float, float, bool, frozenset]:
    """Integrate one sample interval exactly, switching the flow at every change of contact.

    Returns the state at the end of the interval, the contact, and the surfaces it ends on.
    ``fast_end`` is the exact one-step result for an interval without contact change (used
    when none is found, so that the state is the same number the Monte Carlo computes).
    """
    t = 0.0
    for piece in range(_MAX_SUBPIECES):
        flow = lp.flow(tau, contact)
        rem = length - t
        best, hit = rem, None
        for surface, cx, cv in lp.guards(contact):
            h = cx * y + cv * v
            on_s = surface in on or abs(h) <= _ZERO_TOL * (abs(cx * y) + abs(cv * v))
            r = flow.first_root(cx, cv, 0.0, y, v, best, on_surface=on_s)
            if r is not None and (hit is None or r < best):
                best, hit = r, surface
        if hit is None:
            if piece == 0 and fast_end is not None:
                return fast_end[0], fast_end[1], contact, frozenset()
            y, v = flow.state(y, v, rem)
            return y, v, contact, frozenset()
        at_end = rem - best <= 4.0 * _EPS * (t0 + length)
        y, v = flow.state(y, v, rem if at_end else best)
        t = length if at_end else t + best
        if hit is Surface.CONTACT:
            y = 0.0
        on = lp.on_surfaces(y, v) | {hit}
        after = lp.contact_after(y, v, tau, on)
        if after != contact:
            changes.append((t0 + t, k, contact, after, hit, y, v))
            contact = after
        if at_end:
            return y, v, contact, on
        pieces.append((t0 + t, y, v, tau, contact, k))
    raise HybridModelError(f"more than {_MAX_SUBPIECES} contact changes within the sample interval starting at "
                           f"t = {t0:.12g} s: a Zeno-like accumulation inside one sample")


def simulate_sampled(scenario: Scenario, *, max_events: int = DEFAULT_MAX_EVENTS) -> SampledTrajectory:
    """Simulate the sampled-data loop of ``scenario`` (module docstring), exactly between samples.

    Parameters
    ----------
    scenario
        A scenario with ``sampling`` (``simulation.sample_rate`` and ``robot_mass``) and,
        optionally, ``noise``.
    max_events
        Bound on the number of contact / separation events (the exactly located ones);
        exceeding it raises :class:`~hybrid.EventLimitError`. Switches happen at samples only
        and are bounded by their number.

    Returns
    -------
    SampledTrajectory

    Warns
    -----
    SampledDataWarning
        Before running, when a mode of the loop in contact is unstable or marginal
        (:func:`sampled_stability`), with the rate above which it is stable.
    """
    if isinstance(max_events, bool) or not isinstance(max_events, int) or max_events < 1:
        raise ValueError(f"max_events: expected an integer >= 1, got {max_events!r}")
    lp = _Loop(scenario)
    stability = tuple(sampled_stability(scenario))
    _warn_stability(scenario, stability)
    n, ke, be, xe, mr, bd, kd = lp.n, lp.ke, lp.be, lp.xe, lp.mr, lp.bd, lp.kd
    m_lo, m_hi, ff_lo, ff_hi = lp.m_lo, lp.m_hi, lp.ff_lo, lp.ff_hi
    mass_law, ff_law, unilateral, one_zero = lp.mass_law, lp.ff_law, lp.unilateral, lp.one_zero
    p00, p01, p10, p11, g0, g1 = lp.step
    ts = lp.ts
    noise = scenario.noise.samples(n).tolist() if scenario.noise is not None else [0.0] * n
    out = {name: np.empty(n) for name in ("y", "v", "f", "a", "am", "m", "ff", "u", "tau")}
    touch = np.empty(n, dtype=bool)
    Y, V, F, A, AM, MM, FF, U, TAU = (out[s] for s in ("y", "v", "f", "a", "am", "m", "ff", "u", "tau"))
    pieces: list = []
    changes: list = []
    y, v = scenario.initial_position - xe, scenario.initial_velocity
    contact = y > 0.0 and (not unilateral or ke * y + be * v > 0.0)
    on = lp.on_surfaces(y, v)
    tau_prev = 0.0
    M = m_lo
    ff = ff_hi if v < 0.0 else ff_lo
    rate = lp.rate
    for k in range(n):
        f = ke * y + be * v if contact else 0.0
        a = (tau_prev - f) / mr
        am = a + noise[k]
        if k:
            if mass_law:
                prod = v * am
                if prod > 0.0:
                    M = m_hi
                elif prod < 0.0:
                    M = m_lo
            if ff_law:
                if v < 0.0:
                    ff = ff_hi
                elif v > 0.0:
                    ff = ff_lo
        u = (ff - f - bd * v - kd * (xe + y)) / M
        tau = mr * u + f
        t0 = k / rate
        if on:
            after = lp.contact_after(y, v, tau, on)
            if after != contact:
                if k:
                    changes.append((t0, k, contact, after, Surface.CONTACT if Surface.CONTACT in on
                                    else Surface.FORCE, y, v))
                contact = after
                f = ke * y + be * v if contact else 0.0
                if not k:
                    a = (tau_prev - f) / mr
                    am = a + noise[k]
                u = (ff - f - bd * v - kd * (xe + y)) / M
                tau = mr * u + f
        Y[k], V[k], F[k], A[k], AM[k], MM[k], FF[k], U[k], TAU[k], touch[k] = y, v, f, a, am, M, ff, u, tau, contact
        full = k < n - 1 or lp.last_full
        if contact and full:
            y1 = p00 * y + p01 * v + g0 * tau
            v1 = p10 * y + p11 * v + g1 * tau
            if one_zero and not on:
                if unilateral:
                    f1 = ke * y1 + be * v1
                    s0 = ke * v + be * ((tau - f) / mr)
                    s1 = ke * v1 + be * ((tau - f1) / mr)
                    inside = f1 > 0.0 and not (s0 < 0.0 <= s1)
                else:
                    inside = y1 > 0.0 and not (v < 0.0 <= v1)
                if inside:  # no root of the contact guard on [t_k, t_k+1]: rigorous (one extremum at most)
                    y, v, tau_prev = y1, v1, tau
                    continue
            fast = (y1, v1)
        elif full and not on:
            acc = tau / mr  # free motion: y(t) = y + v t + acc t^2 / 2, as AffineFlow(0, 0, acc)
            y1 = y + v * ts + 0.5 * acc * ts * ts
            top = max(y, y1, y - v * v / (2.0 * acc) if acc < 0.0 < v < -acc * ts else y)
            if top < -4.0 * _EPS * (abs(y) + abs(v * ts) + abs(acc * ts * ts)):  # no root of x - x_e: rigorous
                y, v, tau_prev = y1, v + acc * ts, tau
                continue
            fast = None
        else:
            fast = None
        n_changes = len(changes)
        y, v, contact, on = _interval(lp, k, t0, lp.ts if full else lp.last, y, v, tau, contact, on, fast,
                                      pieces, changes)
        if len(changes) > max_events and len(changes) > n_changes:
            last = changes[-1]
            window = last[0] - changes[-min(100, len(changes))][0]
            raise EventLimitError(max_events, last[4].value, last[0], window)
        tau_prev = tau
    f_end = ke * y + be * v if contact else 0.0
    final = State(scenario.duration, xe + y, v, f_end)
    times = np.arange(n) / rate
    if pieces:
        extra = np.array([p[:4] for p in pieces], dtype=float).T
        pt = np.concatenate([times, extra[0]])
        order = np.argsort(pt, kind="stable")
        pc = np.concatenate([touch, np.array([p[4] for p in pieces], dtype=bool)])[order]
        pk = np.concatenate([np.arange(n), np.array([p[5] for p in pieces], dtype=np.int64)])[order]
        piece_arrays = (pt[order], np.concatenate([Y, extra[1]])[order], np.concatenate([V, extra[2]])[order],
                        np.concatenate([TAU, extra[3]])[order], pc, pk)
    else:
        piece_arrays = (times, Y, V, TAU, touch, np.arange(n))
    return SampledTrajectory(scenario, times, xe + Y, V, F, A, AM, MM, FF, U, TAU, touch, final, stability,
                             piece_arrays, tuple(changes), (y, v))


@dataclass(frozen=True, eq=False)
class SampledTrajectory:
    """The result of :func:`simulate_sampled`, with the interface of :class:`~hybrid.Trajectory`.

    Per-sample arrays (index k, time ``sample_times[k] = k T_s``): ``positions``,
    ``velocities``, ``forces`` (the measured contact force, 0 in free motion),
    ``accelerations`` (``xddot(t_k^-)``), ``accel_measured`` (that plus the noise),
    ``masses`` and ``feedforwards`` (M_k, ff_k), ``commands`` (u_k of eq. 12),
    ``actuator_forces`` (tau_k), ``in_contact``.

    ``events`` (switches at samples, contact changes at their exact times), ``peaks`` and
    ``chattering`` are computed on first access; ``stability`` is :func:`sampled_stability`
    of the scenario. There are no ``segments``: the pieces (one per sample, more where the
    contact changes inside an interval) are kept as arrays for :meth:`sample`. ``sliding`` is always ``None``: a sampled
    loop cannot slide, it chatters (see ``chattering``).
    """

    scenario: Scenario
    sample_times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    forces: np.ndarray
    accelerations: np.ndarray
    accel_measured: np.ndarray
    masses: np.ndarray
    feedforwards: np.ndarray
    commands: np.ndarray
    actuator_forces: np.ndarray
    in_contact: np.ndarray
    final: State
    stability: tuple[ModeStability, ...]
    _pieces: tuple
    _changes: tuple
    _end: tuple[float, float]

    @property
    def sliding(self) -> None:
        """Always ``None``: a sampled loop chatters instead (see :attr:`chattering`)."""
        return None

    @property
    def sampling(self) -> Sampling:
        """The scenario's :class:`~hybrid.Sampling` (sample rate and robot mass)."""
        return self.scenario.sampling

    # -- events --------------------------------------------------------------------------
    def _mode(self, contact: bool, mass: float, ff: float) -> Mode:
        sc = self.scenario
        ml, fl = sc.mass_law, sc.feedforward_law
        ms = None if ml is None else ("max" if mass == ml.m_max and mass != ml.m_min else "min")
        fs = None if fl is None else ("max" if ff == fl.ff_max and ff != fl.ff_min else "min")
        return Mode(bool(contact), float(mass), float(ff), sc.impedance.stiffness, ms, fs, None)

    @functools.cached_property
    def events(self) -> tuple[Event, ...]:
        """Switches (at the samples where M_k or ff_k changes) and contact changes, in time order."""
        m, ff, v, am = self.masses, self.feedforwards, self.velocities, self.accel_measured
        ff_changed = ff[1:] != ff[:-1]
        changed = np.flatnonzero((m[1:] != m[:-1]) | ff_changed) + 1
        sv = np.sign(v)
        out: list[tuple[float, int, Event]] = []
        cache: dict = {}

        def mode(c: bool, mass: float, f: float) -> Mode:
            key = (c, mass, f)
            if key not in cache:
                cache[key] = self._mode(c, mass, f)
            return cache[key]

        for k in changed.tolist():
            by_v = ff_changed[k - 1] or sv[k] != sv[k - 1]
            surface = Surface.VELOCITY if by_v else Surface.ACCELERATION
            direction = int(sv[k]) if by_v else int(np.sign(am[k]))
            c = bool(self.in_contact[k])
            ev = Event(float(self.sample_times[k]), EventKind.SWITCH, surface, mode(c, m[k - 1], ff[k - 1]),
                       mode(c, m[k], ff[k]), float(self.positions[k]), float(v[k]), float(self.forces[k]), direction)
            out.append((ev.t, 0, ev))
        env = self.scenario.environment
        for t, k, before, after, surface, y, vel in self._changes:
            kind = EventKind.CONTACT if after else EventKind.SEPARATION
            force = env.stiffness * y + env.damping * vel if after else 0.0
            ev = Event(t, kind, surface, mode(before, m[k], ff[k]), mode(after, m[k], ff[k]), env.surface + y, vel,
                       force, 1 if after else -1)
            out.append((t, 1, ev))
        out.sort(key=lambda item: (item[0], item[1]))
        return tuple(ev for _, _, ev in out)

    @functools.cached_property
    def chattering(self) -> tuple[tuple[float, float], ...]:
        """Windows ``(t_start, t_end)`` in which M or ff switched at >= 90% of the samples of
        every run of ``CHATTER_WINDOW`` consecutive samples (the windows merged)."""
        m, ff = self.masses, self.feedforwards
        switched = np.zeros(len(m), dtype=np.int64)
        switched[1:] = (m[1:] != m[:-1]) | (ff[1:] != ff[:-1])
        w = CHATTER_WINDOW
        if len(m) < w:
            return ()
        counts = np.convolve(switched, np.ones(w, dtype=np.int64), mode="valid")  # counts[j]: samples j..j+w-1
        starts = np.flatnonzero(counts >= math.ceil(CHATTER_FRACTION * w - 1e-9))
        if starts.size == 0:
            return ()
        covered = np.zeros(len(m) + 1, dtype=np.int64)
        np.add.at(covered, starts, 1)
        np.add.at(covered, starts + w, -1)
        mask = np.cumsum(covered[:-1]) > 0
        edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
        t = self.sample_times
        out = []
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            hits = np.flatnonzero(switched[a:b]) + a
            out.append((float(t[hits[0]]), float(t[hits[-1]])))
        return tuple(out)

    # -- dense output and peaks --------------------------------------------------------------
    def _ends(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """End time, position about the surface and velocity of every piece."""
        pt, py, pv = self._pieces[0], self._pieces[1], self._pieces[2]
        t1 = np.append(pt[1:], self.scenario.duration)
        return t1, np.append(py[1:], self._end[0]), np.append(pv[1:], self._end[1])

    @functools.cached_property
    def peaks(self) -> tuple[Peak, ...]:
        """Local maxima of the contact force, in time order (exact: closed-form critical points).

        The force slope ``K_e v + B_e a`` jumps at every sample with ``tau_k``, so a noisy
        switching of M_k near a force minimum (where ``a`` is small) can make kinks that are
        genuine, if tiny, local maxima at sample instants.
        """
        lp = _Loop(self.scenario)
        ke, be, mr = lp.ke, lp.be, lp.mr
        pt, py, pv, ptau, pc, _ = self._pieces
        t1, y1, v1 = self._ends()
        f0 = ke * py + be * pv
        f1 = ke * y1 + be * v1
        s0 = ke * pv + be * (ptau - f0) / mr  # force slope just after the piece starts
        s1 = ke * v1 + be * (ptau - f1) / mr  # and just before it ends
        found: list[Peak] = []
        both = pc[:-1] & pc[1:]
        for i in np.flatnonzero(both & (s1[:-1] > 0.0) & (s0[1:] < 0.0)).tolist():
            found.append(Peak(float(pt[i + 1]), float(f0[i + 1])))
        length = t1 - pt
        if lp.one_zero:
            candidates = np.flatnonzero(pc & (s0 > 0.0) & (s1 < 0.0))
        else:
            candidates = np.flatnonzero(pc)
        for i in candidates.tolist():
            flow = lp.flow(float(ptau[i]), True)
            w0 = float(py[i]) - flow.origin
            for tc, w, v in flow.maxima_rel(ke, be, w0, float(pv[i]), float(length[i])):
                found.append(Peak(float(pt[i]) + tc, ke * (flow.origin + w) + be * v))
        found.sort()
        return tuple(found)

    def sample(self, t: np.ndarray | float) -> dict[str, np.ndarray]:
        """Dense output at times ``t``: position, velocity, acceleration, force, mass, feedforward.

        Exact between samples (the closed-form flow of each piece); at a sample or event time
        the value of the piece that starts there. ``acceleration`` is the physical one,
        ``(tau_k - f)/m_r``; ``mass`` and ``feedforward`` the controller's M_k and ff_k.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        pt, py, pv, ptau, pc, pk = self._pieces
        env, mr = self.scenario.environment, self.scenario.sampling.robot_mass
        ke, be = env.stiffness, env.damping
        idx = np.clip(np.searchsorted(pt, t, side="right") - 1, 0, len(pt) - 1)
        tau = t - pt[idx]
        y0, v0, force, contact = py[idx], pv[idx], ptau[idx], pc[idx]
        y, v, a = np.empty_like(t), np.empty_like(t), np.empty_like(t)
        free = ~contact
        u = force[free] / mr
        y[free] = y0[free] + v0[free] * tau[free] + 0.5 * u * tau[free] ** 2
        v[free] = v0[free] + u * tau[free]
        a[free] = u
        sel = np.flatnonzero(contact)
        if sel.size and ke > 0.0:
            template = AffineFlow(ke / mr, be / mr, 0.0, 0.0)  # the homogeneous part, shared by all pieces
            cww, cvw = template.advance_many_rel(1.0, 0.0, tau[sel])
            cwv, cvv = template.advance_many_rel(0.0, 1.0, tau[sel])
            origin = force[sel] / ke
            w0 = y0[sel] - origin
            w = cww * w0 + cwv * v0[sel]
            v[sel] = cvw * w0 + cvv * v0[sel]
            y[sel] = origin + w
            a[sel] = -template.k * w - template.beta * v[sel]
        elif sel.size:
            lp = _Loop(self.scenario)
            for j in sel.tolist():
                flow = lp.flow(float(force[j]), True)
                y[j], v[j] = flow.state(float(y0[j]), float(v0[j]), float(tau[j]))
                a[j] = flow.acceleration(y[j], v[j])
        f = np.where(contact, ke * y + be * v, 0.0)
        return {"position": env.surface + y, "velocity": v, "acceleration": a, "force": f,
                "mass": self.masses[pk[idx]], "feedforward": self.feedforwards[pk[idx]]}

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of :meth:`Trajectory.to_dict`, plus ``"sampling"``."""
        noise = self.scenario.noise
        return {
            "scenario": self.scenario.to_dict(),
            "events": [e.to_dict() for e in self.events],
            "peaks": [{"t": p.t, "force": p.force} for p in self.peaks],
            "sliding": None,
            "final": {"t": self.final.t, "position": self.final.position,
                      "velocity": self.final.velocity, "force": self.final.force},
            "sampling": {
                "rate": self.sampling.rate, "robot_mass": self.sampling.robot_mass,
                "samples": int(len(self.sample_times)),
                "noise": None if noise is None else {**noise.to_dict(), "rms_g": noise.rms_g, "rms": noise.rms},
                "chattering": [list(w) for w in self.chattering],
                "stability": [m.to_dict() for m in self.stability],
            },
        }


# -- Monte Carlo over noise seeds ------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class MonteCarlo:
    """Runs of the sampled loop in contact for many noise seeds (:func:`noise_monte_carlo`).

    Arrays of shape ``(n_seeds, n_t)`` at the recorded samples ``t`` (shape ``(n_t,)``):
    ``position``, ``velocity``, ``force``, ``mass`` (M_k), ``feedforward`` (ff_k) and
    ``energy = M_k v^2 / 2 + (K_d + K_e)(x - x_inf)^2 / 2`` with ``x_inf`` of eq. (19) for the
    active ff_k (the energy (33) of the active mode).
    """

    seeds: tuple[int, ...]
    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    mass: np.ndarray
    feedforward: np.ndarray
    energy: np.ndarray


def _check_seeds(seeds: Sequence[int] | np.ndarray) -> tuple[int, ...]:
    try:
        items = [] if isinstance(seeds, (str, bytes)) else list(seeds)
    except TypeError:
        items = []
    if not items:
        raise ScenarioError("seeds", "a non-empty sequence of integers >= 0", f"{type(seeds).__name__} {seeds!r}"[:200])
    out = []
    for s in items:
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0:
            raise ScenarioError("seeds", "integers >= 0", f"{type(s).__name__} {s!r}"[:200])
        out.append(int(s))
    return tuple(out)


def noise_monte_carlo(scenario: Scenario, seeds: Sequence[int] | np.ndarray, *,
                      record_every: int = 1, progress: Callable[[int, int], None] | None = None) -> MonteCarlo:
    """Run the sampled loop for every seed at once, vectorised over the seeds.

    Each seed's run is :func:`simulate_sampled` of the scenario with ``noise.seed = seed``
    (same noise stream, same arithmetic, so the same numbers), for runs that stay in contact:
    the step is the exact ZOH transition ``z_k+1 = Phi z_k + Gamma tau_k`` of the contact flow
    (``z = (x - x_e, xdot)``, :func:`_transition`).

    Parameters
    ----------
    scenario
        With ``sampling`` and ``noise`` (whose seed is replaced by each of ``seeds``).
    seeds
        Non-empty sequence of integers >= 0.
    record_every
        Record every this many samples (>= 1); the loop runs at every sample regardless.
    progress
        Called as ``progress(done, total)`` with the samples done after each block of samples
        (e.g. to drive a progress bar); ``None`` for none.

    Raises
    ------
    HybridModelError
        When a seed leaves contact: checked at every sample and, within every interval, at
        the only interior extremum the guard can have (located exactly where the endpoint
        slopes allow one).
    ScenarioError
        Without ``sampling`` or ``noise``, or on invalid ``seeds`` / ``record_every``.
    """
    seeds = _check_seeds(seeds)
    if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
        raise ScenarioError("record_every", "an integer >= 1", record_every)
    lp = _Loop(scenario)
    if scenario.noise is None:
        raise ScenarioError("noise", "a noise table (the Monte Carlo draws one noise stream per seed)",
                            "nothing (the table is missing)")
    _warn_stability(scenario, tuple(sampled_stability(scenario)))
    n, ke, be, xe, mr, bd, kd = lp.n, lp.ke, lp.be, lp.xe, lp.mr, lp.bd, lp.kd
    m_lo, m_hi, ff_lo, ff_hi = lp.m_lo, lp.m_hi, lp.ff_lo, lp.ff_hi
    n_s = len(seeds)
    y0, v0 = scenario.initial_position - xe, scenario.initial_velocity
    ff0 = ff_hi if v0 < 0.0 else ff_lo
    # the start is the same for every seed (M_0 = m_min, ff_0 by the sign of v_0): decide the contact as the engine does
    on0 = lp.on_surfaces(y0, v0)
    c0 = y0 > 0.0 and (not lp.unilateral or ke * y0 + be * v0 > 0.0)
    if on0:
        f_guess = ke * y0 + be * v0 if c0 else 0.0
        tau_guess = mr * ((ff0 - f_guess - bd * v0 - kd * (xe + y0)) / m_lo) + f_guess
        c0 = lp.contact_after(y0, v0, tau_guess, on0)
    if not c0:
        raise HybridModelError("noise_monte_carlo: the run starts in free motion; it needs runs that stay in contact "
                               "(use simulate_sampled)")
    y = np.full(n_s, y0)
    v = np.full(n_s, v0)
    tau = np.zeros(n_s)  # the actuator force before the start
    M = np.full(n_s, m_lo)
    ff: np.ndarray | float = np.full(n_s, ff0) if lp.ff_law else ff0
    gens = [np.random.default_rng(s) for s in seeds]
    rms = scenario.noise.rms
    n_t = (n - 1) // record_every + 1
    rec = {name: np.empty((n_t, n_s)) for name in ("y", "v", "m", "ff")}
    chunk = 4096
    Yb, Vb, Tb = np.empty((chunk + 1, n_s)), np.empty((chunk + 1, n_s)), np.empty((chunk, n_s))
    Mb, FFb = np.full((chunk, n_s), m_lo), np.full((chunk, n_s), ff0)
    mass_law, ff_law = lp.mass_law, lp.ff_law
    for c_start in range(0, n, chunk):
        c_end = min(n, c_start + chunk)
        size = c_end - c_start
        Z = np.empty((size, n_s))
        for j, g in enumerate(gens):
            Z[:, j] = g.standard_normal(size)
        Z *= rms
        Yb[0], Vb[0] = y, v
        for j in range(size):
            k = c_start + j
            p00, p01, p10, p11, g0, g1 = lp.step if (k < n - 1 or lp.last_full) else lp.step_last
            f = ke * y + be * v
            am = (tau - f) / mr + Z[j]
            if k:
                if mass_law:
                    prod = v * am
                    M = np.where(prod > 0.0, m_hi, np.where(prod < 0.0, m_lo, M))
                if ff_law:
                    ff = np.where(v < 0.0, ff_hi, np.where(v > 0.0, ff_lo, ff))
            if kd:
                u = (ff - f - bd * v - kd * (xe + y)) / M
            else:  # the same number: subtracting K_d x = 0 changes nothing
                u = (ff - f - bd * v) / M
            tau = mr * u + f
            y, v = p00 * y + p01 * v + g0 * tau, p10 * y + p11 * v + g1 * tau
            Yb[j + 1], Vb[j + 1], Tb[j] = y, v, tau
            if mass_law:
                Mb[j] = M
            if ff_law:
                FFb[j] = ff
        _check_contact(lp, seeds, c_start, Yb[:size + 1], Vb[:size + 1], Tb[:size])
        ks = np.arange(c_start, c_end)
        keep = ks % record_every == 0
        rows = ks[keep] // record_every
        rec["y"][rows], rec["v"][rows] = Yb[:size][keep], Vb[:size][keep]
        rec["m"][rows], rec["ff"][rows] = Mb[:size][keep], FFb[:size][keep]
        if progress is not None:
            progress(c_end, n)
    ys, vs, ms, ffs = (np.ascontiguousarray(rec[s].T) for s in ("y", "v", "m", "ff"))
    total = kd + ke
    dev = ys - (ffs - kd * xe) / total if total > 0.0 else np.zeros_like(ys)
    energy = 0.5 * ms * vs * vs + 0.5 * total * dev * dev
    t = np.arange(0, n, record_every) / lp.rate
    return MonteCarlo(seeds, t, xe + ys, vs, ke * ys + be * vs, ms, ffs, energy)


def _check_contact(lp: _Loop, seeds: tuple[int, ...], k0: int, Y: np.ndarray, V: np.ndarray,
                   T: np.ndarray) -> None:
    """Raise if a seed leaves contact in intervals ``k0 ..``: rows of ``Y``, ``V`` are the states at
    the samples (one more than ``T``, the actuator forces)."""
    ke, be, mr = lp.ke, lp.be, lp.mr
    if lp.unilateral:
        h = ke * Y + be * V
        s0 = ke * V[:-1] + be * ((T - h[:-1]) / mr)
        s1 = ke * V[1:] + be * ((T - h[1:]) / mr)
        bad = (h[1:] <= 0.0) | ((s0 < 0.0) & (s1 >= 0.0))
    else:
        bad = (Y[1:] <= 0.0) | ((V[:-1] < 0.0) & (V[1:] >= 0.0))
    if not lp.one_zero:
        bad[:] = True
    for j, s in zip(*np.nonzero(bad), strict=True):
        k = k0 + int(j)
        length = lp.ts if (k < lp.n - 1 or lp.last_full) else lp.last
        y, v = float(Y[j, s]), float(V[j, s])
        flow = lp.flow(float(T[j, s]), True)
        h0 = lp.guard_cx * y + lp.guard_cv * v
        root = flow.first_root(lp.guard_cx, lp.guard_cv, 0.0, y, v, length,
                               on_surface=abs(h0) <= _ZERO_TOL * (abs(lp.guard_cx * y) + abs(lp.guard_cv * v)))
        end = lp.guard_cx * float(Y[j + 1, s]) + lp.guard_cv * float(V[j + 1, s])
        if root is not None or end <= 0.0:
            t = k / lp.rate + (root if root is not None else length)
            raise HybridModelError(f"noise_monte_carlo: seed {seeds[s]} leaves contact at t = {t:.9g} s (in the "
                                   f"sample interval {k}); the vectorised Monte Carlo needs runs that stay in contact "
                                   "(use simulate_sampled for this seed)")
