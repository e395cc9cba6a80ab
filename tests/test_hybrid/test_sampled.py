"""The sampled-data loop: convergence to the ideal impedance, stability, exact contact events, schema."""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import edited
from scipy.linalg import expm
from scipy.optimize import brentq

from hybrid import (
    AccelerometerNoise,
    Environment,
    EventKind,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    SampledDataWarning,
    SampledTrajectory,
    Sampling,
    Scenario,
    ScenarioError,
    Stability,
    StiffnessSwitching,
    Surface,
    load_scenario,
    sampled_stability,
    scenario_from_dict,
    simulate,
    simulate_sampled,
)

KE, BE, MR = 1.0e5, 10.0, 10.0


def paper(*laws, mass: float = 10.0, duration: float = 0.2, rate: float | None = None, robot_mass: float = MR,
          x0: float = 0.0, v0: float = 0.0, ff: float = 1000.0, contact: str = "linear") -> Scenario:
    """The paper's set (section 3.2.1): B_d = 10, K_d = 0, K_e = 1e5, B_e = 10, x_e = 0."""
    sampling = None if rate is None else Sampling(rate, robot_mass)
    return Scenario(Impedance(mass, 10.0, 0.0, ff), Environment(KE, BE, 0.0, contact), tuple(laws), duration, x0, v0,
                    sampling=sampling)


def _quiet(sc: Scenario) -> SampledTrajectory:
    with warnings.catch_warnings():
        warnings.simplefilter("error", SampledDataWarning)
        return simulate_sampled(sc)


def _plant_step(y: float, v: float, tau: float, t: float) -> tuple[float, float]:
    """Independent oracle: m_r yddot = tau - K_e y - B_e ydot over t (exponential of the augmented matrix)."""
    m = np.array([[0.0, 1.0, 0.0], [-KE / MR, -BE / MR, tau / MR], [0.0, 0.0, 0.0]]) * t
    z = expm(m) @ np.array([y, v, 1.0])
    return float(z[0]), float(z[1])


# -- (a), (b): convergence to the ideal impedance ---------------------------------------------------
def test_force_converges_to_the_ideal_model_like_the_sample_period() -> None:
    """Mass case 10/20 of the paper, robot_mass = 10, 0.2 s: max force error vs the exact hybrid run."""
    ideal = simulate(paper(MassSwitching(10.0, 20.0)))
    peak = max(p.force for p in ideal.peaks)
    errors = []
    for rate in (1e4, 1e5, 1e6):
        traj = _quiet(paper(MassSwitching(10.0, 20.0), rate=rate))
        errors.append(float(np.max(np.abs(traj.forces - ideal.sample(traj.sample_times)["force"]))))
    assert errors[0] > errors[1] > errors[2]
    for coarse, fine in zip(errors, errors[1:], strict=False):
        assert 5.0 < coarse / fine < 20.0  # O(T_s): a factor 10 per decade
    assert errors[2] < 0.01 * peak


@pytest.mark.parametrize("mass", [10.0, 20.0, 5.0])
def test_without_switching_the_force_peaks_are_the_exact_continuous_ones(mass: float) -> None:
    """Every force peak over 0.2 s: within 3e-4 (relative) and 2 us at 1 MHz, converging like T_s
    (with M_d = m_r the force compensation cancels and only the sampled damping differs: ~1e-8)."""
    ideal = simulate(paper(mass=mass)).peaks
    worst = {}
    for rate in (1e5, 1e6):
        sampled = _quiet(paper(mass=mass, rate=rate)).peaks
        assert len(sampled) == len(ideal) >= 2
        worst[rate] = max(abs(s.force - i.force) / i.force for s, i in zip(sampled, ideal, strict=True))
        assert all(abs(s.t - i.t) < 2e-6 * 1e6 / rate for s, i in zip(sampled, ideal, strict=True))
    assert worst[1e6] < 3e-4 and 5.0 < worst[1e5] / worst[1e6] < 20.0
    if mass == MR:
        assert worst[1e6] < 1e-7


