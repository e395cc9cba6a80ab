"""LMI certificates: the normalized oracle, exact re-checks, rates, robustness, honesty."""

from __future__ import annotations

import copy
import math
from fractions import Fraction

import numpy as np
import pytest
from conftest import paper_scenario
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid import EnvironmentBox, FeedforwardSwitching, MassSwitching, half_cycle_map, simulate
from proofs.certificates.checkers.exact import check_lyapunov, frac_matrix
from proofs.certificates.checkers.verify import verify_certificate
from proofs.certificates.issuers.certify import certify, check_along_trajectory, lyapunov_value
from proofs.certificates.issuers.search import MassSwitchingProblem, build_problem, exact_rate, search_cqlf, search_pwq

PAPER = paper_scenario(MassSwitching(10.0, 20.0))


def _problem(mu: float, zeta: float, sectors: int = 8) -> MassSwitchingProblem:
    z = Fraction(zeta)
    return MassSwitchingProblem(Fraction(1), Fraction(mu), (z, z), (1.0, 1.0), (2 * zeta, 2 * zeta), sectors)


@settings(max_examples=25, deadline=None)
@given(mu=st.floats(1.0, 4.0), zeta=st.floats(0.0, 0.6))
def test_cqlf_exists_iff_mu_below_one_plus_two_zeta_squared(mu: float, zeta: float) -> None:
    """Normalized oracle: a common quadratic function exists iff mu < (1 + 2 zeta)^2 (from
    Shorten-Narendra: A1 A2 has a negative real eigenvalue iff sqrt(mu) - 1 >= 2 zeta)."""
    bound = (1 + 2 * zeta) ** 2
    if abs(mu - bound) < 0.02 * bound:
        return  # too close to the boundary for a numerical SDP to decide
    res = search_cqlf(_problem(mu, zeta))
    expected = "exists" if mu < bound else "none"
    assert res.analytic_verdict == expected  # exact rational Shorten-Narendra: decisive for one pair
    assert res.sdp_verdict in (expected, "undecided")  # the SDP never contradicts it
    assert res.verdict == expected
    assert ("<" if mu < bound else ">=") in res.normalized["oracle"]  # the relation that holds is printed


def test_paper_parameters_certified_at_90_percent_of_the_exact_rate_with_no_cqlf() -> None:
    cert = certify(PAPER, sectors=32)
    doc = cert.document
    assert cert.certified and doc["exact_check"]["ok"]
    assert doc["exact_rate"] == pytest.approx(half_cycle_map(10, 20, 1e5, 20).rate, rel=1e-12)
    assert 0.9 * doc["exact_rate"] <= doc["alpha"] <= doc["exact_rate"]
    # exact Shorten-Narendra proves no CQLF; the SDP margin (-2.6e-11) is solver noise: undecided by itself
    assert doc["cqlf"]["analytic_verdict"] == "none" and doc["cqlf"]["sdp_verdict"] == "undecided"
    assert doc["cqlf"]["verdict"] == "none" and "mu = m_max/m_min = 2 >= (1 + 2 zeta)^2 = 1.0404" in cert.summary
    assert verify_certificate(doc, PAPER).ok  # independent, model-bound re-check of the document
    assert check_along_trajectory(PAPER, cert) <= 1.0 + 1e-9  # V decays at least at the rate


def test_refinement_never_lowers_alpha() -> None:
    """The uniform sector sets are nested (4 | 8 | 16), so the feasible sets are too; bisection
    resolves alpha to 1e-3 relative (the adaptive rays of different counts are not nested)."""
    alphas = [search_pwq(build_problem(PAPER, sectors=n, placement="uniform")).alpha for n in (4, 8, 16)]
    for coarse, fine in zip(alphas, alphas[1:], strict=False):
        assert fine >= coarse * (1 - 2e-3)
    assert alphas[-1] <= exact_rate(build_problem(PAPER)) / build_problem(PAPER).worst_time_scale


