"""Scopes that are stated and sound: every defect of the review gives a refusal or an honest
partial certificate, decided in one place for certify, verify and sweep."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import paper_scenario

from hybrid import (
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
    half_cycle_map,
    sampled_stability,
    simulate,
)
from proofs.certificates.checkers.scope import certificate_scope
from proofs.certificates.issuers.certify import EXIT_CODES, certify


def _sampled(robot_mass: float, rate: float) -> Scenario:
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    0.5, sampling=Sampling(rate, robot_mass))


def test_the_sampled_loop_of_a_50_kg_robot_at_100_hz_is_not_given_the_ideal_certificate() -> None:
    # (at 1 kHz the sector certificate now proves the switched loop stable, though both modes are unstable)
    scenario = _sampled(50.0, 100.0)
    modes = {m.mass: m for m in sampled_stability(scenario)}
    assert modes[10.0].spectral_radius > 1.0  # its m_min mode is unstable there (the reason it matters)
    cert = certify(scenario, sectors=8)
    # the sampled-data certificate is searched, and not found: failed (1), never the ideal loop's certificate
    assert cert.status == "infeasible" and cert.exit_code == 1 and not cert.certified
    assert cert.kind == cert.document["kind"] == "sampled-piecewise-quadratic"
    assert "sampled-data loop" in cert.summary and "M_d = 10 kg: unstable" in cert.summary
    assert "lyapunov" not in cert.document and cert.document["pieces"] is None
    assert cert.document["covers"]["loop"].startswith("sampled-data loop at 100 Hz")


def test_an_undamped_oscillator_with_a_zero_band_is_not_stable_and_never_certified() -> None:
    scenario = Scenario(Impedance(10.0, 0.0, 0.0, 1000.0), Environment(1.0e5, 0.0, 0.0),
                        (FeedforwardSwitching(1000.0, 1000.0),), 2.0, 0.01, 0.1)  # stays in contact
    cert = certify(scenario)
    assert cert.status == "not-stable" and cert.exit_code == 1
    # the oracle: the energy of the undamped oscillator is conserved along the exact run
    traj = simulate(scenario)
    s = traj.sample(np.linspace(0.0, 2.0, 2001))
    energy = 10.0 * s["velocity"] ** 2 / 2 + 1.0e5 * (s["position"] - 0.01) ** 2 / 2
    assert np.ptp(energy) <= 1e-9 * energy.max()
    # a band, or damping, is what the proof needs: then it is certified
    for law, env in ((FeedforwardSwitching(1000.0, 1001.0), Environment(1.0e5, 0.0, 0.0)),
                     (FeedforwardSwitching(1000.0, 1000.0), Environment(1.0e5, 1.0, 0.0))):
        ok = Scenario(Impedance(10.0, 0.0, 0.0, 1000.0), env, (law,), 2.0)
        assert certify(ok).certified, (law, env)


@pytest.mark.parametrize("policy", ["skip", "readjust-paper", "readjust-midpoint"])
def test_the_band_certificate_requires_the_allow_policy(policy: str) -> None:
    cert = certify(paper_scenario(FeedforwardSwitching(1000.0, 1200.0, policy)))
    assert cert.status == "not-covered" and cert.exit_code == 3 and "'allow'" in cert.summary


def test_readjust_paper_really_leaves_the_surface() -> None:
    """Why the band certificate must not be issued for it: the robot leaves and re-impacts hard."""
    traj = simulate(paper_scenario(FeedforwardSwitching(1000.0, 1200.0, "readjust-paper")))
    assert any(e.kind == "separation" for e in traj.events)
    assert max(p.force for p in traj.peaks) > 3500.0


def test_both_laws_and_the_stiffness_law_are_out_of_scope() -> None:
    """Both laws together have their own kind now (the band, by the energy argument); law (52) stays
    out of scope, and both laws with no damping and a zero band are never certified."""
    from hybrid import StiffnessSwitching

    both = certify(paper_scenario(MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1200.0)))
    assert both.status == "certified" and both.exit_code == 0 and both.kind == "mass-feedforward-band"
    assert "band" in both.summary and both.document["rate_to_band"]["alpha"] > 0
    bare = Scenario(Impedance(10.0, 0.0, 0.0, 1000.0), Environment(1.0e5, 0.0, 0.0),
                    (MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1000.0)), 0.5)
    refused = certify(bare)
    assert refused.status == "not-covered" and refused.exit_code == 3 and "never certified" in refused.summary
    stiff = certify(paper_scenario(StiffnessSwitching(0.0, 5.0e4)))
    assert stiff.status == "not-covered" and "(52)" in stiff.summary


def test_sweep_and_certify_decide_coverage_in_the_same_place() -> None:
    """The mass + feedforward laws: a band certificate, whose rate toward the band the sweep gives
    (at most certify's); the sampled loop: NaN with a note naming its kind."""
    from analysis.sweep import certificate_column, certified_rates

    scenarios = [paper_scenario(MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1200.0)),
                 paper_scenario(MassSwitching(10.0, 20.0)),
                 _sampled(50.0, 100.0)]
    rates, notes = certificate_column(scenarios, sectors=8)
    assert np.array_equal(certified_rates(scenarios, sectors=8), rates, equal_nan=True)
    assert certificate_scope(scenarios[0]).kind == "mass-feedforward-band"
    band = certify(scenarios[0], sectors=8).document["rate_to_band"]
    assert 0 < rates[0] <= band["alpha"] * (1 + 1e-12) and notes[0].endswith("the rate toward the band")
    assert rates[1] > 0 and notes[1].startswith("certified")
    assert rates[1] <= certify(scenarios[1], sectors=8).document["alpha"] * (1 + 1e-12)
    assert math.isnan(rates[2]) and "sampled-piecewise-quadratic" in notes[2]  # the sweep gives no sampled rate


