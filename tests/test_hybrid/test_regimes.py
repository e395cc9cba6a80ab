"""Hard numerical regimes, each against an oracle (closed form or 40-digit reference)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest

from hybrid import (
    Environment,
    EventKind,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Scenario,
    half_cycle_map,
    simulate,
)

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from reference_mpmath import mass_case_event_times  # noqa: E402


def test_very_stiff_environment_with_a_tiny_mass() -> None:
    """K_e = 1e9, M_d = 1e-3 (w = 1e6 rad/s): the step response over 2000 rad matches the closed
    form, and the switched event times match the 40-digit reference."""
    K, B, M, ff = 1.0e9, 0.2, 1.0e-3, 1.0
    sc = Scenario(Impedance(M, 0.1, 0.0, ff), Environment(K, 0.1, 0.0), (), 2.0e-3)
    traj = simulate(sc)
    sigma, w = -B / (2 * M), math.sqrt(K / M - (B / (2 * M)) ** 2)
    t = np.linspace(0.0, 2.0e-3, 401)
    x_ref = ff / K * (1 - np.exp(sigma * t) * (np.cos(w * t) - sigma / w * np.sin(w * t)))
    assert np.max(np.abs(traj.sample(t)["position"] - x_ref)) < 1e-9 * ff / K
    sc = Scenario(Impedance(M, 0.1, 0.0, ff), Environment(K, 0.1, 0.0), (MassSwitching(M, 2 * M),), 4.0e-5)
    events = [e for e in simulate(sc).events if e.kind is EventKind.SWITCH]
    ref = mass_case_event_times(M, 2 * M, B, K, ff, 0.0, 0.0, 4.0e-5)
    assert len(events) == len(ref) > 10
    for e, (t_ref, surface, _) in zip(events, ref, strict=True):
        assert e.surface.value == surface
        assert abs(mp.mpf(e.t) - t_ref) < 1e-18  # relative 1e-12 of the event times ~1e-6 s


def test_exactly_critical_damping() -> None:
    """B^2 = 4 K M exactly (mu2 = 0): x = x_inf (1 - (1 + w t) e^{-w t})."""
    sc = Scenario(Impedance(1.0, 190.0, 0.0, 100.0), Environment(1.0e4, 10.0, 0.0), (), 0.1)
    traj = simulate(sc)
    assert traj.segments[0].flow.mu2 == 0.0
    t = np.linspace(0.0, 0.1, 1001)
    x_ref = 0.01 * (1 - (1 + 100 * t) * np.exp(-100 * t))
    assert np.max(np.abs(traj.sample(t)["position"] - x_ref)) < 1e-16
    assert traj.peaks == ()  # no overshoot of the force (B_e s + K_e over a double real pole, B_e small)


def test_overdamped_contact() -> None:
    """Two real roots (17): x = x_inf (1 + (s2 e^{s1 t} - s1 e^{s2 t}) / (s1 - s2))."""
    sc = Scenario(Impedance(1.0, 990.0, 0.0, 100.0), Environment(1.0e4, 10.0, 0.0), (), 0.2)
    s1, s2 = (-1000 + math.sqrt(1000**2 - 4e4)) / 2, (-1000 - math.sqrt(1000**2 - 4e4)) / 2
    t = np.linspace(0.0, 0.2, 801)
    x_ref = 0.01 * (1 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2))
    assert np.max(np.abs(simulate(sc).sample(t)["position"] - x_ref)) < 1e-15


def test_undamped_oscillation_keeps_its_energy_and_its_clock() -> None:
    """B = 0, M constant (the mass law with m_min = m_max still switches): v = 0 at k pi/w,
    a = 0 at (k + 1/2) pi/w, for a thousand seconds (fast-forward with lambda = -1), and the
    energy is conserved."""
    # start at rest half-way to the equilibrium: the motion stays clear of the surface
    sc = Scenario(Impedance(1.0, 0.0, 0.0, 1.0), Environment(1.0e2, 0.0, 0.0), (MassSwitching(1.0, 1.0),), 1000.0,
                  0.005, 0.0)
    traj = simulate(sc)
    w = 10.0
    times = np.array([e.t for e in traj.events])
    k = np.arange(1, len(times) + 1)
    assert len(times) == math.floor(1000.0 * w / (math.pi / 2))
    assert np.max(np.abs(times - k * math.pi / (2 * w))) < 1e-10  # 6366 events over 1e3 s
    s = traj.sample(np.array([999.0, 999.5]))
    energy = 0.5 * s["velocity"] ** 2 + 0.5 * 100.0 * (s["position"] - 0.01) ** 2
    assert energy == pytest.approx(0.5 * 100.0 * 0.005**2, rel=1e-9)


def test_environment_and_impedance_stiffness_with_an_offset_surface() -> None:
    """K_d != 0, x_e != 0: the final position and force are the corrected (19) and (21)."""
    Kd, Ke, xe, ff = 1.0e3, 1.0e5, 0.01, 100.0
    sc = Scenario(Impedance(1.0, 400.0, Kd, ff), Environment(Ke, 10.0, xe), (), 2.0, xe, 0.0)
    final = simulate(sc).final
    assert final.position == pytest.approx((ff + Ke * xe) / (Kd + Ke), rel=1e-12)
    assert final.force == pytest.approx(Ke * (ff - Kd * xe) / (Kd + Ke), rel=1e-9)


def test_grazing_contact_touches_without_force() -> None:
    """Free motion that reaches x_e with zero velocity (its maximum exactly on the surface):
    no force, and the motion is the free closed form, wherever rounding puts the touch."""
    Kd, ff = 100.0, -1.0  # centre x_c = ff / K_d = -0.01, start at -0.02, top exactly at 0
    sc = Scenario(Impedance(1.0, 0.0, Kd, ff), Environment(1.0e5, 10.0, 0.0), (), 1.0, -0.02, 0.0)
    traj = simulate(sc)
    t = np.linspace(0.0, 1.0, 2001)
    s = traj.sample(t)
    assert np.max(np.abs(s["position"] - (-0.01 - 0.01 * np.cos(10.0 * t)))) < 1e-12
    assert np.max(np.abs(s["force"])) < 1e-6  # at most a rounding-level touch
    for e in traj.events:  # any touch is reported at a top of the motion, with no exactness claimed
        assert abs(math.remainder(e.t - math.pi / 10, 2 * math.pi / 10)) < 1e-6


def test_switch_exactly_at_t0_on_the_acceleration_surface() -> None:
    """Start at x = x_inf (xddot = 0 exactly) moving: the mass law leaves a = 0 the way the flow
    goes (xddot < 0 with xdot > 0: m_min), and the first event is the quarter period of m_min."""
    sc = Scenario(Impedance(1.0, 0.0, 0.0, 100.0), Environment(1.0e4, 0.0, 0.0), (MassSwitching(1.0, 4.0),),
                  0.05, 0.01, 0.1)
    traj = simulate(sc)
    assert traj.segments[0].mode.mass_state == "min"
    assert traj.events[0].surface.value == "v=0"
    assert traj.events[0].t == pytest.approx(math.pi / 2 / 100.0, abs=1e-15)


@pytest.mark.parametrize("duration", [1.0e-6, 1.0e3])
def test_durations_from_a_microsecond_to_a_thousand_seconds(duration: float) -> None:
    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                  duration)
    traj = simulate(sc)
    if duration < 1e-3:
        w = math.sqrt(1.0e5 / 20.0 - (20.0 / 40.0) ** 2)  # from rest: m_max (xdot xddot > 0)
        x = 0.01 * (1 - math.exp(-0.5 * duration) * (math.cos(w * duration) + 0.5 / w * math.sin(w * duration)))
        assert traj.events == () and traj.final.position == pytest.approx(x, rel=1e-10)
    else:
        hc = half_cycle_map(10.0, 20.0, 1.0e5, 20.0)
        assert traj.final.force == pytest.approx(1000.0, rel=1e-12)
        assert abs(len(traj.events) - 2 * duration / hc.period) < 4


def test_events_closer_than_a_picosecond() -> None:
    """Unilateral contact with B_e / K_e = 1e-13 s: the separation (force = 0) precedes the
    crossing of x = x_e by ~1e-13 s; it is found at the exact root of the force, with a small
    reported error bound."""
    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 1.0e-8, 0.0, "unilateral"),
                  (FeedforwardSwitching(1000.0, 1200.0, "readjust-paper"),), 0.5)
    traj = simulate(sc)
    sep = next(e for e in traj.events if e.kind is EventKind.SEPARATION)
    assert sep.surface.value == "f=0" and sep.position > 0.0
    gap = sep.position / -sep.velocity  # time left to reach x_e at this speed
    assert 0.5e-13 < gap < 2e-13
    assert abs(1.0e5 * sep.position + 1.0e-8 * sep.velocity) < 1e-12
    assert sep.t_error_bound < 1e-15


def test_error_bounds_are_reported_and_flag_grazing() -> None:
    """Transversal crossings get bounds near the rounding of t; a grazing touch of the surface
    (x reaches x_e with xdot = 0) is reported with a large bound: exactness is not claimed."""
    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                  0.5)
    bounds = [e.t_error_bound for e in simulate(sc).events]
    assert all(0.0 < b < 1e-15 for b in bounds)
    graze = Scenario(Impedance(1.0, 0.0, 0.0, 1.0), Environment(1.0e2, 0.0, 0.0), (), 1.0)  # from rest at x_e
    touches = [e for e in simulate(graze).events if e.kind in (EventKind.CONTACT, EventKind.SEPARATION)]
    assert touches and all(e.t_error_bound > 1e-9 for e in touches)


def test_an_oscillation_below_double_precision_is_refused_not_simulated() -> None:
    """K_e = 1e308 with M_d = 10: a half period of 1e-153 s at t ~ 0.2 s cannot be resolved. It
    used to exhaust the memory listing its zeros (found by the fuzz suite's time limit)."""
    import time

    from hybrid import Environment, Impedance, Scenario, ScenarioError, simulate

    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1e308, 10.0, 0.0), (), 0.2)
    start = time.perf_counter()
    with pytest.raises(ScenarioError, match="half period"):
        simulate(sc)
    assert time.perf_counter() - start < 1.0
    simulate(Scenario(Impedance(1e-3, 0.1, 0.0, 1.0), Environment(1e9, 0.1, 0.0), (), 1e-3))  # 1e6 rad/s: fine


@pytest.mark.parametrize("stiffness,law,field", [
    (0.0, None, "environment.stiffness"),
    (1e300, None, "impedance.stiffness"),
    (0.0, (0.0, 1e300), "switching.stiffness.max"),
])
def test_an_unresolvable_oscillation_names_the_stiffness_that_makes_it(stiffness: float, law: tuple | None,
                                                                        field: str) -> None:
    """The error names the largest stiffness of sqrt((K_d + K_e) / M_d) (it named environment.stiffness
    when K_d or law (52)'s max was the one)."""
    from hybrid import Environment, Impedance, Scenario, ScenarioError, StiffnessSwitching, simulate

    laws = () if law is None else (StiffnessSwitching(*law),)
    sc = Scenario(Impedance(10.0, 10.0, stiffness, 1000.0), Environment(1e300 if field.startswith("env") else 1e5,
                                                                        10.0, 0.0), laws, 0.5)
    with pytest.raises(ScenarioError, match=rf"^{field}: expected a contact frequency .* half period"):
        simulate(sc)
