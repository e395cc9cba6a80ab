"""The compiled stepper of the sampled loop (hybrid.sampled_kernel): one kernel behind simulate_sampled and
noise_monte_carlo, its closed-form intervals against a 40-digit mpmath reference, and its flow helpers against
the exact engine's AffineFlow."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from mpmath import mp

from hybrid import (
    AccelerometerNoise,
    AffineFlow,
    Environment,
    EventKind,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
    noise_monte_carlo,
    simulate_sampled,
)
from hybrid import sampled_kernel as K

KE, BE, MR = 1.0e5, 10.0, 10.0


def _case(rate: float = 1e5, duration: float = 0.05, contact: str = "linear",
          laws: tuple = (MassSwitching(10.0, 20.0),), seed: int = 0, **kw) -> Scenario:
    """The paper's set (Fig. 8): B_d = 10, K_d = 0, ff = 1000, K_e = 1e5, B_e = 10, noise at the sample rate."""
    return Scenario(Impedance(10.0, 10.0, kw.pop("kd", 0.0), 1000.0), Environment(KE, BE, 0.0, contact), laws,
                    duration, kw.pop("x0", 0.0), kw.pop("v0", 0.0), sampling=Sampling(rate, MR),
                    noise=AccelerometerNoise("z", rate, seed))


def _exact(ke: float, be: float, mr: float, tau: float, y: float, v: float, t: float) -> tuple[float, float]:
    """40-digit reference: ``m_r yddot = tau - K_e y - B_e ydot`` over ``t`` by the exponential of the augmented
    matrix (mpmath), from the float inputs taken exactly."""
    with mp.workdps(40):
        a = mp.matrix([[0, 1, 0], [-mp.mpf(ke) / mr, -mp.mpf(be) / mr, mp.mpf(tau) / mr], [0, 0, 0]]) * mp.mpf(t)
        z = mp.expm(a) * mp.matrix([mp.mpf(y), mp.mpf(v), 1])
        return float(z[0]), float(z[1])


# -- one kernel, called two ways -------------------------------------------------------------------------
@pytest.mark.parametrize("contact,laws,kd", [
    ("linear", (MassSwitching(10.0, 20.0),), 0.0),
    ("unilateral", (MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1200.0)), 0.0),
    ("linear", (MassSwitching(10.0, 20.0),), 50.0),
])
def test_the_monte_carlo_of_seed_s_is_simulate_sampled_of_seed_s_bit_for_bit(contact, laws, kd) -> None:
    sc = _case(contact=contact, laws=laws, kd=kd)
    seeds = [3, 0, 17]
    mc = noise_monte_carlo(sc, seeds)
    thin = noise_monte_carlo(sc, seeds, record_every=13)
    for i, seed in enumerate(seeds):
        tr = simulate_sampled(replace(sc, noise=replace(sc.noise, seed=seed)))
        assert tr.in_contact.all()
        for got, want in ((mc.position[i], tr.positions), (mc.velocity[i], tr.velocities),
                          (mc.force[i], tr.forces), (mc.mass[i], tr.masses), (mc.feedforward[i], tr.feedforwards)):
            assert np.array_equal(got, want)
        assert np.array_equal(thin.force[i], tr.forces[::13]) and np.array_equal(thin.t, tr.sample_times[::13])
    assert len(set(mc.mass.sum(axis=1))) == 3  # the seeds switch differently


