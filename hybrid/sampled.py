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
(the 2x2 affine flow of :mod:`hybrid.flows`: ``k = K_e/m_r``, ``beta = B_e/m_r``,
``u = tau_k/m_r`` about the surface, or ``k = beta = 0`` in free motion), and a change of
contact inside an interval is located exactly (the first root of ``x - x_e``, or of the force)
and the flow switched there.

One stepper
-----------
The loop runs in the compiled kernel :func:`hybrid.sampled_kernel.run_block` (numba): the
controller at each sample, the closed-form interval and the exact contact changes, on the
engine's flow kernels (:mod:`hybrid.kernel`, the one implementation of the closed forms, roots
and signs). The peaks (:func:`~hybrid.kernel.segment_peaks`, the one peak finder, on
:func:`~hybrid.sampled_kernel.peak_table`), the settling time and the dense output
(:func:`~hybrid.sampled_kernel.dense`) use them too. The first call in a fresh
environment compiles the kernels (tens of seconds); they are cached on disk (``__pycache__``,
or ``NUMBA_CACHE_DIR``) and load in about a second afterwards.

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
:func:`noise_monte_carlo` runs many noise seeds in parallel (``numba.prange`` over the
seeds), each by the stepper of :func:`simulate_sampled` on the same noise stream, so each seed
gives the same numbers, bit for bit; for runs that stay in contact.
"""

from __future__ import annotations

import functools
import math
import os
import warnings
from collections.abc import Callable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.linalg import expm

from . import kernel as E
from . import sampled_kernel as K
from .automaton import Mode, Surface
from .errors import EventLimitError, HybridModelError, ScenarioError
from .jit import PARALLEL_LOCK
from .model import Sampling
from .records import DEFAULT_MAX_EVENTS, Event, EventKind, Peak, State, check_band, check_count
from .scenario import as_scenario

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
    "MC_BLOCK",
    "MC_CHUNK_BLOCKS",
    "MC_NOISE_BYTES",
    "CHATTER_WINDOW",
    "CHATTER_FRACTION",
]

MC_BLOCK = 4096  # samples per progress report of the Monte Carlo
MC_CHUNK_BLOCKS = 8  # blocks per kernel call (one parallel region), as the noise buffers' memory allows
MC_NOISE_BYTES = 64 * 2**20  # bound on the two noise buffers of the Monte Carlo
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


def _force_row(scenario: Scenario, mass: float, model_mass: float) -> tuple[float, float]:
    """``L``: the held force ``tau = m_hat (ff - f - B_d v - K_d x)/M + f`` (eqs. 12, 14) with
    ``f = K_e y + B_e v`` is ``L z + const``, ``L = (K_e - m_hat (K_e + K_d)/M, B_e - m_hat (B_e + B_d)/M)``,
    ``m_hat`` the controller's model of the robot's inertia."""
    env, imp = scenario.environment, scenario.impedance
    return (env.stiffness - model_mass * (env.stiffness + imp.stiffness) / mass,
            env.damping - model_mass * (env.damping + imp.damping) / mass)


def _closed_loop(scenario: Scenario, mass: float, rate: float, model_mass: float | None = None) -> np.ndarray:
    """``Phi + Gamma L`` of the loop in contact with the controller mass ``mass`` at ``rate``
    (:func:`_force_row`; ``model_mass`` the controller's inertia, default the robot's own ``m_r``)."""
    env, mr = scenario.environment, scenario.sampling.robot_mass
    ke, be = env.stiffness, env.damping
    p00, p01, p10, p11, g0, g1 = _transition(ke, be, mr, 1.0 / rate)
    lx, lv = _force_row(scenario, mass, mr if model_mass is None else model_mass)
    A = np.array([[p00 + g0 * lx, p01 + g0 * lv], [p10 + g1 * lx, p11 + g1 * lv]])
    if not np.all(np.isfinite(A)):
        raise ScenarioError("simulation.sample_rate", "a rate at which the exact one-sample map of the loop in contact "
                            "is finite in floating point (T_s sqrt(K_e / robot_mass) far below 700)",
                            f"{rate:g} Hz (K_e = {ke:g} N/m, robot_mass = {mr:g} kg, M_d = {mass:g} kg: the map "
                            "overflows)")
    return A


def contact_step(scenario: Scenario, mass: float, rate: float,
                 model_mass: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The exact one-sample map of the loop in contact with the controller mass ``mass``.

    About the rest point ``y* = (ff - K_d x_e) / (K_d + K_e)`` (the same for every mass of law
    (39)), with ``x_k = (y_k - y*, v_k)``::

        x_k+1 = A x_k,    a_k+1 = xddot(t_k+1^-) = c . x_k

    ``A = Phi + Gamma L`` (:func:`_closed_loop`: the ZOH step of eq. (15) under the force of
    eqs. (12), (14)) and ``c = (L - (K_e, B_e) A) / m_r``: the acceleration the next sample
    measures (before noise, eq. 49) is a linear function of the current state and mode.

    ``model_mass``: the inertia the controller's model assigns the robot in eq. (14) (``m_hat`` in
    ``tau = m_hat u + f``), when it is not the plant's ``robot_mass`` (an arm whose model does not know
    its payload, P15); default the plant's own. The rest point is the same for every ``m_hat``.

    Returns
    -------
    tuple of numpy.ndarray
        ``A`` (2x2) and ``c`` (2,).
    """
    env, mr = scenario.environment, scenario.sampling.robot_mass
    A = _closed_loop(scenario, mass, rate, model_mass)
    L = np.array(_force_row(scenario, mass, mr if model_mass is None else model_mass))
    c = (L - np.array([env.stiffness, env.damping]) @ A) / mr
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