def test_switch_events_follow_the_ideal_ones_at_the_samples() -> None:
    rate = 1e5
    ideal = [e for e in simulate(paper(MassSwitching(10.0, 20.0))).events if e.kind is EventKind.SWITCH]
    traj = _quiet(paper(MassSwitching(10.0, 20.0), rate=rate))
    switches = [e for e in traj.events if e.kind is EventKind.SWITCH]
    first = switches[0]  # M_0 = m_min; the first sample with v a > 0 selects m_max
    assert first.t == pytest.approx(1.0 / rate) and (first.mode_before.mass, first.mode_after.mass) == (10.0, 20.0)
    assert len(switches[1:]) == len(ideal) >= 8
    for s, i in zip(switches[1:], ideal, strict=True):
        assert abs(s.t - i.t) <= 4.0 / rate and s.surface is i.surface and s.direction == i.direction
        assert abs(s.t * rate - round(s.t * rate)) < 1e-6  # at a sample instant
    assert traj.sliding is None and traj.chattering == ()


def test_the_control_law_and_the_measured_acceleration() -> None:
    """u_k = (ff_k - f_k - B_d v_k - K_d x_k)/M_k (12), tau_k = m_r u_k + f_k (14), a_k = xddot(t_k^-)."""
    traj = _quiet(paper(MassSwitching(10.0, 20.0), rate=1e4, duration=0.05))
    u = (traj.feedforwards - traj.forces - 10.0 * traj.velocities) / traj.masses
    assert np.allclose(traj.commands, u, rtol=1e-14, atol=1e-12)
    assert np.allclose(traj.actuator_forces, MR * traj.commands + traj.forces, rtol=1e-14, atol=1e-10)
    a_before = (traj.actuator_forces[:-1] - traj.forces[1:]) / MR
    assert np.allclose(traj.accelerations[1:], a_before, rtol=1e-12, atol=1e-9)
    assert np.array_equal(traj.accel_measured, traj.accelerations)  # no noise
    dense = traj.sample(traj.sample_times[1:] - 1e-12)
    assert np.allclose(dense["acceleration"], traj.accelerations[1:], rtol=1e-6, atol=1e-3)


def test_dense_output_is_the_exact_flow_between_samples() -> None:
    traj = _quiet(paper(MassSwitching(10.0, 20.0), rate=1e3, duration=0.05))
    ts = 1e-3
    at = traj.sample(traj.sample_times)
    assert np.allclose(at["position"], traj.positions, rtol=1e-13, atol=1e-17)
    assert np.allclose(at["force"], traj.forces, rtol=1e-12, atol=1e-9)
    assert np.array_equal(at["mass"], traj.masses)
    for k in (3, 17, 40):
        tau = 0.37 * ts
        y, v = _plant_step(traj.positions[k], traj.velocities[k], traj.actuator_forces[k], tau)
        mid = traj.sample(traj.sample_times[k] + tau)
        assert mid["position"][0] == pytest.approx(y, rel=1e-10)
        assert mid["velocity"][0] == pytest.approx(v, rel=1e-9, abs=1e-12)
        assert mid["force"][0] == pytest.approx(KE * y + BE * v, rel=1e-10)
    nxt = _plant_step(traj.positions[5], traj.velocities[5], traj.actuator_forces[5], ts)
    assert traj.positions[6] == pytest.approx(nxt[0], rel=1e-12)