def test_a_run_resumed_at_any_sample_is_the_same_run() -> None:
    """The Monte Carlo advances the kernel in blocks, simulate_sampled resumes it when its records fill up:
    stopping and resuming changes nothing, here across contact changes inside intervals."""
    from hybrid.sampled import SampledLoop  # the kernel's constants of a scenario

    sc = _case(rate=100.0, duration=0.3, x0=1e-4, v0=-0.2)
    tr = simulate_sampled(sc)
    changes = [e for e in tr.events if e.kind is not EventKind.SWITCH]
    assert len(changes) >= 2
    lp = SampledLoop(sc)
    n, noise = lp.n, sc.noise.samples(lp.n)
    ch, pc = np.empty((100 + K.MAX_SUBPIECES, K.N_CHANGE)), np.empty((100 + K.MAX_SUBPIECES, K.N_PIECE))
    rec = np.empty((K.N_FIELDS, n))
    st = lp.initial_state()
    k, n_ch, n_pc, stops = 0, 0, 0, 0
    for split in (7, 8, 20, n):  # in blocks; and the records are given room for one more change or piece only,
        while True:  # so that the kernel stops before the sample after each, to be resumed there
            status, n_ch, n_pc = K.run_block(lp.params, st, k, split, noise[k:], 1, rec,
                                             ch[:n_ch + K.MAX_SUBPIECES + 2], n_ch, pc[:n_pc + K.MAX_SUBPIECES + 1],
                                             n_pc, 100, K.MODE_SIMULATE)
            if status != K.STATUS_BUFFERS_FULL:
                break
            stops += 1
            k = int(st[K.S_INFO_K])
        assert status == K.STATUS_OK
        k = split
    assert stops >= 1  # (the separation and the contact are in the same interval: one stop after it)
    assert n_ch == len(changes)
    assert np.array_equal(rec[K.R_Y], tr.positions) and np.array_equal(rec[K.R_V], tr.velocities)
    assert np.array_equal(rec[K.R_AM], tr.accel_measured) and np.array_equal(rec[K.R_TAU], tr.actuator_forces)
    assert np.array_equal(ch[:n_ch, K.C_T], [e.t for e in changes])


# -- the closed-form interval against mpmath ------------------------------------------------------------------
# (K_e, B_e, m_r, tau, y0, v0, t): under-damped, over-damped (m t <= 1 and > 1), critically damped (mu2 = 0
# exactly), K_e = 0 with damping, a far equilibrium (|tau/K_e| > 1e6: the augmented exponential), free motion
FLOWS = [
    ("under", 1.0e5, 10.0, 10.0, 1000.0, 0.012, -0.3, 1e-3),
    ("under-short", 1.0e5, 10.0, 10.0, 1500.0, 0.0101, 0.02, 1e-6),
    ("over", 1.0e2, 1.0e3, 1.0, 50.0, 0.2, 1.0, 1e-3),
    ("over-long", 1.0e2, 1.0e3, 1.0, 50.0, 0.2, 1.0, 2e-2),
    ("critical", 100.0, 20.0, 1.0, 30.0, 0.05, -2.0, 0.05),
    ("no-stiffness", 0.0, 20.0, 2.0, 30.0, 0.05, -2.0, 0.05),
    ("far", 1.0e-4, 10.0, 10.0, 1000.0, 0.01, 0.5, 1e-2),
]


@pytest.mark.parametrize("name,ke,be,mr,tau,y0,v0,t", FLOWS, ids=[f[0] for f in FLOWS])
def test_the_contact_interval_is_the_exact_flow(name, ke, be, mr, tau, y0, v0, t) -> None:
    k, beta, u, origin, relative = K.flow_of(True, ke, be, mr, tau)
    assert relative == (name not in ("far", "no-stiffness"))
    w, v = K.advance(k, beta, u, relative, y0 - origin, v0, t)
    y_ref, v_ref = _exact(ke, be, mr, tau, y0, v0, t)
    assert abs(origin + w - y_ref) <= 1e-14 * (abs(y_ref) + abs(origin) + abs(v0 * t))
    assert abs(v - v_ref) <= 1e-14 * (abs(v_ref) + abs(v0) + abs(u * t) + abs(k * y0 * t))
    a = K.accel(k, beta, u, relative, w, v)
    assert a == pytest.approx((tau - ke * y_ref - be * v_ref) / mr, rel=1e-9, abs=1e-9 * abs(tau / mr))


