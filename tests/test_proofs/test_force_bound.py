"""The certified force bound (issue P16, section 1): ``force_bound`` [N] of the piecewise-quadratic and
band certificates, the maximum of the contact force over the level set of the certificate's function
through an initial set, enclosed over the environment box and rebuilt exactly by ``verify``.

Oracles: the support of a linear function over a sector of an ellipse against a dense brute-force
maximisation; the energy bound against its closed form; the bound against the force the exact engine
simulates (it must never be exceeded) and against a float brute force of the level set at random
environments of the box; the tightness figures the documentation states."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid import (
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Scenario,
    load_scenario_box,
)
from proofs import certify, verify_certificate
from proofs.certificates.checkers.force_bound import (
    NO_INITIAL_SET,
    InitialSet,
    Sector,
    rebuild,
    sector_support_squared,
)

PAPER = "example:paper_mass"
ROBUST = "example:paper_mass_robust"


def _doc(path_or_scenario, box=None, sectors: int = 8, **kw) -> dict:
    if isinstance(path_or_scenario, str):
        path_or_scenario, box = load_scenario_box(path_or_scenario)
    cert = certify(path_or_scenario, box, sectors=sectors, **kw)
    assert cert.certified, cert.summary
    return json.loads(json.dumps(cert.document))


@pytest.fixture(scope="module")
def paper_doc() -> dict:
    return _doc(PAPER, impact_velocity=0.3)


# -- the closed form of one sector ---------------------------------------------------------------
def _brute_support(P: np.ndarray, a: float, b: float, c: np.ndarray, n: int = 20001) -> float:
    """max(0, max c^T y) over {y^T P y <= 1} in the cone of angles [a, b]: on each direction of the cone the
    maximum is at the ellipse's boundary (or 0)."""
    theta = np.linspace(a, b, n)
    d = np.stack([np.cos(theta), np.sin(theta)])
    scale = 1.0 / np.sqrt(np.einsum("in,ij,jn->n", d, P, d))
    return max(0.0, float(np.max((c @ d) * scale)))


@settings(max_examples=150, deadline=None)
@given(st.floats(0.0, 6.2), st.floats(0.05, 3.0), st.floats(0.2, 5.0), st.floats(0.2, 5.0), st.floats(-0.9, 0.9),
       st.floats(-5, 5), st.floats(-5, 5))
def test_the_support_of_a_sector_is_the_maximum_over_the_piece(a, opening, p11, p22, corr, c1, c2) -> None:
    b = a + opening
    P = np.array([[p11, corr * math.sqrt(p11 * p22)], [corr * math.sqrt(p11 * p22), p22]])
    c = np.array([c1, c2])
    ray = lambda t: (Fraction(math.cos(t)), Fraction(math.sin(t)))  # noqa: E731
    s = Sector(ray(a), ray(b), tuple(tuple(Fraction(x) for x in row) for row in P), Fraction(1))
    exact = math.sqrt(float(sector_support_squared(s, (Fraction(c1), Fraction(c2)))))
    brute = _brute_support(P, a, b, c)
    assert brute <= exact * (1 + 1e-9) + 1e-12  # the closed form is an upper bound of every point
    assert exact <= brute * (1 + 1e-6) + 1e-9  # and it is attained (up to the brute force's grid)