# -- (c): stability of the sampled loop ------------------------------------------------------------------
def _rho_python_control(mass: float, rate: float, robot_mass: float = MR, bd: float = 10.0, kd: float = 0.0) -> float:
    """Independent: python-control's ZOH discretisation of the plant and the discrete law tau = L z."""
    import control

    plant = control.ss([[0.0, 1.0], [-KE / robot_mass, -BE / robot_mass]], [[0.0], [1.0 / robot_mass]],
                       np.eye(2), np.zeros((2, 1)))
    disc = control.c2d(plant, 1.0 / rate, method="zoh")
    # tau = m_r (ff - K_e y - B_e v - B_d v - K_d x)/M + K_e y + B_e v
    gain = np.array([[KE - robot_mass * (KE + kd) / mass, BE - robot_mass * (BE + bd) / mass]])
    return float(max(abs(np.linalg.eigvals(disc.A + disc.B @ gain))))


@pytest.mark.parametrize("mass,rate,robot_mass", [(5.0, 500.0, 10.0), (5.0, 1e4, 10.0), (10.0, 1e3, 20.0),
                                                 (20.0, 300.0, 10.0), (10.0, 1e5, 10.0)])
def test_spectral_radius_matches_python_control(mass: float, rate: float, robot_mass: float) -> None:
    (mode,) = sampled_stability(paper(mass=mass, rate=rate, robot_mass=robot_mass))
    assert mode.spectral_radius == pytest.approx(_rho_python_control(mass, rate, robot_mass), rel=1e-9)
    assert mode.figure == pytest.approx(KE / (rate ** 2 * mass), rel=1e-15)
    assert (mode.status is Stability.UNSTABLE) == (mode.spectral_radius >= 1.0)


@pytest.mark.parametrize("mass,robot_mass", [(5.0, 10.0), (1.0, 10.0), (10.0, 40.0)])
def test_the_instability_threshold_has_a_closed_form(mass: float, robot_mass: float) -> None:
    """r = m_r/M_d > 1: the held over-compensation -(r - 1) K_e y(t - T_s/2) is a negative damping
    (r - 1) K_e T_s / 2 against r (B_d + B_e): unstable below K_e (r - 1) / (2 r (B_d + B_e))."""
    r = robot_mass / mass
    threshold = KE * (r - 1.0) / (2.0 * r * (BE + 10.0))
    (below,) = sampled_stability(paper(mass=mass, rate=0.995 * threshold, robot_mass=robot_mass))
    (above,) = sampled_stability(paper(mass=mass, rate=1.005 * threshold, robot_mass=robot_mass))
    assert below.spectral_radius > 1.0 > above.spectral_radius
    assert below.status is Stability.UNSTABLE
    assert threshold < below.stable_rate < 1.05 * threshold  # and a little more to be well damped


def test_an_unstable_rate_makes_the_force_grow_and_warns() -> None:
    """M_d = 5 < m_r = 10 overcompensates the force with one sample of delay: unstable at 500 Hz."""
    sc = paper(mass=5.0, rate=500.0, robot_mass=MR, duration=1.0, x0=0.0101)
    (mode,) = sampled_stability(sc)
    assert mode.status is Stability.UNSTABLE and mode.spectral_radius > 1.0
    expected = (r"^sampled loop at simulation.sample_rate = 500 Hz: mode M_d = 5 kg in contact is unstable: "
                r".*K_e T_s\^2/M_d = 0\.08; stable at and above about " + f"{mode.stable_rate:.4g} Hz$")
    with pytest.warns(SampledDataWarning, match=expected):
        traj = simulate_sampled(sc)
    dev = np.abs(traj.forces - 1000.0)
    early, late = dev[(traj.sample_times < 0.1)].max(), dev[(traj.sample_times > 0.9)].max()
    growth = mode.spectral_radius ** (0.85 * 500.0)
    assert late > 5.0 * early and 0.3 * growth < late / early < 3.0 * growth
    assert all(e.kind is not EventKind.SEPARATION for e in traj.events)