def sampled_stability(scenario: Scenario | str | os.PathLike[str]) -> list[ModeStability]:
    """Stability in contact of the sampled loop, one entry per controller mass.

    For each M_d (m_min and m_max of law (39), or the fixed M_d) the exact one-sample map of
    the loop in contact, ``Phi + Gamma L`` (module docstring; the measured acceleration does
    not enter ``u``, only the choice of M_d), and its spectral radius.

    Raises
    ------
    ScenarioError
        When the scenario has no ``simulation.sample_rate``, or (a path or ``"example:NAME"``)
        cannot be read (:func:`hybrid.scenario.as_scenario`), or when the one-sample map overflows
        the floats (``T_s sqrt(K_e / m_r)`` far beyond 1).
    TypeError
        When ``scenario`` is not a Scenario, a path or ``"example:NAME"``.

    See Also
    --------
    hybrid.simulate_sampled : Runs the sampled loop (and warns when it is unstable).
    proofs.find_min_sample_rate : A sample rate at which the loop is certified.

    Examples
    --------
    >>> from hybrid import load_scenario, scenario_from_dict
    >>> doc = load_scenario("example:paper_mass").to_dict()
    >>> doc["simulation"].update(sample_rate=1000.0, robot_mass=20.0, duration=0.05)
    >>> from hybrid import sampled_stability
    >>> modes = sampled_stability(scenario_from_dict(doc))
    >>> [(mode.mass, mode.status.value) for mode in modes]
    [(10.0, 'unstable'), (20.0, 'stable')]
    >>> round(modes[0].stable_rate)  # [Hz]
    1270
    """
    scenario = as_scenario(scenario)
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
class SampledLoop:
    """The constants of one scenario's loop, for the kernel (:data:`params`) and the summaries."""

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
        k, beta = self.ke / self.mr, self.be / self.mr
        mu2 = 0.25 * beta * beta - k
        # the velocity (and the force slope) are homogeneous solutions: zeros pi/w apart, so at
        # most one in an interval shorter than pi/w, and at most one anyway when not oscillating
        self.half_period = math.pi / math.sqrt(-mu2) if mu2 < 0.0 else math.inf
        self.one_zero = self.ts < self.half_period

    @functools.cached_property
    def params(self) -> np.ndarray:
        """The constants as the kernel's array ``p`` (:mod:`hybrid.sampled_kernel`, ``P_*``)."""
        p = np.zeros(K.N_PARAMS)
        p[K.P_KE], p[K.P_BE], p[K.P_XE], p[K.P_MR], p[K.P_BD], p[K.P_KD] = (self.ke, self.be, self.xe, self.mr,
                                                                            self.bd, self.kd)
        p[K.P_M_LO], p[K.P_M_HI], p[K.P_FF_LO], p[K.P_FF_HI] = self.m_lo, self.m_hi, self.ff_lo, self.ff_hi
        p[K.P_RATE], p[K.P_TS], p[K.P_LAST], p[K.P_LAST_FULL], p[K.P_N] = (self.rate, self.ts, self.last,
                                                                           self.last_full, self.n)
        p[K.P_UNILATERAL], p[K.P_MASS_LAW], p[K.P_FF_LAW], p[K.P_ONE_ZERO] = (self.unilateral, self.mass_law,
                                                                              self.ff_law, self.one_zero)
        return p

    def initial_state(self) -> np.ndarray:
        """The kernel's carried state at the start (:func:`~hybrid.sampled_kernel.init_state`)."""
        st = np.empty(K.N_STATE)
        K.init_state(self.params, float(self.sc.initial_position - self.xe), float(self.sc.initial_velocity), st)
        return st