def test_reversed_law_is_unstable_and_never_certified() -> None:
    """m_max while decelerating: the half-cycle factor exceeds 1, and no certificate is found."""
    assert half_cycle_map(20.0, 10.0, 1e5, 20.0).rate < 0
    problem = build_problem(PAPER, sectors=16)
    reversed_problem = MassSwitchingProblem(problem.m_max, problem.m_min, problem.zeta, problem.stiffness,
                                            problem.damping, 16)
    res = search_pwq(reversed_problem)
    assert res.status == "infeasible" and res.alpha is None


def test_perturbed_certificate_fails_the_exact_check() -> None:
    full = certify(PAPER, sectors=8).document
    doc = full["lyapunov"]

    def verify_certificate(lyap):  # the lyapunov part against the rebuilt model of the document
        return check_lyapunov(lyap, Fraction(10), Fraction(20), tuple(Fraction(z) for z in full["zeta"]))

    assert verify_certificate(doc).ok
    bad = copy.deepcopy(doc)
    P = frac_matrix(bad["sectors"][3]["P"])
    bad["sectors"][3]["P"][1][1] = str(P[1][1] * Fraction(1, 3))
    assert not verify_certificate(bad).ok
    bad = copy.deepcopy(doc)
    bad["alpha"] = str(Fraction(bad["alpha"]) * 3)
    assert not verify_certificate(bad).ok
    bad = copy.deepcopy(doc)
    bad["continuity"][0]["ray"] = ["1", "1/7"]  # a ray the matrices were not built to agree on
    assert not verify_certificate(bad).ok


def test_robust_certificate_over_the_environment_box_holds_on_a_fine_grid() -> None:
    """K_e in [1e4, 1e6], B_e in [5, 50]: certified at the two ends of the zeta interval; the
    decrease conditions are then checked exactly at a 7 x 7 grid of the box, and the rate along
    simulated runs at corners of the box."""
    box = EnvironmentBox((1.0e4, 1.0e6), (5.0, 50.0))
    cert = certify(PAPER, box, sectors=32)
    assert cert.certified, cert.summary
    doc = cert.document
    lyap = doc["lyapunov"]
    problem = build_problem(PAPER, box, sectors=32)
    alpha = Fraction(lyap["alpha"])
    for Ke in np.geomspace(1e4, 1e6, 7):
        for Be in np.linspace(5.0, 50.0, 7):
            zeta = Fraction((10.0 + Be) / (2 * math.sqrt(Ke * 10.0)))
            assert problem.zeta[0] <= zeta <= problem.zeta[1]
            grid_doc = copy.deepcopy(lyap)
            for s in grid_doc["sectors"]:
                s.pop("vertices_note", None)
                lam_lo, lam_hi = (Fraction(x) for x in s["lambda"])
                w = (zeta - problem.zeta[0]) / (problem.zeta[1] - problem.zeta[0])
                A = frac_matrix(s["vertices"][0])
                r = -A[1][0]
                s["vertices"] = [[["0", "1"], [str(-r), str(-2 * zeta * r)]]]
                s["lambda"] = [str((1 - w) * lam_lo + w * lam_hi)]
            assert check_lyapunov(grid_doc, Fraction(10), Fraction(20), (zeta, zeta)).ok, (Ke, Be)
    assert alpha > 0
    for Ke, Be in ((1.0e4, 5.0), (1.0e6, 50.0), (1.0e5, 5.0)):
        sc = paper_scenario(MassSwitching(10.0, 20.0))
        sc = type(sc)(sc.impedance, type(sc.environment)(Ke, Be, 0.0), sc.switching, 0.3, 0.0, 0.0)
        assert check_along_trajectory(sc, cert) <= 1.0 + 1e-9


