"""The sampled-data certificate over an environment box (kind ``sampled-piecewise-quadratic-box``).

Oracles: the exact one-sample maps of :func:`hybrid.sampled.contact_step` (scipy's matrix exponential)
must lie in the cell's interval enclosure; logarithms against mpmath at 50 digits; covers of hand-made
tilings; a constant-mass loop whose one-sample map has spectral radius > 1 over the whole cell
(so it diverges: no Lyapunov function exists) is never certified. The issued document is attacked by
the tamperings of the issue (a cell removed, a cell widened, a rate raised, the covered fraction raised).
"""

from __future__ import annotations

import copy
import dataclasses
import json
import warnings
from fractions import Fraction

import mpmath
import numpy as np
import pytest

from analysis.cli import main
from hybrid import EnvironmentBox, Sampling, load_scenario, sampled_stability
from hybrid.sampled import contact_step
from proofs import verify_certificate
from proofs.certificates.checkers.checking import Collector
from proofs.certificates.checkers.exact_sampled import cell_scale, enclosed_maps
from proofs.certificates.checkers.exact_sampled_box import check_cover, covered_fraction, log_bounds
from proofs.certificates.checkers.scope import SAMPLED_PIECEWISE_QUADRATIC_BOX, certificate_scope
from proofs.certificates.issuers.certify import document_base
from proofs.certificates.issuers.sampled_box import BoxOptions, issue_sampled_box

F = Fraction


def _paper(rate: float = 1e3, **changes: object) -> object:
    base = load_scenario("example:paper_mass")
    return dataclasses.replace(base, sampling=Sampling(rate, 20.0), **changes)


def _at(sc: object, ke: float, be: float) -> object:
    return dataclasses.replace(sc, environment=dataclasses.replace(sc.environment, stiffness=ke, damping=be))


def test_the_enclosure_of_a_cell_holds_every_map_of_the_cell() -> None:
    """The exact maps at points inside the cell lie in the interval enclosure (and the enclosure of the
    cell's center alone does not hold the corners' maps: the cell's radius is what encloses them)."""
    sc = _paper()
    cell = ((F(1e4), F(1.03e4)), (F(0), F(20)))
    As, _, _, Cs = enclosed_maps(sc, cell)
    w = cell_scale(sc, cell[0][0])
    S = np.diag([w, 1.0])
    mid = _at(sc, float(sum(cell[0]) / 2), float(sum(cell[1]) / 2))
    point_A, _, _, _ = enclosed_maps(dataclasses.replace(mid, sampling=sc.sampling))
    outside = 0
    for ke in np.linspace(1e4, 1.03e4, 5):
        for be in np.linspace(0.0, 20.0, 3):
            for p, m in enumerate((20.0, 10.0)):
                A, c = contact_step(_at(sc, ke, be), m, 1e3)
                a = S @ A @ np.linalg.inv(S)
                C = np.array([[float(x) for x in r] for r in As[p][0]])
                R = np.array([[float(x) for x in r] for r in As[p][1]])
                assert np.all(np.abs(a - C) <= R * (1 + 1e-9) + 1e-15), (ke, be, m)
                cc = (c @ np.linalg.inv(S)) / w
                Cc, Rc = (np.array([[float(x) for x in r] for r in M]) for M in Cs[p])
                assert np.all(np.abs(cc - Cc[0]) <= Rc[0] * (1 + 1e-9) + 1e-15)
                Cp = np.array([[float(x) for x in r] for r in point_A[p][0]])
                Rp = np.array([[float(x) for x in r] for r in point_A[p][1]])
                outside += not np.all(np.abs(a - Cp) <= Rp + 1e-15)
    assert outside > 0


@pytest.mark.parametrize("q", [F(100), F(2), F(101, 100), F(10**6, 3), F(1), F(7, 4), F(3, 2)])
def test_log_bounds_enclose_the_logarithm(q: Fraction) -> None:
    lo, hi = log_bounds(q)
    with mpmath.workdps(60):
        exact = mpmath.log(mpmath.mpf(q.numerator) / q.denominator)
        assert mpmath.mpf(lo.numerator) / lo.denominator <= exact <= mpmath.mpf(hi.numerator) / hi.denominator
    assert hi - lo < F(1, 2**80)


