"""The package's event times against the independent mpmath reference, and the reference
against closed forms.

The package's times are compared with the bound it documents: every event's error against the
40-digit reference is at most its own ``t_error_bound``, with and without the cycle
fast-forward, and the bound is itself small (at most :data:`DOCUMENTED_BOUND` on the examples,
the figure of ``docs/reliability.md``), so a regression of the times, a bound that is copied
instead of propagated, or a bound inflated until it says nothing all fail.
"""

from __future__ import annotations

import functools
import math
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from mpmath import mp
from reference_mpmath import ACCELERATION, DPS, VELOCITY, mass_case_event_times

from hybrid import Environment, EventKind, Impedance, MassSwitching, Scenario, load_scenario, simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EPS = 2.220446049250313e-16
DOCUMENTED_BOUND = 1e-15  # [s]: docs/reliability.md, t_error_bound on the examples (0.5 s runs)
ORACLE_TOLERANCE = mp.mpf(10) ** -30  # [s], reference versus closed form

# the paper's set (section 3.2.1): B = B_d + B_e, K = K_d + K_e, ff
B, K, FF = 10.0 + 10.0, 0.0 + 1.0e5, 1000.0

# the mass-law examples the reference covers (contact throughout, underdamped in both masses)
REFERENCE_EXAMPLES = ["paper_mass", "fig05a_mmin10", "fig05b_mmin5", "fig05c_mmin1", "fig06a_mmax10",
                      "fig06b_mmax20", "fig06c_mmax50"]
OUT_OF_REFERENCE = {"full_task_switching": "free motion before the contact, unilateral, overdamped at m_min",
                    "paper_mass_robust": "an interval environment: certified, not simulated",
                    "paper_mass_unilateral": "unilateral contact (the reference is the linear model)",
                    "arm_planar2": "a robot arm (the joint-space model, not the 1-DOF one)",
                    "template_own_robot": "a robot arm (the joint-space model, not the 1-DOF one)",
                    **{name: "a robot arm, sampled (the joint-space model, not the 1-DOF one)" for name in (
                        "arm_planar2_1khz", "arm_panda_1khz", "arm_ur5_1khz", "arm_panda_1khz_payload",
                        "arm_ur5_1khz_payload")}}


def reference_for(sc: Scenario) -> list:
    imp, env, law = sc.impedance, sc.environment, sc.mass_law
    assert law is not None and env.surface == 0.0 and env.contact == "linear"
    return mass_case_event_times(law.m_min, law.m_max, imp.damping + env.damping,
                                 imp.stiffness + env.stiffness, imp.feedforward,
                                 sc.initial_position, sc.initial_velocity, sc.duration)


@functools.cache
def example_reference(name: str) -> list:
    """The reference event times of the example ``name`` (computed once per session)."""
    return reference_for(load_scenario(EXAMPLES / f"{name}.toml"))


def bound_violations(sc: Scenario, ref: list, *, fast_forward: bool) -> tuple[list[str], float]:
    """The events of ``simulate(sc)`` whose error against ``ref`` exceeds their ``t_error_bound``
    (as messages), and the largest bound."""
    tr = simulate(sc, fast_forward=fast_forward)
    assert all(e.kind is EventKind.SWITCH for e in tr.events), "the run should stay in contact"
    assert len(tr.events) == len(ref)
    bad = []
    with mp.workdps(DPS):
        for i, ((t_ref, surface, mass), event) in enumerate(zip(ref, tr.events, strict=True)):
            assert event.surface.value == surface, f"event {i}"
            assert event.mode_after.mass == mass, f"event {i}"
            error = abs(mp.mpf(event.t) - t_ref)
            if not error <= event.t_error_bound:
                bad.append(f"event {i} at {event.t!r}: error {mp.nstr(error, 3)} > bound {event.t_error_bound:.3g}")
    return bad, max(e.t_error_bound for e in tr.events)


# fig05c (m_min = 1) decays to |xdot| ~ 1e-8 m/s by t = 0.3 s: it checks that the engine keeps
# the relative precision of a small motion around a large equilibrium (state as a deviation).
@pytest.mark.parametrize("fast_forward", [True, False], ids=["fast-forward", "stepped"])
@pytest.mark.parametrize("name", REFERENCE_EXAMPLES)
def test_every_event_time_is_within_its_bound(name: str, fast_forward: bool) -> None:
    """|t - t_ref| <= t_error_bound for every event, and the bound is at most the documented
    figure (a 10,000x regression of the times, or of the bound, fails)."""
    sc = load_scenario(EXAMPLES / f"{name}.toml")
    ref = example_reference(name)
    assert len(ref) > 10
    bad, worst = bound_violations(sc, ref, fast_forward=fast_forward)
    assert not bad, f"{len(bad)} of {len(ref)} events exceed their bound: " + "; ".join(bad[:5])
    assert 0.0 < worst <= DOCUMENTED_BOUND


