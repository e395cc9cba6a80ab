"""The sampled loop with law (56) (P13 section 4): its period-2 orbit, proved exactly, is why no
certificate of convergence to the band of rest points exists, and the refusal says so with its numbers.

Oracles: an independent 40-digit ZOH loop (``mpmath.expm`` of the augmented matrix, the controller
of eqs. (12), (14) and law (56) written again from the paper), the first-order closed form
``v* = Delta T_s / (2 M_d)``, the eigenvalues of the one-sample map, and the exact engine.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from mpmath import mp, mpf

from analysis.cli import main
from hybrid import Environment, FeedforwardSwitching, Impedance, MassSwitching, Sampling, Scenario, simulate_sampled
from hybrid.sampled import contact_step
from proofs import certify
from proofs.certificates.checkers.exact_sampled_band import period_two_orbit
from proofs.certificates.checkers.scope import certificate_scope


def _paper(robot_mass: float, rate: float, duration: float = 0.5, **kw) -> Scenario:
    """The paper's law (56) set (Fig. 10: M_d = 10, B_d = 10, K_d = 0, K_e = 1e5, B_e = 10, ff in
    [1000, 1200], policy allow), sampled, impact from rest at the surface."""
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                    (FeedforwardSwitching(1000.0, 1200.0, "allow"),), duration,
                    sampling=Sampling(rate, robot_mass), **kw)


def _mp_loop(sc: Scenario, y0: object, v0: object, n: int) -> list[tuple[mpf, mpf, mpf]]:
    """The sampled loop at 40 digits, independently of the engine and of the enclosures: the exact ZOH step
    of ``m_r yddot = tau - K_e y - B_e ydot`` by ``mpmath.expm``, the controller ``u = (ff - f - B_d v -
    K_d x)/M_d`` (12), ``tau = m_r u + f`` (14), law (56) on the sampled ``v``. ``(y, v, ff)`` at the samples."""
    mp.dps = 40
    env, imp, smp, law = sc.environment, sc.impedance, sc.sampling, sc.feedforward_law
    ke, be, mr = mpf(env.stiffness), mpf(env.damping), mpf(smp.robot_mass)
    M, bd, kd, xe = mpf(imp.mass), mpf(imp.damping), mpf(imp.stiffness), mpf(env.surface)
    h = 1 / mpf(smp.rate)
    E = mp.expm(mp.matrix([[0, h, 0], [-ke / mr * h, -be / mr * h, h / mr], [0, 0, 0]]))
    y, v = mpf(y0), mpf(v0)
    ff = mpf(law.ff_max) if v < 0 else mpf(law.ff_min)
    out = []
    for k in range(n):
        if k:
            ff = mpf(law.ff_max) if v < 0 else mpf(law.ff_min) if v > 0 else ff
        out.append((y, v, ff))
        f = ke * y + be * v
        tau = mr * (ff - f - bd * v - kd * (xe + y)) / M + f
        y, v = E[0, 0] * y + E[0, 1] * v + E[0, 2] * tau, E[1, 0] * y + E[1, 1] * v + E[1, 2] * tau
    return out


@pytest.mark.parametrize("robot_mass", [10.0, 20.0])
def test_the_orbit_is_a_period_2_orbit_of_an_independent_40_digit_loop(robot_mass: float) -> None:
    sc = _paper(robot_mass, 1000.0)
    orbit = period_two_orbit(sc)
    assert orbit is not None
    mp.dps = 40
    Y_MID = mpf(11) / 1000  # (ff_mid - K_d x_e) / (K_d + K_e) of the paper's set, at 40 digits
    v_lo, v_hi = orbit.velocity
    assert 0 < v_lo <= v_hi and v_hi - v_lo < 1e-20
    y0 = Y_MID + mpf(orbit.offset[0].numerator) / orbit.offset[0].denominator
    v0 = mpf(v_lo.numerator) / v_lo.denominator
    run = _mp_loop(sc, y0, v0, 40)
    for k, (y, v, ff) in enumerate(run):
        assert ff == (1000 if k % 2 == 0 else 1200)  # ff alternates at every sample
        assert abs(v - (v0 if k % 2 == 0 else -v0)) < mpf(10) ** -18  # v_k = +-v*: never at rest
        assert abs((y - Y_MID) - (y0 - Y_MID) * (1 if k % 2 == 0 else -1)) < mpf(10) ** -18
        assert y > float(orbit.contact_margin)  # in contact, above the stated margin
    # and between the samples: y(t) of the exact flow of the first two intervals stays above the margin
    h, ke, be, mr = mpf(1) / 1000, mpf(1.0e5), mpf(10), mpf(robot_mass)
    for y, v, ff in run[:2]:
        tau = mr * (ff - ke * y - be * v - 10 * v) / 10 + ke * y + be * v
        for j in range(1, 10):
            t = h * j / 10
            E = mp.expm(mp.matrix([[0, t, 0], [-ke / mr * t, -be / mr * t, t / mr], [0, 0, 0]]))
            assert E[0, 0] * y + E[0, 1] * v + E[0, 2] * tau > float(orbit.contact_margin)
    # the stated force at the samples: K_e y_mid +- the swing
    swing = mpf(orbit.force_swing.numerator) / orbit.force_swing.denominator
    for y, v, _ in run[:2]:
        assert abs(100000 * y + 10 * v - 1100) <= swing + mpf(10) ** -18  # force_mid = K_e y_mid = 1100 N (the
        # start is the enclosure's end, 1e-27 m off the orbit: 1e-22 N)
    assert orbit.force_mid == 1100 and swing < mpf("0.06")


@pytest.mark.parametrize("robot_mass", [10.0, 20.0])
def test_v_star_is_delta_ts_over_2_md_to_first_order(robot_mass: float) -> None:
    """The closed form ``v* = Delta T_s / (2 M_d)`` (the ff step of one sample, half of it each way):
    the relative error shrinks with T_s."""
    errors = []
    for rate in (1.0e3, 1.0e4):
        orbit = period_two_orbit(_paper(robot_mass, rate))
        assert orbit is not None
        errors.append(abs(float(orbit.velocity[0]) / (100.0 / rate / 20.0) - 1.0))
    assert errors[0] < 2e-3 and errors[1] < 1e-4 and errors[1] < errors[0] / 10


def test_the_stability_verdict_is_that_of_the_eigenvalues() -> None:
    for robot_mass, rate in ((10.0, 1000.0), (20.0, 1000.0), (20.0, 1.0e4), (20.0, 100.0)):
        sc = _paper(robot_mass, rate)
        orbit = period_two_orbit(sc)
        assert orbit is not None
        rho = max(abs(np.linalg.eigvals(contact_step(sc, 10.0, rate)[0])))
        assert orbit.stability == ("attracting" if rho < 1 else "repelling"), (robot_mass, rate, rho)
        assert orbit.spectral_radius == pytest.approx(rho, rel=1e-12)


@pytest.mark.parametrize("robot_mass, damping, rate", [(10.0, 10.0, 20.0), (100.0, 5000.0, 150.0)])
def test_no_orbit_is_claimed_where_the_independent_loop_has_none(robot_mass: float, damping: float,
                                                                  rate: float) -> None:
    """Where ``v* = e_v . Delta (I + A)^-1 g < 0`` (by the 40-digit maps: 20 Hz; and a velocity gain
    ``B_d T_s / M_d = 3.3`` at 150 Hz, where the contact bound itself holds) the two points would take
    the wrong feedforwards: they are no orbit, and none is claimed."""
    sc = dataclasses.replace(_paper(robot_mass, rate), impedance=Impedance(10.0, damping, 0.0, 1000.0))
    mp.dps = 40
    h, ke, be, mr, M = mpf(1) / mpf(rate), mpf(1.0e5), mpf(10), mpf(robot_mass), mpf(10)
    E = mp.expm(mp.matrix([[0, h, 0], [-ke / mr * h, -be / mr * h, h / mr], [0, 0, 0]]))
    L = [ke - mr * ke / M, be - mr * (be + mpf(damping)) / M]
    A = mp.matrix([[E[i, 0] + E[i, 2] * L[0], E[i, 1] + E[i, 2] * L[1]] for i in range(2)])
    z = mp.lu_solve(mp.eye(2) + A, mp.matrix([E[0, 2], E[1, 2]]) * (mr / M) * 100)
    assert z[1] < 0
    assert period_two_orbit(sc) is None
    assert "no period-2 orbit is proved at this rate" in certificate_scope(sc).reason


def test_the_engine_converges_to_the_orbit_not_to_the_band_at_the_rate_of_the_map() -> None:
    """From the paper's impact (rest at the surface), the exact engine at 1 kHz with m_r = M_d approaches
    the orbit with the per-sample factor of the one-sample map's spectral radius, and ends chattering at
    ``|v_k| = v*``: it never reaches the band (``v = 0``)."""
    sc = _paper(10.0, 1000.0, duration=10.0)
    orbit = period_two_orbit(sc)
    assert orbit is not None and orbit.stability == "attracting"
    tr = simulate_sampled(sc)
    v_star, z_y = float(orbit.velocity[0]), float(orbit.offset[0])
    sign = np.where(tr.feedforwards == 1000.0, 1.0, -1.0)
    dist = np.hypot(100.0 * (tr.positions - 0.011 - sign * z_y), tr.velocities - sign * v_star)
    factor = (dist[6000] / dist[3000]) ** (1.0 / 3000)
    assert factor == pytest.approx(orbit.spectral_radius, abs=1e-5)
    tail = np.abs(tr.velocities[-1000:])
    assert tail.min() > 0.999 * v_star and tail.max() < 1.001 * v_star
    assert np.all(np.diff(tr.feedforwards[-1000:]) != 0) and tr.in_contact.all()


def test_the_engine_and_the_40_digit_loop_agree_and_chatter_off_the_band_with_a_20_kg_robot() -> None:
    """m_r = 20 kg at 1 kHz: the orbit is repelling, yet the run from the impact never reaches the band:
    in its last second no 20 samples in a row have ``|v_k| < 1e-3`` m/s. The engine is the 40-digit loop."""
    sc = _paper(20.0, 1000.0, duration=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the loop's linear mode is unstable at 1 kHz: SampledDataWarning
        tr = simulate_sampled(sc)
    ref = _mp_loop(sc, 0, 0, 400)
    for k in (1, 10, 100, 399):
        assert abs(tr.positions[k] - float(ref[k][0])) < 1e-12 and abs(tr.velocities[k] - float(ref[k][1])) < 1e-9
        assert tr.feedforwards[k] == float(ref[k][2])
    tail = np.abs(tr.velocities[-1000:])
    windows = np.lib.stride_tricks.sliding_window_view(tail, 20).max(axis=1)
    assert windows.min() > 1e-3 and tr.in_contact.all()
    orbit = period_two_orbit(sc)
    assert orbit is not None and orbit.stability == "repelling"


def test_certify_refuses_with_the_orbit_and_exits_3(tmp_path, capsys) -> None:
    sc = _paper(20.0, 1000.0)
    cert = certify(sc)
    assert cert.status == "not-covered" and cert.exit_code == 3
    orbit = period_two_orbit(sc)
    assert cert.document["reason"].startswith(orbit.reason())
    assert "nor is an ultimate bound certified: the one-sample map in contact is not proved stable (Jury test: " \
           "repelling)" in cert.summary  # the 20 kg robot's map is unstable at 1 kHz: no quadratic bound exists
    assert "period-2 orbit" in cert.summary and f"+-{float(orbit.velocity[0]):.6g} m/s" in cert.summary
    assert "\n" not in cert.summary
    path = tmp_path / "law56.toml"
    path.write_text("[impedance]\nmass = 10.0\ndamping = 10.0\nstiffness = 0.0\nfeedforward = 1000.0\n"
                    "[environment]\nstiffness = 1.0e5\ndamping = 10.0\n"
                    "[switching.feedforward]\nmin = 1000.0\nmax = 1200.0\nsliding = \"allow\"\n"
                    "[simulation]\nduration = 0.5\nsample_rate = 1000.0\nrobot_mass = 20.0\n")
    assert main(["certify", str(path)]) == 3
    out = capsys.readouterr().out
    assert out.startswith("cannot decide: no certificate of convergence to the band of rest points exists")
    assert "+-0.00500584 m/s" in out  # the 40-digit loop's v* (test above), to the 6 digits printed


def test_both_laws_sampled_stay_not_covered_without_an_orbit_claim() -> None:
    sc = dataclasses.replace(_paper(20.0, 1000.0), switching=(MassSwitching(10.0, 20.0),
                                                               FeedforwardSwitching(1000.0, 1200.0, "allow")))
    assert period_two_orbit(sc) is None
    scope = certificate_scope(sc)
    assert scope.verdict == "out-of-scope" and "period-2 orbit that" not in scope.reason
    assert scope.reason.endswith("(M_d switches too: no period-2 orbit of law (56) alone is sought)")


def test_a_zero_band_is_named_as_such_not_as_a_missing_orbit() -> None:
    """``ff_min = ff_max``: law (56) is a constant feedforward, the loop in contact is linear, and with a stable
    map it converges to its one rest point (the exact engine, 1 kHz, m_r = M_d: ``|v_k|`` falls by the spectral
    radius 0.999 per sample, to below 1e-3 of its start in 8 s). The texts must say that there is no
    switching, not that an orbit failed to be proved (``v* <= 0`` ...), and must not deny convergence."""
    sc = dataclasses.replace(_paper(10.0, 1000.0, duration=8.0), impedance=Impedance(10.0, 10.0, 0.0, 1100.0),
                             switching=(FeedforwardSwitching(1100.0, 1100.0, "allow"),))
    run = simulate_sampled(dataclasses.replace(sc, initial_position=0.012, initial_velocity=0.05))
    head, tail = np.abs(run.velocities[:100]).max(), np.abs(run.velocities[-100:]).max()
    assert tail < 1e-3 * head  # it converges: the band is the point f = 1100 N
    assert period_two_orbit(sc) is None
    cert = certify(sc)
    assert cert.status == "certified", cert.summary
    assert "ff_min = ff_max" in cert.summary and "not convergence to the band" not in cert.summary
    unstable = dataclasses.replace(sc, sampling=Sampling(1000.0, 20.0))  # the 20 kg robot's map: unstable
    reason = certificate_scope(unstable).reason
    assert "ff_min = ff_max" in reason and "v* <= 0" not in reason