def test_an_undamped_constant_mass_reports_rate_zero_not_minus_zero() -> None:
    scenario = Scenario(Impedance(10.0, 0.0, 0.0, 1000.0), Environment(1.0e5, 0.0, 0.0), (), 0.5)
    assert half_cycle_map(10.0, 10.0, 1.0e5, 0.0).rate == 0.0
    cert = certify(scenario, sectors=8)
    rate = cert.document["exact_rate"]
    assert rate == 0.0 and math.copysign(1.0, rate) == 1.0
    assert cert.status == "infeasible" and cert.exit_code == 1  # V constant: no decay to certify


def test_every_status_has_an_exit_code() -> None:
    assert EXIT_CODES == {"certified": 0, "infeasible": 1, "not-stable": 1, "partial": 1, "inconclusive": 3,
                          "not-covered": 3}


def test_the_cqlf_verdict_is_undecided_when_the_sdp_and_the_exact_test_disagree(monkeypatch) -> None:
    from proofs.certificates.checkers import exact
    from proofs.certificates.issuers.search import build_problem, search_cqlf

    problem = build_problem(paper_scenario(MassSwitching(10.0, 10.2)), sectors=8)  # mu = 1.02 < (1 + 2 zeta)^2
    honest = search_cqlf(problem)
    assert honest.verdict == "exists" and honest.sdp_verdict == "exists"  # exactly re-checked P
    assert honest.analytic_verdict == "undecided"  # two zeta ends (outward rounding): four matrices, not a pair
    monkeypatch.setattr(exact, "shorten_narendra", lambda A1, A2: False)
    forged = search_cqlf(problem)
    assert forged.analytic_verdict == "none" and forged.sdp_verdict == "exists" and forged.verdict == "undecided"
    assert forged.summary.startswith("whether a common quadratic function exists is undecided")


def test_every_certificate_states_what_it_does_not_cover() -> None:
    for scenario in (paper_scenario(MassSwitching(10.0, 20.0)), paper_scenario(FeedforwardSwitching(1000.0, 1200.0))):
        cert = certify(scenario, sectors=8)
        assert cert.certified
        if cert.document["covers_contact_loss"]:  # K_d = 0, ff > 0: the band's extension (P9 §3), law (39)'s (P13 §3)
            assert cert.kind in ("feedforward-band", "piecewise-quadratic")
            assert "not covered: solutions with infinitely many events" in cert.summary
        else:
            assert "not covered: free motion and contact loss" in cert.summary
        assert cert.document["covers"]["not_covered"] and cert.document["covers"]["loop"].startswith("ideal")


# -- a rest point outside the contact region (P12, section 9) -------------------------------------
def _ff(ff: float, *laws) -> Scenario:
    """The paper's set with the feedforward ``ff`` [N]."""
    return Scenario(Impedance(10.0, 10.0, 0.0, ff), Environment(1.0e5, 10.0, 0.0), laws, 0.5)


