"""The paper's studies, computed with the exact engine and the closed forms.

Each function returns plain data (numbers and arrays) that :mod:`analysis.figures` plots
and :mod:`analysis.report` tabulates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from hybrid import (
    Environment,
    EventKind,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Scenario,
    Trajectory,
    simulate,
)

__all__ = [
    "PAPER_IMPEDANCE",
    "PAPER_ENVIRONMENT",
    "paper_case",
    "RunSummary",
    "summarize",
    "ReboundRow",
    "rebound_study",
    "quadrant_switching_portrait",
    "ellipse",
]

PAPER_IMPEDANCE = Impedance(10.0, 10.0, 0.0, 1000.0)  # section 3.2.1
PAPER_ENVIRONMENT = Environment(1.0e5, 10.0, 0.0)


def paper_case(*laws, duration: float = 0.5, x0: float = 0.0, v0: float = 0.0,
               impedance: Impedance = PAPER_IMPEDANCE) -> Scenario:
    """The paper's set with the given switching laws, impact at t = 0 from rest at the surface."""
    return Scenario(impedance, PAPER_ENVIRONMENT, tuple(laws), duration, x0, v0)


@dataclass(frozen=True)
class RunSummary:
    """Figures of one run: first and largest force peak, settling, sliding, final force."""

    first_peak: float | None
    first_peak_t: float | None
    max_force: float
    settling_time: float | None
    sliding_t: float | None
    sliding_force: float | None
    final_force: float
    events: int


def summarize(traj: Trajectory, *, band: float = 0.05, points: int = 20001) -> RunSummary:
    """Summary of ``traj``.

    ``settling_time`` is the exact settling time of :meth:`hybrid.Trajectory.settling_time` (the
    one definition, :func:`hybrid.kernel.settling_time`, shared with ``impswitch sweep``): the last
    time the force is outside ``band`` (relative) of its final value, 0 if never; ``None`` when the
    final force is 0. ``points`` samples the force only for ``max_force`` of a run without peaks.
    """
    settle = float(traj.settling_time(band))
    settling = None if math.isnan(settle) else settle
    final = traj.final.force
    first = traj.peaks[0] if traj.peaks else None
    if traj.peaks:
        peak_max = max(p.force for p in traj.peaks)
    else:
        peak_max = float(np.max(traj.sample(np.linspace(0.0, traj.scenario.duration, points))["force"]))
    s = traj.sliding
    return RunSummary(first.force if first else None, first.t if first else None, peak_max, settling,
                      s.t if s else None, s.force if s else None, final, len(traj.events))


@dataclass(frozen=True)
class ReboundRow:
    """One rebound (section 4): simulated and closed-form impact velocity and times."""

    label: str
    parameter: float
    impact_velocity_sim: float
    impact_velocity_closed: float
    return_time_sim: float
    return_time_closed: float
    stop_time_sim: float
    small_damping_velocity: float
    trajectory: Trajectory


def _closed_form(kind: str, m1: float, ff1: float, m2: float, ff2: float, v0: float,
                 B: float) -> tuple[float, float, float, float]:
    """``(t_stop, t_total, v_impact, v_small_damping)`` from :mod:`proofs.symbolic.rebound` (50 digits)."""
    import sympy as sp

    from proofs import rebound
    from proofs.symbolic import symbols as S

    r = rebound(sp.Rational(m1), sp.Rational(ff1), sp.Rational(m2), sp.Rational(ff2))
    subs = {S.B_d: sp.Rational(B), S.v0: sp.Rational(v0)}
    t1 = float(r.t_stop.subs(subs).evalf(50))
    t2 = float(r.t_return.subs(subs).evalf(50))
    v = float(r.impact_velocity.subs(subs).evalf(50))
    v_small = float(r.small_damping_velocity.subs(subs).evalf(50))
    return t1, t1 + t2, v, v_small


