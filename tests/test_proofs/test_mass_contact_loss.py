"""Contact loss under law (39) alone (P13 section 3): the piecewise-quadratic certificate's extension.

Oracles: the exact hybrid engine (``hybrid.simulate``: impact and separation velocities over many
multi-impact runs), the ballistic flight ``M xddot + B_d xdot = ff`` solved by hand in mpmath (one
flight), and the undamped contact phase solved by hand (four harmonic arcs, energy conserved on each).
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

import mpmath
import pytest

from hybrid import Environment, EventKind, Impedance, MassSwitching, Scenario, load_scenario, simulate
from proofs import verify_certificate
from proofs.certificates.checkers.exact_loss import fixed_mass_identities, no_loss_speed_squared
from proofs.certificates.checkers.scope import certificate_scope, mass_loss_conditions, point_box
from proofs.certificates.issuers.band import fixed_mass_identities_hold
from proofs.certificates.issuers.certify import certify

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "paper_mass_unilateral.toml"


def bouncing(m: tuple[float, float] = (1.0, 4.0), ff: float = 20.0, B_d: float = 0.0, B_e: float = 0.0,
             contact: str = "linear", v0: float = 2.0, K_e: float = 1.0e6, duration: float = 1.0) -> Scenario:
    """Law (39) alone, a light robot arriving fast on a stiff surface: several contact losses."""
    return Scenario(Impedance(m[0], B_d, 0.0, ff), Environment(K_e, B_e, 0.0, contact), (MassSwitching(*m),),
                    duration, -0.001, v0)


def events(scenario: Scenario, kind: EventKind) -> list[float]:
    return [e.velocity for e in simulate(scenario).events if e.kind == kind]


def impact_ratios(scenario: Scenario) -> list[float]:
    v = [u for u in events(scenario, EventKind.CONTACT) if u > 0.0]
    return [b / a for a, b in itertools.pairwise(v)]


def _edit(doc: dict, path: str, value) -> dict:
    out = copy.deepcopy(doc)
    node = out
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[int(key)] if isinstance(node, list) else node[key]
    node[int(keys[-1]) if isinstance(node, list) else keys[-1]] = value
    return out


@pytest.fixture(scope="module")
def paper() -> tuple[Scenario, dict, str]:
    scenario = load_scenario(EXAMPLE)
    cert = certify(scenario)
    assert cert.certified, cert.summary
    return scenario, cert.document, cert.summary


# -- the paper's mass case, unilateral, impact at 0.3 m/s ------------------------------------------
def test_the_paper_mass_case_with_unilateral_contact_is_covered_over_contact_loss(paper) -> None:
    scenario, doc, summary = paper
    assert (scenario.environment.contact, scenario.initial_velocity) == ("unilateral", 0.3)
    assert doc["kind"] == "piecewise-quadratic" and doc["covers_contact_loss"] is True
    f = doc["contact_loss"]["factor_per_impact"]
    assert (f["r"], f["r_squared"], f["r_float"]) == ("1/2", "1/4", 0.5)  # m_min/m_max = 10/20
    assert all(c["holds"] for c in doc["contact_loss"]["preconditions"])
    # V_0^2 = ff^2 (m_max - m_min) / (m_min (K_e m_min + B^2)), B = 10 + 10
    assert Fraction(doc["contact_loss"]["no_loss_below"]["V0_squared"]) == Fraction(1000**2 * 10, 10 * (10**6 + 400))
    assert "covers contact loss (unilateral contact): v_(n+1) <= r v_n per impact with r = m_min/m_max = 0.5" in summary
    check = verify_certificate(doc, scenario)
    assert check.ok, check.failures
    # the impact at 0.3 m/s is below V_0 ~ 1 m/s: the engine never leaves the surface, as stated
    assert doc["contact_loss"]["no_loss_below"]["V0_float"] > 0.3
    assert not events(scenario, EventKind.SEPARATION)


def test_impswitch_certify_and_verify_the_example(tmp_path: Path) -> None:
    out = tmp_path / "cert.json"

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True,
                              cwd=ROOT, timeout=300)

    proc = run("certify", str(EXAMPLE), "--json", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "covers contact loss (unilateral contact)" in proc.stdout
    doc = json.loads(out.read_text())
    assert doc["covers_contact_loss"] is True and doc["contact_loss"]["factor_per_impact"]["r"] == "1/2"
    proc = run("verify", str(out), str(EXAMPLE))
    assert proc.returncode == 0 and "covers contact loss and re-impact: yes" in proc.stdout, proc.stdout
    out.write_text(json.dumps(_edit(doc, "covers_contact_loss", False)))
    assert run("verify", str(out)).returncode == 1


# -- tampering: the checker rebuilds the factor and the preconditions --------------------------------
@pytest.mark.parametrize(("path", "value"), [
    ("covers_contact_loss", False),
    ("contact_loss", None),
    ("contact_loss.factor_per_impact.r", "1/4"),
    ("contact_loss.factor_per_impact.r", "3/4"),
    ("contact_loss.factor_per_impact.r_squared", "1/2"),  # the brief's sqrt(m_min/m_max) squared
    ("contact_loss.factor_per_impact.r_float", 0.25),
    ("contact_loss.no_loss_below.V0_squared", "2/1"),
    ("contact_loss.no_loss_below.V0_float", 5.0),
    ("contact_loss.preconditions.1.holds", False),
    ("contact_loss.preconditions.4.value", "1/4"),
    ("contact_loss.contact_model", "linear"),
    ("contact_loss.steps", []),
])
def test_an_edited_contact_loss_is_refused(paper, path: str, value) -> None:
    _, doc, _ = paper
    assert verify_certificate(doc).ok
    assert not verify_certificate(_edit(doc, path, value)).ok


def test_a_contact_only_document_claiming_contact_loss_is_refused(paper) -> None:
    """K_d = 100: the certificate is about the contact dynamics only; forging the coverage (with the
    honest document's contact_loss copied in) is refused, as is dropping the field."""
    _, covered, _ = paper
    scenario = dataclasses.replace(load_scenario(EXAMPLE), impedance=Impedance(10.0, 10.0, 100.0, 1000.0))
    cert = certify(scenario)
    doc = cert.document
    assert cert.certified and doc["covers_contact_loss"] is False and doc["contact_loss"] is None
    assert "covers_contact_loss: false" in cert.summary and verify_certificate(doc).ok
    assert not verify_certificate(_edit(doc, "covers_contact_loss", True)).ok
    forged = _edit(_edit(doc, "covers_contact_loss", True), "contact_loss", covered["contact_loss"])
    assert not verify_certificate(forged).ok
    missing = copy.deepcopy(doc)
    del missing["contact_loss"]
    assert not verify_certificate(missing).ok


@pytest.mark.parametrize(("change", "failed"), [
    ({"switching": ()}, ("law (39) switches the mass", "r = m_min / m_max < 1")),
    ({"switching": (MassSwitching(10.0, 10.0),)}, ("r = m_min / m_max < 1",)),
    ({"impedance": Impedance(10.0, 10.0, 50.0, 1000.0)}, ("K_d = 0",)),
    ({"impedance": Impedance(10.0, 10.0, 0.0, -10.0), "initial_position": -0.01}, ("ff > 0",)),
])
def test_contact_loss_is_not_covered_where_a_precondition_fails(change: dict, failed: tuple[str, ...]) -> None:
    """Exactly the named preconditions fail; the scope then covers the contact dynamics only (or, with
    ff <= 0, refuses: the rest point is not in contact)."""
    scenario = dataclasses.replace(load_scenario(EXAMPLE), **change)
    conditions = mass_loss_conditions(scenario, point_box(scenario))
    assert [name for name, ok, _ in conditions if not ok] == [
        name for name, _, _ in conditions if name.startswith(failed)]
    scope = certificate_scope(scenario)
    assert scope.covers_contact_loss is False
    if scope.covered:
        assert scope.kind == "piecewise-quadratic" and all(f in " ".join(scope.not_covered) for f in failed)


def test_the_checker_of_contact_loss_imports_no_solver() -> None:
    code = ("import sys, proofs.certificates.checkers.exact_loss, proofs.certificates.checkers.verify; "
            "bad = [m for m in ('sympy', 'cvxpy', 'scipy', 'clarabel') if m in sys.modules]; assert not bad, bad")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.returncode == 0, proc.stderr


# -- the identities of step 1 -------------------------------------------------------------------------
def test_the_fixed_mass_identities_hold_symbolically_and_exactly_and_can_fail() -> None:
    assert fixed_mass_identities_hold() == {"contact": True, "free": True, "free_inside": True, "jump_slope": True}
    scenario = bouncing(B_d=5.0, B_e=200.0)
    assert all(ok for _, ok, _ in fixed_mass_identities(scenario))
    with_spring = dataclasses.replace(scenario, impedance=Impedance(1.0, 5.0, 100.0, 20.0))  # K_d x xdot is left over
    assert not all(ok for _, ok, _ in fixed_mass_identities(with_spring))


# -- the factor against the engine ---------------------------------------------------------------------
RUNS = [dict(m=m, ff=ff, B_d=B_d, B_e=B_e, contact=c, v0=v0)
        for m, ff, (B_d, B_e), c, v0 in itertools.product(((1.0, 4.0), (2.0, 3.0)), (20.0, 60.0),
                                                          ((0.0, 0.0), (5.0, 0.0), (5.0, 200.0), (50.0, 200.0)),
                                                          ("linear", "unilateral"), (1.0, 3.0))]


def test_the_worst_ratio_of_impact_velocities_is_at_most_m_min_over_m_max() -> None:
    """32 multi-impact runs (masses, ff, B_d, B_e, contact model, impact velocity): every ratio
    v_(n+1)/v_n <= r = m_min/m_max as the certificate states; without damping the worst one is
    within 0.1 % of r (so r is sharp, and the brief's sqrt(m_min/m_max) is far from it)."""
    worst: dict[bool, float] = {True: 0.0, False: 0.0}
    impacts = 0
    for run in RUNS:
        scenario = bouncing(**run)
        ratios = impact_ratios(scenario)
        impacts += len(ratios)
        r = float(mass_loss_conditions(scenario, point_box(scenario))[-1][2])  # the factor the scope decides on
        assert r == run["m"][0] / run["m"][1]
        assert ratios and max(ratios) <= r, (run, ratios)
        undamped = run["B_d"] == run["B_e"] == 0.0
        worst[undamped] = max(worst[undamped], max(ratios) / r)
    print(f"worst v_(n+1)/v_n / r over {impacts} impacts: {worst[True]:.6f} undamped, {worst[False]:.6f} damped")
    assert worst[True] >= 0.999 and impacts >= 60


def test_the_certificate_states_the_factor_that_bounds_the_engine() -> None:
    scenario = bouncing(B_d=5.0, B_e=200.0, contact="unilateral")
    cert = certify(scenario)
    assert cert.certified and cert.document["covers_contact_loss"] is True
    r = cert.document["contact_loss"]["factor_per_impact"]["r_float"]
    assert r == 0.25
    ratios = impact_ratios(scenario)
    assert len(ratios) >= 3 and max(ratios) <= r
    assert verify_certificate(cert.document, scenario).ok


# -- independent closed forms ----------------------------------------------------------------------------
def flight_return_velocity(v_exit: float, m_min: float, m_max: float, ff: float, B_d: float) -> mpmath.mpf:
    """One free flight (K_d = 0, eq. 70) solved by hand: leave x_e at -v_exit under m_min (v < 0, a > 0),
    stop, come back under m_max from rest; the velocity at x_e again (mpmath, 40 digits)."""
    mpmath.mp.dps = 40
    v_e, m1, m2, f, b = (mpmath.mpf(z) for z in (v_exit, m_min, m_max, ff, B_d))
    if b == 0:
        d = m1 * v_e**2 / (2 * f)
        return mpmath.sqrt(2 * f * d / m2)
    # away: m1 v' = f - b v, v(0) = -v_e: v(t) = f/b - (f/b + v_e) exp(-b t/m1); v = 0 at t1
    t1 = m1 / b * mpmath.log(1 + b * v_e / f)
    d = -(f / b * t1 - m1 / b * (f / b + v_e) * (1 - mpmath.exp(-b * t1 / m1)))  # the distance travelled
    # back from rest: x(t) = f/b t - m2 f/b^2 (1 - exp(-b t/m2)) = d, then v = f/b (1 - exp(-b t/m2))
    t2 = mpmath.findroot(lambda t: f / b * t - m2 * f / b**2 * (1 - mpmath.exp(-b * t / m2)) - d,
                         mpmath.sqrt(2 * m2 * d / f))
    return f / b * (1 - mpmath.exp(-b * t2 / m2))


@pytest.mark.parametrize(("v_exit", "B_d"), [(0.5, 0.0), (0.5, 5.0), (2.0, 0.5), (1.0, 50.0)])
def test_one_flight_of_the_engine_matches_the_closed_form(v_exit: float, B_d: float) -> None:
    m_min, m_max, ff = 1.0, 4.0, 20.0
    scenario = dataclasses.replace(bouncing(B_d=B_d), initial_position=0.0, initial_velocity=-v_exit)
    first = [u for u in events(scenario, EventKind.CONTACT) if u > 0.0][0]
    closed = flight_return_velocity(v_exit, m_min, m_max, ff, B_d)
    assert first == pytest.approx(float(closed), rel=1e-9)
    bound = math.sqrt(m_min / m_max) * v_exit  # the flight's half of the factor: equality without damping
    assert first <= bound * (1 + 1e-12)
    if B_d == 0.0:
        assert first == pytest.approx(bound, rel=1e-12)


@pytest.mark.parametrize(("m", "ff", "v_n"), [((1.0, 4.0), 20.0, 2.0), ((2.0, 3.0), 60.0, 1.0),
                                              ((1.0, 4.0), 200.0, 0.5)])
def test_the_undamped_contact_phase_matches_the_closed_form(m: tuple[float, float], ff: float, v_n: float) -> None:
    """B = 0: four harmonic arcs with E conserved on each (m_max to a = 0, m_min to v = 0, m_max to a = 0,
    m_min to x_e) give v_exit^2 = (m_min/m_max) v_n^2 - (ff^2/K_e)(1/m_min - m_min/m_max^2) <= (m_min/m_max) v_n^2."""
    m_min, m_max = m
    K_e = 1.0e6
    scenario = dataclasses.replace(bouncing(m=m, ff=ff, duration=0.05), initial_position=0.0,
                                   initial_velocity=0.0)
    # arrive at x_e with v_n: start above the surface so that the flight under m_max ends at v_n
    scenario = dataclasses.replace(scenario, initial_position=-(m_max * v_n**2 / (2 * ff)), duration=1.0)
    traj = simulate(scenario)
    impact = next(e for e in traj.events if e.kind == EventKind.CONTACT)
    exit_ = next(e for e in traj.events if e.kind == EventKind.SEPARATION)
    assert impact.velocity == pytest.approx(v_n, rel=1e-9)
    vn = mpmath.mpf(impact.velocity)
    v_exit2 = (mpmath.mpf(m_min) / m_max) * vn**2 - mpmath.mpf(ff) ** 2 / K_e * (1 / mpmath.mpf(m_min)
                                                                               - mpmath.mpf(m_min) / m_max**2)
    assert -exit_.velocity == pytest.approx(float(mpmath.sqrt(v_exit2)), rel=1e-9)
    assert exit_.velocity**2 <= m_min / m_max * impact.velocity**2


@pytest.mark.parametrize(("B_d", "B_e"), [(0.0, 0.0), (5.0, 200.0), (50.0, 0.0)])
@pytest.mark.parametrize("contact", ["linear", "unilateral"])
def test_an_impact_below_the_stated_threshold_is_the_last(B_d: float, B_e: float, contact: str) -> None:
    """no_loss_below: after an impact slower than V_0 the engine never separates; V_0 is not vacuous:
    without damping the exact threshold (from the closed form above) is V_0 sqrt(1 + m_min/m_max)."""
    m_min, m_max, ff, K_e = 1.0, 4.0, 20.0, 1.0e6
    scenario = bouncing(B_d=B_d, B_e=B_e, contact=contact)
    V0 = math.sqrt(float(no_loss_speed_squared(scenario, point_box(scenario))))
    below = dataclasses.replace(scenario, initial_position=0.0, initial_velocity=0.999 * V0, duration=0.2)
    assert not events(below, EventKind.SEPARATION)
    if B_d == B_e == 0.0:
        exact = math.sqrt(ff**2 / K_e * (m_max**2 - m_min**2) / (m_min**2 * m_max))
        assert exact == pytest.approx(V0 * math.sqrt(1 + m_min / m_max), rel=1e-12)
        above = dataclasses.replace(below, initial_velocity=1.001 * exact)
        assert events(above, EventKind.SEPARATION)


def test_a_certificate_over_contact_loss_covers_only_scenarios_that_meet_its_preconditions(paper) -> None:
    """K_d = 1e-9 N/m: the same function still holds in contact (its zeta range encloses the scenario's),
    but contact loss is not covered for it, so the document's claim does not cover that scenario."""
    scenario, doc, _ = paper
    assert verify_certificate(doc, dataclasses.replace(scenario, initial_velocity=0.1)).ok
    other = dataclasses.replace(scenario, impedance=Impedance(10.0, 10.0, 1e-9, 1000.0))
    check = verify_certificate(doc, other)
    assert not check.ok and check.valid
    assert check.failures == ("SCENARIO: the certificate covers contact loss, the scenario does not meet its "
                              "preconditions (proofs.certificates.checkers.scope.mass_loss_conditions)",)
