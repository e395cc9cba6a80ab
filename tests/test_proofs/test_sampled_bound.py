"""The ultimate bound of the sampled loop with law (56) (kind ``sampled-feedforward-bound``, P13
section 4): the larger set that is certified where convergence to the band is not.

Oracles: the inequality ``V_k+1 <= lambda V_k + mu`` sample by sample along the exact engine from
many states, the rest points of the sampled loop (``v = 0``, ``f = ff_min`` or ``ff_max``:
invariant, so inside every ultimate bound) and its period-2 orbit; every stated field tampered with.
"""

from __future__ import annotations

import copy
import dataclasses
import json
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from mpmath import mp, mpf

from analysis.cli import main
from hybrid import Environment, EventKind, FeedforwardSwitching, Impedance, Sampling, Scenario, simulate_sampled
from proofs import certify, verify_certificate
from proofs.certificates.checkers.exact_sampled_band import bound_fields, period_two_orbit
from proofs.certificates.checkers.scope import SAMPLED_FEEDFORWARD_BOUND, certificate_scope


def _paper(robot_mass: float, rate: float, duration: float = 0.5, **kw) -> Scenario:
    """The paper's law (56) set (Fig. 10), sampled; the robot's inertia is M_d (10 kg) unless given."""
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                    (FeedforwardSwitching(1000.0, 1200.0, "allow"),), duration,
                    sampling=Sampling(rate, robot_mass), **kw)


@pytest.fixture(scope="module")
def issued() -> tuple[Scenario, dict]:
    scenario = _paper(10.0, 1000.0)
    cert = certify(scenario)
    assert cert.status == "certified" and cert.kind == SAMPLED_FEEDFORWARD_BOUND, cert.summary
    return scenario, json.loads(json.dumps(cert.document))


def _P(doc: dict) -> np.ndarray:
    return np.array([[float(Fraction(x)) for x in row] for row in doc["P"]])


def test_the_scope_covers_the_stable_map_only() -> None:
    assert certificate_scope(_paper(10.0, 1000.0)).kind == SAMPLED_FEEDFORWARD_BOUND
    refused = certificate_scope(_paper(20.0, 1000.0))  # spectral radius 1.00025: no quadratic bound exists
    assert refused.kind is None and "Jury test: repelling" in refused.reason


def test_v_decreases_by_lambda_plus_mu_at_every_sample_of_the_engine(issued) -> None:
    """From 12 states, up to 0.3 m/s (within contact), along the exact engine: ``V_k+1 <= lambda V_k +
    mu`` at every sample (the float tolerance is 1e-9 of V), and the runs end inside the stated bounds."""
    scenario, doc = issued
    P, lam, mu = _P(doc), float(Fraction(doc["lambda"])), float(Fraction(doc["mu"]))
    rng = np.random.default_rng(7)
    y_mid = 0.011
    for y0, v0 in zip(y_mid + rng.uniform(-0.003, 0.003, 12), rng.uniform(-0.3, 0.3, 12), strict=True):
        run = simulate_sampled(dataclasses.replace(scenario, duration=8.0, initial_position=float(y0),
                                                   initial_velocity=float(v0)))
        assert run.in_contact.all()
        z = np.stack([run.positions - y_mid, run.velocities])
        V = np.einsum("ik,ij,jk->k", z, P, z)
        assert np.all(V[1:] <= lam * V[:-1] + mu + 1e-9 * V[:-1]), (y0, v0)
        tail = slice(-500, None)
        assert np.abs(run.velocities[tail]).max() <= doc["velocity_bound"]
        assert np.abs(run.forces[tail] - doc["force_mid"]).max() <= doc["force_deviation_bound"]


def test_the_bound_holds_the_sampled_rest_points_and_the_orbit(issued) -> None:
    """The sampled loop rests at ``v = 0`` with ``f = ff_min`` or ``ff_max`` (the held ff balances the
    force): those points are invariant, so every ultimate bound contains them, ``|f - f_mid| = Delta =
    100 N``; and the period-2 orbit, ``|v| = v*``."""
    scenario, doc = issued
    P, level = _P(doc), float(Fraction(doc["level"]))
    for f in (1000.0, 1200.0):
        z = np.array([f / 1.0e5 - 0.011, 0.0])
        assert z @ P @ z <= level
    assert doc["force_deviation_bound"] >= 100.0
    orbit = period_two_orbit(scenario)
    assert doc["velocity_bound"] >= float(orbit.velocity[1])
    assert doc["no_convergence_to_band"] == orbit.reason()