def test_fast_forward_applies_to_the_reference_examples() -> None:
    """The fast-forward path is the one tested above: it shortens the stepped runs (its events
    carry bounds that grow with the cycles skipped, not copies of the first cycle's)."""
    for name in REFERENCE_EXAMPLES:
        sc = load_scenario(EXAMPLES / f"{name}.toml")
        fast, slow = simulate(sc), simulate(sc, fast_forward=False)
        bounds = [e.t_error_bound for e in fast.events]
        assert len(set(bounds)) == len(bounds), f"{name}: repeated bounds (copied, not propagated)"
        assert [e.t_error_bound for e in fast.events] != [e.t_error_bound for e in slow.events], name


def test_every_mass_law_example_is_checked_or_out_of_the_reference() -> None:
    """No mass-law example is left out silently: every other one is outside the reference."""
    others = {}
    for path in sorted(EXAMPLES.glob("*.toml")):
        if "[switching.mass]" not in path.read_text(encoding="utf-8") or path.stem in REFERENCE_EXAMPLES:
            continue
        others[path.stem] = path
    assert set(others) == set(OUT_OF_REFERENCE)
    with pytest.raises(ValueError, match="not underdamped"):  # M = 1 with B = 2010: overdamped
        reference_for(replace(load_scenario(others["full_task_switching"]), environment=Environment(1e6, 10.0, 0.0)))


@st.composite
def mass_cases(draw: st.DrawFn) -> Scenario:
    """Law (39) in contact: masses, damping, stiffness, feedforward and a start near the surface."""
    m_min = draw(st.floats(1.0, 20.0))
    m_max = m_min * draw(st.floats(1.0, 5.0))
    k_e = draw(st.floats(1.0e4, 1.0e5))
    k_d = draw(st.sampled_from([0.0, 100.0, 2000.0]))
    b_d, b_e = draw(st.floats(0.0, 40.0)), draw(st.floats(0.0, 20.0))
    ff = draw(st.floats(100.0, 2000.0))
    x_star = ff / (k_d + k_e)
    x0 = x_star * draw(st.sampled_from([0.0, 0.5, 1.5]))
    v0 = draw(st.sampled_from([0.0, 0.0, 0.05, -0.05]))
    duration = draw(st.floats(0.05, 0.25))
    return Scenario(Impedance(m_min, b_d, k_d, ff), Environment(k_e, b_e, 0.0),
                    (MassSwitching(m_min, m_max),), duration, x0, v0)


def _check_drawn(sc: Scenario) -> None:
    imp, env, law = sc.impedance, sc.environment, sc.mass_law
    b, k = imp.damping + env.damping, imp.stiffness + env.stiffness
    assume(b * b < 4.0 * law.m_min * k * 0.98)  # underdamped in both masses, with a margin
    try:
        ref = reference_for(sc)
    except ValueError:  # contact lost, or a sliding start: outside the reference
        assume(False)
    assume(len(ref) >= 3)
    for fast_forward in (True, False):
        bad, worst = bound_violations(sc, ref, fast_forward=fast_forward)
        assert not bad, f"fast_forward={fast_forward}: " + "; ".join(bad[:5])
        omega = math.sqrt(k / law.m_max)  # the slowest oscillation
        assert worst <= 8.0 * EPS * sc.duration + 32.0 * EPS / omega


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(mass_cases())
def test_drawn_cases_are_within_their_bound(sc: Scenario) -> None:
    """Hypothesis-drawn mass cases: every event within its bound, with and without the
    fast-forward, and the bound at most ``8 EPS T + 32 EPS / omega``."""
    _check_drawn(sc)


@pytest.mark.slow
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(mass_cases())
def test_many_drawn_cases_are_within_their_bound(sc: Scenario) -> None:
    """:func:`test_drawn_cases_are_within_their_bound` on more cases."""
    _check_drawn(sc)


def test_paper_case_starts_with_m_max_and_alternates() -> None:
    ref = mass_case_event_times(10.0, 20.0, B, K, FF)
    assert [s for _, s, _ in ref[:4]] == [ACCELERATION, VELOCITY, ACCELERATION, VELOCITY]
    assert all(m == (10.0 if s == ACCELERATION else 20.0) for _, s, m in ref)
    assert all(0 < a[0] < b[0] for a, b in zip(ref, ref[1:], strict=False))
    assert ref[-1][0] <= 0.5