def test_solver_statuses_are_mapped_honestly(monkeypatch: pytest.MonkeyPatch) -> None:
    from proofs.certificates.issuers import search as certificates

    problem = build_problem(PAPER, sectors=8)
    for status in ("optimal_inaccurate", "infeasible", "solver_error: boom"):
        monkeypatch.setattr(certificates.CompiledSearch, "solve", lambda self, a, s=status: (s, 1.0))
        res = search_pwq(problem)
        assert res.status != "certified" and res.alpha is None and res.document is None
        expected = "infeasible" if status == "infeasible" else "inconclusive"
        assert res.status == expected, status


def test_feedforward_law_gets_the_band_certificate() -> None:
    cert = certify(paper_scenario(FeedforwardSwitching(1000.0, 1200.0)))
    assert cert.certified and cert.kind == "feedforward-band"
    assert "cannot be certified" in cert.summary  # no certificate of convergence to a point
    # the run ends on the band: force between ff_min and ff_max at rest
    traj = simulate(paper_scenario(FeedforwardSwitching(1000.0, 1200.0), duration=2.0))
    assert traj.sliding is not None and 1000.0 <= traj.sliding.force <= 1200.0


def test_lyapunov_value_is_continuous_across_internal_rays() -> None:
    """Evaluated by sector lookup on either side of every internal ray, V agrees (the exact
    check proves it on the ray); across the axes it may drop (the decrease conditions)."""
    cert = certify(PAPER, sectors=16)
    lyap = cert.document["lyapunov"]
    for c in lyap["continuity"]:
        phi = math.atan2(float(Fraction(c["ray"][1])), float(Fraction(c["ray"][0])))
        V = lyapunov_value(lyap, 1.0, np.cos([phi - 1e-9, phi + 1e-9]), np.sin([phi - 1e-9, phi + 1e-9]))
        assert V[0] > 0 and V[0] == pytest.approx(V[1], rel=1e-7)
    theta = np.linspace(0, 2 * np.pi, 2001)
    assert np.all(lyapunov_value(lyap, 1.0, np.cos(theta), np.sin(theta)) > 0)


def test_missing_solver_is_reported_and_no_success_is_claimed(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    import json

    from analysis.cli import main
    from proofs.certificates.issuers import search as certificates

    monkeypatch.setattr(certificates, "SOLVER", "NO_SUCH_SOLVER")
    out = tmp_path / "cert.json"
    assert main(["certify", "example:paper_mass", "--sectors", "8", "--json", str(out)]) == 3  # cannot decide
    doc = json.loads(out.read_text())
    assert doc["status"] == "inconclusive" and "NO_SUCH_SOLVER" in doc["solver_status"]
    assert doc["lyapunov"] is None and doc["alpha"] is None


def test_results_do_not_depend_on_the_units() -> None:
    """Lengths in mm instead of m (masses, dampings and stiffnesses / 1000 in N, mm, s): the
    normalised problem is the same, and so are the certified and exact rates. The ill-scaled
    K_e = 1e9, M = 1e-3 is certified as well (the time scale w_K normalises it)."""
    from hybrid import Environment, Impedance, Scenario

    si = certify(PAPER, sectors=16).document
    mm = Scenario(Impedance(10e-3, 10e-3, 0.0, 1000.0), Environment(1e2, 10e-3, 0.0), (MassSwitching(10e-3, 20e-3),),
                  0.5)
    doc = certify(mm, sectors=16).document
    assert doc["alpha"] == pytest.approx(si["alpha"], rel=1e-9)
    assert doc["exact_rate"] == pytest.approx(si["exact_rate"], rel=1e-9)
    stiff = Scenario(Impedance(1e-3, 0.1, 0.0, 1.0), Environment(1e9, 0.1, 0.0), (MassSwitching(1e-3, 2e-3),), 1e-3)
    doc = certify(stiff, sectors=16).document
    assert doc["status"] == "certified" and doc["alpha"] <= doc["exact_rate"]


# -- P9 section 4: adaptive rays at large mass ratios, the exact rate beyond critical damping --------
def _mass_ratio_scenario(mu: float, zeta: float, duration: float = 0.5):
    """The paper's impedance with m_min = 10, m_max = 10 mu and B_e set for ``zeta = B / (2 sqrt(K m_min))``
    (K = 1e5 N/m: w_K = 100 1/s)."""
    from hybrid import Environment, Impedance, Scenario

    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 2000.0 * zeta - 10.0, 0.0),
                    (MassSwitching(10.0, 10.0 * mu),), duration)