def test_verify_rechecks_the_issued_bound_and_the_cli_agrees(issued, tmp_path, capsys) -> None:
    scenario, doc = issued
    check = verify_certificate(doc, scenario)
    assert check.ok and check.rate is None
    path = tmp_path / "bound.json"
    path.write_text(json.dumps(doc))
    assert main(["verify", str(path)]) == 0
    assert "sampled-feedforward-bound" in capsys.readouterr().out
    # --find-sample-rate searches sampled-piecewise-quadratic rates only: it states none here, and verify agrees
    assert verify_certificate({**doc, "certified_sample_rate": None, "sample_rate_search": None}).ok


def _set(path: tuple, value):
    def tamper(doc: dict) -> None:
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value(node[path[-1]]) if callable(value) else value
    return tamper


def _scaled(q: str, factor: Fraction) -> str:
    x = Fraction(q) * factor
    return f"{x.numerator}/{x.denominator}"


TAMPERS = {
    "P entry": _set(("P", 0, 0), lambda q: _scaled(q, Fraction(101, 100))),
    "P off-diagonal (both)": lambda d: [_set(("P", i, j), lambda q: _scaled(q, Fraction(11, 10)))(d)
                                        for i, j in ((0, 1), (1, 0))],
    "lambda lowered": _set(("lambda",), lambda q: _scaled(q, Fraction(999, 1000))),
    "lambda raised": _set(("lambda",), lambda q: _scaled(q, Fraction(10001, 10000))),
    "mu lowered": _set(("mu",), lambda q: _scaled(q, Fraction(1, 2))),
    "tau": _set(("tau",), lambda q: _scaled(q, Fraction(3))),
    "level lowered": _set(("level",), lambda q: _scaled(q, Fraction(9, 10))),
    "velocity_bound lowered": _set(("velocity_bound",), lambda x: x / 2),
    "force_deviation_bound lowered": _set(("force_deviation_bound",), lambda x: x / 2),
    "force_mid": _set(("force_mid",), 1000.0),
    "inside_contact flipped": _set(("inside_contact",), lambda b: not b),
    "no_convergence_to_band dropped": _set(("no_convergence_to_band",), None),
    "statement": _set(("statement",), "V converges to the band"),
    "coordinates": _set(("coordinates",), "z = (x, xdot)"),
    "sample_rate": _set(("sample_rate",), 2000.0),
    "robot_mass": _set(("robot_mass",), 20.0),
    "M_d": _set(("M_d",), 20.0),
    "reason": _set(("reason",), "proved"),
    "status": _set(("status",), "infeasible"),
    "covers_contact_loss flipped": _set(("covers_contact_loss",), True),
    "covers": _set(("covers", "phase"), "contact, free motion and re-impact"),
    "scope": _set(("scope",), "convergence to the band"),
    "exact_check": _set(("exact_check",), {"ok": True, "conditions": 7, "failures": []}),
    "the document's scenario (robot mass)": _set(("scenario", "simulation", "robot_mass"), 20.0),
    "the document's scenario (ff_max)": _set(("scenario", "switching", "feedforward", "max"), 1300.0),
    "an extra field": _set(("rate",), 9.0),
    "a search record claimed": _set(("certified_sample_rate",), 1000.0),
    "kind": _set(("kind",), "sampled-piecewise-quadratic"),
    "informational (a field hidden among the records)": _set(("informational",), ["generator", "solver", "P"]),
}


@pytest.mark.parametrize("name", sorted(TAMPERS))
def test_every_stated_field_is_rechecked(issued, name: str) -> None:
    _, doc = issued
    forged = copy.deepcopy(doc)
    TAMPERS[name](forged)
    assert forged != doc
    check = verify_certificate(forged)
    assert not check.ok, name


