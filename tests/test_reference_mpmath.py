"""The package's event times against the independent mpmath reference, and the reference
against closed forms."""

from __future__ import annotations

from pathlib import Path

import pytest
from mpmath import mp
from reference_mpmath import ACCELERATION, DPS, VELOCITY, mass_case_event_times

from hybrid import EventKind, Scenario, load_scenario, simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TOLERANCE = 1e-12  # [s], package versus reference
ORACLE_TOLERANCE = mp.mpf(10) ** -30  # [s], reference versus closed form

# the paper's set (section 3.2.1): B = B_d + B_e, K = K_d + K_e, ff
B, K, FF = 10.0 + 10.0, 0.0 + 1.0e5, 1000.0


def reference_for(sc: Scenario) -> list:
    imp, env, law = sc.impedance, sc.environment, sc.mass_law
    assert law is not None and env.surface == 0.0 and env.contact == "linear"
    return mass_case_event_times(law.m_min, law.m_max, imp.damping + env.damping,
                                 imp.stiffness + env.stiffness, imp.feedforward,
                                 sc.initial_position, sc.initial_velocity, sc.duration)


# fig05c (m_min = 1) decays to |xdot| ~ 1e-8 m/s by t = 0.3 s: it checks that the engine keeps
# the relative precision of a small motion around a large equilibrium (state as a deviation).
@pytest.mark.parametrize("name", ["paper_mass", "fig05b_mmin5",
                                  "fig05c_mmin1",
                                  "fig06a_mmax10", "fig06c_mmax50"])
def test_package_event_times_match_reference(name: str) -> None:
    sc = load_scenario(EXAMPLES / f"{name}.toml")
    ref = reference_for(sc)
    tr = simulate(sc)
    assert all(e.kind is EventKind.SWITCH for e in tr.events), "the run should stay in contact"
    got = [e for e in tr.events if e.kind is EventKind.SWITCH]
    assert len(ref) > 10
    assert len(got) == len(ref)
    with mp.workdps(DPS):
        for i, ((t_ref, surface, mass), event) in enumerate(zip(ref, got, strict=True)):
            assert event.surface.value == surface, f"event {i}"
            assert event.mode_after.mass == mass, f"event {i}"
            error = abs(mp.mpf(event.t) - t_ref)
            assert error <= TOLERANCE, f"event {i} ({surface}): {event.t!r} vs {mp.nstr(t_ref, 40)}"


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
    """The 1e-12 s comparison is discriminating: a 1e-9 relative error in m_max is caught."""
    sc = load_scenario(EXAMPLES / "paper_mass.toml")
    got = [e.t for e in simulate(sc).events if e.kind is EventKind.SWITCH]
    wrong = mass_case_event_times(10.0, 20.0 * (1 + 1e-9), B, K, FF)
    assert len(wrong) == len(got)
    with mp.workdps(DPS):
        assert max(abs(mp.mpf(t) - r[0]) for t, r in zip(got, wrong, strict=True)) > TOLERANCE


def test_reference_rejects_uncovered_cases() -> None:
    with pytest.raises(ValueError, match="underdamped"):
        mass_case_event_times(10.0, 20.0, 1.0e4, 1.0, FF)
    with pytest.raises(ValueError, match="contact lost"):
        mass_case_event_times(10.0, 20.0, B, K, -FF, x0=0.001)
