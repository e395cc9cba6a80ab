"""The certified force bound of the sampled kinds (P16 section 1, :mod:`proofs.certificates.checkers.sampled_force`).

Oracles: the exact simulation of the sampled loop (:func:`hybrid.simulate_sampled`: the forces at the
samples and its exact peaks between them) from the initial set; the closed form of the support
function against a dense maximisation; an independent float evaluation of the bound's formula (numpy
and scipy's matrix exponential over a dense grid of the time since the sample); every field tampered
with."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import warnings
from fractions import Fraction

import numpy as np
import pytest
from scipy.linalg import expm

from hybrid import (
    AccelerometerNoise,
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
    simulate_sampled,
)
from hybrid.sampled import contact_step
from proofs import verify_certificate
from proofs.certificates.checkers.force_bound import InitialSet, rebuild
from proofs.certificates.checkers.sampled_force import (
    NOISE_REFUSAL,
    box_quadratic_max,
    sampled_refusal,
    support_squared,
)
from proofs.certificates.checkers.scope import point_box
from proofs.certificates.issuers.certify import certify


def _sampled(rate: float = 1000.0, robot_mass: float = 20.0, **kw) -> Scenario:
    """The paper's set (law (39), M_d in [10, 20] kg, K_e = 1e5, B_e = 10, B_d = 10, ff = 1000 N), sampled."""
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    0.3, sampling=Sampling(rate, robot_mass), **kw)


@pytest.fixture(scope="module")
def impact() -> tuple[Scenario, dict]:
    scenario = _sampled()
    cert = certify(scenario, impact_velocity=0.3)
    assert cert.status == "certified", cert.summary
    return scenario, json.loads(json.dumps(cert.document))


def _largest_simulated(scenario: Scenario, position: float, velocity: float) -> tuple[float, float]:
    """The largest force at the samples and the largest overall (exact peaks between them) of one run."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = simulate_sampled(dataclasses.replace(scenario, initial_position=position, initial_velocity=velocity))
    assert run.in_contact[1:].all()
    at_samples = float(run.forces.max())
    return at_samples, max([at_samples] + [p.force for p in run.peaks])


def test_the_bound_holds_along_the_simulated_impacts(impact) -> None:
    """Impacts at the surface with 0 to 0.3 m/s (the loop started at a sample, as the simulator does): every
    force, at the samples and between them, is below the bound; the samples' bound too."""
    scenario, doc = impact
    bound = doc["force_bound"]
    samples_only = float(rebuild(doc, scenario, point_box(scenario),
                                 InitialSet.impact_at(0.3, 0.0)).point)
    worst = 0.0
    for v0 in np.linspace(0.0, 0.3, 13):
        at_samples, overall = _largest_simulated(scenario, 0.0, float(v0))
        assert overall <= bound and at_samples <= samples_only, v0
        worst = max(worst, overall)
    assert worst > 1500.0  # the runs press: the comparison is not vacuous


def test_a_box_of_contact_states_is_bounded_too() -> None:
    scenario = _sampled()
    initial = InitialSet((Fraction(1, 200), Fraction(3, 250)), (Fraction(-1, 5), Fraction(1, 5)))
    cert = certify(scenario, initial_set=initial)
    doc = json.loads(json.dumps(cert.document))
    assert verify_certificate(doc).ok
    rng = np.random.default_rng(3)
    points = [(x, v) for x in (0.005, 0.012) for v in (-0.2, 0.2)] + list(zip(rng.uniform(0.005, 0.012, 6),
                                                                              rng.uniform(-0.2, 0.2, 6), strict=True))
    for x, v in points:
        assert _largest_simulated(scenario, float(x), float(v))[1] <= doc["force_bound"], (x, v)