def test_a_consistent_forgery_with_a_smaller_mu_fails_the_exact_condition(issued) -> None:
    """Halve mu and restate every field that follows from it (level, the bounds): only the condition
    ``Q >= 0`` on the enclosure can catch it, and it does."""
    scenario, doc = issued
    forged = copy.deepcopy(doc)
    P = [[Fraction(x) for x in row] for row in doc["P"]]
    lam, mu = Fraction(doc["lambda"]), Fraction(doc["mu"]) / 2
    forged["mu"] = f"{mu.numerator}/{mu.denominator}"
    forged.update(bound_fields(scenario, P, lam, mu))
    forged["exact_check"] = None
    check = verify_certificate(forged)
    assert not check.ok and len(check.failures) == 1 and check.failures[0].startswith("Q: not positive definite")


@pytest.mark.parametrize("factor", [Fraction(9999, 10000), Fraction(1, 2)])
def test_a_consistent_forgery_with_a_smaller_lambda_fails_the_exact_condition(issued, factor: Fraction) -> None:
    """A faster decay claimed (``lambda`` lowered, ``mu`` raised to keep the stated level, every derived field
    restated): only ``Q >= 0`` can catch it, and it does."""
    scenario, doc = issued
    forged = copy.deepcopy(doc)
    P = [[Fraction(x) for x in row] for row in doc["P"]]
    lam = Fraction(doc["lambda"]) * factor
    mu = Fraction(doc["level"]) * (1 - lam)
    forged["lambda"], forged["mu"] = f"{lam.numerator}/{lam.denominator}", f"{mu.numerator}/{mu.denominator}"
    forged.update(bound_fields(scenario, P, lam, mu))
    assert forged["level"] == doc["level"]
    check = verify_certificate(forged)
    assert not check.ok and any(f.startswith("Q: not positive definite") for f in check.failures)


def test_it_covers_its_own_loop_only(issued) -> None:
    scenario, doc = issued
    assert verify_certificate(doc, dataclasses.replace(scenario, duration=3.0)).ok
    other = dataclasses.replace(scenario, switching=(FeedforwardSwitching(1000.0, 1300.0, "allow"),))
    check = verify_certificate(doc, other)
    assert not check.ok and any("ff_max" in f for f in check.failures)
    unstable = verify_certificate(doc, _paper(20.0, 1000.0))  # the 20 kg robot: refused by the scope
    assert not unstable.ok and any("SCENARIO is not covered" in f for f in unstable.failures)


def test_the_guide_states_the_issued_bound(issued) -> None:
    """docs/guide/certificates.md gives the paper's 10 kg figures: they are the issued ones, at their digits."""
    from pathlib import Path

    _, doc = issued
    text = (Path(__file__).resolve().parents[2] / "docs" / "guide" / "certificates.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| 10 kg (= `M_d`) | certified"))
    assert f"`\\|xdot\\| <= {doc['velocity_bound']:.4g}` m/s" in row
    assert f"`\\|f - 1100 N\\| <= {doc['force_deviation_bound']:.4g}` N" in row and doc["force_mid"] == 1100.0
    assert f"`lambda = {float(Fraction(doc['lambda'])):.9g}` per sample" in row and doc["inside_contact"] is True


def test_extreme_parameters_are_refused_in_one_line_not_raised() -> None:
    """K_e = 1e15 N/m at 10 Hz with a 1 g robot: exp of the one-sample matrix cannot be enclosed; the
    scope says so (exit 3), no exception."""
    sc = dataclasses.replace(_paper(1.0e-3, 10.0), environment=Environment(1.0e15, 10.0, 0.0))
    cert = certify(sc)
    assert cert.exit_code == 3 and "cannot be enclosed reliably" in cert.summary and "\n" not in cert.summary


def test_a_stable_map_whose_best_grid_point_rounds_badly_is_still_certified() -> None:
    """The paper's set at 100 Hz with ``m_r = M_d``: the one-sample map is stable (Jury; spectral radius
    0.9908 by the eigenvalues), so a bound exists (the LMI is homogeneous in ``(P, mu, tau)`` and, for any
    ``lambda`` in ``(rho^2, 1)``, a Lyapunov ``P`` with a large ``mu`` satisfies it). The solver's best grid
    point lies on the boundary ``lambda P = A^T P A`` and fails the exact check once rounded; the other
    feasible points of the grid must be tried before "infeasible" is said."""
    sc = _paper(10.0, 100.0)
    assert certificate_scope(sc).kind == SAMPLED_FEEDFORWARD_BOUND
    cert = certify(sc)
    assert cert.status == "certified" and cert.exit_code == 0, cert.summary
    assert verify_certificate(json.loads(json.dumps(cert.document)), sc).ok