def test_the_cover_is_decided_exactly() -> None:
    box = ((F(1), F(4)), (F(0), F(2)))
    tiling = [((F(1), F(2)), (F(0), F(2))), ((F(2), F(4)), (F(0), F(1))), ((F(2), F(4)), (F(1), F(2)))]
    out = Collector()
    check_cover(tiling, box, out)
    assert not out.failures
    gap = Collector()
    check_cover(tiling[:2], box, gap)
    assert any("gap" in f for f in gap.failures)
    overlap = Collector()
    check_cover([tiling[0], ((F(2) - F(1, 10**9), F(4)), (F(0), F(1))), tiling[2]], box, overlap)
    assert any("overlap" in f for f in overlap.failures)
    outside = Collector()
    check_cover([((F(1), F(2)), (F(0), F(2))), ((F(2), F(5)), (F(0), F(2)))], box, outside)
    assert any("inside the box" in f for f in outside.failures)
    # the fraction in log K_e x B_e: ln 2 * 2 of ln 4 * 2 is exactly 1/2; its lower bound is just below
    half = covered_fraction(tiling, [True, False, False], box)
    assert F(1, 2) - F(1, 2**70) < half <= F(1, 2)
    assert covered_fraction(tiling, [True, True, True], box) == 1


def _issue(sc: object, box: EnvironmentBox, options: BoxOptions) -> object:
    scope = certificate_scope(sc, box)
    assert scope.kind == SAMPLED_PIECEWISE_QUADRATIC_BOX
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return issue_sampled_box(sc, box, scope, document_base(sc, box, scope), sectors=options.sectors,
                                 options=options)


@pytest.fixture(scope="module")
def two_cells() -> tuple[object, dict]:
    """A certified box of two cells (the paper's set, 20 kg robot, 1 kHz, K_e in [1e4, 1.01e4])."""
    sc = _paper()
    box = EnvironmentBox((1.0e4, 1.01e4), (0.0, 1.0))
    cert = _issue(sc, box, BoxOptions(sectors=8, initial=(2, 1), min_width=1.0))
    return sc, json.loads(json.dumps(cert.document))


def test_a_small_box_is_certified_and_verified(two_cells: tuple[object, dict]) -> None:
    _, doc = two_cells
    assert doc["status"] == "certified" and len(doc["cells"]) == 2
    check = verify_certificate(doc)
    assert check.ok, check.failures
    assert check.rate == min(Fraction(c["rate_lower_bound"]) for c in doc["cells"])
    assert doc["covered_fraction_lower_bound"] == "1/1"


def _tampered(doc: dict, how: str) -> dict:
    bad = copy.deepcopy(doc)
    cells = bad["cells"]
    if how == "cell removed":
        cells.pop()
    elif how == "cell widened":  # the first cell's upper stiffness moved into the second cell
        k0, k1 = (Fraction(x) for x in cells[0]["stiffness"])
        wide = k1 + (k1 - k0) / 2
        cells[0]["stiffness"][1] = f"{wide.numerator}/{wide.denominator}"
        cells[1]["stiffness"][0] = cells[0]["stiffness"][1]
    elif how == "cell widened beyond the box":
        k0, k1 = (Fraction(x) for x in cells[-1]["stiffness"])
        wide = k1 * 2
        cells[-1]["stiffness"][1] = f"{wide.numerator}/{wide.denominator}"
    elif how == "rate raised":
        for c in cells:
            sigma = Fraction(c["rate_lower_bound"]) * 3
            c["rate_lower_bound"], c["rate"] = f"{sigma.numerator}/{sigma.denominator}", float(sigma)
        sigma = min(Fraction(c["rate_lower_bound"]) for c in cells)
        bad["rate_lower_bound"], bad["rate"] = f"{sigma.numerator}/{sigma.denominator}", float(sigma)
    elif how == "box rate raised":
        sigma = Fraction(bad["rate_lower_bound"]) * 2
        bad["rate_lower_bound"], bad["rate"] = f"{sigma.numerator}/{sigma.denominator}", float(sigma)
    elif how == "fraction raised":  # one cell marked not certified, the fraction still stated as 1
        cells[1] = {"stiffness": cells[1]["stiffness"], "damping": cells[1]["damping"], "status": "not certified",
                    "reason": "not certified at the minimum width"}
        bad["status"] = "partial"
        bad["rate_lower_bound"], bad["rate"] = cells[0]["rate_lower_bound"], cells[0]["rate"]
    bad["exact_check"] = None
    return bad