def _float_formula(doc: dict, scenario: Scenario, v_max: float, grid: int = 300,
                   box: tuple[tuple[float, float], tuple[float, float]] | None = None) -> float:
    """The bound's maximisation in floats, independently of the checker: the level over a dense grid of
    impact velocities (or of the initial ``box`` of positions and velocities) and every piece; then, for
    every piece, the states of its level set on its cone (dense directions u of the measured plane's sector,
    w = H_p^-1 u scaled to w^T P w = L) and their force after a time s (dense in [0, T_s]) of the held
    command's flow (scipy's expm of the augmented ZOH matrix)."""
    env, imp, smp = scenario.environment, scenario.impedance, scenario.sampling
    ke, be, mr, h = env.stiffness, env.damping, smp.robot_mass, 1.0 / smp.rate
    w = doc["w_K"]
    half = doc["sectors"] // 2
    rays = [np.array([float(Fraction(a)), float(Fraction(b))]) for a, b in doc["rays"]]
    rays = rays + [-r for r in rays]
    P = [np.array([[float(Fraction(x)) for x in row] for row in pc["P"]]) for pc in doc["pieces"]]
    y_star = (imp.feedforward - imp.stiffness * env.surface) / (imp.stiffness + ke)
    (x0, x1), (v0, v1) = box or ((env.surface, env.surface), (0.0, v_max))  # the initial states
    X, V = np.meshgrid(np.linspace(x0, x1, grid if x1 > x0 else 1), np.linspace(v0, v1, grid))
    W = np.stack([w * (X.ravel() - env.surface - y_star), V.ravel()])
    level = max(float(np.einsum("ik,ij,jk->k", W, Pi, W).max()) for Pi in P)
    S, Si, k = np.diag([w, 1.0]), np.diag([1.0 / w, 1.0]), np.array([ke / w, be])
    best = 0.0
    for p, M in enumerate((20.0, 10.0)):
        A1, c1 = contact_step(scenario, M, smp.rate)
        H = np.array([(S @ A1 @ Si)[1], (c1 @ Si) / w])  # u = (v_k, a_k / w_K) = H_p w
        L = np.array([ke - mr * (ke + imp.stiffness) / M, be - mr * (be + imp.damping) / M])  # eqs. (12), (14)
        rows = []
        for s in np.linspace(0.0, h, grid):
            E = expm(np.array([[0.0, s, 0.0], [-ke / mr * s, -be / mr * s, s / mr], [0.0, 0.0, 0.0]]))
            rows.append((S @ (E[:2, :2] + np.outer(E[:2, 2], L)) @ Si).T @ k)
        rows = np.array(rows)
        t = np.linspace(0.0, 1.0, grid)
        for sec in range(half):
            u = np.outer(1 - t, rays[sec]) + np.outer(t, rays[sec + 1])
            ws = np.linalg.solve(H, u.T)
            ws *= np.sqrt(level / np.einsum("ik,ij,jk->k", ws, P[p * half + sec], ws))
            best = max(best, float(np.abs(rows @ ws).max()))
    return imp.feedforward * ke / (imp.stiffness + ke) + best


def test_the_bound_is_its_formula_evaluated_in_floats(impact) -> None:
    """The rational bound is above the float maximisation of the same quantity (the level set on each piece's
    cone, the flow between the samples), and within the sub-intervals' width of it."""
    scenario, doc = impact
    value = _float_formula(doc, scenario, 0.3)
    assert value <= doc["force_bound"] <= value * (1 + 1e-3)


@pytest.mark.parametrize("seed", range(4))
def test_support_closed_form_against_a_dense_maximisation(seed: int) -> None:
    """``sqrt(L c^T Q^-1 c)`` is the maximum of ``c^T w`` on the ellipse ``w^T Q w <= L`` (dense boundary),
    the maximum over a box of ``c`` is at a vertex (dense grid), and the quadratic's maximum over a box
    (any sign) is found exactly (dense grid)."""
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(2, 2))
    Q = B @ B.T + 0.1 * np.eye(2)
    Qf = [[Fraction(float(x)) for x in row] for row in Q]
    Qf[1][0] = Qf[0][1]
    Qn = np.array([[float(x) for x in row] for row in Qf])
    L = float(rng.uniform(0.5, 3.0))
    lo = rng.normal(size=2)
    hi = lo + rng.uniform(0.0, 1.0, size=2)
    cbox = [(Fraction(float(a)), Fraction(float(b))) for a, b in zip(lo, hi, strict=True)]
    closed = math.sqrt(L * float(support_squared(Qf, cbox)))
    t = np.linspace(0.0, 2 * math.pi, 20001)
    root = np.linalg.cholesky(np.linalg.inv(Qn))  # w = sqrt(L) root (cos, sin) spans the boundary
    ws = math.sqrt(L) * root @ np.stack([np.cos(t), np.sin(t)])
    dense = max(float(np.max(np.array([c0, c1]) @ ws)) for c0 in np.linspace(lo[0], hi[0], 21)
                for c1 in np.linspace(lo[1], hi[1], 21))
    assert dense <= closed * (1 + 1e-9) and closed <= dense * (1 + 1e-6)
    P = rng.normal(size=(2, 2))
    P = P + P.T  # indefinite in general
    Pf = [[Fraction(float(P[0, 0])), Fraction(float(P[0, 1]))], [Fraction(float(P[0, 1])), Fraction(float(P[1, 1]))]]
    exact = float(box_quadratic_max(Pf, cbox))
    g0, g1 = np.meshgrid(np.linspace(lo[0], hi[0], 801), np.linspace(lo[1], hi[1], 801))
    grid = P[0, 0] * g0**2 + 2 * P[0, 1] * g0 * g1 + P[1, 1] * g1**2
    assert max(0.0, float(grid.max())) <= exact * (1 + 1e-9) + 1e-12
    assert exact <= max(0.0, float(grid.max())) + 1e-5 * max(1.0, exact)