def test_inside_contact_holds_between_the_samples_too() -> None:
    """``inside_contact: true`` says that the set ``V <= level`` lies in the contact region, so that it is
    invariant for the loop itself (the one-sample map is that of the contact). At 3 Hz (the paper's set, ``m_r =
    M_d``), with the band placed so that the set's lowest sample lies 0.05 % above the surface, a trajectory
    that starts inside the set leaves the surface between the first two samples (the exact engine): the flag
    must then be false. It is computed with the Gronwall bound of the flow over one sample (as the orbit's
    contact margin is)."""
    def scenario(mid: float) -> Scenario:
        return Scenario(Impedance(10.0, 10.0, 0.0, mid - 100.0), Environment(1.0e5, 10.0, 0.0),
                        (FeedforwardSwitching(mid - 100.0, mid + 100.0, "allow"),), 2.0,
                        sampling=Sampling(3.0, 10.0))

    first = certify(scenario(1100.0)).document  # A, g and Delta do not depend on ff_mid (x_e = 0): nor does P
    P, level = _P(first), float(Fraction(first["level"]))
    y_low = float(np.sqrt(level * np.linalg.inv(P)[0, 0]))
    mid = 1.0e5 * y_low * 1.0005
    sc = scenario(mid)
    cert = certify(sc)
    assert cert.status == "certified", cert.summary
    doc = cert.document
    P, level = _P(doc), float(Fraction(doc["level"]))
    z0 = np.linalg.cholesky(np.linalg.inv(P)) @ np.array([1.0, 0.0]) * np.sqrt(level) * 0.99999  # V(z0) < level
    assert z0 @ P @ z0 < level
    run = simulate_sampled(dataclasses.replace(sc, initial_position=mid / 1.0e5 + float(z0[0]),
                                               initial_velocity=float(z0[1])))
    assert run.in_contact[0] and run.in_contact[1]  # the samples are in contact, the flow between them is not:
    assert any(e.kind == EventKind.SEPARATION and e.t < 1 / 3.0 for e in run.events)  # in the first interval
    assert doc["inside_contact"] is False
    assert "(inside the contact" not in cert.summary and "not proved inside the contact region" in cert.summary


def test_inside_contact_is_kept_by_the_engine_from_the_set_at_1_khz(issued) -> None:
    """The paper's 10 kg bound at 1 kHz is inside the contact, samples and flow: from 24 points of the
    boundary ``V = level`` the exact engine never leaves the surface, and stays in the set at the samples."""
    scenario, doc = issued
    assert doc["inside_contact"] is True
    P, level = _P(doc), float(Fraction(doc["level"]))
    chol = np.linalg.cholesky(np.linalg.inv(P))
    for th in np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False):
        z0 = chol @ np.array([np.cos(th), np.sin(th)]) * np.sqrt(level) * (1 - 1e-9)
        run = simulate_sampled(dataclasses.replace(scenario, duration=0.3, initial_position=0.011 + float(z0[0]),
                                                   initial_velocity=float(z0[1])))
        assert not any(e.kind == EventKind.SEPARATION for e in run.events) and run.in_contact.all(), th
        z = np.stack([run.positions - 0.011, run.velocities])
        assert np.einsum("ik,ij,jk->k", z, P, z).max() <= level * (1 + 1e-9), th


def _stability_edge(robot_mass: float) -> float:
    """The sample rate above which the paper's set with this robot has a stable one-sample map (bisection of
    the spectral radius of :func:`hybrid.sampled.contact_step`, scipy's expm: 1250.08 Hz for 20 kg)."""
    from hybrid.sampled import contact_step

    lo, hi = 100.0, 1.0e5
    for _ in range(60):
        mid = (lo * hi) ** 0.5
        sc = _paper(robot_mass, mid)
        rho = max(abs(np.linalg.eigvals(contact_step(sc, 10.0, mid)[0])))
        lo, hi = (mid, hi) if rho > 1 else (lo, mid)
    return hi