OUTSIDE = {  # each: the certified set would lie (partly) at x <= x_e, where the robot has left the surface
    "law (39), ff = -1000 N": _ff(-1000.0, MassSwitching(10.0, 20.0)),
    "no law, ff = -1000 N": _ff(-1000.0),
    "no law, ff = 0": _ff(0.0),  # x* = x_e: zero force, on the boundary
    "band [-200, -100] N": _ff(-150.0, FeedforwardSwitching(-200.0, -100.0)),
    "band [-100, 200] N": _ff(100.0, FeedforwardSwitching(-100.0, 200.0)),  # partly outside
    "both laws, band [-200, -100] N": _ff(-150.0, MassSwitching(10.0, 20.0), FeedforwardSwitching(-200.0, -100.0)),
    "K_d x_e > ff": Scenario(Impedance(10.0, 10.0, 1.0e4, 50.0), Environment(1.0e5, 10.0, 0.01),
                             (MassSwitching(10.0, 20.0),), 0.5),  # ff - K_d x_e = 50 - 100 < 0
    "sampled, ff = -1000 N": Scenario(Impedance(10.0, 10.0, 0.0, -1000.0), Environment(1.0e5, 10.0, 0.0),
                                      (MassSwitching(10.0, 20.0),), 0.5, sampling=Sampling(1.0e3, 20.0)),
}


@pytest.mark.parametrize("name", list(OUTSIDE))
def test_a_rest_point_outside_the_contact_is_refused_not_certified(name: str) -> None:
    """A negative feedforward was certified (exit 0, "convergence to the band"), though the robot
    leaves the surface at once: the statement is about the contact dynamics x > x_e only. The
    oracle: x* - x_e = (ff - K_d x_e)/(K_d + K_e), whose sign is that of ff - K_d x_e."""
    scenario = OUTSIDE[name]
    scope = certificate_scope(scenario)
    assert scope.kind is None and scope.verdict == "out-of-scope", scope
    assert "x* < x_e" in scope.reason or "x* = x_e" in scope.reason, scope.reason
    cert = certify(scenario, sectors=8)
    assert cert.status == "not-covered" and cert.exit_code == 3 and cert.summary.startswith("cannot decide")
    assert scope.reason in cert.summary


def test_the_rest_point_check_is_exact_at_the_boundary() -> None:
    """``ff = K_d x_e`` (200 N/m x 0.5 m) puts x* on the surface (refused); one ulp more force puts it
    inside (covered)."""
    def at(ff: float) -> Scenario:
        return Scenario(Impedance(10.0, 10.0, 200.0, ff), Environment(1.0e5, 10.0, 0.5),
                        (MassSwitching(10.0, 20.0),), 0.5, 0.5)

    assert "x* = x_e" in certificate_scope(at(100.0)).reason
    assert "x* < x_e" in certificate_scope(at(math.nextafter(100.0, 0.0))).reason
    assert certificate_scope(at(math.nextafter(100.0, math.inf))).covered


def test_the_rest_point_refusal_is_shared_by_verify_and_sweep(tmp_path, capsys) -> None:
    """One place decides it: verify rebuilds the scope from the document's scenario (a certified
    document whose feedforward is edited to -1000 N is rejected), and the sweep notes it."""
    from analysis.cli import main
    from analysis.sweep import certificate_column
    from proofs import verify_certificate

    doc = certify(paper_scenario(MassSwitching(10.0, 20.0)), sectors=8).document
    assert doc["status"] == "certified"
    forged = {**doc, "scenario": {**doc["scenario"], "impedance": {**doc["scenario"]["impedance"],
                                                                   "feedforward": -1000.0}}}
    check = verify_certificate(forged)
    assert not check.ok and any("x* < x_e" in f for f in check.failures), check.failures
    rates, notes = certificate_column([OUTSIDE["law (39), ff = -1000 N"]], sectors=8)
    assert math.isnan(rates[0]) and notes[0].startswith("not covered") and "x* < x_e" in notes[0]
    path = tmp_path / "negative.toml"
    path.write_text("[impedance]\nmass = 10.0\ndamping = 10.0\nstiffness = 0.0\nfeedforward = -150.0\n"
                    "[environment]\nstiffness = 1.0e5\ndamping = 10.0\n[switching.feedforward]\nmin = -200.0\n"
                    "max = -100.0\n[simulation]\nduration = 0.5\n")
    assert main(["certify", str(path)]) == 3
    out = capsys.readouterr().out
    assert out.startswith("cannot decide") and "x* < x_e" in out and "convergence to the band" not in out