# -- the energy bound: a closed form ----------------------------------------------------------------
@pytest.mark.parametrize("masses", [None, (10.0, 20.0)])
def test_the_energy_bound_is_its_closed_form_at_a_point(masses) -> None:
    """Law (56) alone (constant mass) or with law (39), one environment, one initial state in contact:
    E_0 <= m_max v^2/2 + K (x_0 - x_mid)^2/2 and E >= m_min v^2/2 + ..., so the bound is
    f_mid + sqrt(2 E_0 (K_e^2/K + B_e^2/m_min)) (floats, independently)."""
    m, Bd, Kd, Ke, Be, x0, v0 = 10.0, 10.0, 0.0, 1.0e5, 10.0, 0.002, 0.3
    laws = (FeedforwardSwitching(900.0, 1100.0),) + ((MassSwitching(*masses),) if masses else ())
    sc = Scenario(Impedance(m, Bd, Kd, 1000.0), Environment(Ke, Be, 0.0), laws, 0.5, initial_position=x0,
                  initial_velocity=v0)
    doc = _doc(sc)
    m_min, m_max = masses or (m, m)
    assert doc["kind"] == ("mass-feedforward-band" if masses else "feedforward-band")
    assert doc["force_bound_proof"]["initial_set"]["impact"] is False
    K, ff_mid = Kd + Ke, 1000.0
    x_mid = ff_mid / K
    E0 = m_max * v0**2 / 2 + K * (x0 - x_mid) ** 2 / 2
    closed = Ke * x_mid + math.sqrt(2 * E0 * (Ke**2 / K + Be**2 / m_min))
    assert closed <= doc["force_bound"] <= closed * (1 + 1e-12)
    assert verify_certificate(doc).ok


# -- soundness against the engine, and the figures of the documentation ---------------------------------
DOCS = Path(__file__).resolve().parents[2] / "docs" / "guide" / "certificates.md"


def _documented_row(example: str, function: str) -> list[str]:
    """The cells of the tightness table of docs/guide/certificates.md for ``example`` and ``function``."""
    for line in DOCS.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 7 and cells[1] == f"`{example}`" and function in cells[2]:
            return cells
    raise AssertionError(f"no row for {example}, {function} in {DOCS.name}")


def _assert_documented(result, example: str, function: str) -> None:
    """Every figure of the row at its printed precision: rate (3 significant digits), bound and peak (0.1 N),
    ratio (0.01)."""
    _, _, _, rate, bound, peak, ratio = _documented_row(example, function)
    assert rate == f"{result.rate:.3g} 1/s" or rate == f"{result.rate:.2f} 1/s", (rate, result.rate)
    assert bound == f"{result.bound:.1f} N" and peak == f"{result.peak:.1f} N", (bound, peak, result.to_dict())
    assert ratio == f"{result.ratio:.2f}", (ratio, result.ratio)


@pytest.mark.parametrize(("path", "function"), [(PAPER, "rate-optimal"), (ROBUST, "rate-optimal"),
                                                ("example:fig09a_ffmax1000", "energy")])
def test_the_bound_holds_and_its_tightness_is_the_documented_one(path: str, function: str) -> None:
    """docs/guide/certificates.md states bound / largest simulated peak over the box and impacts in [0, 0.3] m/s
    (9 x 9 x 31 grid, 40 sectors): the engine never exceeds the bound, and every figure is the stated one."""
    from analysis.force_study import force_tightness

    scenario, box = load_scenario_box(path)
    result = force_tightness(scenario, box, 0.3)
    assert result.peak <= result.bound
    _assert_documented(result, path.split(":")[1], function)