@pytest.mark.parametrize("factor", [1.01, 1.1])
def test_a_stable_map_near_the_stability_edge_is_certified(factor: float) -> None:
    """The 20 kg robot just above the rate where its map becomes stable: a bound exists (homogeneous LMI, a
    Lyapunov P and a large mu), the solver finds it, but every optimum sits on ``lambda P = A^T P A`` and
    fails the exact check once rounded; a margin in the search must recover it."""
    edge = _stability_edge(20.0)
    assert 1250.0 < edge < 1250.2
    sc = _paper(20.0, edge * factor)
    assert certificate_scope(sc).kind == SAMPLED_FEEDFORWARD_BOUND
    cert = certify(sc)
    assert cert.status == "certified", cert.summary
    assert verify_certificate(json.loads(json.dumps(cert.document)), sc).ok



@st.composite
def random_loops(draw) -> Scenario:
    """A sampled loop with law (56) drawn from wide ranges (robot heavier or lighter than ``M_d``)."""
    M = draw(st.floats(2.0, 20.0))
    ff_min = draw(st.floats(200.0, 1500.0))
    return Scenario(Impedance(M, draw(st.floats(0.0, 50.0)), draw(st.sampled_from([0.0, 300.0, 5000.0])), ff_min),
                    Environment(10 ** draw(st.floats(4.0, 6.0)), draw(st.floats(0.0, 50.0)), 0.0,
                                draw(st.sampled_from(["linear", "unilateral"]))),
                    (FeedforwardSwitching(ff_min, ff_min + draw(st.floats(0.0, 400.0)), "allow"),), 1.0,
                    sampling=Sampling(10 ** draw(st.floats(2.5, 4.0)), M * draw(st.floats(0.5, 1.8))))


def test_the_bound_holds_one_sample_of_an_independent_40_digit_loop_on_random_loops() -> None:
    """Random loops; where a bound is issued, one sample of the 40-digit loop (``mpmath.expm`` of the
    augmented matrix, the controller of eqs. (12), (14) and law (56) written again) from 40 states, both
    signs of ``v`` and ``v = 0`` with either held ``ff``, out to 10 times the level: ``V_k+1 <= lambda V_k +
    mu``. An independent oracle of the enclosure, the S-procedure and the mirror argument together."""
    seen = []

    @settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(random_loops())
    def run(sc: Scenario) -> None:
        cert = certify(sc)
        if cert.status != "certified":
            return
        seen.append(sc)
        doc = cert.document
        mp.dps = 40
        P = [[mpf(Fraction(x).numerator) / Fraction(x).denominator for x in row] for row in doc["P"]]
        lam, mu = (mpf(Fraction(doc[k]).numerator) / Fraction(doc[k]).denominator for k in ("lambda", "mu"))
        env, imp, smp, law = sc.environment, sc.impedance, sc.sampling, sc.feedforward_law
        ke, be, mr, M = mpf(env.stiffness), mpf(env.damping), mpf(smp.robot_mass), mpf(imp.mass)
        bd, kd = mpf(imp.damping), mpf(imp.stiffness)
        h = 1 / mpf(smp.rate)
        E = mp.expm(mp.matrix([[0, h, 0], [-ke / mr * h, -be / mr * h, h / mr], [0, 0, 0]]))
        y_mid = (mpf(law.ff_min) + mpf(law.ff_max)) / 2 / (kd + ke)

        def V(y, v):
            return P[0][0] * y * y + 2 * P[0][1] * y * v + P[1][1] * v * v

        rng = np.random.default_rng(len(seen))
        chol = np.linalg.cholesky(np.linalg.inv(_P(doc)))
        level = float(Fraction(doc["level"]))
        for i in range(40):
            z = chol @ rng.normal(size=2) * np.sqrt(level) * rng.uniform(0.0, 10.0)
            if i % 10 == 0:
                z[1] = 0.0
            y, v = y_mid + mpf(float(z[0])), mpf(float(z[1]))
            for ff in ([law.ff_max] if v < 0 else [law.ff_min] if v > 0 else [law.ff_min, law.ff_max]):
                f = ke * y + be * v
                tau = mr * (mpf(ff) - f - bd * v - kd * y) / M + f  # x_e = 0
                y1 = E[0, 0] * y + E[0, 1] * v + E[0, 2] * tau
                v1 = E[1, 0] * y + E[1, 1] * v + E[1, 2] * tau
                assert V(y1 - y_mid, v1) <= lam * V(y - y_mid, v) + mu, (sc, z, ff)

    run()
    assert len(seen) >= 3  # the draws certify often enough for the property to be exercised


