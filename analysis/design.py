"""Impedance parameters by the design rules of section 2.4, with a linear analysis per mode.

The rules (paper, section 2.4)::

    ff  = F_ref                                   # zero force error, eq. (21) with K_d = 0
    K_d = 0                                       # velocity control in free motion, eq. (23)
    B_d = F_ref / v_ref                           # the approach speed, eq. (24)
    M_d = M_crit / S,  M_crit = (B_d + B_e)^2 / (4 K_e)     # eq. (25) with K_d = 0
    M_d = min_mass                                # when K_e is unknown: "as small as possible"

Eq. (25), ``M_d < (B_d + B_e)^2 / (4 (K_d + K_e))``, makes the discriminant (18) positive:
it is the condition for an **overdamped** contact (the paper's text says "underdamped",
a slip; its own list of rules says "overdamped"). ``M_crit`` is the critically damped
mass; a safety factor ``S > 1`` keeps the contact strictly overdamped, with damping ratio
``sqrt(S)``.

Each mode is analysed with python-control: free motion, eq. (22),
``M_d s^2 + B_d s + K_d``, and contact, eq. (16), ``M_d s^2 + (B_d + B_e) s + (K_d + K_e)``.
For the contact the output is the force on the environment, ``f = K_e (x - x_e) + B_e xdot``,
for a step of the feedforward::

    f(s) / ff(s) = (B_e s + K_e) / (M_d s^2 + (B_d + B_e) s + (K_d + K_e))

whose zero ``-K_e / B_e`` can make even an overdamped contact overshoot (when it lies
to the right of the slow pole, possible only when ``B_e > B_d``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from enum import StrEnum
from numbers import Real
from typing import Any

import control
import numpy as np

from hybrid import Environment, Impedance, Scenario, ScenarioError

__all__ = [
    "Damping",
    "Design",
    "MassRule",
    "ModeAnalysis",
    "Phase",
    "StepResponse",
    "analyse_contact",
    "analyse_free",
    "select_parameters",
    "APPROACH_DISTANCE",
]

APPROACH_DISTANCE = 0.02
"""Default distance [m] between the start of the run and the surface (at least; see
:meth:`Design.to_scenario`)."""

_GRID_MIN, _GRID_MAX = 4_001, 100_001  # points of the uniform time grid of a response


class Phase(StrEnum):
    """The phase of a mode: free motion, eq. (22), or contact, eq. (16)."""

    FREE = "free motion"
    CONTACT = "contact"


class Damping(StrEnum):
    """The sign of the discriminant (18) of the characteristic polynomial."""

    OVERDAMPED = "overdamped"  # (18) > 0: real distinct poles
    CRITICAL = "critically damped"  # (18) = 0: a double real pole
    UNDERDAMPED = "underdamped"  # (18) < 0: complex conjugate poles


class MassRule(StrEnum):
    """How M_d was chosen."""

    EQ25 = "eq. (25) / safety factor"
    MIN_MASS = "min_mass"


@dataclass(frozen=True)
class StepResponse:
    """The response of one output to a step of the feedforward ``ff`` (python-control ``step_info``).

    Attributes
    ----------
    output, unit
        ``"velocity"`` [m/s] (free motion) or ``"force"`` [N] on the environment (contact).
    initial_velocity
        xdot(0) [m/s], from ``x = x_e`` (contact) or from rest (free motion).
    feedforward
        The step height ff [N].
    final_value
        ``dcgain * ff``: ff / B_d in free motion (eq. 23), ff in contact with K_d = 0 (eq. 21).
    steady_state_ratio
        ``final_value / ff`` (the DC gain).
    overshoot
        Percent above ``final_value`` (0 for a response that never exceeds it).
    peak
        The largest value on the computed horizon.
    peak_time
        Time of the overshoot peak [s]; ``None`` when there is no overshoot.
    settling_time, rise_time
        2 % settling time and 10-90 % rise time [s].
    horizon
        End of the uniform time grid the figures were computed on [s].
    """

    output: str
    unit: str
    initial_velocity: float
    feedforward: float
    final_value: float
    steady_state_ratio: float
    overshoot: float
    peak: float
    peak_time: float | None
    settling_time: float
    rise_time: float
    horizon: float

    def to_dict(self) -> dict[str, Any]:
        """Every field as JSON."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class ModeAnalysis:
    """Linear analysis of one mode: ``mass s^2 + damping s + stiffness`` and its step response.

    Attributes
    ----------
    phase, equation
        Free motion, eq. (22), or contact, eq. (16).
    mass, damping, stiffness
        Coefficients of the characteristic polynomial: (M_d, B_d, K_d) or (M_d, B_d + B_e, K_d + K_e).
    numerator, denominator
        The transfer function of :attr:`step` (``control.tf`` coefficients, highest power first).
    poles
        ``control.poles`` of the characteristic polynomial, slowest first (roots (17)).
    discriminant
        ``damping^2 - 4 stiffness mass``, eq. (18).
    regime
        From the sign of (18).
    damping_ratio, natural_frequency
        ``damping / (2 sqrt(stiffness mass))`` (``inf`` when stiffness = 0) and ``sqrt(stiffness / mass)``.
    pole_damping_ratios, pole_frequencies
        ``control.damp`` per pole (``nan`` for a pole at 0; 1 for every real pole).
    time_constants
        ``-1 / Re(p)`` of the poles with ``Re(p) < 0``, largest first [s].
    step
        Response to a step of ff: velocity from rest (free) or force from rest at the surface (contact).
    impact
        Contact only: force for the step of ff with the impact at ``initial_velocity = v_ref``
        (the end of the free approach); ``None`` for free motion.
    """

    phase: Phase
    equation: str
    mass: float
    damping: float
    stiffness: float
    numerator: tuple[float, ...]
    denominator: tuple[float, ...]
    poles: tuple[complex, ...]
    discriminant: float
    regime: Damping
    damping_ratio: float
    natural_frequency: float
    pole_damping_ratios: tuple[float, ...]
    pole_frequencies: tuple[float, ...]
    time_constants: tuple[float, ...]
    step: StepResponse
    impact: StepResponse | None = None

    @property
    def overdamped(self) -> bool:
        """Real distinct poles, (18) > 0."""
        return self.regime is Damping.OVERDAMPED

    def to_dict(self) -> dict[str, Any]:
        """The analysis as JSON: poles as ``[re, im]`` pairs, non-finite damping ratios as ``None``."""
        return {
            "phase": self.phase.value, "equation": self.equation,
            "polynomial": {"mass": self.mass, "damping": self.damping, "stiffness": self.stiffness},
            "transfer_function": {"numerator": list(self.numerator), "denominator": list(self.denominator)},
            "poles": [[p.real, p.imag] for p in self.poles],
            "discriminant": self.discriminant, "regime": self.regime.value, "overdamped": self.overdamped,
            "damping_ratio": _finite(self.damping_ratio), "natural_frequency": self.natural_frequency,
            "pole_damping_ratios": [_finite(z) for z in self.pole_damping_ratios],
            "pole_frequencies": list(self.pole_frequencies), "time_constants": list(self.time_constants),
            "step": self.step.to_dict(), "impact": None if self.impact is None else self.impact.to_dict(),
        }


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _number(name: str, value: object, *, expected: str = "a finite number > 0", minimum: float = 0.0,
            strict: bool = True) -> float:
    """``value`` as a float ``> minimum`` (``>=`` if not ``strict``), or a one-line :class:`ScenarioError`."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ScenarioError(name, expected, f"{type(value).__name__} {value!r}"[:200])
    x = float(value)
    if not math.isfinite(x) or not (x > minimum if strict else x >= minimum):
        raise ScenarioError(name, expected, x)
    return x


# -- the analysis of one mode ---------------------------------------------------------------------------


def _grid(poles: np.ndarray) -> np.ndarray:
    """A uniform grid over 12 slowest time constants, with 20 points per fastest one."""
    moving = poles[np.abs(poles) > 0.0]
    horizon = 12.0 / float(np.min(-moving.real))
    n = int(np.clip(math.ceil(horizon * 20.0 * float(np.max(np.abs(moving)))) + 1, _GRID_MIN, _GRID_MAX))
    return np.linspace(0.0, horizon, n)


def _response(info: dict[str, float], *, output: str, unit: str, v0: float, ff: float, final: float,
              horizon: float) -> StepResponse:
    overshoot = float(info["Overshoot"])
    return StepResponse(output, unit, v0, ff, final, final / ff, overshoot, float(info["Peak"]),
                        float(info["PeakTime"]) if overshoot > 0.0 else None,
                        float(info["SettlingTime"]), float(info["RiseTime"]), horizon)


def _characteristic(mass: float, damping: float, stiffness: float) -> dict[str, Any]:
    char = control.tf([1.0], [mass, damping, stiffness])
    poles = np.asarray(control.poles(char), dtype=complex)
    poles = tuple(complex(p) for p in poles[np.lexsort((-poles.imag, -poles.real))])  # slowest first
    with np.errstate(invalid="ignore", divide="ignore"):  # zeta = 0/0 for a pole at 0
        wn, zeta, damp_poles = control.damp(char, doprint=False)
    damp_poles = np.asarray(damp_poles, dtype=complex)
    order = np.lexsort((-damp_poles.imag, -damp_poles.real))
    disc = damping**2 - 4.0 * stiffness * mass  # (18)
    regime = Damping.OVERDAMPED if disc > 0.0 else Damping.CRITICAL if disc == 0.0 else Damping.UNDERDAMPED
    return {
        "mass": mass, "damping": damping, "stiffness": stiffness, "poles": poles,
        "discriminant": disc, "regime": regime,
        "damping_ratio": damping / (2.0 * math.sqrt(stiffness * mass)) if stiffness > 0.0 else math.inf,
        "natural_frequency": math.sqrt(stiffness / mass),
        "pole_damping_ratios": tuple(float(z) for z in np.asarray(zeta)[order]),
        "pole_frequencies": tuple(float(w) for w in np.asarray(wn)[order]),
        "time_constants": tuple(sorted((-1.0 / p.real for p in poles if p.real < 0.0), reverse=True)),
    }


def analyse_free(mass: float, damping: float, feedforward: float) -> ModeAnalysis:
    """Free motion, eq. (22) with K_d = 0: ``ff = M_d xddot + B_d xdot``.

    The velocity for a step of ff from rest is ``v(s) / ff(s) = 1 / (M_d s + B_d)``: it tends to
    ``ff / B_d`` (eq. 23), which is v_ref by eq. (24), with the time constant ``M_d / B_d``.

    Parameters
    ----------
    mass, damping
        M_d > 0 [kg], B_d > 0 [N s/m].
    feedforward
        ff > 0 [N].
    """
    mass = _number("mass", mass)
    damping = _number("damping", damping)
    feedforward = _number("feedforward", feedforward)
    char = _characteristic(mass, damping, 0.0)
    velocity = control.tf([1.0], [mass, damping])
    T = _grid(np.asarray(control.poles(velocity), dtype=complex))
    final = float(control.dcgain(velocity)) * feedforward
    info = control.step_info(velocity * feedforward, timepts=T)
    step = _response(info, output="velocity", unit="m/s", v0=0.0, ff=feedforward, final=final, horizon=T[-1])
    return ModeAnalysis(Phase.FREE, "(22)", numerator=tuple(velocity.num[0][0].tolist()),
                        denominator=tuple(velocity.den[0][0].tolist()), step=step, **char)


def analyse_contact(mass: float, damping: float, env_stiffness: float, env_damping: float, feedforward: float,
                    *, impact_velocity: float = 0.0) -> ModeAnalysis:
    """Contact, eq. (16) with K_d = 0: ``ff + K_e x_e = M_d xddot + (B_d + B_e) xdot + K_e x``.

    The force on the environment for a step of ff from rest at the surface is
    ``f(s) / ff(s) = (B_e s + K_e) / (M_d s^2 + (B_d + B_e) s + K_e)``; its steady state is
    ``ff`` whatever the environment (eq. 21 with K_d = 0). The same step with the impact at
    ``impact_velocity`` (the end of the free approach) is :attr:`ModeAnalysis.impact`.

    Parameters
    ----------
    mass, damping
        M_d > 0 [kg], B_d > 0 [N s/m].
    env_stiffness, env_damping
        K_e > 0 [N/m], B_e >= 0 [N s/m].
    feedforward
        ff > 0 [N].
    impact_velocity
        xdot at the impact [m/s], >= 0.
    """
    mass = _number("mass", mass)
    damping = _number("damping", damping)
    K_e = _number("env_stiffness", env_stiffness)
    B_e = _number("env_damping", env_damping, expected="a finite number >= 0", strict=False)
    feedforward = _number("feedforward", feedforward)
    v0 = _number("impact_velocity", impact_velocity, expected="a finite number >= 0", strict=False)
    c = damping + B_e  # eq. (16)
    char = _characteristic(mass, c, K_e)
    force = control.tf([B_e, K_e], [mass, c, K_e])
    gain = float(control.dcgain(force))
    final = gain * feedforward
    # the same transfer function in the state (x - x_e, xdot): starts from the impact velocity, and
    # spares scipy's tf -> ss conversion (which warns on a tiny B_e)
    plant = control.ss([[0.0, 1.0], [-K_e / mass, -c / mass]], [[0.0], [1.0 / mass]], [[K_e, B_e]], [[0.0]])
    T = _grid(np.asarray(char["poles"]))
    step = _response(control.step_info(plant * feedforward, timepts=T), output="force", unit="N", v0=0.0,
                     ff=feedforward, final=final, horizon=T[-1])
    out = control.forced_response(plant, T, U=np.full(T.shape, feedforward), X0=[0.0, v0])
    info = control.step_info(np.asarray(out.outputs).ravel(), T, final_output=final)
    impact = _response(info, output="force", unit="N", v0=v0, ff=feedforward, final=final, horizon=T[-1])
    return ModeAnalysis(Phase.CONTACT, "(16)", numerator=tuple(force.num[0][0].tolist()),
                        denominator=tuple(force.den[0][0].tolist()), step=step, impact=impact, **char)


def _round_up(x: float) -> float:
    """``x > 0`` rounded up to three significant digits (a readable duration)."""
    q = 10.0 ** (math.floor(math.log10(x)) - 2)
    return float(f"{math.ceil(x / q) * q:.3g}")


# -- the design --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Design:
    """Impedance parameters chosen by :func:`select_parameters`, with the analysis of each mode.

    Attributes
    ----------
    force_ref, velocity_ref, env_stiffness, env_damping, safety_factor, min_mass
        The inputs (``env_stiffness`` and ``min_mass`` may be ``None``).
    feedforward, stiffness, damping, mass
        ff = F_ref, K_d = 0, B_d = F_ref / v_ref (eq. 24), M_d.
    critical_mass
        ``(B_d + B_e)^2 / (4 K_e)``, the largest mass of an overdamped contact (eq. 25); ``None``
        when K_e is unknown.
    mass_rule
        How M_d was chosen.
    free, contact
        The analysis of free motion and of the contact (``None`` when K_e is unknown).
    """

    force_ref: float
    velocity_ref: float
    env_stiffness: float | None
    env_damping: float
    safety_factor: float
    min_mass: float | None
    feedforward: float
    stiffness: float
    damping: float
    mass: float
    critical_mass: float | None
    mass_rule: MassRule
    free: ModeAnalysis
    contact: ModeAnalysis | None

    @property
    def impedance(self) -> Impedance:
        """The impedance (11) with these parameters."""
        return Impedance(self.mass, self.damping, self.stiffness, self.feedforward)

    def to_dict(self) -> dict[str, Any]:
        """The design as a JSON-able dict (strict JSON: no inf or nan)."""
        return {
            "inputs": {"force_ref": self.force_ref, "velocity_ref": self.velocity_ref,
                       "env_stiffness": self.env_stiffness, "env_damping": self.env_damping,
                       "safety_factor": self.safety_factor, "min_mass": self.min_mass},
            "impedance": {"mass": self.mass, "damping": self.damping, "stiffness": self.stiffness,
                          "feedforward": self.feedforward},
            "rules": {"feedforward": "ff = F_ref (eq. 21, K_d = 0)", "stiffness": "K_d = 0 (eq. 23)",
                      "damping": "B_d = F_ref / v_ref (eq. 24)", "mass": self.mass_rule.value},
            "critical_mass": self.critical_mass,
            "modes": {"free": self.free.to_dict(), "contact": None if self.contact is None else self.contact.to_dict()},
        }

    def _run(self, env_stiffness: float | None, env_damping: float | None, surface: float, contact: str,
             duration: float | None, initial_position: float | None) -> tuple[Environment, float, float]:
        if env_stiffness is None:
            env_stiffness = self.env_stiffness
            if env_stiffness is None:
                raise ScenarioError("env_stiffness", "a value to build a scenario (the design was made without "
                                    "K_e)", "nothing")
        K_e = _number("env_stiffness", env_stiffness)
        B_e = self.env_damping if env_damping is None else env_damping
        B_e = _number("env_damping", B_e, expected="a finite number >= 0", strict=False)
        env = Environment(K_e, B_e, surface, contact)  # validates surface and contact
        if initial_position is None:
            distance = max(APPROACH_DISTANCE, 20.0 * self.velocity_ref * self.mass / self.damping)
            initial_position = env.surface - distance
        x0 = _number("initial_position", initial_position, expected="a finite number", minimum=-math.inf)
        if duration is None:
            same = (K_e, B_e) == (self.env_stiffness, self.env_damping) and self.contact is not None
            mode = self.contact if same else analyse_contact(self.mass, self.damping, K_e, B_e, self.feedforward,
                                                             impact_velocity=self.velocity_ref)
            assert mode is not None and mode.impact is not None
            settling = max(mode.step.settling_time, mode.impact.settling_time)
            duration = _round_up(3.0 * max(env.surface - x0, 0.0) / self.velocity_ref + 10.0 * settling)
        return env, x0, duration

    def to_scenario(self, *, env_stiffness: float | None = None, env_damping: float | None = None,
                    surface: float = 0.0, contact: str = "unilateral", duration: float | None = None,
                    initial_position: float | None = None, initial_velocity: float = 0.0) -> Scenario:
        """The full task as a scenario: free approach at rest from ``initial_position``, impact, force regulation.

        Parameters
        ----------
        env_stiffness, env_damping
            The environment of the run; default: the design's. Required when the design was
            made without K_e.
        surface
            x_e [m].
        contact
            ``"unilateral"`` (default: the environment can only push) or ``"linear"``.
        duration
            Default ``3 d / v_ref + 10 T_s``: three times the approach at v_ref over the
            distance ``d = surface - initial_position``, then ten 2 % settling times ``T_s`` of
            the contact force (the larger of the step from rest and the impact at v_ref),
            rounded up to three significant digits.
        initial_position
            Default ``surface - max(2 cm, 20 v_ref M_d / B_d)``: 2 cm before the surface, or
            farther when the free time constant ``M_d / B_d`` is long, so that the velocity
            is v_ref to ``exp(-20)`` at the impact.
        initial_velocity
            xdot(0) [m/s]; default at rest.

        Raises
        ------
        hybrid.ScenarioError
            No K_e (neither in the design nor given), or an invalid value.
        """
        env, x0, T = self._run(env_stiffness, env_damping, surface, contact, duration, initial_position)
        return Scenario(self.impedance, env, (), T, x0, initial_velocity)

    def to_toml(self, **run: Any) -> str:
        """The scenario of :meth:`to_scenario` (same keywords) as TOML text, with the design as comments.

        :func:`hybrid.load_scenario` reads it back to an equal :class:`~hybrid.Scenario`.
        """
        sc = self.to_scenario(**run)
        data = sc.to_dict()
        env = sc.environment
        lines = [
            f"# impswitch design: the rules of section 2.4 for F_ref = {self.force_ref!r} N, "
            f"v_ref = {self.velocity_ref!r} m/s",
            f"#   ff = F_ref = {self.feedforward!r} N, K_d = 0 (eq. 21: the force reaches F_ref for any K_e)",
            f"#   B_d = F_ref / v_ref = {self.damping!r} N s/m (eq. 24)",
        ]
        if self.mass_rule is MassRule.EQ25:
            lines.append(f"#   M_d = M_crit / {self.safety_factor!r} = {self.mass!r} kg, "
                         f"M_crit = (B_d + B_e)^2 / (4 K_e) = {self.critical_mass!r} kg (eq. 25: overdamped contact)")
        else:
            lines.append(f"#   M_d = min_mass = {self.mass!r} kg (K_e unknown: as small as allowed)")
        if (env.stiffness, env.damping) != (self.env_stiffness, self.env_damping):
            lines.append(f"# run against K_e = {env.stiffness!r} N/m, B_e = {env.damping!r} N s/m")
        lines.append(f"# run: from x = {sc.initial_position!r} m at xdot = {sc.initial_velocity!r} m/s, "
                     f"surface at {env.surface!r} m, {sc.duration!r} s")
        for table, values in data.items():
            lines.append(f"[{table}]")
            lines += [f"{key} = {toml_value(value)}" for key, value in values.items() if value is not None]
        return "\n".join(lines) + "\n"


def toml_value(value: object) -> str:
    """A TOML literal of a bool, string, int or float (a float's ``repr`` round-trips exactly through
    :mod:`tomllib`)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    raise TypeError(f"no TOML literal for {type(value).__name__}")