def _down(x: float, by: float | None = None) -> float:
    return math.nextafter(x, 0.0) if by is None else x * (1 - by)


TAMPERS = {
    "lowered by 1 ulp": lambda d: d.update(force_bound=_down(d["force_bound"])),
    "lowered by 1 %": lambda d: d.update(force_bound=_down(d["force_bound"], 0.01)),
    "raised by 1 ulp": lambda d: d.update(force_bound=math.nextafter(d["force_bound"], math.inf)),
    "raised by 1 %": lambda d: d.update(force_bound=d["force_bound"] * 1.01),
    "upper_bound changed": lambda d: d["force_bound_proof"].update(
        upper_bound=str(Fraction(d["force_bound_proof"]["upper_bound"]) * Fraction(999, 1000))),
    "initial set changed": lambda d: d["force_bound_proof"]["initial_set"].update(velocity=["0/1", "1/10"]),
    "statement changed": lambda d: d["force_bound_proof"].update(
        statement=d["force_bound_proof"]["statement"].replace("and between the samples", "and for ever")),
    "bound removed": lambda d: d.update(force_bound=None),
}


@pytest.mark.parametrize("name", list(TAMPERS))
def test_tampering_with_the_force_bound_fails_verify(impact, name: str) -> None:
    _, doc = impact
    assert verify_certificate(doc).ok
    bad = copy.deepcopy(doc)
    TAMPERS[name](bad)
    check = verify_certificate(bad)
    assert not check.ok and any("force_bound" in f for f in check.failures), name


def test_the_issuers_numbers_are_the_checkers(impact) -> None:
    """The document's bound is the one the checker rebuilds from the model, to the last digit."""
    scenario, doc = impact
    again = rebuild(doc, scenario, point_box(scenario), InitialSet.from_dict(doc["force_bound_proof"]["initial_set"],
                                                                                0.0))
    assert Fraction(doc["force_bound_proof"]["upper_bound"]) == again.upper
    assert doc["force_bound"] >= float(again.upper) and math.nextafter(doc["force_bound"], 0.0) < again.upper
    assert "between the samples" in doc["force_bound_proof"]["statement"]


def test_noise_states_no_bound_with_its_reason() -> None:
    scenario = _sampled(1.0e4, initial_position=0.011, noise=AccelerometerNoise("z", 1.0e4, 1))
    assert sampled_refusal({"kind": "sampled-piecewise-quadratic", "status": "certified"}, scenario) == NOISE_REFUSAL
    cert = certify(scenario)
    assert cert.status == "certified", cert.summary
    doc = json.loads(json.dumps(cert.document))
    assert doc["force_bound"] is None and doc["force_bound_proof"]["statement"] == NOISE_REFUSAL
    assert verify_certificate(doc).ok
    bad = copy.deepcopy(doc)
    bad["force_bound"] = 5000.0
    assert not verify_certificate(bad).ok


@pytest.fixture(scope="module")
def band() -> tuple[Scenario, dict]:
    scenario = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                        (FeedforwardSwitching(1000.0, 1200.0, "allow"),), 0.5, sampling=Sampling(1000.0, 10.0))
    cert = certify(scenario, impact_velocity=0.3)
    assert cert.status == "certified" and cert.kind == "sampled-feedforward-bound", cert.summary
    return scenario, json.loads(json.dumps(cert.document))


def test_the_feedforward_bound_from_inside_its_level_set_is_the_documents_own(band) -> None:
    """From the middle rest point (V_0 = 0 < level) the bound is force_mid + the document's own bound on
    |f - force_mid| over V <= level (bound_fields, rebuilt by the band's checker), up to its rounding."""
    scenario, doc = band
    mid = Fraction(1100, 10**5)  # y_mid = ff_mid / (K_d + K_e), x_e = 0
    inside = rebuild(doc, scenario, point_box(scenario), InitialSet((mid, mid), (Fraction(0), Fraction(0)))).upper
    oracle = doc["force_mid"] + doc["force_deviation_bound"]
    assert oracle * (1 - 1e-12) <= inside <= oracle * (1 + 1e-9)


