"""The accelerometer noise (eqs. 49-50) and its Monte Carlo over seeds."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest

from hybrid import (
    ADXL330_DENSITY,
    STANDARD_GRAVITY,
    AccelerometerNoise,
    Environment,
    HybridModelError,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
    ScenarioError,
    noise_monte_carlo,
    noise_rms,
    simulate_sampled,
)


def _mass_case(rate: float, seed: int = 0, duration: float = 0.05, bandwidth: float | None = None, **kw) -> Scenario:
    """The paper's mass case (Fig. 8): M_d switched 10/20, B_d = 10, ff = 1000, K_e = 1e5, B_e = 10."""
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0, kw.pop("contact", "linear")),
                    (MassSwitching(10.0, 20.0),), duration, kw.pop("x0", 0.0), kw.pop("v0", 0.0),
                    sampling=Sampling(rate, 10.0), noise=AccelerometerNoise("z", bandwidth or rate, seed))


# -- eq. (49) ---------------------------------------------------------------------------------------
def test_eq50_value_and_the_misprint() -> None:
    n = noise_rms("z", 1.0e4)
    assert n == pytest.approx(350e-6 * math.sqrt(16000.0), rel=1e-15)
    assert n == pytest.approx(0.044272, abs=5e-7)  # the paper prints 0.04272: a dropped digit
    assert abs(n - 0.04272) > 1e-3


def test_the_papers_high_bandwidths() -> None:
    assert noise_rms("z", 1.0e5) == pytest.approx(0.14, rel=1e-12)
    assert noise_rms("z", 1.0e6) == pytest.approx(0.44272, abs=1e-5)


def test_axes_density_override_and_units() -> None:
    assert ADXL330_DENSITY == {"x": 280.0, "y": 280.0, "z": 350.0}
    assert noise_rms("x", 1.0e4) == noise_rms("y", 1.0e4) == pytest.approx(280e-6 * math.sqrt(16000.0))
    assert noise_rms("z", 1.0e4, 100.0) == pytest.approx(100e-6 * math.sqrt(16000.0))
    noise = AccelerometerNoise("z", 1.0e5, 0)
    assert noise.rms_g == pytest.approx(0.14) and noise.rms == pytest.approx(0.14 * 9.80665)
    assert STANDARD_GRAVITY == 9.80665
    assert AccelerometerNoise("x", 1.0e5, 0, density=350.0).rms == noise.rms


@pytest.mark.parametrize("args,field,expected", [
    (("w", 1e4, 0), "noise.axis", '"x" | "y" | "z"'),
    (("z", 0.0, 0), "noise.bandwidth", "> 0"),
    (("z", -1e4, 0), "noise.bandwidth", "> 0"),
    (("z", 1e4, -1), "noise.seed", "an integer >= 0"),
    (("z", 1e4, True), "noise.seed", "an integer >= 0"),
    (("z", 1e4, 1.5), "noise.seed", "an integer >= 0"),
    (("z", 1e4, 0, -350.0), "noise.density", "> 0"),
    (("z", 1e4, 0, math.nan), "noise.density", "finite"),
])
def test_noise_validation_names_the_field(args, field, expected) -> None:
    with pytest.raises(ScenarioError) as info:
        AccelerometerNoise(*args)
    msg = str(info.value)
    assert msg.startswith(field + ": expected") and expected in msg and "got" in msg


def test_the_stream_is_default_rng_in_sample_order_and_block_invariant() -> None:
    noise = AccelerometerNoise("z", 1e5, 7)
    ref = noise.rms * np.random.default_rng(7).standard_normal(1000)
    assert np.array_equal(noise.samples(1000), ref)
    g = np.random.default_rng(7)
    blocks = np.concatenate([g.standard_normal(n) for n in (1, 10, 300, 689)]) * noise.rms
    assert np.array_equal(blocks, ref)


# -- the noise in the sampled loop --------------------------------------------------------------------
def test_noise_is_reproducible_by_seed_and_differs_between_seeds() -> None:
    a, b = simulate_sampled(_mass_case(1e5, seed=3)), simulate_sampled(_mass_case(1e5, seed=3))
    c = simulate_sampled(_mass_case(1e5, seed=4))
    assert np.array_equal(a.accel_measured, b.accel_measured) and np.array_equal(a.forces, b.forces)
    assert not np.array_equal(a.accel_measured, c.accel_measured)
    assert np.any(a.masses != c.masses)  # the noise changes the switching of the mass


def test_the_measured_noise_is_the_stream_and_has_the_rms() -> None:
    sc = _mass_case(1e5, seed=11, duration=0.2)
    traj = simulate_sampled(sc)
    n = len(traj.sample_times)
    drawn = traj.accel_measured - traj.accelerations
    stream = sc.noise.samples(n)
    scale = np.abs(traj.accelerations) + np.abs(stream)
    assert np.all(np.abs(drawn - stream) <= 1e-12 * scale)  # one draw per sample, in sample order
    assert np.std(drawn) == pytest.approx(sc.noise.rms, rel=0.03)
    assert abs(np.mean(drawn)) < 5.0 * sc.noise.rms / math.sqrt(n)