def rebound_study(kind: str, values: tuple[float, ...], *, v0: float = 0.1, m_fixed: float = 10.0,
                  ff_fixed: float = 1000.0) -> list[ReboundRow]:
    """Figs. 14-17: the robot leaves the surface at ``-v0`` in free motion (eq. 70).

    Parameters
    ----------
    kind
        ``"m_max"`` (Fig. 14, ``m_min = m_fixed``), ``"m_min"`` (Fig. 15, ``m_max = m_fixed``),
        ``"ff_min"`` (Fig. 16, ``ff_max = ff_fixed``) or ``"ff_max"`` (Fig. 17, ``ff_min = ff_fixed``).
    values
        The values of the varied parameter.
    """
    B = PAPER_IMPEDANCE.damping
    rows = []
    for value in values:
        if kind == "m_max":
            law, m1, m2, ff1, ff2 = MassSwitching(m_fixed, value), m_fixed, value, ff_fixed, ff_fixed
        elif kind == "m_min":
            law, m1, m2, ff1, ff2 = MassSwitching(value, m_fixed), value, m_fixed, ff_fixed, ff_fixed
        elif kind == "ff_min":
            law, m1, m2, ff1, ff2 = FeedforwardSwitching(value, ff_fixed), m_fixed, m_fixed, ff_fixed, value
        elif kind == "ff_max":
            law, m1, m2, ff1, ff2 = FeedforwardSwitching(ff_fixed, value), m_fixed, m_fixed, value, ff_fixed
        else:
            raise ValueError(f"kind: expected m_max, m_min, ff_min or ff_max, got {kind!r}")
        t1, t_total, v_closed, v_small = _closed_form(kind, m1, ff1, m2, ff2, v0, B)
        imp = Impedance(m_fixed, B, 0.0, ff_fixed)
        sc = Scenario(imp, PAPER_ENVIRONMENT, (law,), 1.5 * t_total, 0.0, -v0)
        traj = simulate(sc)
        hit = next(e for e in traj.events if e.kind is EventKind.CONTACT)
        stop = next(e for e in traj.events if e.surface.value == "v=0")
        rows.append(ReboundRow(kind, value, hit.velocity, v_closed, hit.t, t_total, stop.t, v_small, traj))
    return rows


def ellipse(energy: float, k: float, m: float, points: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (26)-(30): the level set ``k x^2/2 + m xdot^2/2 = E`` (semi-axes (28), (30))."""
    th = np.linspace(0.0, 2 * np.pi, points)
    return math.sqrt(2 * energy / k) * np.cos(th), math.sqrt(2 * energy / m) * np.sin(th)


def quadrant_switching_portrait(k_hi: float, k_lo: float, m_hi: float, m_lo: float, x0: float, v0: float,
                                quarters: int = 12) -> tuple[np.ndarray, np.ndarray, list[tuple[float, float]]]:
    """Fig. 4: the undamped oscillator with high mass and low stiffness in the even quadrants
    (returning, ``x xdot < 0``) and the opposite in the odd ones, from ``(x0, v0)``.

    Each quarter is an arc of the ellipse of that quadrant's ``(k, m)`` through the state on
    the axis it starts from (the energy of that mode is conserved within the quadrant).
    Returns the path and the axis crossings.
    """
    xs, vs, crossings = [], [], [(x0, v0)]
    x, v = x0, v0
    th = np.linspace(0.0, np.pi / 2, 100)
    for _ in range(quarters):
        if x == 0.0:  # on the velocity axis, entering the quadrant where x has the sign of v
            k, m = (k_hi, m_lo)  # odd quadrant: moving away
            a = abs(v) * math.sqrt(m / k)
            sx, sv = math.copysign(1.0, v), math.copysign(1.0, v)
            xs.append(sx * a * np.sin(th))
            vs.append(sv * abs(v) * np.cos(th))
            x, v = sx * a, 0.0
        else:  # on the position axis, returning
            k, m = (k_lo, m_hi)
            b = abs(x) * math.sqrt(k / m)
            sx = math.copysign(1.0, x)
            xs.append(sx * abs(x) * np.cos(th))
            vs.append(-sx * b * np.sin(th))
            x, v = 0.0, -sx * b
        crossings.append((x, v))
    return np.concatenate(xs), np.concatenate(vs), crossings


def with_duration(sc: Scenario, duration: float) -> Scenario:
    """``sc`` with another duration."""
    return replace(sc, duration=duration)
