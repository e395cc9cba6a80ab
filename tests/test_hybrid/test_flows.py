"""Closed-form flows against independent references: scipy's expm, python-control, dense sampling."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from hybrid import AffineFlow, homogeneous_zeros

# (k, beta, u): under-, over-, critically damped, k = 0 with and without damping
CASES = [(1.0e4, 2.0, 100.0), (1.0e4, 400.0, 100.0), (100.0, 20.0, 3.0), (0.0, 1.0, 100.0),
         (0.0, 0.0, 5.0), (25.0, 0.0, -1.0), (1.0e4, 200.0, 0.0)]


def expm_state(k: float, beta: float, u: float, x0: float, v0: float, t: float) -> np.ndarray:
    """Reference: augmented-matrix exponential of [[A, b], [0, 0]]."""
    M = np.array([[0.0, 1.0, 0.0], [-k, -beta, u], [0.0, 0.0, 0.0]])
    return (expm(M * t) @ np.array([x0, v0, 1.0]))[:2]


@pytest.mark.parametrize("k,beta,u", CASES)
def test_state_matches_matrix_exponential(k: float, beta: float, u: float) -> None:
    flow = AffineFlow(k, beta, u)
    for t in (0.0, 1e-4, 0.003, 0.02, 0.1):
        got = np.array(flow.state(0.01, -0.3, t))
        ref = expm_state(k, beta, u, 0.01, -0.3, t)
        assert np.allclose(got, ref, rtol=1e-11, atol=1e-14), (t, got, ref)
        xs, vs = flow.states(0.01, -0.3, np.array([t]))
        assert np.allclose([xs[0], vs[0]], got, rtol=1e-14, atol=1e-16)


def test_critical_damping_is_continuous_with_its_neighbours() -> None:
    """mu2 = 0 exactly, and a hair either side, give the same solution (no cancellation)."""
    k = 100.0
    for beta in (20.0, 20.0 * (1 + 1e-9), 20.0 * (1 - 1e-9)):
        assert AffineFlow(k, beta, 3.0).state(0.0, 1.0, 0.05) == pytest.approx(
            AffineFlow(k, 20.0, 3.0).state(0.0, 1.0, 0.05), rel=1e-7)


def test_mode_matches_python_control_forced_response() -> None:
    """The contact mode of the paper (M = 10) against control.forced_response with a constant input."""
    M, B, K, ff = 10.0, 20.0, 1.0e5, 1000.0
    flow = AffineFlow(K / M, B / M, ff / M)
    sys = control.ss(flow.A, np.array([[0.0], [1.0]]), np.eye(2), np.zeros((2, 1)))
    t = np.linspace(0.0, 0.2, 2001)
    resp = control.forced_response(sys, T=t, U=np.full(t.shape, flow.u), X0=[0.0, 0.0])
    x, v = flow.states(0.0, 0.0, t)
    assert np.max(np.abs(resp.states[0] - x)) < 1e-9 * 0.02
    assert np.max(np.abs(resp.states[1] - v)) < 1e-9 * 2.0


def _not_tiny(q: float) -> bool:
    """Exclude magnitudes at which the dense-sampling oracle itself underflows or cannot
    resolve the sign (a start within rounding of a surface counts as on it)."""
    return q == 0.0 or abs(q) > 1e-9


@settings(max_examples=200, deadline=None)
@given(mu2=st.sampled_from([-4.0e4, -1.0, 0.0, 1.0, 2.5e3]), q0=st.floats(-5, 5).filter(_not_tiny),
       q1=st.floats(-50, 50).filter(_not_tiny))
def test_homogeneous_zeros_are_zeros_and_none_is_missed(mu2: float, q0: float, q1: float) -> None:
    def g(t: np.ndarray) -> np.ndarray:
        if mu2 < 0:
            w = math.sqrt(-mu2)
            return np.cos(w * t) * q0 + np.sin(w * t) / w * q1
        if mu2 > 0:
            m = math.sqrt(mu2)
            return np.cosh(m * t) * q0 + np.sinh(m * t) / m * q1
        return q0 + t * q1

    hi = 0.2
    zeros = list(homogeneous_zeros(mu2, q0, q1, 0.0, hi))
    assert zeros == sorted(zeros)
    scale = abs(q0) + abs(q1) + 1e-300
    for z in zeros:
        assert abs(g(np.array([z]))[0]) <= 1e-9 * scale * max(1.0, math.cosh(math.sqrt(abs(mu2)) * z))
    t = np.linspace(1e-9, hi - 1e-9, 20001)
    vals = g(t)
    changes = np.count_nonzero(np.sign(vals[1:]) * np.sign(vals[:-1]) < 0)
    assert changes == len([z for z in zeros if t[0] < z < t[-1]])


@settings(max_examples=150, deadline=None)
@given(case=st.sampled_from(CASES), x0=st.floats(-0.05, 0.05).filter(_not_tiny),
       v0=st.floats(-1, 1).filter(_not_tiny),
       cx=st.floats(-1, 1).filter(_not_tiny), cv=st.floats(-1, 1).filter(_not_tiny),
       d=st.floats(-0.05, 0.05).filter(_not_tiny))
def test_first_root_is_the_first_sign_change(case, x0, v0, cx, cv, d) -> None:
    """Against dense sampling: the first sign change of h(t) on (0, 0.1] is the root returned."""
    flow = AffineFlow(*case)
    hi = 0.1
    root = flow.first_root(cx, cv, d, x0, v0, hi)
    t = np.linspace(0.0, hi, 40001)
    xs, vs = flow.states(x0, v0, t)
    h = cx * xs + cv * vs + d
    sign = np.sign(h)
    idx = np.nonzero(sign[1:] * sign[:-1] < 0)[0]
    if root is None:
        # no sampled sign change either, except a double root the sampling cannot resolve
        assert len(idx) == 0 or np.min(np.abs(h)) < 1e-9
    else:
        x, v = flow.state(x0, v0, root)
        assert abs(cx * x + cv * v + d) < 1e-9 * (abs(cx) + abs(cv) + abs(d) + 1e-12)
        if len(idx):
            assert root <= t[idx[0] + 1] + 1e-12
            assert root >= t[idx[0]] - 1e-12 or np.min(np.abs(h[: idx[0] + 1])) < 1e-9


@pytest.mark.parametrize("k,beta", [(1e-12, 2.0), (1e-12, 0.0), (1e-300, 1.0), (2.2e-309, 0.5), (1e-9, 2e-4)])
def test_far_equilibrium_flows_keep_their_precision(k: float, beta: float) -> None:
    """A tiny k puts the equilibrium u/k far away (or at infinity): the deviation form would
    lose everything; the far form keeps full precision (reference: 30-digit mpmath expm)."""
    import mpmath as mp

    flow = AffineFlow(k, beta, 100.0)
    assert not flow.relative and flow.origin == 0.0
    for t in (1e-3, 0.1, 0.5):
        got = np.array(flow.state(-0.02, 0.3, t))
        with mp.workdps(30):
            m = mp.matrix([[0, t, 0], [-mp.mpf(k) * t, -mp.mpf(beta) * t, 100 * mp.mpf(t)], [0, 0, 0]])
            ref = mp.expm(m) * mp.matrix([mp.mpf("-0.02"), mp.mpf("0.3"), 1])
            ref = np.array([float(ref[0]), float(ref[1])])
        assert np.allclose(got, ref, rtol=1e-13, atol=1e-15), (t, got, ref)
    root = flow.first_root(1.0, 0.0, 0.0, -0.02, 0.0, 1.0)
    x, _ = flow.state(-0.02, 0.0, root)
    assert abs(x) < 1e-15


def test_long_overdamped_segments_do_not_overflow() -> None:
    """cosh(m t) overflows beyond m t = 710 while exp(sigma t) cosh(m t) is tiny: the
    exponential form must be used (found on a 10 s overdamped contact of a design)."""
    flow = AffineFlow(1.0e5 / 5.0, 2010.0 / 5.0, 100.0 / 5.0)  # m = ~346 1/s
    x, v = flow.state(0.0, 0.05, 10.0)
    assert x == pytest.approx(100.0 / 1.0e5, rel=1e-12) and abs(v) < 1e-300 + 1e-12
    xs, vs = flow.states(0.0, 0.05, np.array([1e-4, 0.5, 10.0]))
    ref = expm_state(flow.k, flow.beta, flow.u, 0.0, 0.05, 1e-4)
    assert np.allclose([xs[0], vs[0]], ref, rtol=1e-12)
    assert xs[2] == pytest.approx(x, rel=1e-15)