def test_the_suggested_rate_is_the_stability_boundary() -> None:
    sc = paper(mass=5.0, rate=500.0, robot_mass=MR)
    (mode,) = sampled_stability(sc)
    rate = mode.stable_rate
    assert 1000.0 < rate < 2000.0
    (above,) = sampled_stability(replace(sc, sampling=Sampling(rate * (1 + 1e-6), MR)))
    (below,) = sampled_stability(replace(sc, sampling=Sampling(rate * (1 - 1e-6), MR)))
    assert above.status is Stability.STABLE and above.stable_rate is None
    assert below.status is not Stability.STABLE
    with pytest.warns(SampledDataWarning, match="marginal|unstable"):
        simulate_sampled(replace(sc, sampling=Sampling(rate * (1 - 1e-6), MR), duration=0.01))


def test_a_stable_rate_raises_no_warning() -> None:
    for sc in (paper(mass=5.0, rate=1e4), paper(MassSwitching(10.0, 20.0), rate=1e6, duration=0.01)):
        modes = sampled_stability(sc)
        assert all(m.status is Stability.STABLE for m in modes)
        _quiet(sc)  # a SampledDataWarning would be an error here
    masses = [m.mass for m in sampled_stability(paper(MassSwitching(10.0, 20.0), rate=1e6))]
    assert masses == [10.0, 20.0]


# -- (f): exact contact changes inside a sample interval -----------------------------------------------
def test_contact_from_free_motion_at_its_analytic_time_inside_an_interval() -> None:
    """Approach from x0 = -5 mm at 0.5 m/s, 100 Hz: x(t) = x0 + v0 t + u_0 t^2 / 2 with the held
    command u_0 = (ff - B_d v0)/M_d until contact."""
    sc = paper(rate=100.0, duration=0.05, x0=-0.005, v0=0.5)
    traj = _quiet(sc)
    u0 = (1000.0 - 10.0 * 0.5) / 10.0
    root = (-0.5 + math.sqrt(0.25 + 2.0 * u0 * 0.005)) / u0
    (contact,) = [e for e in traj.events if e.kind is EventKind.CONTACT]
    assert contact.t == pytest.approx(root, rel=1e-13)
    assert 0.0 < contact.t < 0.01 and contact.surface is Surface.CONTACT and contact.direction == 1
    assert contact.velocity == pytest.approx(0.5 + u0 * root, rel=1e-13)
    assert not traj.in_contact[0] and traj.in_contact[1] and traj.forces[0] == 0.0


@pytest.mark.parametrize("contact", ["linear", "unilateral"])
def test_separation_at_its_analytic_time_inside_an_interval(contact: str) -> None:
    """In contact at y0 = 1 mm withdrawing at 1 m/s with ff = 0, 100 Hz: the first interval's flow under
    tau_0 reaches x = x_e (linear) or f = 0 (unilateral) before the next sample."""
    sc = paper(rate=100.0, duration=0.03, x0=0.001, v0=-1.0, ff=0.0, contact=contact)
    traj = _quiet(sc)
    f0 = KE * 0.001 + BE * -1.0
    tau0 = MR * (0.0 - f0 - 10.0 * -1.0) / 10.0 + f0
    cx, cv = (1.0, 0.0) if contact == "linear" else (KE, BE)

    def guard(t: float) -> float:
        y, v = _plant_step(0.001, -1.0, tau0, t)
        return cx * y + cv * v

    root = brentq(guard, 1e-9, 0.01, xtol=1e-16, rtol=1e-15)
    sep = [e for e in traj.events if e.kind is EventKind.SEPARATION][0]
    assert sep.t == pytest.approx(root, rel=1e-11) and sep.t < 0.01
    assert sep.surface is (Surface.CONTACT if contact == "linear" else Surface.FORCE)
    assert not traj.in_contact[1] and traj.forces[1] == 0.0


def test_event_limit_counts_contact_changes() -> None:
    from hybrid import EventLimitError

    sc = paper(rate=100.0, duration=0.05, x0=1e-4, v0=-0.2)
    assert sum(e.kind is not EventKind.SWITCH for e in _quiet(sc).events) >= 2
    with pytest.raises(EventLimitError):
        simulate_sampled(sc, max_events=1)