@pytest.mark.parametrize("how", ["cell removed", "cell widened", "cell widened beyond the box", "rate raised",
                                 "box rate raised", "fraction raised"])
def test_tampering_fails_verify(two_cells: tuple[object, dict], how: str, tmp_path: object) -> None:
    _, doc = two_cells
    bad = _tampered(doc, how)
    check = verify_certificate(bad)
    assert not check.ok, how
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad))
    assert main(["verify", str(path)]) == 1


def test_an_honest_partial_document_verifies_with_its_fraction(two_cells: tuple[object, dict], tmp_path: object,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    """The certified part of a box (one cell of two) with the fraction rebuilt: verified; its fraction is
    the log-measure of the first cell over the box's, as a rigorous lower bound (mpmath oracle)."""
    _, doc = two_cells
    bad = _tampered(doc, "fraction raised")
    cells = [tuple(tuple(Fraction(x) for x in c[k]) for k in ("stiffness", "damping")) for c in bad["cells"]]
    box = ((F(1e4), F(1.01e4)), (F(0), F(1)))
    frac = covered_fraction(cells, [True, False], box)
    bad["covered_fraction_lower_bound"] = f"{frac.numerator}/{frac.denominator}"
    from proofs.certificates.checkers.checking import float_toward_zero

    bad["covered_fraction"] = float_toward_zero(frac)
    from proofs.certificates.checkers.sampled_force import PARTIAL_REFUSAL

    check = verify_certificate(bad)
    assert not check.ok and any(f.startswith("force_bound") for f in check.failures)  # the whole box's bound
    bad["force_bound"] = None
    bad["force_bound_proof"].update(upper_bound=None, statement=PARTIAL_REFUSAL)  # a partial box states none
    check = verify_certificate(bad)
    assert check.ok, check.failures
    path = tmp_path / "partial.json"
    path.write_text(json.dumps(bad))
    assert main(["verify", str(path)]) == 0
    assert "status partial: the box is NOT certified (1 cells are not)" in capsys.readouterr().out
    with mpmath.workdps(50):
        k0, k1 = cells[0][0]
        exact = mpmath.log(mpmath.mpf(k1.numerator) / k1.denominator * k0.denominator / k0.numerator) / mpmath.log(
            mpmath.mpf("1.01"))
        assert exact - mpmath.mpf(10) ** -20 < frac.numerator / mpmath.mpf(frac.denominator) <= exact


def test_a_diverging_environment_is_never_certified() -> None:
    """A constant mass of 10 kg on a 20 kg robot at 1 kHz with K_e in [5e5, 1e6]: the one-sample map has
    spectral radius > 1 at the cell's corners (so the loop in contact diverges there and no Lyapunov
    function exists); the cell is not certified and its reason is the simulated divergence."""
    sc = _paper(switching=())
    for ke in (5e5, 1e6):
        assert all(m.spectral_radius > 1 for m in sampled_stability(_at(sc, ke, 0.0)))
    box = EnvironmentBox((5.0e5, 1.0e6), (0.0, 0.0))
    cert = _issue(sc, box, BoxOptions(sectors=8, initial=(1, 1), min_width=1.0))
    doc = json.loads(json.dumps(cert.document))
    assert cert.status == "partial" and cert.exit_code == 1
    assert [c["status"] for c in doc["cells"]] == ["not certified"]
    assert doc["cells"][0]["reason"].startswith("diverges in simulation at K_e = ")
    assert doc["rate"] is None and doc["covered_fraction_lower_bound"] == "0/1"
    assert verify_certificate(doc).ok


def test_an_uncovered_box_scenario_is_refused(tmp_path: object) -> None:
    """The sampled loop with law (56) over a box: cannot decide (exit 3)."""
    path = tmp_path / "s.toml"
    path.write_text(
        "[impedance]\nmass = 10.0\ndamping = 10.0\nstiffness = 0.0\nfeedforward = 1000.0\n"
        "[environment]\nstiffness = [1.0e4, 1.0e5]\ndamping = [0.0, 10.0]\nsurface = 0.0\n"
        "[switching.feedforward]\nmin = 1000.0\nmax = 1200.0\n"
        "[simulation]\nduration = 0.5\ninitial_position = 0.0\ninitial_velocity = 0.0\nsample_rate = 1000.0\n"
        "robot_mass = 20.0\n")
    assert main(["certify", str(path)]) == 3


def test_workers_are_validated_as_in_sweep(tmp_path: object, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["certify", "example:paper_mass", "--workers", "0"]) == 2
    assert "--workers: expected an integer >= 1, got 0" in capsys.readouterr().err
    assert main(["certify", "example:paper_mass", "--dask", " "]) == 2
    assert "--dask: expected a scheduler address" in capsys.readouterr().err


def test_the_scope_of_a_sampled_box() -> None:
    """A box of the sampled loop is the box kind (a point stays the point kind); with noise it is refused."""
    from hybrid import AccelerometerNoise

    sc = _paper()
    assert certificate_scope(sc, EnvironmentBox((1e4, 1e5), (0.0, 10.0))).kind == SAMPLED_PIECEWISE_QUADRATIC_BOX
    assert certificate_scope(sc).kind == "sampled-piecewise-quadratic"
    noisy = dataclasses.replace(sc, noise=AccelerometerNoise("z", 1e3, 1))
    refused = certificate_scope(noisy, EnvironmentBox((1e4, 1e5), (0.0, 10.0)))
    assert not refused.covered and "noise-free" in refused.reason


def test_certify_reads_the_box_of_a_scenario_file(tmp_path: object) -> None:
    """``proofs.certify(path)`` takes the intervals of the file as its box: a constant 10 kg mass on a 20 kg
    robot at 1 kHz, K_e in [5e5, 5.05e5] (spectral radius > 1: never certified)."""
    from proofs import certify

    path = tmp_path / "box.toml"
    path.write_text(
        "[impedance]\nmass = 10.0\ndamping = 10.0\nstiffness = 0.0\nfeedforward = 1000.0\n"
        "[environment]\nstiffness = [5.0e5, 5.05e5]\ndamping = 0.0\nsurface = 0.0\n"
        "[simulation]\nduration = 0.5\ninitial_position = 0.0\ninitial_velocity = 0.0\nsample_rate = 1000.0\n"
        "robot_mass = 20.0\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cert = certify(path, sectors=8)
    assert cert.kind == SAMPLED_PIECEWISE_QUADRATIC_BOX and cert.status == "partial"
    assert cert.document["environment_box"]["stiffness"] == [5.0e5, 5.05e5]
    assert all(c["status"] == "not certified" for c in cert.document["cells"])


def test_verify_covers_a_scenario_inside_the_certified_cells(two_cells: tuple[object, dict]) -> None:
    """A point or a sub-box of the certified cells is covered, with the rate of the cells holding it; a point
    outside the box, or another robot mass, is not."""
    sc, doc = two_cells
    inside = verify_certificate(doc, _at(sc, 1.003e4, 0.5))
    assert inside.ok and inside.scenario_rate is not None
    sub = verify_certificate(doc, sc, EnvironmentBox((1.0e4, 1.008e4), (0.0, 1.0)))
    assert sub.ok and sub.scenario_rate == min(Fraction(c["rate_lower_bound"]) for c in doc["cells"])
    assert not verify_certificate(doc, _at(sc, 1.02e4, 0.5)).ok
    heavier = dataclasses.replace(_at(sc, 1.003e4, 0.5), sampling=Sampling(1e3, 30.0))
    assert not verify_certificate(doc, heavier).ok


def test_the_box_sample_rate_search_is_the_point_search(monkeypatch: pytest.MonkeyPatch) -> None:
    """``find_min_box_sample_rate`` runs the search of ``find_min_sample_rate`` (scan 1, 2, 4, ... Hz, then
    bisection to 5 %), each rate decided for the whole box: with an oracle certifying from 100 Hz it
    brackets 100 Hz, and its record is the one the checker rebuilds (``check_search_record``)."""
    import proofs.certificates.issuers.sampled_box as sb
    from proofs.certificates.checkers.rate_search import check_search_record

    seen: list[float] = []

    def oracle(scenario: object, box: object, options: object, map: object = None) -> bool:
        seen.append(scenario.sampling.rate)
        return scenario.sampling.rate >= 100.0

    monkeypatch.setattr(sb, "box_certifiable", oracle)
    search = sb.find_min_box_sample_rate(_paper(), EnvironmentBox((1e4, 1e6), (10.0, 10.0)), BoxOptions())
    lo, hi = search.bracket
    assert search.certified_rate == hi and 100.0 <= hi and lo < 100.0 and hi / lo <= 1.05
    assert seen[:8] == [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0]
    assert "lower rates are not claimed" in search.statement()
    assert check_search_record(search.to_dict(), hi) is None
    assert check_search_record(search.to_dict(), lo) is not None


def _fake_certifier(rate_of: object) -> object:
    """A stand-in for ``certify_cell``: certified at ``rate_of(cell)`` (or failed when it is None)."""

    def certify(scenario: object, cell: object, options: object, start: float | None = None) -> dict:
        bounds = {"stiffness": [str(cell[0][0]), str(cell[0][1])], "damping": [str(cell[1][0]), str(cell[1][1])]}
        rate = rate_of(cell)
        if rate is None:
            return {**bounds, "status": "failed", "note": "fake", "seconds": 0.0}
        return {**bounds, "status": "certified", "rate": rate, "seconds": 0.0}

    return certify


def test_the_target_rate_splits_slow_certified_cells_and_never_loses_one(monkeypatch: pytest.MonkeyPatch) -> None:
    """``BoxOptions.target_rate``: a certified cell below it is split while wider than ``min_width``;
    every cell under it replaces it only when all are certified at a higher least rate (the box's rate
    never drops, no certified cell is lost); without a target the branch and bound splits only failing
    cells."""
    import math

    from proofs.certificates.issuers import sampled_box

    sc = _paper()
    box = EnvironmentBox((1.0e4, 1.0e4 * math.e), (0.0, 0.0))  # log width 1: splits at 1/2, 1/4, 1/8

    def narrow_is_fast(cell: tuple) -> float:  # the rate grows as the cell narrows, as a cell's function does
        return 1.0 / float(sampled_box.cell_width(sc, cell)[0]) ** 0.5

    monkeypatch.setattr(sampled_box, "certify_cell", _fake_certifier(narrow_is_fast))
    plain, _ = sampled_box._cover(sc, box, BoxOptions(initial=(1, 1), min_width=0.2), None)
    assert len(plain) == 1 and plain[0]["rate"] == pytest.approx(1.0)
    split, tried = sampled_box._cover(sc, box, BoxOptions(initial=(1, 1), min_width=0.2, target_rate=10.0), None)
    assert len(split) == 8 and tried == 1 + 2 + 4 + 8  # down to 1/8 (< 0.2): each half faster than its parent
    assert min(c["rate"] for c in split) == pytest.approx(8 ** 0.5)
    widths = [math.log(Fraction(c["stiffness"][1]) / Fraction(c["stiffness"][0])) for c in split]
    assert sum(widths) == pytest.approx(1.0)  # the halves tile the box

    def halves_fail(cell: tuple) -> float | None:  # a narrower cell fails: the parent is kept
        return 1.0 if float(sampled_box.cell_width(sc, cell)[0]) > 0.9 else None

    monkeypatch.setattr(sampled_box, "certify_cell", _fake_certifier(halves_fail))
    kept, tried = sampled_box._cover(sc, box, BoxOptions(initial=(1, 1), min_width=0.2, target_rate=10.0), None)
    assert tried == 15 and len(kept) == 1 and kept[0]["status"] == "certified" and kept[0]["rate"] == 1.0
    # a failing half of a certified cell is split on; its halves, certified faster, then replace it
    # (and the parent): the least rate over the eight cells of width 1/8 beats the parent's

    def quarter_fails(cell: tuple) -> float | None:
        width = float(sampled_box.cell_width(sc, cell)[0])
        return None if 0.3 < width < 0.7 else 1.0 / width ** 0.5

    monkeypatch.setattr(sampled_box, "certify_cell", _fake_certifier(quarter_fails))
    deep, tried = sampled_box._cover(sc, box, BoxOptions(initial=(1, 1), min_width=0.2, target_rate=10.0), None)
    assert tried == 15 and len(deep) == 8 and min(c["rate"] for c in deep) == pytest.approx(8 ** 0.5)
    # with stop (the test of --find-sample-rate), a failing cell under a certified one does not stop the search
    stopped, _ = sampled_box._cover(sc, box, BoxOptions(initial=(1, 1), min_width=0.2, target_rate=10.0), None,
                                    stop=True)
    assert len(stopped) == 8 and all(c["status"] == "certified" for c in stopped)

    def halves_slower(cell: tuple) -> float:  # narrower but slower: the parent is kept too
        return float(sampled_box.cell_width(sc, cell)[0])

    monkeypatch.setattr(sampled_box, "certify_cell", _fake_certifier(halves_slower))
    kept, _ = sampled_box._cover(sc, box, BoxOptions(initial=(1, 1), min_width=0.2, target_rate=10.0), None)
    assert len(kept) == 1 and kept[0]["rate"] == pytest.approx(1.0)


def test_the_backed_off_rates_pass_and_the_secant_is_near_the_least_failing_one() -> None:
    """From a check that fails at 1.5 times the solver's rate: :func:`backed_off` (Weyl: lowering the rate
    adds ``2 (sigma - sigma') T_s P_a`` to each decrease condition) passes the exact check, and the root
    of :func:`secant_rate` between the two checks (each margin is concave in the rate) passes too and lies
    within 10 % below the lowest failing rate found by bisection of exact checks."""
    import math

    from proofs.certificates.checkers.exact_sampled_box import check_cell
    from proofs.certificates.issuers import sampled, sampled_box
    from proofs.certificates.issuers.sampled import build_layout, build_sampled_problem, search_sampled, sector_body

    sc = _paper()
    cell = ((F(1e4), F(1.02e4)), (F(0), F(2)))
    w = cell_scale(sc, cell[0][0])
    center = _at(sc, math.sqrt(1e4 * 1.02e4), 1.0)
    problem, layout = build_sampled_problem(center, w), build_layout(center, 8, cell)
    points = tuple((build_sampled_problem(_at(sc, k, b), w), sampled.piece_cones(_at(sc, k, b), w, problem, layout))
                   for k, b in sampled_box._points(cell))
    res = search_sampled(problem, layout, points=points, margin=1e-4, steps=6)
    sol = (res.P, res.t_pos, res.t_dec)

    def checked(rate: float) -> tuple[bool, dict, Collector]:
        body = sector_body(problem, layout, rate / w, sol)
        body.pop("P_float")
        doc = {**body, "w_K": w, "rate": float(F(body["rate_lower_bound"]))}
        out = Collector()
        check_cell(sc, doc, cell, out, "")
        return not out.failures, doc, out

    top = 1.5 * res.sigma * w
    ok, doc, out = checked(top)
    assert not ok and all(c["condition"].startswith("decrease") for c in out.conditions if not c["ok"])
    predicted = sampled_box.backed_off(doc, out.conditions, top)
    passed, _, out1 = checked(predicted)
    assert 0 < predicted < top and passed
    secant = sampled_box.secant_rate((top, out.conditions), (predicted, out1.conditions))
    assert predicted < secant < top and checked(secant)[0]
    lo, hi = secant, top  # the lowest failing rate, by bisection
    for _ in range(7):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if checked(mid)[0] else (lo, mid)
    assert secant >= 0.9 * hi, (predicted, secant, hi)
    positivity = [{"condition": "positive 0", "ok": False, "margin": -1.0}]
    assert sampled_box.backed_off(doc, positivity, top) == 0.0


@pytest.mark.parametrize("factor", [0.8, 1.7])
def test_a_started_search_finds_the_same_rate_in_fewer_solves(factor: float) -> None:
    """``search_sampled(start=...)`` (a half's search starts at its parent's rate): from below (feasible,
    doubled once) or above (infeasible, halved), the rate is the unstarted search's within the bisection's
    precision (2 %), in fewer solves."""
    import math

    from proofs.certificates.issuers import sampled, sampled_box
    from proofs.certificates.issuers.sampled import build_layout, build_sampled_problem, search_sampled

    sc = _paper()
    cell = ((F(1e5), F(1.05e5)), (F(0), F(5)))
    w = cell_scale(sc, cell[0][0])
    center = _at(sc, math.sqrt(1e5 * 1.05e5), 2.5)
    problem, layout = build_sampled_problem(center, w), build_layout(center, 8, cell)
    points = tuple((build_sampled_problem(_at(sc, k, b), w), sampled.piece_cones(_at(sc, k, b), w, problem, layout))
                   for k, b in sampled_box._points(cell))
    plain = search_sampled(problem, layout, points=points, margin=1e-4, steps=6)
    started = search_sampled(problem, layout, points=points, margin=1e-4, steps=6, start=factor * plain.sigma * w)
    assert started.status == plain.status == "certified"
    assert started.sigma == pytest.approx(plain.sigma, rel=0.02) and started.solves < plain.solves
