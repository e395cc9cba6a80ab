"""The studies against their closed forms."""

from __future__ import annotations

import math

import pytest

from analysis.studies import quadrant_switching_portrait, rebound_study


@pytest.mark.parametrize("kind,values", [("m_max", (10.0, 50.0)), ("m_min", (5.0, 1.0)),
                                         ("ff_min", (500.0, 100.0)), ("ff_max", (2000.0, 10000.0))])
def test_contact_loss_closed_form_matches_simulation(kind: str, values: tuple[float, ...]) -> None:
    """Section 4: the impact velocity and the time to re-impact from the Lambert-W closed form of
    proofs.rebound (with the damping) equal the exact simulation of eq. (70) to 1e-9."""
    for row in rebound_study(kind, values):
        assert row.impact_velocity_sim == pytest.approx(row.impact_velocity_closed, rel=1e-9)
        assert row.return_time_sim == pytest.approx(row.return_time_closed, rel=1e-9)
        # small damping: close to v0 sqrt(m1 ff2 / (m2 ff1)) (B_d = 10 is small against ff = 1000)
        assert row.impact_velocity_sim == pytest.approx(row.small_damping_velocity, rel=2e-3)
        assert row.impact_velocity_sim < 0.1  # every switching slows the re-impact


def test_quadrant_switching_contracts_by_the_closed_form_factor() -> None:
    """Fig. 4: each axis crossing is the previous crossing of the same axis times
    sqrt(m_lo k_lo / (m_hi k_hi)) (quarter ellipses of (26)-(30))."""
    _, _, crossings = quadrant_switching_portrait(4.0, 1.0, 4.0, 1.0, 0.0, 0.1, quarters=8)
    factor = math.sqrt(1.0 * 1.0 / (4.0 * 4.0))
    v_axis = [abs(v) for x, v in crossings if x == 0.0]
    for a, b in zip(v_axis, v_axis[1:], strict=False):
        assert b == pytest.approx(a * factor, rel=1e-12)


@pytest.mark.parametrize("name", ["fig05c_mmin1", "fig06c_mmax50", "fig09b_ffmax1200", "fig13c_ffmin600", "fig11_skip"])
def test_the_report_settling_time_is_the_exact_one_of_sweeps(name: str) -> None:
    """One settling-time definition (P11): the report's summary gives the sweep's exact value, which
    lies within one step below the old 20,001-point grid estimate (the first sample back in the band)."""
    import numpy as np

    from analysis.studies import summarize
    from hybrid import load_scenario, simulate, simulate_batch

    sc = load_scenario(f"example:{name}")
    traj = simulate(sc)
    exact = float(simulate_batch([sc], record=False, settling_band=0.05).settling_time[0])  # in the batch kernel
    assert summarize(traj).settling_time == exact
    t = np.linspace(0.0, sc.duration, 20001)
    outside = np.flatnonzero(np.abs(traj.sample(t)["force"] - traj.final.force) > 0.05 * abs(traj.final.force))
    assert t[outside[-1]] <= exact <= t[outside[-1] + 1]