# -- chattering, dispatch, JSON --------------------------------------------------------------------------
def test_the_feedforward_law_chatters_where_the_ideal_model_slides() -> None:
    sc = load_scenario(Path(__file__).resolve().parents[2] / "examples" / "fig10_allow.toml")
    ideal = simulate(sc)
    assert ideal.sliding is not None
    traj = _quiet(replace(sc, sampling=Sampling(1e3, MR)))
    assert traj.sliding is None and traj.chattering
    start, end = traj.chattering[0]
    assert ideal.sliding.t - 0.002 < start < ideal.sliding.t + 0.02 and end > 0.45
    flips = np.diff(np.sign(traj.velocities[(traj.sample_times > start) & (traj.sample_times < end)]))
    assert np.mean(flips != 0) > 0.9


def test_simulate_dispatches_and_the_document_is_json() -> None:
    sc = replace(paper(MassSwitching(10.0, 20.0), rate=1e4, duration=0.05),
                 noise=AccelerometerNoise("z", 1e4, 2))
    traj = simulate(sc)
    assert isinstance(traj, SampledTrajectory)
    doc = json.loads(json.dumps(traj.to_dict()))
    assert set(doc) == {"scenario", "events", "peaks", "sliding", "final", "sampling"}
    assert doc["sampling"]["rate"] == 1e4 and doc["sampling"]["samples"] == 500
    assert doc["sampling"]["noise"]["rms_g"] == pytest.approx(350e-6 * math.sqrt(1.6e4))
    assert scenario_from_dict(doc["scenario"]) == sc
    assert doc["final"]["t"] == 0.05 and len(doc["peaks"]) == len(traj.peaks)


def test_stiffness_law_and_sliding_policies_are_rejected_with_a_sample_rate() -> None:
    with pytest.raises(ScenarioError, match=r"^switching.stiffness: expected no stiffness law with simulation"):
        paper(StiffnessSwitching(0.0, 100.0), rate=1e3)
    with pytest.raises(ScenarioError, match=r'^switching.feedforward.sliding: expected "allow" with .*got "skip"'):
        paper(FeedforwardSwitching(1000.0, 1200.0, "skip"), rate=1e3)
    paper(FeedforwardSwitching(1000.0, 1200.0, "allow"), rate=1e3)


# -- (g): the scenario keys -------------------------------------------------------------------------------
GOOD = {
    "impedance": {"mass": 10.0, "damping": 10.0, "stiffness": 0.0, "feedforward": 1000.0},
    "environment": {"stiffness": 1.0e5, "damping": 10.0, "surface": 0.0, "contact": "linear"},
    "switching": {"mass": {"min": 10.0, "max": 20.0}},
    "simulation": {"duration": 0.5, "initial_position": 0.0, "initial_velocity": 0.0,
                   "sample_rate": 1.0e6, "robot_mass": 10.0},
    "noise": {"axis": "z", "bandwidth": 1.0e6, "seed": 0},
}


def _with(path: str, value) -> dict:
    return edited(GOOD, path, value)


def test_round_trip_with_sampling_and_noise() -> None:
    sc = scenario_from_dict(GOOD)
    assert sc.sampling == Sampling(1.0e6, 10.0) and sc.noise == AccelerometerNoise("z", 1.0e6, 0)
    assert sc.noise.rms_g == pytest.approx(0.44272, abs=1e-5)
    assert scenario_from_dict(sc.to_dict()) == sc
    with_density = scenario_from_dict(_with("noise.density", 120.0))
    assert with_density.noise.density == 120.0 and scenario_from_dict(with_density.to_dict()) == with_density
    plain = scenario_from_dict(_with("noise", KeyError))
    assert plain.noise is None and "noise" not in plain.to_dict() and scenario_from_dict(plain.to_dict()) == plain
    ideal = Scenario(sc.impedance, sc.environment, sc.switching, sc.duration)
    assert ideal.sampling is None and "sample_rate" not in ideal.to_dict()["simulation"]