@pytest.mark.parametrize("field, value", [("sample_rate", "1.0e-300"), ("robot_mass", "1.0e-300"),
                                          ("K_e", "1.0e300")])
def test_a_one_sample_map_that_overflows_is_one_line_not_a_traceback(tmp_path, capsys, field: str,
                                                                     value: str) -> None:
    """``T_s sqrt(K_e / m_r)`` beyond the floats (the ZOH step overflows to inf): ``certify`` refuses in one
    line (exit 3, the scope's reason and that the modes cannot be computed), ``simulate`` is a one-line
    error naming the sample rate (exit 2)."""
    text = ("[impedance]\nmass = 10.0\ndamping = 10.0\nstiffness = 0.0\nfeedforward = 1000.0\n"
            "[environment]\nstiffness = 1.0e5\ndamping = 10.0\n"
            "[switching.feedforward]\nmin = 1000.0\nmax = 1200.0\nsliding = \"allow\"\n"
            "[simulation]\nduration = 0.01\nsample_rate = 1000.0\nrobot_mass = 10.0\n")
    old = {"sample_rate": "sample_rate = 1000.0", "robot_mass": "robot_mass = 10.0",
           "K_e": "stiffness = 1.0e5"}[field]
    path = tmp_path / "extreme.toml"
    path.write_text(text.replace(old, old.split(" = ")[0] + " = " + value))
    assert main(["certify", str(path)]) == 3
    out = capsys.readouterr()
    lines = out.out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cannot decide: ") and "Traceback" not in out.err
    assert "the modes of the sampled loop in contact cannot be computed" in lines[0]
    assert main(["simulate", str(path), "--json", str(tmp_path / "run.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "simulation.sample_rate: expected" in err[0], err


@pytest.mark.slow
def test_the_bound_holds_along_the_engine_on_random_loops() -> None:
    """Random loops (:func:`random_loops`); where a bound is issued, the exact engine from 4 states on and out
    to 3 times the level set: ``V_k+1 <= lambda V_k + mu`` at every sample whose interval is in contact, and,
    where ``inside_contact``, a run that starts in ``V <= level`` never leaves the surface."""
    import warnings

    seen = []

    @settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow],
              phases=[Phase.explicit, Phase.reuse, Phase.generate])  # no shrinking: each example runs the engine
    @given(random_loops(), st.integers(0, 2**31))
    def run(sc: Scenario, seed: int) -> None:
        cert = certify(sc)
        if cert.status != "certified":
            return
        seen.append(sc)
        doc = cert.document
        P, level = _P(doc), float(Fraction(doc["level"]))
        lam, mu = float(Fraction(doc["lambda"])), float(Fraction(doc["mu"]))
        law = sc.feedforward_law
        y_mid = (law.ff_min + law.ff_max) / 2 / (sc.impedance.stiffness + sc.environment.stiffness)
        rng = np.random.default_rng(seed)
        chol = np.linalg.cholesky(np.linalg.inv(P))
        for scale in (1.0 - 1e-9, 1.0 - 1e-9, 2.0, 3.0):
            th = rng.uniform(0.0, 2.0 * np.pi)
            z0 = chol @ np.array([np.cos(th), np.sin(th)]) * np.sqrt(level * scale)
            if y_mid + z0[0] <= 0:
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                tr = simulate_sampled(dataclasses.replace(sc, initial_position=y_mid + float(z0[0]),
                                                          initial_velocity=float(z0[1])))
            left = [e.t for e in tr.events if e.kind == EventKind.SEPARATION]
            assert not (doc["inside_contact"] and scale < 1 and left), (sc, z0)
            k_end = min(int(np.floor(left[0] * sc.sampling.rate)) if left else len(tr.velocities) - 1,
                        int(np.argmin(tr.in_contact)) - 1 if not tr.in_contact.all() else len(tr.velocities) - 1)
            z = np.stack([tr.positions - y_mid, tr.velocities])
            V = np.einsum("ik,ij,jk->k", z, P, z)
            assert np.all(V[1:k_end + 1] <= lam * V[:k_end] + mu + 1e-9 * np.maximum(V[:k_end], level)), (sc, z0)

    run()
    assert len(seen) >= 3