def select_parameters(force_ref: float, velocity_ref: float, *, env_stiffness: float | None = None,
                      env_damping: float = 0.0, safety_factor: float = 2.0, min_mass: float | None = None) -> Design:
    """Impedance parameters by the rules of section 2.4, and the linear analysis of each mode.

    ``ff = F_ref``, ``K_d = 0``, ``B_d = F_ref / v_ref`` (eq. 24) and

    - K_e known: ``M_d = M_crit / safety_factor`` with ``M_crit = (B_d + B_e)^2 / (4 K_e)``
      (eq. 25 with K_d = 0). ``M_crit`` is the critically damped mass; below it the contact
      is **overdamped** (eq. 25 is the overdamping condition), and with ``safety_factor > 1``
      strictly so, with damping ratio ``sqrt(safety_factor)``. If ``min_mass`` is also given
      it must not exceed ``M_d``.
    - K_e unknown: ``M_d = min_mass`` ("as small as possible"), which is then required.

    Parameters
    ----------
    force_ref
        F_ref > 0 [N], the force to hold on the environment.
    velocity_ref
        v_ref > 0 [m/s], the approach speed towards the surface (positive into the environment).
    env_stiffness
        K_e > 0 [N/m], or ``None`` if unknown.
    env_damping
        B_e >= 0 [N s/m]. ``B_e = 0`` when unknown is the conservative choice: it gives the
        smallest M_crit.
    safety_factor
        S > 1: ``M_d = M_crit / S``.
    min_mass
        The smallest M_d > 0 [kg] the controller allows.

    Returns
    -------
    Design

    Raises
    ------
    hybrid.ScenarioError
        (a ``ValueError``) naming the argument, what was expected and what was given.
    """
    F = _number("force_ref", force_ref)
    v = _number("velocity_ref", velocity_ref, expected="a finite number > 0 (the approach speed; "
                "B_d = F_ref / v_ref must be > 0, eq. 24)")
    K_e = None if env_stiffness is None else _number("env_stiffness", env_stiffness,
                                                     expected="a finite number > 0, or None if unknown")
    B_e = _number("env_damping", env_damping, expected="a finite number >= 0", strict=False)
    S = _number("safety_factor", safety_factor, expected="a finite number > 1", minimum=1.0)
    m_min = None if min_mass is None else _number("min_mass", min_mass, expected="a finite number > 0, or None")
    B_d = F / v  # (24)
    if not (math.isfinite(B_d) and B_d > 0.0):
        raise ScenarioError("force_ref", "force_ref / velocity_ref (= B_d, eq. 24) to be a finite number > 0",
                            f"{F:g} / {v:g} = {B_d:g}", "choose values of ordinary size")
    if K_e is None:
        if m_min is None:
            raise ScenarioError("min_mass", "a value when env_stiffness is unknown (the smallest admissible M_d, "
                                "section 2.4)", "nothing")
        M_crit, M_d, rule = None, m_min, MassRule.MIN_MASS
    else:
        M_crit = (B_d + B_e) ** 2 / (4.0 * K_e)  # (25) with K_d = 0
        M_d, rule = M_crit / S, MassRule.EQ25
        if m_min is not None and m_min > M_d:
            raise ScenarioError("min_mass", f"a value <= M_crit / safety_factor = {M_d:.6g} kg (eq. 25)", m_min,
                                f"lower safety_factor to at most {M_crit / m_min:.6g} or min_mass")
    rates = [] if M_d <= 0.0 else [B_d / M_d, F / M_d] + ([] if K_e is None else [(B_d + B_e) / M_d, K_e / M_d])
    if not (M_d > 0.0 and all(math.isfinite(r) for r in rates)):
        raise ScenarioError("env_stiffness" if K_e is not None else "min_mass",
                            f"values that give a finite model: M_d = {M_d:g} kg (eq. 25) with B_d = {B_d:g} N s/m "
                            "makes B/M_d, K_e/M_d or F/M_d overflow or M_d vanish", K_e if K_e is not None else m_min,
                            "choose values of ordinary size")
    free = analyse_free(M_d, B_d, F)
    contact = None if K_e is None else analyse_contact(M_d, B_d, K_e, B_e, F, impact_velocity=v)
    return Design(F, v, K_e, B_e, S, m_min, F, 0.0, B_d, M_d, M_crit, rule, free, contact)