_SURFACES = {K.ON_CONTACT: Surface.CONTACT, K.ON_FORCE: Surface.FORCE}


def _raise_status(status: int, st: np.ndarray) -> None:
    """Raise the error a kernel reported (``st``: its carried state, with the ``S_INFO_*`` slots)."""
    if status == K.STATUS_OK:
        return
    t = float(st[K.S_INFO_T])
    if status == K.STATUS_ZENO:
        raise HybridModelError(f"more than {K.MAX_SUBPIECES} contact changes within the sample interval starting "
                               f"at t = {t:.12g} s: a Zeno-like accumulation inside one sample")
    if status == K.STATUS_RESOLUTION:
        raise HybridModelError(f"an oscillation of half period {float(st[K.S_INFO_X]):.3g} s at t = {t:.6g} s is "
                               "below the resolution of double precision; the exact engine cannot resolve it "
                               "(reduce the stiffness-to-mass ratio)")
    if status == K.STATUS_NO_CONVERGENCE:
        raise RuntimeError(f"the root of a contact guard in the sample interval {int(st[K.S_INFO_K])} did not "
                           f"converge after 400 iterations")
    raise HybridModelError(f"the sampled-loop kernel stopped with status {status} at t = {t:.9g} s")


def simulate_sampled(scenario: Scenario | str | os.PathLike[str], *,
                     max_events: int = DEFAULT_MAX_EVENTS) -> SampledTrajectory:
    """Simulate the sampled-data loop of ``scenario`` (module docstring), exactly between samples.

    The samples are advanced by the compiled stepper :func:`hybrid.sampled_kernel.run_block`
    (eqs. 12, 14, 15, laws (39) and (56) at the samples, the closed-form flow between them),
    the one :func:`noise_monte_carlo` runs for every seed.

    Parameters
    ----------
    scenario
        A scenario with ``sampling`` (``simulation.sample_rate`` and ``robot_mass``) and,
        optionally, ``noise``; or a scenario file path or ``"example:NAME"`` (:func:`hybrid.scenario.as_scenario`:
        anything else is a TypeError).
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

    See Also
    --------
    hybrid.sampled_stability : Whether the loop is stable in contact at its sample rate.
    hybrid.noise_monte_carlo : Many noise seeds.
    hybrid.simulate : The ideal continuous loop.

    Examples
    --------
    >>> from hybrid import load_scenario, scenario_from_dict
    >>> doc = load_scenario("example:paper_mass").to_dict()
    >>> doc["simulation"].update(sample_rate=2000.0, robot_mass=20.0, duration=0.05)
    >>> from hybrid import simulate_sampled
    >>> run = simulate_sampled(scenario_from_dict(doc))
    >>> round(run.peaks[0].force, 1)  # the ideal loop's first peak is 1688.4 N
    1696.0
    """
    scenario = as_scenario(scenario)
    max_events = check_count("max_events", max_events)
    lp = SampledLoop(scenario)
    stability = tuple(sampled_stability(scenario))
    _warn_stability(scenario, stability)
    n, ke, be, xe = lp.n, lp.ke, lp.be, lp.xe
    noise = scenario.noise.samples(n) if scenario.noise is not None else np.zeros(n)
    st = lp.initial_state()
    rec = np.empty((K.N_FIELDS, n))
    room = 2 * (K.MAX_SUBPIECES + 2)
    ch, pc = np.empty((room, K.N_CHANGE)), np.empty((room, K.N_PIECE))
    k, n_ch, n_pc = 0, 0, 0
    while True:
        status, n_ch, n_pc = K.run_block(lp.params, st, k, n, noise[k:], 1, rec, ch, n_ch, pc, n_pc, max_events,
                                         K.MODE_SIMULATE)
        if status != K.STATUS_BUFFERS_FULL:
            break
        k = int(st[K.S_INFO_K])  # resume there with twice the room
        ch = np.concatenate([ch, np.empty_like(ch)]) if len(ch) - n_ch <= K.MAX_SUBPIECES + 1 else ch
        pc = np.concatenate([pc, np.empty_like(pc)]) if len(pc) - n_pc <= K.MAX_SUBPIECES else pc
    changes = tuple((float(c[K.C_T]), int(c[K.C_K]), bool(c[K.C_BEFORE]), bool(c[K.C_AFTER]),
                     _SURFACES[int(c[K.C_SURFACE])], float(c[K.C_Y]), float(c[K.C_V])) for c in ch[:n_ch])
    if status == K.STATUS_EVENT_LIMIT:
        last = changes[-1]
        window = last[0] - changes[-min(100, len(changes))][0]
        raise EventLimitError(max_events, last[4].value, last[0], window)
    _raise_status(status, st)
    y, v, contact = float(st[K.S_Y]), float(st[K.S_V]), bool(st[K.S_CONTACT])
    f_end = ke * y + be * v if contact else 0.0
    final = State(scenario.duration, xe + y, v, f_end)
    Y, V, F, A, AM, MM, FF, U, TAU = (rec[i] for i in (K.R_Y, K.R_V, K.R_F, K.R_A, K.R_AM, K.R_M, K.R_FF, K.R_U,
                                                       K.R_TAU))
    touch = rec[K.R_CONTACT] != 0.0
    times = np.arange(n) / lp.rate
    if n_pc:
        extra = pc[:n_pc].T
        pt = np.concatenate([times, extra[K.Q_T]])
        order = np.argsort(pt, kind="stable")
        pc_ = np.concatenate([touch, extra[K.Q_CONTACT] != 0.0])[order]
        pk = np.concatenate([np.arange(n), extra[K.Q_K].astype(np.int64)])[order]
        piece_arrays = (pt[order], np.concatenate([Y, extra[K.Q_Y]])[order], np.concatenate([V, extra[K.Q_V]])[order],
                        np.concatenate([TAU, extra[K.Q_TAU]])[order], pc_, pk)
    else:
        piece_arrays = (times, Y, V, TAU, touch, np.arange(n))
    return SampledTrajectory(scenario, times, xe + Y, V, F, A, AM, MM, FF, U, TAU, touch, final, stability,
                             piece_arrays, changes, (y, v))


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
        lp = SampledLoop(self.scenario)
        table = self._peak_table
        cap = max(16, table.shape[0] // 8)
        while True:
            pk_t, pk_f = np.empty(cap), np.empty(cap)
            count = E.segment_peaks(table, lp.ke, lp.be, 0.0, pk_t, pk_f)  # the one peak finder
            if count <= cap:
                return tuple(Peak(t, f) for t, f in zip(pk_t[:count].tolist(), pk_f[:count].tolist(), strict=True))
            cap = count

    @functools.cached_property
    def _peak_table(self) -> np.ndarray:
        """The engine's segment table of the pieces (positions about the surface)."""
        lp = SampledLoop(self.scenario)
        pt, py, pv, ptau, pc, _ = self._pieces
        t1, _, _ = self._ends()
        return K.peak_table(lp.ke, lp.be, lp.mr, pt, t1, py, pv, ptau, pc.astype(np.bool_))

    def settling_time(self, band: float = 0.05) -> float:
        """The exact settling time (:func:`hybrid.kernel.table_settling_time`, the one definition):
        the last time ``|f - f(T)| > band |f(T)|``, 0 if never, NaN if ``f(T) = 0``."""
        band = check_band("band", band)
        lp = SampledLoop(self.scenario)
        return float(E.table_settling_time(self._peak_table, lp.ke, lp.be, 0.0, float(self.final.force), band))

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
        shape = t.shape
        flat = idx.ravel()
        y, v, a = K.dense(ke, be, mr, py[flat], pv[flat], ptau[flat], pc[flat], (t - pt[idx]).ravel())
        y, v, a = y.reshape(shape), v.reshape(shape), a.reshape(shape)
        f = np.where(pc[idx], ke * y + be * v, 0.0)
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
    if isinstance(seeds, Mapping | AbstractSet):  # no order, or keys that are not the seeds
        raise ScenarioError("seeds", "a non-empty sequence of integers >= 0", f"{type(seeds).__name__} {seeds!r}"[:200])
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
    """Run the sampled loop for every seed, in parallel over the seeds.

    Each seed's run is :func:`simulate_sampled` of the scenario with ``noise.seed = seed``: the
    same compiled stepper (:func:`hybrid.sampled_kernel.run_block`, called per seed by
    :func:`hybrid.sampled_kernel.run_seeds` with ``numba.prange``) on the same noise stream, so
    the same numbers, for runs that stay in contact. The samples are run in chunks of up to
    ``MC_CHUNK_BLOCKS`` blocks of ``MC_BLOCK`` samples (two chunks of noise within
    ``MC_NOISE_BYTES``): one kernel call per chunk, whose noise for all seeds (the stream of
    :meth:`AccelerometerNoise.samples`: numpy's generators fill arrays draw by draw) is drawn in
    a thread while the kernel runs the chunk before.

    Parameters
    ----------
    scenario
        With ``sampling`` and ``noise`` (whose seed is replaced by each of ``seeds``).
    seeds
        Non-empty sequence of integers >= 0.
    record_every
        Record every this many samples (>= 1); the loop runs at every sample regardless.
    progress
        Called as ``progress(done, total)`` with the samples done, once per block of
        ``MC_BLOCK`` samples (after the chunk that holds it; e.g. to drive a progress bar);
        ``None`` for none.

    Raises
    ------
    HybridModelError
        When the run starts in free motion, or a seed leaves contact (the stepper's exact
        contact change: at a sample, or inside an interval at a root of the contact guard).
    ScenarioError
        Without ``sampling`` or ``noise``, or on invalid ``seeds`` / ``record_every``.

    See Also
    --------
    hybrid.simulate_sampled : One run of the sampled loop.
    hybrid.noise_rms : The noise level of equation (49).

    Examples
    --------
    >>> from hybrid import load_scenario, scenario_from_dict
    >>> doc = load_scenario("example:paper_mass").to_dict()
    >>> doc["simulation"].update(sample_rate=2000.0, robot_mass=20.0, duration=0.05)
    >>> doc["noise"] = {"axis": "z", "bandwidth": 1.0e6, "seed": 0}
    >>> from hybrid import noise_monte_carlo
    >>> runs = noise_monte_carlo(scenario_from_dict(doc), [1, 2, 3])
    >>> runs.seeds, runs.force.shape  # one row per seed
    ((1, 2, 3), (3, 100))
    >>> bool(runs.force[:, -1].std() > 0)  # the seeds give different runs
    True
    """
    seeds = _check_seeds(seeds)
    record_every = check_count("record_every", record_every)
    if progress is not None and not callable(progress):
        raise ScenarioError("progress", "a function progress(done, total), or None", type(progress).__name__)
    lp = SampledLoop(scenario)
    if scenario.noise is None:
        raise ScenarioError("noise", "a noise table (the Monte Carlo draws one noise stream per seed)",
                            "nothing (the table is missing)")
    _warn_stability(scenario, tuple(sampled_stability(scenario)))
    n, ke, xe, kd = lp.n, lp.ke, lp.xe, lp.kd
    n_s = len(seeds)
    st = np.empty((n_s, K.N_STATE))
    st[:] = lp.initial_state()  # the same start for every seed
    n_t = (n - 1) // record_every + 1
    rec = np.empty((n_s, K.N_MC_FIELDS, n_t))
    gens = [np.random.default_rng(s) for s in seeds]
    rms = scenario.noise.rms
    # the samples of one kernel call: whole blocks, up to MC_CHUNK_BLOCKS (fewer parallel regions: numba's idle
    # threads spin between regions), as the two noise buffers fit in MC_NOISE_BYTES
    chunk = MC_BLOCK * max(1, min(MC_CHUNK_BLOCKS, MC_NOISE_BYTES // (2 * 8 * n_s * MC_BLOCK)))
    buffers = (np.empty((n_s, chunk)), np.empty((n_s, chunk)))
    starts = range(0, n, chunk)

    def draw(b: int) -> None:  # the noise of chunk b [m/s^2]: the next draws of each seed's stream
        size = min(n, starts[b] + chunk) - starts[b]
        noise = buffers[b % 2]
        for j, g in enumerate(gens):
            g.standard_normal(size, out=noise[j, :size])
            noise[j, :size] *= rms

    draw(0)
    # the next chunk's noise is drawn (numpy releases the GIL while it fills) while the kernel runs this one
    with ThreadPoolExecutor(1) as pool, K.parallel_chunksize(1):  # seeds handed out one by one: no thread idles
        for b, c_start in enumerate(starts):
            ahead = pool.submit(draw, b + 1) if b + 1 < len(starts) else None
            c_end = min(n, c_start + chunk)
            with PARALLEL_LOCK:
                K.run_seeds(lp.params, st, c_start, c_end, buffers[b % 2], record_every, rec)
            if ahead is not None:
                ahead.result()
            _check_seed_status(seeds, st)
            if progress is not None:
                for done in range(c_start + MC_BLOCK, c_end + MC_BLOCK, MC_BLOCK):
                    progress(min(done, c_end), n)
    ys, vs, fs, ms, ffs = (rec[:, i] for i in (K.R_Y, K.R_V, K.R_F, K.R_M, K.R_FF))
    total = kd + ke
    dev = ys - (ffs - kd * xe) / total if total > 0.0 else np.zeros_like(ys)
    energy = 0.5 * ms * vs * vs + 0.5 * total * dev * dev
    t = np.arange(0, n, record_every) / lp.rate
    return MonteCarlo(seeds, t, xe + ys, vs, fs, ms, ffs, energy)


def _check_seed_status(seeds: tuple[int, ...], st: np.ndarray) -> None:
    """Raise for the seed that stopped first (the earliest sample interval, then the seed order)."""
    status = st[:, K.S_STATUS]
    bad = np.flatnonzero(status != K.STATUS_OK)
    if not bad.size:
        return
    if np.any(status[bad] == K.STATUS_STARTS_FREE):
        raise HybridModelError("noise_monte_carlo: the run starts in free motion; it needs runs that stay in contact "
                               "(use simulate_sampled)")
    s = int(bad[np.argmin(st[bad, K.S_INFO_K])])  # argmin: the first of equal intervals, in seed order
    if status[s] != K.STATUS_LEFT_CONTACT:
        _raise_status(int(status[s]), st[s])
    raise HybridModelError(f"noise_monte_carlo: seed {seeds[s]} leaves contact at t = {st[s, K.S_INFO_T]:.9g} s (in "
                           f"the sample interval {int(st[s, K.S_INFO_K])}); the Monte Carlo needs runs that stay in "
                           "contact (use simulate_sampled for this seed)")