def test_every_sample_interval_of_a_run_is_the_exact_flow() -> None:
    """Free motion from x0 = -2 mm at 0.2 m/s, contact inside an interval, then in contact with the mass
    switched and noise: every sample is the 40-digit flow of the previous one under its held force."""
    sc = _case(rate=1e3, duration=0.04, x0=-0.002, v0=0.2)
    tr = simulate_sampled(sc)
    (contact,) = [e for e in tr.events if e.kind is EventKind.CONTACT]
    k_c = int(contact.t * 1e3)
    assert 2 <= k_c and not tr.in_contact[k_c] and tr.in_contact[k_c + 1:].all()
    free = contact_checked = 0
    for k in range(len(tr.sample_times) - 1):
        if k == k_c:  # the flow switches at the contact time inside this interval
            t_c = contact.t - k * 1e-3
            y_c, v_c = _exact(0.0, 0.0, MR, tr.actuator_forces[k], tr.positions[k], tr.velocities[k], t_c)
            assert abs(y_c) <= 1e-15 and v_c == pytest.approx(contact.velocity, rel=1e-13)
            y_ref, v_ref = _exact(KE, BE, MR, tr.actuator_forces[k], 0.0, contact.velocity, 1e-3 - t_c)
            contact_checked += 1
        else:
            ke, be = (KE, BE) if tr.in_contact[k] else (0.0, 0.0)
            y_ref, v_ref = _exact(ke, be, MR, tr.actuator_forces[k], tr.positions[k], tr.velocities[k], 1e-3)
            free += not tr.in_contact[k]
        scale = abs(tr.positions[k]) + abs(tr.velocities[k]) * 1e-3 + abs(tr.actuator_forces[k] / MR) * 1e-6
        assert abs(tr.positions[k + 1] - y_ref) <= 1e-13 * scale, k
        assert tr.velocities[k + 1] == pytest.approx(v_ref, rel=1e-12, abs=1e-12 * abs(tr.velocities[k])), k
    assert free == k_c and contact_checked == 1


@pytest.mark.parametrize("contact", ["linear", "unilateral"])
def test_the_separation_inside_an_interval_is_the_40_digit_root(contact: str) -> None:
    """In contact at 1 mm withdrawing at 1 m/s with ff = 0, 100 Hz: the root of x - x_e (linear) or of the
    force (unilateral) along the first interval's flow, against mpmath's root of the exact flow."""
    sc = replace(_case(rate=100.0, duration=0.03, x0=0.001, v0=-1.0, contact=contact, laws=()),
                 impedance=Impedance(10.0, 10.0, 0.0, 0.0), noise=None)
    tr = simulate_sampled(sc)
    sep = [e for e in tr.events if e.kind is EventKind.SEPARATION][0]
    tau0 = float(tr.actuator_forces[0])
    cx, cv = (1.0, 0.0) if contact == "linear" else (KE, BE)
    with mp.workdps(40):
        a = mp.matrix([[0, 1, 0], [-mp.mpf(KE) / MR, -mp.mpf(BE) / MR, mp.mpf(tau0) / MR], [0, 0, 0]])

        def guard(t):
            z = mp.expm(a * t) * mp.matrix([mp.mpf(0.001), mp.mpf(-1.0), 1])
            return cx * z[0] + cv * z[1]

        root = mp.findroot(guard, (mp.mpf(sep.t) * (1 - mp.mpf(1e-6)), mp.mpf(sep.t) * (1 + mp.mpf(1e-6))),
                           solver="anderson")
    assert abs(sep.t - float(root)) <= 4e-15 * float(root)


# -- the flow helpers are AffineFlow's formulas (the engine's): to be merged -------------------------------------
@pytest.mark.parametrize("name,ke,be,mr,tau,y0,v0,t", FLOWS, ids=[f[0] for f in FLOWS])
def test_the_flow_helpers_agree_with_affine_flow(name, ke, be, mr, tau, y0, v0, t) -> None:
    k, beta, u, origin, relative = K.flow_of(True, ke, be, mr, tau)
    flow = AffineFlow(ke / mr, be / mr, tau / mr, tau / ke if ke > 0.0 else None)
    assert (origin, relative) == (flow.origin, flow.relative)
    w, v = K.advance(k, beta, u, relative, y0 - origin, v0, t)
    w_ref, v_ref = flow.advance_rel(y0 - flow.origin, v0, t)
    if relative or k == 0.0:  # the same formulas: the same numbers
        assert (w, v) == (w_ref, v_ref)
    else:  # a far equilibrium: Taylor scaling-and-squaring here, scipy's Pade there
        assert w == pytest.approx(w_ref, rel=1e-13) and v == pytest.approx(v_ref, rel=1e-13)
    for cx, cv in ((1.0, 0.0), (ke, be)):
        for on in (False, True):
            got, status = K.first_root(k, beta, u, origin, relative, cx, cv, y0, v0, 5.0 * t, on)
            want = flow.first_root(cx, cv, 0.0, y0, v0, 5.0 * t, on_surface=on)
            assert status == K.STATUS_OK
            assert (math.isnan(got) and want is None) or got == pytest.approx(want, rel=1e-14)