@pytest.mark.parametrize(("mu", "zeta", "uniform_ratio"), [
    (50, 0.01, 0.578), (50, 0.5, 0.474), (20, 0.99, 0.421),  # the measured hard points of the issue
    (50, 0.99, None), (20, 1.5, None), (50, 2.0, None),       # the hardest, and two beyond critical damping
])
def test_default_certificate_reaches_90_percent_of_the_exact_rate_at_large_mass_ratios(
        mu: float, zeta: float, uniform_ratio: float | None) -> None:
    cert = certify(_mass_ratio_scenario(mu, zeta))
    doc = cert.document
    assert cert.certified and doc["exact_check"]["ok"], cert.summary
    assert doc["exact_rate_source"] == ("half-cycle map" if zeta < 1 else "slow eigenvalue")
    assert 0.9 * doc["exact_rate"] <= doc["alpha"] <= doc["exact_rate"]
    assert verify_certificate(doc, _mass_ratio_scenario(mu, zeta)).ok
    if uniform_ratio is not None:  # the old equal angles at 32 sectors, for comparison
        problem = build_problem(_mass_ratio_scenario(mu, zeta), sectors=32, placement="uniform")
        old = search_pwq(problem).alpha * problem.worst_time_scale / doc["exact_rate"]
        assert old == pytest.approx(uniform_ratio, abs=0.01)


def test_beyond_critical_damping_the_exact_rate_is_the_slow_eigenvalue_of_the_simulation() -> None:
    """zeta = 1.5, mu = 20: the m_min mode does not oscillate, the half-cycle map does not exist, and
    the trajectory ends on the slow eigenvector of the m_min mode: the state's decay over the end of
    a simulated run is the slow eigenvalue; the certified rate is below it and V decays at least at
    the certified rate along the run."""
    sc = _mass_ratio_scenario(20, 1.5, duration=0.3)
    cert = certify(sc)
    doc = cert.document
    slow = 100.0 * (1.5 - math.sqrt(1.5 ** 2 - 1.0))  # w_K (zeta - sqrt(zeta^2 - 1))
    assert doc["exact_rate"] == pytest.approx(slow, rel=1e-12) and doc["exact_rate_source"] == "slow eigenvalue"
    traj = simulate(sc)
    t = np.array([0.2, 0.3])  # after the m_max phase (about 0.07 s) and the fast mode's transient
    s = traj.sample(t)
    norm = np.hypot(s["velocity"], s["acceleration"] / 100.0)
    simulated = -math.log(norm[1] / norm[0]) / (t[1] - t[0])
    assert simulated == pytest.approx(slow, rel=1e-6)
    assert doc["alpha"] <= simulated
    assert check_along_trajectory(sc, cert) <= 1.0 + 1e-9


def test_checker_rebuilds_the_exact_rate_source() -> None:
    sc = _mass_ratio_scenario(20, 1.5)
    doc = certify(sc, sectors=8).document
    assert verify_certificate(doc).ok
    for wrong in ("half-cycle map", None, "simulation"):
        bad = copy.deepcopy(doc)
        bad["exact_rate_source"] = wrong
        check = verify_certificate(bad)
        assert not check.ok and any("exact_rate_source" in f for f in check.failures)
    bad = copy.deepcopy(doc)
    del bad["exact_rate_source"]
    assert not verify_certificate(bad).ok