def test_the_feedforward_bound_holds_at_the_samples(band) -> None:
    """sampled-feedforward-bound: V_k <= max(V_0, level), so the force at every sample is below the bound
    (the exact engine from impacts up to 0.3 m/s); tampered, it fails."""
    scenario, doc = band
    assert doc["force_bound"] is not None and "at the samples only" in doc["force_bound_proof"]["statement"]
    assert verify_certificate(doc).ok
    for v0 in np.linspace(0.0, 0.3, 7):
        at_samples, _ = _largest_simulated(scenario, 0.0, float(v0))
        assert at_samples <= doc["force_bound"], v0
    for name in ("lowered by 1 ulp", "upper_bound changed", "initial set changed"):
        bad = copy.deepcopy(doc)
        TAMPERS[name](bad)
        assert not verify_certificate(bad).ok, name


def test_the_box_bound_holds_at_the_cells_environments() -> None:
    """sampled-piecewise-quadratic-box: the largest of its cells' bounds, each over its cell's K_e and B_e:
    the simulated impacts at the box's corners and centre stay below it; lowered, it fails verify."""
    from hybrid import EnvironmentBox, load_scenario
    from proofs.certificates.checkers.scope import SAMPLED_PIECEWISE_QUADRATIC_BOX, certificate_scope
    from proofs.certificates.issuers.certify import document_base
    from proofs.certificates.issuers.sampled_box import BoxOptions, issue_sampled_box

    scenario = dataclasses.replace(load_scenario("example:paper_mass"), sampling=Sampling(1000.0, 20.0))
    box = EnvironmentBox((1.0e4, 1.01e4), (0.0, 1.0))
    scope = certificate_scope(scenario, box)
    assert scope.kind == SAMPLED_PIECEWISE_QUADRATIC_BOX
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cert = issue_sampled_box(scenario, box, scope, document_base(scenario, box, scope), sectors=8,
                                 options=BoxOptions(sectors=8, initial=(2, 1), min_width=1.0),
                                 initial=InitialSet.impact_at(0.3, 0.0))
    doc = json.loads(json.dumps(cert.document))
    assert cert.status == "certified" and doc["force_bound"] is not None, cert.summary
    assert "every constant environment of the box" in doc["force_bound_proof"]["statement"]
    assert verify_certificate(doc).ok
    for ke in (1.0e4, 1.005e4, 1.01e4):
        for be in (0.0, 0.5, 1.0):
            env = dataclasses.replace(scenario.environment, stiffness=ke, damping=be)
            for v0 in (0.0, 0.15, 0.3):
                overall = _largest_simulated(dataclasses.replace(scenario, environment=env), 0.0, v0)[1]
                assert overall <= doc["force_bound"], (ke, be, v0)
    bad = copy.deepcopy(doc)
    TAMPERS["lowered by 1 ulp"](bad)
    assert not verify_certificate(bad).ok


def test_the_rows_between_the_samples_enclose_the_exact_flow(impact) -> None:
    """The boxes of rows c = A_p(s)^T k on each sub-interval of [0, T_s] (exp(X d)^j exp(X [0, d])) contain
    scipy's row at every s of a dense grid of the sub-interval, for both modes."""
    from proofs.certificates.checkers import sampled_force as SF

    scenario, doc = impact
    env, imp, smp = scenario.environment, scenario.impedance, scenario.sampling
    ke, be, mr, w = env.stiffness, env.damping, smp.robot_mass, doc["w_K"]
    K, B = (Fraction(ke), Fraction(ke)), (Fraction(be), Fraction(be))
    rows = SF._hold_rows(scenario, None, None, K, B, Fraction(w))
    S, Si, k = np.diag([w, 1.0]), np.diag([1.0 / w, 1.0]), np.array([ke / w, be])
    d = 1.0 / (smp.rate * SF.HOLD_PIECES)
    for p, M in enumerate((20.0, 10.0)):
        L = np.array([ke - mr * (ke + imp.stiffness) / M, be - mr * (be + imp.damping) / M])
        for j, box in enumerate(rows[p]):
            cs = []
            for s in np.linspace(j * d, (j + 1) * d, 9):
                E = expm(np.array([[0.0, s, 0.0], [-ke / mr * s, -be / mr * s, s / mr], [0.0, 0.0, 0.0]]))
                cs.append((S @ (E[:2, :2] + np.outer(E[:2, 2], L)) @ Si).T @ k)
            cs = np.array(cs)
            for m in range(2):
                lo, hi = float(box[m][0]), float(box[m][1])
                assert np.all(lo - 1e-9 * abs(lo) <= cs[:, m]) and np.all(cs[:, m] <= hi + 1e-9 * abs(hi)), (p, j, m)
                spread = float(cs[:, m].max() - cs[:, m].min())  # the flow's own variation over the sub-interval
                assert hi - lo <= 1.5 * spread + 1e-9 * max(abs(lo), abs(hi)), (p, j, m)  # a box, not everything