@pytest.mark.parametrize("mass", [10.0, 20.0])
def test_reference_constant_mass_closed_form(mass: float) -> None:
    """m_min == m_max: xdot(t) = C exp(sigma t) sin(omega_d t), so the zeros of xdot are
    k pi / omega_d and those of xddot (sigma sin + omega_d cos = 0) atan(omega_d/|sigma|)/omega_d
    + k pi / omega_d."""
    ref = mass_case_event_times(mass, mass, B, K, FF)
    with mp.workdps(DPS):
        M = mp.mpf(mass)
        sigma = -mp.mpf(B) / (2 * M)
        omega = mp.sqrt(mp.mpf(K) / M - sigma**2)
        v_ref = [t for t, s, _ in ref if s == VELOCITY]
        a_ref = [t for t, s, _ in ref if s == ACCELERATION]
        n_v = int(mp.floor(mp.mpf(0.5) * omega / mp.pi))
        assert n_v > 5 and len(v_ref) == n_v
        for k, t in enumerate(v_ref, start=1):
            assert abs(t - k * mp.pi / omega) <= ORACLE_TOLERANCE, f"v=0 zero {k}"
        phase = mp.atan(omega / -sigma) / omega
        assert len(a_ref) == int(mp.floor((mp.mpf(0.5) - phase) * omega / mp.pi)) + 1
        for k, t in enumerate(a_ref):
            assert abs(t - (phase + k * mp.pi / omega)) <= ORACLE_TOLERANCE, f"a=0 zero {k}"


def test_reference_switched_closed_form() -> None:
    """From rest, law (39) gives a periodic sequence of switches: from xdot = 0 in m_max,
    xddot vanishes after tau_a = atan(w/|s|)/w (w, s of m_max); from xddot = 0 in m_min,
    xdot = v0 exp(s t) (cos w t - (s/w) sin w t) vanishes after tau_v = (pi - atan(w/|s|))/w
    (w, s of m_min). Neither depends on the amplitude, so the events are k P + tau_a (a=0) and
    (k + 1) P (v=0) with P = tau_a + tau_v."""
    m_min, m_max = 10.0, 20.0
    ref = mass_case_event_times(m_min, m_max, B, K, FF)
    with mp.workdps(DPS):
        def omega_sigma(mass: float) -> tuple:
            sigma = -mp.mpf(B) / (2 * mp.mpf(mass))
            return mp.sqrt(mp.mpf(K) / mp.mpf(mass) - sigma**2), sigma

        w, s = omega_sigma(m_max)
        tau_a = mp.atan(w / -s) / w
        w, s = omega_sigma(m_min)
        tau_v = (mp.pi - mp.atan(w / -s)) / w
        period = tau_a + tau_v
        expected = []
        k = 0
        while k * period + tau_a <= mp.mpf(0.5):
            expected.append((k * period + tau_a, ACCELERATION))
            if (k + 1) * period <= mp.mpf(0.5):
                expected.append(((k + 1) * period, VELOCITY))
            k += 1
        assert len(expected) > 10 and len(ref) == len(expected)
        for i, ((t, surface, _), (t_exp, s_exp)) in enumerate(zip(ref, expected, strict=True)):
            assert surface == s_exp, f"event {i}"
            assert abs(t - t_exp) <= ORACLE_TOLERANCE, f"event {i}"


def test_reference_precision_is_self_consistent() -> None:
    """The 50-digit run agrees with a 70-digit run to 40 significant digits."""
    lo = mass_case_event_times(10.0, 20.0, B, K, FF)
    hi = mass_case_event_times(10.0, 20.0, B, K, FF, dps=70)
    assert len(lo) == len(hi) > 10
    with mp.workdps(70):
        for (t_lo, s_lo, m_lo), (t_hi, s_hi, m_hi) in zip(lo, hi, strict=True):
            assert (s_lo, m_lo) == (s_hi, m_hi)
            assert abs(t_lo - t_hi) <= mp.mpf(10) ** -40 * t_hi


def test_comparison_detects_a_small_parameter_error() -> None:
    """The comparison with the bounds is discriminating: a 1e-12 relative error in m_max (times
    off by ~1e-14 s) puts events outside their bound, with and without the fast-forward."""
    sc = load_scenario(EXAMPLES / "paper_mass.toml")
    wrong = [(t, s, 20.0 if m > 10.0 else m) for t, s, m in mass_case_event_times(10.0, 20.0 * (1 + 1e-12), B, K, FF)]
    for fast_forward in (True, False):
        bad, _ = bound_violations(sc, wrong, fast_forward=fast_forward)
        assert len(bad) > len(wrong) // 2


def test_reference_rejects_uncovered_cases() -> None:
    with pytest.raises(ValueError, match="underdamped"):
        mass_case_event_times(10.0, 20.0, 1.0e4, 1.0, FF)
    with pytest.raises(ValueError, match="contact lost"):
        mass_case_event_times(10.0, 20.0, B, K, -FF, x0=0.001)