def test_noise_hardly_changes_the_first_peak_and_raises_later_ones() -> None:
    """Section 3.2.2.2 / Fig. 8 at 1 MHz: the first peak is unchanged, later ones are higher."""
    ideal = simulate_sampled(replace(_mass_case(1e5, duration=0.3), noise=None))
    noisy = simulate_sampled(_mass_case(1e5, duration=0.3, bandwidth=1e6))
    assert noisy.peaks[0].force == pytest.approx(ideal.peaks[0].force, rel=2e-3)
    assert noisy.peaks[3].force > ideal.peaks[3].force


# -- Monte Carlo --------------------------------------------------------------------------------------
def test_monte_carlo_equals_simulate_sampled_per_seed() -> None:
    sc = _mass_case(1e5, duration=0.05)
    seeds = [0, 5, 123]
    mc = noise_monte_carlo(sc, seeds)
    assert mc.position.shape == (3, len(mc.t)) and mc.seeds == tuple(seeds)
    for i, seed in enumerate(seeds):
        tr = simulate_sampled(replace(sc, noise=replace(sc.noise, seed=seed)))
        assert np.allclose(mc.t, tr.sample_times, rtol=0, atol=1e-15)
        for got, want in ((mc.position[i], tr.positions), (mc.velocity[i], tr.velocities),
                          (mc.force[i], tr.forces)):
            assert np.all(np.abs(got - want) <= 1e-12 * np.max(np.abs(want)))
        assert np.array_equal(mc.mass[i], tr.masses) and np.array_equal(mc.feedforward[i], tr.feedforwards)
        x_inf = sc.impedance.feedforward / sc.environment.stiffness  # eq. (19), K_d = 0, x_e = 0
        energy = 0.5 * tr.masses * tr.velocities ** 2 + 0.5 * 1e5 * (tr.positions - x_inf) ** 2
        assert np.allclose(mc.energy[i], energy, rtol=1e-12, atol=1e-18)
    assert not np.array_equal(mc.force[0], mc.force[1])


def test_monte_carlo_records_every_nth_sample_and_the_unilateral_model() -> None:
    sc = _mass_case(1e5, duration=0.02, contact="unilateral")
    full = noise_monte_carlo(sc, [1, 2])
    thin = noise_monte_carlo(sc, [1, 2], record_every=7)
    assert np.array_equal(thin.t, full.t[::7]) and np.array_equal(thin.force, full.force[:, ::7])
    tr = simulate_sampled(replace(sc, noise=replace(sc.noise, seed=2)))
    assert np.allclose(full.force[1], tr.forces, rtol=1e-12, atol=1e-9)


def test_monte_carlo_rejects_a_seed_that_leaves_contact_between_samples() -> None:
    """At 100 Hz from y0 = 0.1 mm withdrawing at 0.2 m/s the robot leaves and re-enters contact
    inside the first interval while both samples are in contact: only the interval check sees it."""
    sc = _mass_case(100.0, duration=0.05, x0=1e-4, v0=-0.2)
    tr = simulate_sampled(sc)
    kinds = [(e.kind.value, e.t) for e in tr.events if e.kind.value != "switch"]
    assert [k for k, _ in kinds[:2]] == ["separation", "contact"] and all(0 < t < 0.01 for _, t in kinds[:2])
    with pytest.raises(HybridModelError, match=r"seed 0 leaves contact at t = .* \(in the sample interval 0\)"):
        noise_monte_carlo(sc, [0, 1])


def test_monte_carlo_validation() -> None:
    sc = _mass_case(1e4, duration=0.01)
    with pytest.raises(ScenarioError, match="seeds: expected a non-empty sequence"):
        noise_monte_carlo(sc, [])
    with pytest.raises(ScenarioError, match="seeds: expected integers >= 0"):
        noise_monte_carlo(sc, [1, -2])
    for unordered in ({1: 2}, {3, 4}):  # a mapping's keys, a set's order: not a sequence of seeds
        with pytest.raises(ScenarioError, match="seeds: expected a non-empty sequence of integers >= 0, got"):
            noise_monte_carlo(sc, unordered)
    for every in (0, 10**30):  # 10**30 was numba's OverflowError
        with pytest.raises(ScenarioError, match=rf"record_every: expected an integer from 1 to 2\*\*62, got {every}"):
            noise_monte_carlo(sc, [1], record_every=every)
    with pytest.raises(ScenarioError, match="progress: expected a function progress"):  # was a TypeError after a chunk
        noise_monte_carlo(sc, [1], progress=3)
    with pytest.raises(ScenarioError, match="noise: expected a noise table"):
        noise_monte_carlo(replace(sc, noise=None), [1])
    with pytest.raises(ScenarioError, match="simulation.sample_rate: expected a sample rate"):
        noise_monte_carlo(replace(sc, noise=None, sampling=None), [1])
    with pytest.raises(HybridModelError, match="starts in free motion"):
        noise_monte_carlo(_mass_case(1e4, duration=0.01, x0=-0.01), [1])


@pytest.mark.slow
def test_monte_carlo_twenty_seeds_at_one_megahertz_is_fast() -> None:
    """The benchmark of the brief: 20 seeds x 0.5 s at 1 MHz (5e5 samples each), vectorised."""
    sc = _mass_case(1e6, duration=0.5)
    start = time.perf_counter()
    mc = noise_monte_carlo(sc, range(20), record_every=100)
    elapsed = time.perf_counter() - start
    assert mc.force.shape == (20, 5000) and np.all(np.isfinite(mc.energy))
    assert elapsed < 60.0