def test_toml_file(tmp_path: Path) -> None:
    path = tmp_path / "sampled.toml"
    path.write_text(
        "[impedance]\nmass = 10.0\ndamping = 10.0\nstiffness = 0.0\nfeedforward = 1000.0\n"
        "[environment]\nstiffness = 1.0e5\ndamping = 10.0\n"
        "[simulation]\nduration = 0.5\nsample_rate = 1000\nrobot_mass = 10\n"
        '[noise]\naxis = "x"\nbandwidth = 1.0e3\nseed = 4\ndensity = 300.0\n')
    sc = load_scenario(path)
    assert sc.sampling == Sampling(1000.0, 10.0) and sc.noise == AccelerometerNoise("x", 1000.0, 4, 300.0)


ROBOT_MASS_MISSING = ("simulation.robot_mass: expected a finite number > 0 (the robot's real inertia along the "
                      "normal, needed with sample_rate), got nothing (the key is missing)")


@pytest.mark.parametrize("path,value,message", [
    ("simulation.robot_mass", KeyError, ROBOT_MASS_MISSING),
    ("simulation.sample_rate", 0.0, "simulation.sample_rate: expected a finite number > 0, got 0.0"),
    ("simulation.sample_rate", math.inf, "simulation.sample_rate: expected a finite number > 0, got inf"),
    ("simulation.sample_rate", "1e6", "simulation.sample_rate: expected a finite number > 0, got str '1e6'"),
    ("simulation.robot_mass", -1.0, "simulation.robot_mass: expected a finite number > 0, got -1.0"),
    ("noise.axis", "w", 'noise.axis: expected one of "x" | "y" | "z", got "w"'),
    ("noise.bandwidth", 0, "noise.bandwidth: expected a finite number > 0, got 0"),
    ("noise.seed", True, "noise.seed: expected an integer >= 0, got bool True"),
    ("noise.seed", -3, "noise.seed: expected an integer >= 0, got int -3"),
    ("noise.density", 0.0, "noise.density: expected a finite number > 0, got 0.0"),
    ("noise.seed", KeyError, "noise.seed: expected a value, got nothing (the key is missing)"),
    ("noise", 3, "noise: expected a table, got int"),
])
def test_invalid_new_keys_are_named(path, value, message) -> None:
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(_with(path, value))
    assert str(info.value) == message


def test_keys_that_need_a_sample_rate() -> None:
    doc = _with("simulation.sample_rate", KeyError)
    with pytest.raises(ScenarioError, match=r"^simulation.robot_mass: expected no robot_mass without "
                                            r"simulation.sample_rate .*got 10.0$"):
        scenario_from_dict(doc)
    del doc["simulation"]["robot_mass"]
    with pytest.raises(ScenarioError, match=r"^noise: expected no \[noise\] table without simulation.sample_rate"):
        scenario_from_dict(doc)
    sc = scenario_from_dict(GOOD)
    with pytest.raises(ScenarioError, match=r"^noise: expected no noise without simulation.sample_rate"):
        replace(sc, sampling=None)
    with pytest.raises(ScenarioError, match=r"^sampling: expected a Sampling, got dict"):
        replace(sc, sampling={"rate": 1.0})


@pytest.mark.parametrize("path,suggested", [
    ("simulation.sample_rat", "sample_rate"), ("simulation.robotmass", "robot_mass"),
    ("noise.bandwith", "bandwidth"), ("nosie", "noise")])
def test_unknown_new_keys_get_the_closest_name(path, suggested) -> None:
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(_with(path, 1.0))
    msg = str(info.value)
    assert msg.startswith(path + ":") and "unknown key" in msg and f"did you mean '{suggested}'" in msg