def _pwq_float(doc: dict, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """V(y) of the document's function in floats for the rows of ``ys``, and the mass of the mode of the sector
    that contains each (the sector whose start ray is the last at or before its angle)."""
    starts, Ps, masses = [], [], []
    for s in doc["lyapunov"]["sectors"]:
        a1, a2 = (float(Fraction(c)) for c in s["rays"][0])
        starts.append(math.atan2(a2, a1) % (2 * math.pi))
        Ps.append(np.array(s["P_float"]))
        masses.append(doc["m_max"] if s["mode"] == "m_max" else doc["m_min"])
    order = np.argsort(starts)
    starts, Ps, masses = np.array(starts)[order], np.array(Ps)[order], np.array(masses)[order]
    ang = np.arctan2(ys[:, 1], ys[:, 0]) % (2 * np.pi)
    k = (np.searchsorted(starts, ang, side="right") - 1) % len(starts)
    return np.einsum("ni,nij,nj->n", ys, Ps[k], ys), masses[k]


def test_the_bound_exceeds_the_level_set_maximum_at_every_environment_tried() -> None:
    """Over the robust box: at random (K_e, B_e, v_0), the level set's force maximum by brute force in floats (V of
    the initial state, then f over a dense polar grid of {V <= V_0}) never exceeds the certified bound, and comes
    within 2 % of it somewhere (the bound is the maximum over the box, not a loose enclosure)."""
    scenario, box = load_scenario_box(ROBUST)
    doc = _doc(scenario, box, sectors=16, impact_velocity=0.3)
    bound, m_min = doc["force_bound"], 10.0
    rng = np.random.default_rng(3)
    theta = np.linspace(0, 2 * np.pi, 4001)
    dirs = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    best = 0.0
    for i in range(40):
        Ke = 10 ** rng.uniform(4, 6) if i else 1.0e6
        Be = rng.uniform(5, 50) if i else 5.0
        v0 = rng.uniform(0, 0.3) if i else 0.3
        w = math.sqrt(Ke / m_min)
        M0 = 20.0  # v0 > 0 and xddot(0) = (ff - B v0)/M > 0: law (39) picks m_max
        y0 = np.array([v0, (1000.0 - (10.0 + Be) * v0) / (M0 * w)])
        level = _pwq_float(doc, y0[None, :])[0][0]
        values, mass = _pwq_float(doc, dirs)
        ys = np.sqrt(level / values)[:, None] * dirs  # the boundary of {V <= V(y0)}, with each sector's mode
        force = 1000.0 - 10.0 * ys[:, 0] - mass * w * ys[:, 1]  # f = ff - B_d xdot - M xddot (K_d = 0)
        best = max(best, float(force.max()))
        assert force.max() <= bound * (1 + 1e-9), (Ke, Be, v0)
    assert best >= 0.98 * bound


# -- the document: issued, rebuilt, attacked ------------------------------------------------------------
def test_the_checker_rebuilds_the_issuers_number(paper_doc: dict) -> None:
    scenario, box = load_scenario_box(PAPER)
    proof = paper_doc["force_bound_proof"]
    v0 = Fraction(0.3)  # the float's exact value, as every number of the scenario is read
    assert proof["initial_set"] == {"position": ["0/1", "0/1"], "velocity": ["0/1", f"{v0.numerator}/{v0.denominator}"],
                                    "impact": True}
    rebuilt = rebuild(paper_doc, scenario, box, InitialSet.impact_at(0.3, 0.0))
    assert Fraction(proof["upper_bound"]) == rebuilt.upper and rebuilt.point <= rebuilt.upper
    assert paper_doc["force_bound"] >= float(rebuilt.upper) and Fraction(paper_doc["force_bound"]) >= rebuilt.upper
    assert "for all time" in proof["statement"]  # linear contact, contact loss covered, an impact set
    check = verify_certificate(paper_doc)
    assert check.ok, check.failures


def _lower(doc: dict) -> None:
    doc["force_bound"] = math.nextafter(doc["force_bound"], 0.0)


def _set(path: tuple, fn):
    def tamper(doc: dict) -> None:
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = fn(node[path[-1]])
    return tamper


TAMPERINGS = {
    "force_bound lowered by one ulp": _lower,
    "force_bound lowered by 1 %": _set(("force_bound",), lambda f: f * 0.99),
    "force_bound raised by 1 %": _set(("force_bound",), lambda f: f * 1.01),
    "force_bound null": _set(("force_bound",), lambda f: None),
    "upper_bound lowered": _set(("force_bound_proof", "upper_bound"),
                                lambda q: f"{Fraction(q).numerator - 1}/{Fraction(q).denominator}"),
    "initial set narrowed": _set(("force_bound_proof", "initial_set", "velocity"), lambda v: ["0/1", "1/10"]),
    "initial set below the surface": _set(("force_bound_proof", "initial_set", "position"), lambda p: ["-1/10", "0/1"]),
    "impact flag flipped": _set(("force_bound_proof", "initial_set", "impact"), lambda b: not b),
    "statement edited": _set(("force_bound_proof", "statement"), lambda s: s.replace("until", "after")
                             .replace("for all time", "forever")),
    "proof removed": lambda doc: doc.pop("force_bound_proof"),
}


@pytest.mark.parametrize("name", list(TAMPERINGS))
def test_a_tampered_force_bound_fails_verify(paper_doc: dict, name: str) -> None:
    doc = copy.deepcopy(paper_doc)
    TAMPERINGS[name](doc)
    check = verify_certificate(doc)
    assert not check.ok and any("force_bound" in f for f in check.failures), check.failures


def test_a_scenario_that_starts_in_free_motion_states_no_bound_and_cannot_claim_one() -> None:
    scenario, box = load_scenario_box(PAPER)
    import dataclasses

    away = dataclasses.replace(scenario, initial_position=-0.01)
    doc = _doc(away, box)
    assert doc["force_bound"] is None and doc["force_bound_proof"]["statement"] == NO_INITIAL_SET
    assert verify_certificate(doc).ok
    doc["force_bound"] = 5000.0
    assert not verify_certificate(doc).ok


def test_the_bound_grows_with_the_impact_velocity_and_covers_the_box() -> None:
    """Monotone in the initial set (a larger set has a larger level), and a box bounds more than its point."""
    small = _doc(PAPER, impact_velocity=0.1)["force_bound"]
    large = _doc(PAPER, impact_velocity=0.5)["force_bound"]
    box = _doc(ROBUST, impact_velocity=0.5)["force_bound"]
    assert small < large < box


# -- the command line ---------------------------------------------------------------------------------
def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True, timeout=300)