@pytest.mark.parametrize(("m_max", "box", "source"), [
    (200.0, EnvironmentBox((1.0e4, 1.0e6), (5.0, 50.0)), "half-cycle map"),
    (200.0, EnvironmentBox((1.0e5, 4.0e5), (1500.0, 3000.0)), "half-cycle map and slow eigenvalue"),
])
def test_robust_box_loses_no_more_than_the_box_forces(m_max: float, box: EnvironmentBox, source: str) -> None:
    """The certified normalised rate is at least 90 % of the least exact normalised rate over the
    box's zeta interval (which every zeta of the interval attains: what the box forces on one
    certificate for the box), and the physical rate is below the exact rate minimum over the box."""
    from hybrid.return_map import exact_decay_rate

    sc = paper_scenario(MassSwitching(10.0, m_max))
    cert = certify(sc, box)
    doc = cert.document
    assert cert.certified and doc["exact_rate_source"] == source, cert.summary
    problem = build_problem(sc, box)
    mu = float(problem.m_max / problem.m_min)
    zetas = np.linspace(float(problem.zeta[0]), float(problem.zeta[1]), 401)
    forced = min(exact_decay_rate(1.0, mu, 1.0, 2.0 * z)[0] for z in zetas)
    assert 0.9 * forced <= doc["alpha_normalized"] <= forced
    assert doc["exact_rate"] == pytest.approx(exact_rate(problem, grid=9), rel=1e-12)
    assert doc["alpha"] <= doc["exact_rate"]
    assert verify_certificate(doc, sc, box).ok


@settings(max_examples=40, deadline=None)
@given(mu=st.floats(1.0, 200.0), zeta=st.floats(0.0, 5.0), width=st.floats(0.0, 2.0),
       sectors=st.sampled_from([4, 8, 12, 32, 40, 64]), placement=st.sampled_from(["adaptive", "uniform"]))
def test_rays_are_exact_consecutive_and_contain_the_axes(mu: float, zeta: float, width: float, sectors: int,
                                                         placement: str) -> None:
    z = (Fraction(zeta), Fraction(zeta + width))
    problem = MassSwitchingProblem(Fraction(1), Fraction(mu), z, (1.0, 1.0), (1.0, 1.0), sectors, placement)
    rays = problem.rays
    assert len(rays) == sectors and all(isinstance(c, Fraction) for r in rays for c in r)
    angles = [math.atan2(float(r[1]), float(r[0])) % (2 * math.pi) for r in rays]
    assert angles == sorted(angles) and angles[0] == 0.0
    n_max, n_min = problem.split
    assert 2 * (n_max + n_min) == sectors and n_max >= 1 and n_min >= 1
    for k, axis in zip((0, n_max, n_max + n_min, 2 * n_max + n_min), ((1, 0), (0, 1), (-1, 0), (0, -1)), strict=True):
        assert rays[k] == axis
    for s in range(sectors):
        (a, b), (c, d) = problem.sector_rays(s)
        assert a * d - b * c > 0  # an opening in (0, pi)
    assert all(lo > 0 and hi > 0 for lo, hi in problem.scales)


def test_one_compiled_problem_serves_every_ray_placement() -> None:
    """The rays are Parameters of the compiled problem: a problem of another mass ratio and damping
    (other rays) on the cached compiled problem gives the certificate of its own compiled problem."""
    from proofs.certificates.issuers.search import compiled_problem

    comp = compiled_problem(16, 1)
    for mu, zeta in ((50, 0.5), (2, 1.5)):
        problem = _problem(mu, zeta, sectors=16)
        on_cache, own = search_pwq(problem, compiled=comp), search_pwq(problem)
        assert on_cache.status == own.status == "certified"
        assert on_cache.alpha == pytest.approx(own.alpha, rel=3e-3)
        assert check_lyapunov(on_cache.document, problem.m_min, problem.m_max, problem.zeta).ok
