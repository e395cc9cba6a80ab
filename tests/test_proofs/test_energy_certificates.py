"""The energy certificate of both laws (39) + (56) and of contact loss (P9 sections 2 and 3).

Oracles: the exact hybrid engine (``hybrid.simulate``: the energy along its segments, its events on
``xddot = 0``, its impact velocities) and section 4's Lambert-W closed form (:mod:`proofs.symbolic.rebound`).
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import json
import math
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from conftest import paper_scenario

from hybrid import (
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Scenario,
    load_scenario,
    simulate,
)
from proofs import verify_certificate
from proofs.certificates.checkers.scope import MASS_FEEDFORWARD_BAND, certificate_scope
from proofs.certificates.issuers.band import energy_identities_hold
from proofs.certificates.issuers.certify import certify

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def both_laws_full_task() -> Scenario:
    """full_task_switching.toml (unilateral, K_e = 1e6, mass 1..5 kg) with law (56) added, ff in [100, 150] N."""
    base = load_scenario(EXAMPLES / "full_task_switching.toml")
    return dataclasses.replace(base, switching=(MassSwitching(1.0, 5.0), FeedforwardSwitching(100.0, 150.0)))


def both_laws_fig10() -> Scenario:
    """fig10_allow.toml (linear contact, ff 1000/1200) with law (39) added, m in [10, 20] kg."""
    base = load_scenario(EXAMPLES / "fig10_allow.toml")
    return dataclasses.replace(base, switching=(MassSwitching(10.0, 20.0), base.feedforward_law))


def bouncing(contact: str = "unilateral", B_d: float = 5.0, laws: tuple | None = None, duration: float = 2.0,
             v0: float = 2.0) -> Scenario:
    """A light robot arriving fast on a stiff surface: it leaves the surface and re-impacts several times."""
    laws = laws or (MassSwitching(1.0, 4.0), FeedforwardSwitching(20.0, 40.0))
    return Scenario(Impedance(1.0, B_d, 0.0, 20.0), Environment(1.0e6, 200.0, 0.0, contact), laws, duration,
                    -0.001, v0)


def energy_along(scenario: Scenario, per_segment: int = 9) -> tuple[np.ndarray, float]:
    """E = M v^2/2 + U(x) (U with the feedforward's potential and the environment's spring where x > x_e)
    at points of every segment of the exact run, in time order, and its scale."""
    imp, env, fl = scenario.impedance, scenario.environment, scenario.feedforward_law
    mid = (fl.ff_min + fl.ff_max) / 2
    values, scale = [], 0.0
    for seg in simulate(scenario).segments:
        tau = np.linspace(0.0, seg.t1 - seg.t0, per_segment)
        if seg.flow is None:  # sliding on xdot = 0: a rest point
            x, v, mass = np.full(tau.shape, seg.x0), np.zeros(tau.shape), seg.mode.plus.mass
        else:
            w, v = seg.flow.advance_many_rel(seg.w0, seg.v0, tau)
            x, mass = seg.flow.origin + w, seg.mode.mass
        y = np.maximum(x - env.surface, 0.0)
        U = imp.stiffness * x**2 / 2 - mid * x + env.stiffness * y**2 / 2
        values.append(mass * v**2 / 2 + U)
        scale = max(scale, float(np.max(np.abs(mid * x) + mass * v**2 + env.stiffness * y**2)))
    return np.concatenate(values), scale


def largest_rise(scenario: Scenario) -> float:
    E, scale = energy_along(scenario)
    return float(np.max(np.diff(E))) / scale


def impact_velocities(scenario: Scenario) -> list[float]:
    traj = simulate(scenario)
    return [e.velocity for e in traj.events if e.kind == "contact" and e.velocity > 0.0]


def in_band(scenario: Scenario, x: float, v: float, tol: float = 1e-6) -> bool:
    imp, env, fl = scenario.impedance, scenario.environment, scenario.feedforward_law
    f = imp.stiffness * x + env.stiffness * (x - env.surface)
    return abs(v) <= tol and fl.ff_min - tol * fl.ff_max <= f <= fl.ff_max * (1 + tol)


# -- sections 2 and 3 are certified, and the engine agrees --------------------------------------
@pytest.mark.parametrize("make", [both_laws_full_task, both_laws_fig10, bouncing,
                                  lambda: bouncing("linear")])
def test_both_laws_are_certified_and_the_energy_never_increases_along_the_exact_run(make) -> None:
    scenario = make()
    cert = certify(scenario)
    assert cert.certified and cert.exit_code == 0 and cert.kind == MASS_FEEDFORWARD_BAND
    assert "band" in cert.summary and "toward the band at a rate >=" in cert.summary
    assert cert.document["covers_contact_loss"] is True
    check = verify_certificate(cert.document, scenario)
    assert check.ok, check.failures
    assert largest_rise(scenario) <= 1e-12
    final = simulate(dataclasses.replace(scenario, duration=max(scenario.duration, 2.0))).final
    assert in_band(scenario, final.position, final.velocity), final


def test_the_energy_oracle_can_fail() -> None:
    """The monotonicity test detects a wrong energy: with the environment's spring halved in U, or
    without the active mass's jumps being taken into account (kinetic term with the wrong mass on one
    segment), E rises along the same exact run."""
    scenario = bouncing()
    env, fl = scenario.environment, scenario.feedforward_law
    s = simulate(scenario).sample(np.linspace(0.0, 0.05, 20001))
    y = np.maximum(s["position"] - env.surface, 0.0)
    half_spring = s["mass"] * s["velocity"] ** 2 / 2 - (fl.ff_min + fl.ff_max) / 2 * s["position"] + \
        env.stiffness / 2 * y**2 / 2
    assert np.max(np.diff(half_spring)) > 1e-5 * np.max(np.abs(half_spring))
    E, scale = energy_along(scenario)
    assert np.max(np.diff(E)) <= 1e-12 * scale
    assert E[0] - E[-1] > 0.5 * E[0] - (-E[-1] if E[-1] < 0 else 0)  # and it really dissipates


@pytest.mark.slow
def test_no_energy_rise_in_a_search_over_overdamped_and_underdamped_modes() -> None:
    """The counterexample search before claiming the exclusion: m_min overdamped (B_d = 2000), undamped,
    both contact models, from rest at the surface and arriving at 1 m/s; the largest relative rise."""
    worst = -math.inf
    for m_min, m_max, B_d, K_e, B_e, ff, ratio, contact, v0 in itertools.product(
            (1.0, 5.0), (5.0, 20.0), (0.0, 10.0, 2000.0), (1.0e5, 1.0e6), (0.0, 10.0, 500.0), (100.0, 1000.0),
            (1.0, 1.5), ("linear", "unilateral"), (0.0, 1.0)):
        scenario = Scenario(Impedance(m_min, B_d, 0.0, ff), Environment(K_e, B_e, 0.0, contact),
                            (MassSwitching(m_min, m_max), FeedforwardSwitching(ff, ff * ratio)), 0.3, -0.01, v0)
        if not certificate_scope(scenario).covered:
            continue
        worst = max(worst, largest_rise(scenario))
    assert worst <= 1e-12, worst


def test_on_xddot_zero_the_engine_switches_only_from_m_max_to_m_min() -> None:
    """Step 3 of the argument, against the engine: every mass switch on ``a = 0`` with ``v != 0``
    goes m_max -> m_min (also in the overdamped m_min mode, where the paper worried about a rise)."""
    seen = 0
    for B_d, contact in itertools.product((0.0, 10.0, 2000.0, 20000.0), ("linear", "unilateral")):
        scenario = bouncing(contact, B_d=B_d, duration=0.5)
        for e in simulate(scenario).events:
            if e.surface.value == "a=0" and abs(e.velocity) > 0.0 and e.mode_before.mass != e.mode_after.mass:
                assert (e.mode_before.mass, e.mode_after.mass) == (4.0, 1.0), e
                seen += 1
    assert seen > 10


def test_the_symbolic_identities_of_the_argument_hold() -> None:
    assert energy_identities_hold() == {"contact": True, "free": True, "free_inside": True, "jump_slope": True}


# -- section 3: the factor per impact -----------------------------------------------------------
@pytest.mark.parametrize("contact", ["unilateral", "linear"])
@pytest.mark.parametrize("B_d", [0.0, 5.0, 50.0])
def test_impact_velocities_decrease_at_least_by_the_reported_factor(contact: str, B_d: float) -> None:
    scenario = bouncing(contact, B_d=B_d)
    cert = certify(scenario)
    assert cert.certified and cert.document["covers_contact_loss"] is True
    r = cert.document["contact_loss"]["factor_per_impact"]["r_upper_float"]
    assert r == pytest.approx(math.sqrt(1.0 * 20.0 / (4.0 * 40.0)), rel=1e-15)
    v = impact_velocities(scenario)
    assert len(v) >= 3, v
    ratios = [b / a for a, b in itertools.pairwise(v)]
    assert max(ratios) <= r, (ratios, r)


def test_the_factor_is_the_small_damping_limit_and_bounds_the_lambert_w_closed_form() -> None:
    from proofs.symbolic.rebound import rebound
    from proofs.symbolic.symbols import B_d, v0

    m1, ff1, m2, ff2 = 1, 40, 4, 20  # away: m_min, ff_max; back: m_max, ff_min
    rb = rebound(sp.Integer(m1), sp.Integer(ff1), sp.Integer(m2), sp.Integer(ff2))
    r = math.sqrt(m1 * ff2 / (m2 * ff1))
    assert float(rb.small_damping_velocity.subs(v0, 1)) == pytest.approx(r, rel=1e-15)
    r_exact = sp.sqrt(sp.Rational(m1 * ff2, m2 * ff1))
    for speed, damping in itertools.product(("1/100", "1/2", "2", "20"), ("1/10000", "1/10", "5", "50")):
        # exact arguments: Python floats would enter as 15-digit Floats, too few near W0's branch point
        speed_q, damping_q = sp.Rational(speed), sp.Rational(damping)
        ratio = (rb.impact_velocity.subs({v0: speed_q, B_d: damping_q}) / (r_exact * speed_q)).evalf(n=60)
        assert 0 < ratio <= 1, (speed, damping, ratio)
        if damping_q * speed_q <= sp.Rational(1, 1000):  # small damping: the bound is tight
            assert ratio >= 0.999


def test_one_flight_of_the_engine_matches_the_lambert_w_closed_form() -> None:
    """Leave x = x_e at -v0 in free flight (K_d = 0): the engine's impact velocity is section 4's."""
    from proofs.symbolic.rebound import rebound
    from proofs.symbolic.symbols import B_d, v0

    rb = rebound(sp.Integer(1), sp.Integer(40), sp.Integer(4), sp.Integer(20))
    for speed, damping in ((0.5, 5.0), (2.0, 0.5), (1.0, 50.0)):
        scenario = dataclasses.replace(bouncing(B_d=damping, duration=1.0), initial_position=0.0,
                                       initial_velocity=-speed)
        first = impact_velocities(scenario)[0]
        closed = float(rb.impact_velocity.subs({v0: speed, B_d: damping}).evalf(n=50))
        assert first == pytest.approx(closed, rel=1e-9)
        assert first <= math.sqrt(1 * 20 / (4 * 40)) * speed


# -- what is refused ------------------------------------------------------------------------------
@pytest.mark.parametrize("policy", ["skip", "readjust-paper", "readjust-midpoint"])
def test_history_dependent_policies_are_never_certified(policy: str) -> None:
    for laws in ((MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1200.0, policy)),
                 (FeedforwardSwitching(1000.0, 1200.0, policy),)):
        cert = certify(paper_scenario(*laws))
        assert not cert.certified and cert.status == "not-covered" and cert.exit_code == 3, cert.summary
        assert cert.document["kind"] == "not-covered" and cert.document["covers_contact_loss"] is False


def test_readjust_paper_makes_ff_max_smaller_than_ff_min() -> None:
    """Why readjust-paper must never be certified: eq. (69) as printed gives ff_max = (f - ff_min)/2 < ff_min."""
    traj = simulate(load_scenario(EXAMPLES / "fig12_readjust_paper.toml"))
    law = traj.scenario.feedforward_law
    readjusted = [e.mode_after.feedforward for e in traj.events
                  if getattr(e.mode_after, "feedforward_state", None) == "readjusted"]
    assert readjusted and min(readjusted) < law.ff_min
    assert certify(traj.scenario).exit_code == 3


def test_both_laws_without_damping_and_with_a_zero_band_are_never_certified() -> None:
    scenario = Scenario(Impedance(10.0, 0.0, 0.0, 1000.0), Environment(1.0e5, 0.0, 0.0),
                        (MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1000.0)), 0.5)
    cert = certify(scenario)
    assert cert.status == "not-covered" and cert.exit_code == 3


@pytest.mark.parametrize(("change", "why"), [
    ({"stiffness": 100.0}, "K_d = 0"),
    ({"stiffness": 100.0, "ff": (0.0, 40.0), "surface": -0.5}, "ff_min > 0"),  # in contact: ff_min - K_d x_e = 50 N
    ({"same": True}, "r^2"),
])
def test_contact_loss_is_refused_where_the_factor_is_not_proved(change: dict, why: str) -> None:
    """K_d > 0 (another free-flight potential), ff_min <= 0 (no return), r = 1 (constant mass and
    feedforward: no geometric decrease): a certificate of the contact dynamics only."""
    imp = Impedance(1.0, 5.0, change.get("stiffness", 0.0), 20.0)
    lo, hi = change.get("ff", (20.0, 40.0))
    laws = (MassSwitching(1.0, 1.0), FeedforwardSwitching(20.0, 20.0)) if "same" in change else (
        MassSwitching(1.0, 4.0), FeedforwardSwitching(lo, hi))
    x_e = change.get("surface", 0.0)
    scenario = Scenario(imp, Environment(1.0e6, 200.0, x_e, "unilateral"), laws, 0.5, x_e)
    cert = certify(scenario)
    assert cert.certified and cert.document["covers_contact_loss"] is False
    assert cert.document["contact_loss"] is None and "covers_contact_loss: false" in cert.summary
    assert why in " ".join(cert.document["covers"]["not_covered"])
    assert verify_certificate(cert.document, scenario).ok


def test_no_law_with_unilateral_contact_does_not_cover_contact_loss() -> None:
    """Constant mass and feedforward: the factor per impact is not uniformly below 1 (without damping
    the impact velocity repeats exactly), so contact loss is never covered then."""
    for B in (5.0, 0.0):
        scenario = Scenario(Impedance(1.0, B, 0.0, 20.0), Environment(1.0e6, 40 * B, 0.0, "unilateral"), (), 1.0,
                            -0.001, 2.0)
        assert certificate_scope(scenario).covers_contact_loss is False
    v = impact_velocities(scenario)
    assert len(v) >= 3 and min(b / a for a, b in itertools.pairwise(v)) >= 1 - 1e-12


# -- tampering ------------------------------------------------------------------------------------
def _edit(doc: dict, path: str, value) -> dict:
    out = copy.deepcopy(doc)
    node = out
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[int(key)] if isinstance(node, list) else node[key]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return out


@pytest.fixture(scope="module")
def issued() -> dict:
    cert = certify(bouncing())
    assert cert.certified
    return cert.document


@pytest.mark.parametrize(("path", "value"), [
    ("contact_loss.factor_per_impact.r_squared", "1/100"),
    ("contact_loss.factor_per_impact.r_upper", "1/10"),
    ("contact_loss.factor_per_impact.r_upper_float", 0.1),
    ("band.set", "xdot = 0"),
    ("covers_contact_loss", False),
    ("scenario.switching.mass.max", 8.0),
    ("scenario.switching.mass.min", 2.0),
    ("scenario.switching.feedforward.max", 400.0),
    ("scenario.switching.feedforward.min", 1.0),
    ("scenario.impedance.stiffness", 100.0),
    ("scenario.switching.feedforward.sliding", "readjust-paper"),
    ("conditions.0.holds", False),
    ("conditions.4.value", "1/1"),
    ("dEdt.where", "B = B_d"),
    ("rate_to_band.alpha", 1.0e6),
    ("rate_to_band.statement", "V decays"),
    ("rate_to_band.lyapunov.alpha", "1000"),
    ("rate_to_band.m_max", 2.0),
    ("status", "inconclusive"),
])
def test_an_edited_document_is_rejected(issued: dict, path: str, value) -> None:
    assert verify_certificate(issued).ok
    assert not verify_certificate(_edit(issued, path, value)).ok


def test_a_contact_only_document_claiming_contact_loss_is_rejected() -> None:
    scenario = dataclasses.replace(bouncing(), impedance=Impedance(1.0, 5.0, 100.0, 20.0))
    doc = certify(scenario).document
    assert doc["covers_contact_loss"] is False and verify_certificate(doc).ok
    forged = _edit(doc, "covers_contact_loss", True)
    assert not verify_certificate(forged).ok


def test_the_certificate_covers_a_scenario_only_with_the_same_laws(issued: dict) -> None:
    assert verify_certificate(issued, bouncing()).ok
    other = bouncing(laws=(MassSwitching(1.0, 5.0), FeedforwardSwitching(20.0, 40.0)))
    assert not verify_certificate(issued, other).ok


def test_impswitch_certify_and_verify_issue_and_recheck_the_kind(tmp_path: Path) -> None:
    toml = tmp_path / "both.toml"
    toml.write_text((EXAMPLES / "full_task_switching.toml").read_text() +
                    "[switching.feedforward]\nmin = 100.0\nmax = 150.0\nsliding = \"allow\"\n")
    cert = tmp_path / "both.json"

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True,
                              cwd=ROOT, timeout=120)

    proc = run("certify", str(toml), "--json", str(cert))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    doc = json.loads(cert.read_text())
    assert doc["kind"] == MASS_FEEDFORWARD_BAND and doc["covers_contact_loss"] is True
    proc = run("verify", str(cert), str(toml))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    cert.write_text(json.dumps(_edit(doc, "contact_loss.factor_per_impact.r_squared", "1/1000")))
    assert run("verify", str(cert)).returncode == 1


def test_the_energy_checker_imports_no_solver_and_no_symbolic_algebra() -> None:
    code = ("import sys, proofs.certificates.checkers.exact_energy, proofs.certificates.checkers.verify; "
            "bad = [m for m in ('sympy', 'cvxpy', 'scipy') if m in sys.modules]; assert not bad, bad")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.returncode == 0, proc.stderr


# -- law (56) alone: the same extension over contact loss -----------------------------------------
@pytest.mark.parametrize("contact", ["unilateral", "linear"])
def test_law_56_alone_covers_contact_loss_with_the_factor_sqrt_ff_min_over_ff_max(contact: str) -> None:
    scenario = bouncing(contact, laws=(FeedforwardSwitching(20.0, 40.0),))
    cert = certify(scenario)
    assert cert.certified and cert.kind == "feedforward-band" and cert.document["covers_contact_loss"] is True
    r = cert.document["contact_loss"]["factor_per_impact"]["r_upper_float"]
    assert r == pytest.approx(math.sqrt(0.5), rel=1e-15)
    assert verify_certificate(cert.document, scenario).ok
    assert largest_rise(scenario) <= 1e-12
    v = impact_velocities(scenario)
    assert len(v) >= 3 and max(b / a for a, b in itertools.pairwise(v)) <= r
    for path, value in (("covers_contact_loss", False), ("contact_loss.factor_per_impact.r_squared", "1/4"),
                        ("contact_loss", None)):
        assert not verify_certificate(_edit(cert.document, path, value)).ok, path


def test_fig10_is_certified_over_contact_loss_and_fig11_12_are_refused() -> None:
    fig10 = certify(load_scenario(EXAMPLES / "fig10_allow.toml"))
    assert fig10.certified and fig10.document["covers_contact_loss"] is True
    for name in ("fig11_skip", "fig12_readjust_paper", "fig12_readjust_midpoint"):
        assert certify(load_scenario(EXAMPLES / f"{name}.toml")).exit_code == 3, name


def test_the_factor_per_impact_is_nearly_attained_without_damping() -> None:
    """Law (56) alone, B_d = B_e = 0 (certified: the band dissipates): the engine's ratios of impact
    velocities lie in [0.98 r, r], so the reported factor is a sharp bound, not a loose one."""
    scenario = Scenario(Impedance(1.0, 0.0, 0.0, 20.0), Environment(1.0e6, 0.0, 0.0, "unilateral"),
                        (FeedforwardSwitching(20.0, 40.0),), 2.0, -0.001, 2.0)
    cert = certify(scenario)
    assert cert.certified and cert.document["covers_contact_loss"] is True
    r = cert.document["contact_loss"]["factor_per_impact"]["r_upper_float"]
    v = impact_velocities(scenario)
    ratios = [b / a for a, b in itertools.pairwise(v)]
    assert len(ratios) >= 5 and max(ratios) <= r and ratios[0] >= 0.98 * r, (ratios, r)
    assert largest_rise(scenario) <= 1e-12


# -- the rate toward the band (the piecewise-quadratic function of the masses) -------------------
@pytest.mark.parametrize("laws", [(FeedforwardSwitching(1000.0, 1200.0),),
                                  (MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1200.0)),
                                  (MassSwitching(10.0, 20.0), FeedforwardSwitching(600.0, 2000.0))])
def test_the_rate_toward_the_band_holds_along_the_exact_run_and_a_faster_one_does_not(laws) -> None:
    from proofs.certificates.issuers.certify import check_along_trajectory

    scenario = dataclasses.replace(paper_scenario(*laws), duration=0.5)
    cert = certify(scenario)
    part = cert.document["rate_to_band"]
    assert cert.certified and part["alpha"] > 0 and verify_certificate(cert.document, scenario).ok
    assert check_along_trajectory(scenario, cert) <= 1.0 + 1e-9  # V(t) <= V(0) exp(-2 alpha t) along the run
    faster = copy.deepcopy(cert)
    faster.document["rate_to_band"]["alpha_normalized"] *= 3.0  # the oracle can fail: a rate 3x too fast
    assert check_along_trajectory(scenario, faster) > 1.0
    # the (xdot, a) flow is law (39)'s alone: the rate is at most its exact rate (half-cycle map)
    mass_only = dataclasses.replace(scenario, switching=tuple(law for law in laws if isinstance(law, MassSwitching)))
    assert part["alpha"] <= certify(mass_only, sectors=8).document["exact_rate"]
    assert verify_certificate(cert.document).rate == Fraction(part["alpha_lower_bound"])


def test_without_a_certified_function_the_band_certificate_claims_no_rate() -> None:
    from proofs.certificates.checkers.exact import NO_BAND_RATE, NO_RATE_NOTES

    scenario = paper_scenario(FeedforwardSwitching(1000.0, 1200.0))
    doc = certify(scenario).document
    stripped = {**doc, "rate": None, "rate_to_band": {"statement": NO_BAND_RATE, "note": NO_RATE_NOTES["no-decay"]}}
    check = verify_certificate(stripped)
    assert check.ok and check.rate is None  # claiming less is allowed; it then claims no rate (rate: null)
    assert not verify_certificate({**stripped, "rate": doc["rate"]}).ok  # the common rate claims one: refused