def test_the_rows_between_the_samples_enter_the_bound(impact, monkeypatch: pytest.MonkeyPatch) -> None:
    """The bound is over the flow between the samples, not the samples alone: rows scaled up raise it, and
    leave the samples' own bound unchanged."""
    from proofs.certificates.checkers import sampled_force as SF

    scenario, doc = impact
    initial = InitialSet.impact_at(0.3, 0.0)
    before = rebuild(doc, scenario, point_box(scenario), initial)
    rows = SF._hold_rows

    def wider(*args):  # noqa: ANN002, ANN202  (every row's interval doubled)
        return [[tuple((2 * lo, 2 * hi) for lo, hi in box) for box in mode] for mode in rows(*args)]

    monkeypatch.setattr(SF, "_hold_rows", wider)
    after = rebuild(doc, scenario, point_box(scenario), initial)
    assert after.point == before.point and after.upper > 1.3 * before.upper


def test_verify_prints_the_bound_and_where_it_holds(impact, tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    from analysis.cli import main

    _, doc = impact
    path = tmp_path / "cert.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    assert main(["verify", str(path)]) == 0
    out = capsys.readouterr().out
    assert (f"f <= {doc['force_bound']:.9g} N" in out and "with a velocity in [0, 0.3] m/s (the loop started at a "
            "sample in the set, at the samples and between them)" in out)


def test_the_level_is_over_every_piece_of_both_previous_modes(impact) -> None:
    """The run may hold either mode over its first sample: the level is the largest V over the initial set
    on the pieces of both previous modes. With the m_max pieces' P raised fourfold (a formula check, not a
    certificate), the bound follows the float maximisation, which takes every piece."""
    scenario, doc = impact
    changed = copy.deepcopy(doc)
    for piece in changed["pieces"][:changed["sectors"] // 2]:  # previous mode m_max
        piece["P"] = [[str(4 * Fraction(x)) for x in row] for row in piece["P"]]
    bound = rebuild(changed, scenario, point_box(scenario), InitialSet.impact_at(0.3, 0.0)).upper
    value = _float_formula(changed, scenario, 0.3)
    assert value <= bound <= value * (1 + 1e-3)
    assert bound > Fraction(doc["force_bound_proof"]["upper_bound"]) * Fraction(11, 10)


def test_the_level_is_the_largest_over_a_box_of_initial_states(impact) -> None:
    """An asymmetric box of contact states (the level's maximum at its low velocity end): the bound follows
    the float maximisation over a dense grid of the box."""
    scenario, doc = impact
    initial = InitialSet((Fraction(1, 200), Fraction(3, 250)), (Fraction(-3, 10), Fraction(1, 20)))
    bound = rebuild(doc, scenario, point_box(scenario), initial).upper
    value = _float_formula(doc, scenario, 0.0, grid=200, box=((0.005, 0.012), (-0.3, 0.05)))
    assert value <= bound <= value * (1 + 1e-3)


@pytest.mark.parametrize("seed", range(3))
def test_the_lowered_matrix_is_below_the_exact_one(seed: int) -> None:
    """``P - tau (C + r I)`` rounded to short rationals stays below the exact matrix in the Loewner order
    (exact minors of the difference), the condition for the S-procedure's ellipse to hold the piece."""
    from proofs.certificates.checkers.sampled_force import _lowered

    rng = np.random.default_rng(seed)
    for _ in range(40):
        a, b, c, d, e, g = (Fraction(float(x)) / 3 for x in rng.normal(size=6))
        P = ((abs(a) + 2, b), (b, abs(c) + 2))
        C = ((d, e), (e, g))
        r, tau = Fraction(1, 7) * abs(a), Fraction(float(rng.uniform(0, 1))) / 11
        Q = _lowered(P, C, r, tau)
        exact = (P[0][0] - tau * (C[0][0] + r), P[0][1] - tau * C[0][1], P[1][1] - tau * (C[1][1] + r))
        gap = (exact[0] - Q[0][0], exact[1] - Q[0][1], exact[2] - Q[1][1])
        assert gap[0] >= 0 and gap[2] >= 0 and gap[0] * gap[2] - gap[1] ** 2 >= 0