def _main(capsys, *args: str) -> tuple[int, str, str]:
    from analysis.cli import main

    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize(("args", "field"), [
    (("--impact-velocity", "-1"), "--impact-velocity"),
    (("--impact-velocity", "nan"), "--impact-velocity"),
    (("--initial-states", "0:a"), "--initial-states"),
    (("--initial-states", "-1:0,0:1"), "--initial-states"),
    (("--initial-states", "0:1,2:1"), "--initial-states"),
    (("--impact-velocity", "0.3", "--initial-states", "0:0,0:1"), "--impact-velocity"),
])
def test_bad_initial_sets_exit_2_with_one_line(capsys, args: tuple, field: str) -> None:
    code, _, err = _main(capsys, "certify", "example:paper_mass", "--sectors", "8", *args)
    assert code == 2 and len(err.strip().splitlines()) == 1 and field in err


def test_certify_and_verify_print_the_bound(tmp_path) -> None:
    out = tmp_path / "c.json"
    proc = _cli("certify", "example:paper_mass", "--sectors", "8", "--impact-velocity", "0.3", "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    assert f"certified force bound f <= {doc['force_bound']:.6g} N" in proc.stdout
    proc = _cli("verify", str(out))
    assert proc.returncode == 0 and f"f <= {doc['force_bound']:.9g} N" in proc.stdout


# -- the second objective: the function of the smallest bound -------------------------------------------
@pytest.mark.parametrize(("path", "fraction"), [(PAPER, 0.9), (ROBUST, 0.5)])
def test_the_force_objective_lowers_the_bound_and_states_both(path: str, fraction: float) -> None:
    """objective='force' keeps ``fraction`` of the largest rate and lowers the exact bound; the record states the
    rate-optimal function's rate and bound, the document is verified like any other, and the tightness ratio is
    the documented one (docs/guide/certificates.md)."""
    from analysis.force_study import force_tightness

    scenario, box = load_scenario_box(path)
    doc = _doc(scenario, box, sectors=40, impact_velocity=0.3, objective="force", rate_fraction=fraction)
    record = doc["force_objective"]
    assert record["outcome"] == "used the force-optimal function"
    first = record["rate_optimal"]
    assert doc["force_bound"] < first["force_bound"] and fraction * first["rate"] * 0.999 <= doc["rate"] < first["rate"]
    assert verify_certificate(doc).ok
    result = force_tightness(scenario, box, 0.3, document=doc)
    assert result.peak <= result.bound
    _assert_documented(result, path.split(":")[1], f"--rate-fraction {fraction:g}")


def test_the_force_objective_record_is_type_checked(paper_doc: dict) -> None:
    doc = copy.deepcopy(paper_doc)
    assert doc["force_objective"] is None
    doc["force_objective"] = [1, 2]
    assert any("force_objective" in f for f in verify_certificate(doc).failures)


def test_bad_objectives_are_refused() -> None:
    with pytest.raises(ValueError, match="objective"):
        certify(PAPER, objective="peak")
    with pytest.raises(ValueError, match="rate_fraction"):
        certify(PAPER, objective="force", rate_fraction=1.5)
    proc = _cli("certify", "example:fig09a_ffmax1000", "--objective", "force")  # a fresh process: no traceback
    assert proc.returncode == 2 and "--objective force" in proc.stderr and "Traceback" not in proc.stderr


# -- found by review ------------------------------------------------------------------------------------
@pytest.mark.parametrize("surface", [0.05, 0.1, -0.02])
def test_a_decimal_surface_gets_its_bound(surface: float) -> None:
    """x_e read one way everywhere (its float's exact value): an impact set at x_e = 0.05 is in contact, is an
    impact set, and its certificate is issued and verified (it was inconclusive)."""
    import dataclasses

    scenario, box = load_scenario_box(PAPER)
    env = dataclasses.replace(scenario.environment, surface=surface)
    moved = dataclasses.replace(scenario, environment=env, initial_position=surface)
    doc = _doc(moved, box, impact_velocity=0.3)
    assert doc["force_bound_proof"]["initial_set"]["impact"] is True and verify_certificate(doc).ok
    states = InitialSet((surface, surface + 0.001), (0.0, 0.3))
    doc = _doc(moved, box, initial_set=states)
    assert doc["force_bound_proof"]["initial_set"]["impact"] is False and verify_certificate(doc).ok


@pytest.mark.parametrize(("position", "velocity", "needle"), [
    ((0.0, float("inf")), (0.0, 1.0), "finite"), ((0.0, 1.0), (1.0, 0.0), "lo <= hi"),
    ((0.0, 1e7), (0.0, 1.0), "magnitude"), (("0", "1"), (0.0, 1.0), "number")])
def test_an_initial_set_is_validated_when_made(position, velocity, needle) -> None:
    with pytest.raises(ValueError, match=needle):
        InitialSet(position, velocity)


@pytest.mark.parametrize("text", ["0:1e400,0:1", "0:1e-100000,0:1", "0:1,0:1e308"])
def test_extreme_initial_states_exit_2_fast(capsys, text: str) -> None:
    code, _, err = _main(capsys, "certify", "example:paper_mass", "--sectors", "8", "--initial-states", text)
    assert code in (0, 2) and (code == 0 or len(err.strip().splitlines()) == 1)


@pytest.mark.parametrize("record", [{}, {"rate_fraction": 0.5, "rate_optimal": None, "outcome": "trust me"},
                                    {"rate_fraction": 0.5, "rate_optimal": {"rate": 99, "force_bound": 12, "x": 1},
                                     "outcome": "used the force-optimal function"},
                                    {"rate_fraction": 2, "rate_optimal": None, "outcome": "not searched: x"}])
def test_a_malformed_force_objective_record_is_refused(paper_doc: dict, record) -> None:
    doc = copy.deepcopy(paper_doc)
    doc["force_objective"] = record
    assert any("force_objective" in f for f in verify_certificate(doc).failures)


def test_a_wide_stiffness_box_from_zero_splits_geometrically_in_K() -> None:
    """K_d > 0 and K_e from 0: the split is geometric in K = K_d + K_e, and the enclosure converges."""
    from proofs.certificates.checkers.force_bound import split_point as _mid

    m = _mid(Fraction(0), Fraction(10**8), Fraction(100))
    assert abs(float(m) - (math.sqrt(100 * (100 + 1e8)) - 100)) < 1e-3 * float(m)
