"""The sampled-data certificate (P9 section 1): discrete-time piecewise-quadratic functions of the
loop of :mod:`hybrid.sampled`, exactly re-checked on enclosures of its one-sample maps, and
checked against the exact simulation."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import re
import subprocess
import sys
import time
import warnings
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from hybrid import (
    AccelerometerNoise,
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
    sampled_stability,
    simulate_sampled,
)
from hybrid.sampled import contact_step
from proofs import find_min_sample_rate, verify_certificate
from proofs.certificates.checkers.checking import CertificateFormatError
from proofs.certificates.checkers.exact_sampled import enclosed_maps
from proofs.certificates.issuers.certify import EXIT_CODES, certify
from proofs.certificates.issuers.sampled import is_certifiable

ROOT = Path(__file__).resolve().parents[2]


def _sampled(robot_mass: float, rate: float, duration: float = 5.0, **kw) -> Scenario:
    """The paper's set (M_d in [10, 20] kg by law (39), K_e = 1e5, B_e = 10, B_d = 10, ff = 1000)."""
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    duration, sampling=Sampling(rate, robot_mass), **kw)


@pytest.fixture(scope="module")
def stable() -> tuple[Scenario, dict]:
    scenario = _sampled(20.0, 1.0e4)
    cert = certify(scenario)
    assert cert.status == "certified", cert.summary
    return scenario, json.loads(json.dumps(cert.document))


def _energy_decay(scenario: Scenario) -> float:
    """The decay rate [1/s] of ``M v^2 + K (y - y*)^2`` along ``simulate_sampled``, fitted (halved)
    between one contact period and the float floor: the oracle, independent of the certificate."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = simulate_sampled(scenario)
    assert traj.in_contact.all()
    E = traj.masses * traj.velocities ** 2 + 1.0e5 * (traj.positions - 0.01) ** 2
    t = traj.sample_times
    keep = (t > 0.1) & (E > 1e-22 * E[0])
    return -0.5 * float(np.polyfit(t[keep], np.log(E[keep]), 1)[0])


def test_a_50_kg_robot_at_100_hz_is_not_certified_and_its_modes_are_unstable() -> None:
    scenario = _sampled(50.0, 100.0)
    modes = {m.mass: m for m in sampled_stability(scenario)}
    assert modes[10.0].spectral_radius > 1.0 and modes[20.0].spectral_radius > 1.0
    cert = certify(scenario)
    assert cert.status == "infeasible" and cert.exit_code == 1 == EXIT_CODES["infeasible"]
    assert cert.document["kind"] == "sampled-piecewise-quadratic" and cert.document["pieces"] is None
    assert "proves no instability" in cert.summary  # a failed search is not a proof of instability
    assert "M_d = 10 kg: unstable" in cert.summary


def _u_map(scenario: Scenario, p: float, s: float) -> np.ndarray:
    """``F_(p,s) = H_s A_p H_p^-1``: ``u_k+1 = F u_k`` for the measured samples ``u = (v, a)`` (unscaled)."""
    rate = scenario.sampling.rate
    H = {m: np.vstack([contact_step(scenario, m, rate)[0][1], contact_step(scenario, m, rate)[1]]) for m in (p, s)}
    return H[s] @ contact_step(scenario, p, rate)[0] @ np.linalg.inv(H[p])


def test_the_measured_samples_follow_F_along_simulate_sampled() -> None:
    """The map of the pieces, derived from contact_step, against the exact simulation in contact."""
    scenario = _sampled(20.0, 2000.0, duration=0.3, initial_position=0.011)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = simulate_sampled(scenario)
    assert traj.in_contact.all()
    u = np.column_stack([traj.velocities, traj.accelerations])
    M = traj.masses  # M[k] is decided at t_k from v_k a_k and held over [t_k, t_k+1)
    maps = {(p, s): _u_map(scenario, p, s) for p in (10.0, 20.0) for s in (10.0, 20.0)}
    switches = 0
    for k in range(1, len(M) - 1):
        F = maps[(M[k - 1], M[k])]
        assert np.allclose(F @ u[k], u[k + 1], rtol=1e-7, atol=1e-9 * np.abs(u[k]).max()), k
        switches += M[k - 1] != M[k]
    assert switches > 10


def _cross(a, b) -> float:
    """The z component of the cross product of two plane vectors."""
    return float(a[0] * b[1] - a[1] * b[0])


def _V_along_run(doc: dict, scenario: Scenario, x0: np.ndarray, samples: int) -> np.ndarray:
    """``V_k`` of the document's pieces along the exact one-sample maps (independent of the checker):
    the piece of sample ``k`` is (M_k-1, the sector of u_k whose mode is M_k)."""
    rate, w = scenario.sampling.rate, doc["w_K"]
    n, half = doc["sectors"], doc["sectors"] // 2
    rays = [np.array([float(Fraction(a)), float(Fraction(b))]) for a, b in doc["rays"]]
    rays = rays + [-r for r in rays]
    P = [np.array([[float(Fraction(x)) for x in row] for row in pc["P"]]) for pc in doc["pieces"]]
    maps = {m: contact_step(scenario, m, rate) for m in (20.0, 10.0)}
    idx = {20.0: 0, 10.0: 1}
    S = np.diag([w, 1.0])
    x, M, Mprev = x0.copy(), 10.0, None
    out = []
    for _ in range(samples):
        if Mprev is not None:
            A, c = maps[Mprev]
            xn = A @ x
            u = np.array([xn[1], (c @ x) / w])
            M = 20.0 if u[0] * u[1] > 0 else (10.0 if u[0] * u[1] < 0 else M)
            cands = [j for j in range(n) if _cross(rays[j], u) >= -1e-15 * np.linalg.norm(u)
                     and _cross(u, rays[(j + 1) % n]) >= -1e-15 * np.linalg.norm(u)
                     and (0 if (j % half) < n // 4 else 1) == idx[M]]
            assert cands
            piece = idx[Mprev] * half + cands[0] % half
            ws = S @ x
            out.append(ws @ P[piece] @ ws)
            x = xn
        Mprev = M
    return np.array(out)


@pytest.mark.slow
@pytest.mark.parametrize("robot_mass, rate", [(50.0, 1000.0), (20.0, 1.0e4)])
def test_V_decreases_along_the_exact_maps_by_the_certified_rate(robot_mass, rate) -> None:
    """50 kg at 1 kHz: both modes are unstable, the switched loop is not -- and now certified."""
    scenario = _sampled(robot_mass, rate)
    if robot_mass == 50.0:
        assert all(m.spectral_radius > 1.0 for m in sampled_stability(scenario))
    cert = certify(scenario)
    assert cert.status == "certified" and cert.exit_code == 0, cert.summary
    doc = json.loads(json.dumps(cert.document))
    assert verify_certificate(doc).ok
    assert 0.8 * doc["exact_rate"] <= doc["rate"] <= doc["exact_rate"]
    rho2 = 1 - 2 * doc["rate"] / rate
    rng = np.random.default_rng(1)
    for _ in range(5):
        V = _V_along_run(doc, scenario, rng.normal(size=2) * np.array([1e-3, 0.1]), int(0.05 * rate))
        assert np.all(V[1:] <= rho2 * V[:-1] * (1 + 1e-9) + 1e-300)


def test_a_stable_sampled_loop_is_certified_and_verified(stable) -> None:
    scenario, doc = stable
    assert doc["sample_rate"] == 1.0e4 and doc["covers"]["loop"].startswith("sampled-data loop at 10000 Hz")
    assert doc["covers_contact_loss"] is False
    from proofs.certificates.checkers.exact import DEFAULT_SECTORS

    n = DEFAULT_SECTORS
    assert doc["sectors"] == n and len(doc["pieces"]) == n and len(doc["rays"]) == n // 2
    start = time.perf_counter()
    check = verify_certificate(doc)
    elapsed = time.perf_counter() - start
    assert check.ok, check.failures
    force = doc["force_bound"] is not None  # the force bound's one exact condition (the scenario starts in contact)
    assert force and check.checked == n + len(doc["transitions"]) + 1 and elapsed < 1.0
    assert check.rate == Fraction(doc["rate_lower_bound"]) > 0
    assert verify_certificate(doc, scenario).ok
    # the certified rate is below the decay of the exact simulation, and close to it (the 4 pieces gave 0.667)
    decay = _energy_decay(scenario)
    assert 0.8 * decay <= doc["rate"] <= decay
    assert doc["exact_rate"] is not None and doc["rate"] <= doc["exact_rate"]
    assert doc["exact_rate_source"].startswith("simulation")


@pytest.mark.slow
def test_the_rate_approaches_the_ideal_loops_certificate_as_the_sample_time_vanishes() -> None:
    scenario = _sampled(20.0, 1.0e5)
    cert = certify(scenario)
    ideal = certify(dataclasses.replace(scenario, sampling=None))
    assert cert.status == ideal.status == "certified"
    assert 0.95 * ideal.document["alpha"] <= cert.document["rate"] <= cert.document["exact_rate"]


def _set(doc: dict, path: tuple, value) -> dict:
    out = copy.deepcopy(doc)
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value(node[path[-1]]) if callable(value) else value
    return out


def _bump(p: str) -> str:
    q = Fraction(p) * Fraction(1001, 1000)
    return f"{q.numerator}/{q.denominator}"


def _move_ray(k: int, by: Fraction):  # noqa: ANN202
    def move(doc_rays: list) -> list:
        rays = copy.deepcopy(doc_rays)
        a, b = Fraction(rays[k][0]), Fraction(rays[k][1])
        rays[k] = [str(a * by), str(b)]
        return rays
    return move


@pytest.mark.parametrize("path, value", [
    (("pieces", 1, "P", 1, 1), lambda p: "1/1000"),  # P not positive on its cone
    (("pieces", 0, "P", 0, 1), _bump),  # P no longer symmetric
    (("rate_lower_bound",), "1000/1"),
    (("rate",), lambda r: r * 2),
    (("scenario", "simulation", "sample_rate"), 500.0),
    (("scenario", "simulation", "robot_mass"), 50.0),
    (("sample_rate",), 2.0e4),
    (("transitions", 0, "t", 0), "-1/2"),
    (("transitions",), lambda t: t[1:]),  # a transition removed
    (("transitions",), lambda t: t[:5] + t[6:]),
    (("rays",), _move_ray(3, Fraction(3, 2))),  # a ray moved (the sectors change)
    (("rays",), _move_ray(5, Fraction(1, 2))),
    (("rays", 8), ["1/1000", "1"]),  # the axis a = 0 moved off
    (("rays",), lambda r: r[1:] + r[:1]),  # the rays out of order
    (("sectors",), 16),
    (("pieces", 3, "current"), "m_min"),  # the law's mode of the sector
])
def test_tampering_makes_verify_fail(stable, path, value) -> None:
    _, doc = stable
    bad = _set(doc, path, value)
    check = verify_certificate(bad)
    assert not check.ok, path


def test_a_changed_P_fails_a_decrease_or_positivity_condition(stable) -> None:
    _, doc = stable
    bad = copy.deepcopy(doc)
    P = bad["pieces"][0]["P"]
    P[0][1] = P[1][0] = _bump(_bump(P[0][1]))
    check = verify_certificate(bad)
    assert not check.ok and any("decrease" in f or "positive" in f for f in check.failures), check.failures


def test_the_certified_scenario_must_be_the_loop(stable) -> None:
    scenario, doc = stable
    other = dataclasses.replace(scenario, sampling=Sampling(2.0e4, 20.0))
    assert not verify_certificate(doc, other).ok


def test_the_enclosure_contains_scipys_one_sample_map() -> None:
    scenario = _sampled(20.0, 1.0e3)
    As, _, _, _ = enclosed_maps(scenario)
    w = math.sqrt(1.0e5 / 10.0)
    for k, m in enumerate((20.0, 10.0)):
        A, _ = contact_step(scenario, m, 1.0e3)
        scaled = np.diag([w, 1.0]) @ A @ np.diag([1 / w, 1.0])
        C, R = As[k]
        for i in range(2):
            for j in range(2):
                assert abs(float(C[i][j]) - scaled[i, j]) <= float(R[i][j]) + 1e-12 * abs(scaled[i, j])
                assert float(R[i][j]) < 1e-20


@pytest.mark.slow
def test_no_certificate_where_the_simulated_loop_diverges() -> None:
    """A grid around the stability boundary: whenever certified, the exact simulation decays; the grid
    holds diverging loops too (so the test can fail)."""
    diverging = certified = 0
    for robot_mass in (20.0, 50.0):
        for rate in (50.0, 100.0, 400.0, 850.0, 1000.0, 1500.0, 1800.0, 2500.0):
            scenario = _sampled(robot_mass, rate, duration=3.0, initial_position=0.011)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                lin = _linear_run(scenario, 3.0)
            grows = lin[-1] > lin[0]
            diverging += grows
            if is_certifiable(scenario):
                certified += 1
                assert not grows and lin[-1] < 1e-6 * lin[0], (robot_mass, rate)
    assert certified >= 4 and diverging >= 3


def _linear_run(scenario: Scenario, duration: float, states: bool = False) -> np.ndarray:
    """The energy-like norm along the loop in contact, by the exact one-sample maps (the same
    numbers as simulate_sampled while in contact) -- it may leave the physical surface."""
    rate = scenario.sampling.rate
    maps = {m: contact_step(scenario, m, rate) for m in (10.0, 20.0)}
    x = np.array([scenario.initial_position - 0.01, scenario.initial_velocity])
    M, a = 10.0, None
    out, xs = [], []
    for _ in range(int(duration * rate)):
        if a is not None:
            prod = x[1] * a
            M = 20.0 if prod > 0 else (10.0 if prod < 0 else M)
        A, c = maps[M]
        a = float(c @ x)
        x = A @ x
        xs.append(x)
        out.append(M * x[1] ** 2 + 1.0e5 * x[0] ** 2)
        if out[-1] > 1e30:
            break
    return np.array(xs) if states else np.array(out)


def test_the_linear_run_is_simulate_sampled_in_contact() -> None:
    scenario = _sampled(20.0, 2000.0, duration=0.5, initial_position=0.011)
    traj = simulate_sampled(scenario)
    assert traj.in_contact.all()
    xs = _linear_run(scenario, 0.5, states=True)
    n = min(len(traj.positions) - 1, len(xs))
    assert np.allclose(traj.positions[1:n + 1] - 0.01, xs[:n, 0], rtol=0, atol=1e-12)
    assert np.allclose(traj.velocities[1:n + 1], xs[:n, 1], rtol=0, atol=1e-9)


@pytest.mark.slow
def test_find_sample_rate_gives_a_certified_rate_and_a_failing_one_within_5_percent() -> None:
    search = find_min_sample_rate(_sampled(20.0, 1000.0))
    lo, hi = search.bracket
    assert search.certified_rate == hi and 1.0 <= hi <= 1.0e7 and hi / lo <= 1.05
    assert is_certifiable(_sampled(20.0, hi)) and not is_certifiable(_sampled(20.0, lo))
    assert "not monotone in the sample rate" in search.assumption
    # the scan from 1 Hz on the grid of ratio 2: every grid point below the bracket was tried and failed
    grid = [r for r, _ in search.tried if math.log2(r).is_integer()]
    assert grid[0] == 1.0 and all(not ok for r, ok in search.tried if r in grid and r < hi)
    assert lo in grid or any(r == lo for r, _ in search.tried)


def _oracle(rates: list[float]):
    """A non-monotone stand-in for :func:`is_certifiable`: certified in [99, 105] Hz and from 125 Hz
    up (the shape of the 20 kg robot's: 99.98 Hz certified, 118.4 Hz not), recording each rate."""
    def certifiable(scenario: Scenario, sectors: int = 32) -> bool:
        rate = scenario.sampling.rate
        rates.append(rate)
        return 99.0 <= rate <= 105.0 or rate >= 125.0
    return certifiable


def test_find_sample_rate_states_what_it_proves_never_the_lowest(monkeypatch: pytest.MonkeyPatch) -> None:
    """--find-sample-rate printed "lowest certified sample rate" though lower rates are certified
    (P12): the search reports "certified at F", every rate tried with its outcome, and that lower
    rates are not claimed. With the oracle above it stops at 128 Hz; 100 Hz would be certified."""
    import proofs.certificates.issuers.sampled as sc

    rates: list[float] = []
    monkeypatch.setattr(sc, "is_certifiable", _oracle(rates))
    search = find_min_sample_rate(_sampled(20.0, 1000.0))
    assert search.certified_rate == 128.0 and search.bracket[1] == 128.0
    assert [r for r, _ in search.tried] == rates and rates[:8] == [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0]
    statement = search.statement()
    assert statement.startswith("certified at 128 Hz; the search tried 1 Hz (not certified), 2 Hz (not certified)")
    assert "128 Hz (certified)" in statement and "lower rates are not claimed" in statement
    for rate, ok in search.tried:
        assert f"{rate:.6g} Hz ({'certified' if ok else 'not certified'})" in statement
    doc = search.to_dict()
    assert doc["tried"] == [{"rate": r, "outcome": "certified" if ok else "not certified"} for r, ok in search.tried]
    assert doc["statement"] == statement and doc["certified_rate"] == 128.0
    text = json.dumps(doc).lower() + statement.lower() + search.assumption.lower()
    assert "lowest" not in text and "min_sample_rate" not in text


def test_cli_find_sample_rate_never_claims_the_lowest_rate(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                           capsys: pytest.CaptureFixture) -> None:
    """The CLI's text and JSON: "certified at F Hz; the search tried ...; lower rates are not claimed",
    the certificate at F verified (the search's oracle stands in for its LMI solves)."""
    import proofs.certificates.issuers.sampled as sc
    from analysis.cli import main

    monkeypatch.setattr(sc, "is_certifiable", _oracle([]))
    out = tmp_path / "cert.json"
    code = main(["certify", str(_toml(tmp_path, "s20.toml", "")), "--find-sample-rate", "--sectors", "16",
                 "--json", str(out)])
    text = capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert text.startswith("certified at 128 Hz; the search tried 1 Hz (not certified)"), text[:200]
    assert "lower rates are not claimed" in text and "lowest" not in text.lower()
    assert "lowest" not in json.dumps(doc["sample_rate_search"]).lower() and "min_sample_rate" not in doc
    assert doc["certified_sample_rate"] == doc["sample_rate"] == 128.0
    assert {"rate": 128.0, "outcome": "certified"} in doc["sample_rate_search"]["tried"]
    assert code == (0 if doc["status"] == "certified" else 1)
    assert verify_certificate(doc).ok == (doc["status"] == "certified")


def _toml(tmp_path: Path, name: str, extra: str, robot_mass: float = 20.0, law: str = "") -> Path:
    text = (ROOT / "examples" / "paper_mass.toml").read_text()
    text = text.replace("[simulation]", f"[simulation]\nsample_rate = 1000.0\nrobot_mass = {robot_mass}", 1)
    path = tmp_path / name
    path.write_text(text + law + extra)
    return path


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=600)


@pytest.mark.slow
def test_cli_find_sample_rate_json_and_exit_codes(tmp_path: Path) -> None:
    path = _toml(tmp_path, "s20.toml", "")
    out = tmp_path / "cert.json"
    proc = _run("certify", str(path), "--find-sample-rate", "--json", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.startswith("certified at ") and "lowest" not in proc.stdout
    doc = json.loads(out.read_text())
    # (the 4-piece form's lowest rate was above 500 Hz; the sector pieces certify ~108 Hz)
    assert doc["certified_sample_rate"] == doc["sample_rate"] and 100.0 < doc["certified_sample_rate"] < 160.0
    assert doc["sample_rate_search"]["bracket"][1] == doc["certified_sample_rate"]
    proc = _run("verify", str(out))
    assert proc.returncode == 0, proc.stdout
    # exit 2: no sampled loop
    plain = tmp_path / "plain.toml"
    plain.write_text((ROOT / "examples" / "paper_mass.toml").read_text())
    assert _run("certify", str(plain), "--find-sample-rate").returncode == 2
    # exit 3: the sampled loop with law (56) is not covered
    ff = _toml(tmp_path, "ff.toml", "", law="")
    ff.write_text(re.sub(r"\[switching.mass\][^\n]*\nmin = 10.0\nmax = 20.0",
                         "[switching.feedforward]\nmin = 900.0\nmax = 1000.0", ff.read_text()))
    assert "feedforward" in ff.read_text()
    assert _run("certify", str(ff), "--find-sample-rate").returncode == 3


@pytest.mark.slow
def test_cli_find_sample_rate_exit_1_when_no_rate_is_certified(tmp_path: Path) -> None:
    """No damping and no switching (law (39) alone dissipates, and is certified undamped): the
    sampled loop of a lossless oscillator has no certified rate."""
    undamped = _toml(tmp_path, "undamped.toml", "")
    undamped.write_text(re.sub(r"\[switching.mass\][^\n]*\nmin = 10.0\nmax = 20.0\n", "",
                               undamped.read_text().replace("damping = 10.0", "damping = 0.0")))
    assert "switching" not in undamped.read_text()
    proc = _run("certify", str(undamped), "--find-sample-rate", "--json", "-")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert json.loads(proc.stdout)["certified_sample_rate"] is None


@pytest.mark.slow
def test_the_noise_bound_is_stated_verified_and_holds_along_a_noisy_run() -> None:
    scenario = _sampled(20.0, 1.0e4, duration=3.0, initial_position=0.011,
                        noise=AccelerometerNoise("z", 1.0e4, 1))  # eq. (50): 0.044272 g
    cert = certify(scenario)
    assert cert.status == "certified"
    assert "accelerometer noise (49)" in cert.summary and "ultimate bound" in cert.summary
    doc = json.loads(json.dumps(cert.document))
    nb = doc["noise_bound"]
    assert nb is not None and nb["noise_rms"] == pytest.approx(0.044272 * 9.80665, rel=1e-4)
    check = verify_certificate(doc)
    noise_conditions = 12  # the 4-piece form of the noise bound
    assert check.ok and check.checked == doc["sectors"] + len(doc["transitions"]) + noise_conditions, check.failures
    # tampering with the bound is caught
    bad = copy.deepcopy(doc)
    bad["noise_bound"]["position_bound"] /= 2
    assert not verify_certificate(bad).ok
    bad = copy.deepcopy(doc)
    bad["noise_bound"]["eps"] = "1/1"
    assert not verify_certificate(bad).ok
    # the noisy run (simulate_sampled, Gaussian noise) stays within the bound after the transient
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = simulate_sampled(scenario)
    assert traj.in_contact.all()
    late = traj.sample_times > 1.0
    assert np.max(np.abs(traj.positions[late] - 0.01)) <= nb["position_bound"]
    assert np.max(np.abs(traj.velocities[late])) <= nb["velocity_bound"]
    assert np.max(np.abs(traj.accelerations[late])) <= nb["acceleration_bound"]


def test_the_sampled_loop_with_law_56_is_never_certified_to_converge_to_the_band() -> None:
    """Law (56) sampled (10 kHz, 20 kg: a stable one-sample map) gets the ultimate bound
    (``sampled-feedforward-bound``, tests/test_proofs/test_sampled_bound.py), never a convergence
    certificate: the summary says so and carries the period-2 orbit."""
    scenario = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                        (FeedforwardSwitching(900.0, 1000.0),), 0.5, sampling=Sampling(1.0e4, 20.0))
    cert = certify(scenario)
    assert cert.kind == "sampled-feedforward-bound" and cert.exit_code == 0, cert.summary
    assert "not convergence to the band" in cert.summary and "period-2 orbit that never rests" in cert.summary


_NOISE = '[noise]\naxis = "z"\nbandwidth = 1000.0\nseed = 3\ndensity = 350.0\n'


def test_with_noise_the_noise_free_rate_is_not_claimed(tmp_path: Path) -> None:
    """The reviewer's case: the sector rate holds for noise-free decisions only; without an ultimate
    bound the noisy loop is not certified (exit 1)."""
    path = _toml(tmp_path, "noisy.toml", _NOISE, robot_mass=50.0)
    proc = _run("certify", str(path), "--json", "-")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["status"] == "infeasible" and doc["rate"] is None and doc["noise_bound"] is None
    assert "noise-free loop would be certified at sigma" in doc["reason"] and "noisy loop" in doc["reason"]


def test_a_noise_free_document_with_noise_added_fails_verify(stable) -> None:
    _, doc = stable
    forged = copy.deepcopy(doc)
    forged["scenario"]["noise"] = {"axis": "z", "bandwidth": 1000.0, "seed": 3, "density": 350.0}
    check = verify_certificate(forged)
    assert not check.ok and check.rate is None
    # even labelled as the noisy form, a null noise_bound certifies nothing
    forged["rate_without_noise"], forged["rate_lower_bound_without_noise"] = forged["rate"], forged["rate_lower_bound"]
    forged["rate"] = forged["rate_lower_bound"] = None
    check = verify_certificate(forged)
    assert not check.ok and any("noise_bound" in f for f in check.failures), check.failures


@pytest.mark.slow
def test_with_a_noise_bound_only_the_bound_is_claimed_and_covers_needs_the_same_noise() -> None:
    noise = AccelerometerNoise("z", 1.0e4, 1)
    scenario = _sampled(20.0, 1.0e4, duration=3.0, initial_position=0.011, noise=noise)
    cert = certify(scenario)
    assert cert.status == "certified" and cert.document["noise_bound"] is not None
    doc = json.loads(json.dumps(cert.document))
    assert doc["rate"] is None and doc["rate_lower_bound"] is None and doc["rate_without_noise"] > 0
    check = verify_certificate(doc)
    assert check.ok and check.rate is None, check.failures
    assert "no exponential rate of the noisy loop is claimed" in cert.summary
    assert verify_certificate(doc, dataclasses.replace(scenario, noise=AccelerometerNoise("z", 1.0e4, 7))).ok
    assert not verify_certificate(doc, dataclasses.replace(scenario, noise=None)).ok
    assert not verify_certificate(doc, dataclasses.replace(scenario, noise=AccelerometerNoise("z", 2.0e4, 1))).ok
    bad = copy.deepcopy(doc)
    bad["rate"] = bad["rate_without_noise"]
    assert not verify_certificate(bad).ok


def test_a_forged_document_of_2048_sectors_is_rejected_fast(stable) -> None:
    from proofs.certificates.issuers.sampled import half_rays

    _, doc = stable
    forged = copy.deepcopy(doc)
    n = 2048
    forged["sectors"] = n
    forged["rays"] = [[f"{a.numerator}/{a.denominator}", f"{b.numerator}/{b.denominator}"] for a, b in half_rays(n)]
    forged["pieces"] = [dict(doc["pieces"][0], sector=i % (n // 2)) for i in range(n)]
    start = time.perf_counter()
    check = verify_certificate(forged)
    assert time.perf_counter() - start < 1.0
    assert not check.ok and any("at most 128 sectors" in f for f in check.failures), check.failures
    # long rationals within the sector bound: bad input (text length, bits), fast
    for text, needle in (("1" * 20000 + "/" + "3" * 20000, "expected a text of at most"),
                         ("1" * 2000 + "/" + "3" * 1999, "at most 1100 bits")):
        forged = copy.deepcopy(doc)
        forged["pieces"][0]["t"] = text
        start = time.perf_counter()
        with pytest.raises(CertificateFormatError, match=needle):
            verify_certificate(forged)
        assert time.perf_counter() - start < 1.0


@pytest.mark.parametrize("old, new", [("robot_mass = 20.0", "robot_mass = 1e300"),
                                      ("damping = 10.0\nstiffness = 0.0", "damping = 1e300\nstiffness = 0.0"),
                                      ("sample_rate = 1000.0", "sample_rate = 1e-300"),
                                      ("stiffness = 1.0e5", "stiffness = 1e300")])
def test_extreme_parameters_cannot_be_decided_without_a_traceback(tmp_path: Path, old: str, new: str) -> None:
    path = _toml(tmp_path, "s10k.toml", "")
    text = path.read_text().replace("sample_rate = 1000.0", "sample_rate = 10000.0")
    text = text.replace("sample_rate = 10000.0", "sample_rate = 1000.0") if "sample_rate" in old else text
    assert old in text
    path.write_text(text.replace(old, new, 1))
    out = tmp_path / "cert.json"
    proc = _run("certify", str(path), "--json", str(out))
    assert proc.returncode == 3 and "Traceback" not in proc.stderr, proc.stdout + proc.stderr
    assert proc.stdout.startswith("cannot decide: ")
    proc = _run("verify", str(out))
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stdout + proc.stderr


@pytest.mark.parametrize("key, value", [("robot_mass", 1e300), ("sample_rate", 1e-300)])
def test_verify_of_a_forged_extreme_document_fails_cleanly(stable, key, value) -> None:
    _, doc = stable
    forged = copy.deepcopy(doc)
    forged["scenario"]["simulation"][key] = value
    start = time.perf_counter()
    check = verify_certificate(forged)
    assert not check.ok and time.perf_counter() - start < 30


@pytest.mark.parametrize("field,value", [
    ("exact_check", {"ok": False, "conditions": 1, "failures": ["forged"]}),
    ("exact_check", {"ok": True, "conditions": 10**6, "failures": []}),
    ("P_float", []),
])
def test_the_exact_check_and_the_float_copy_are_rebuilt(stable, field, value) -> None:
    """The review: these fields were informational although they state something."""
    scenario, doc = stable
    assert verify_certificate(doc, scenario).ok
    forged = {**doc, field: value}
    assert not verify_certificate(forged, scenario).ok


@pytest.mark.slow  # one noisy certificate: about 15 s
def test_a_noise_bound_larger_than_the_contact_region_is_called_vacuous(tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture) -> None:
    """20 kg, 1 kHz, 1 MHz noise: |y - y*| <= 0.79 m, about 79 times the static penetration ff / K_e =
    1 cm (P12): the output says "vacuous: the bound leaves the contact region" with the ratio, and the
    JSON carries both, rebuilt by the checker (a flipped verdict or ratio is rejected)."""
    from analysis.cli import main

    path = _toml(tmp_path, "noisy.toml", '[noise]\naxis = "z"\nbandwidth = 1.0e6\nseed = 0\n')
    out = tmp_path / "cert.json"
    assert main(["certify", str(path), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    doc = json.loads(out.read_text())
    nb = doc["noise_bound"]
    penetration = 1000.0 / 1.0e5  # ff / K_e (K_d = 0, x_e = 0): the oracle
    assert nb["static_penetration"] == pytest.approx(penetration, rel=1e-15)
    assert nb["position_bound"] > penetration and nb["leaves_contact"] is True
    assert nb["bound_to_penetration"] == pytest.approx(nb["position_bound"] / penetration, rel=1e-12)
    assert nb["bound_to_penetration"] > 10.0  # about 79 when measured (P12)
    assert "vacuous: the bound leaves the contact region" in text
    assert f"{nb['bound_to_penetration']:.3g} times the static penetration" in text
    assert verify_certificate(doc).ok
    for key, value in (("leaves_contact", False), ("bound_to_penetration", 0.5), ("static_penetration", 1.0)):
        bad = copy.deepcopy(doc)
        bad["noise_bound"][key] = value
        assert not verify_certificate(bad).ok, key


class _FakeLMI:
    """The sector LMI of a loop whose true rate is 0.9 1/s, with a solver that reports 1.0 1/s
    'optimal' (a near-miss at the boundary that the exact re-check then rejects)."""

    def __init__(self, problem, layout, *extra) -> None:  # extra: the points and margin of a box cell
        self.w = problem.w

    def solve(self, sigma: float):
        return sigma * self.w <= 1.0, (sigma * self.w, None, None)  # (P, t_pos, t_dec): here the rate


def test_a_rejected_near_miss_does_not_leave_the_rate_at_the_search_floor(monkeypatch: pytest.MonkeyPatch) -> None:
    """No law, robot mass = M_d, 1 kHz: certified at sigma = 1e-6 1/s while the loop decays at
    0.9997 1/s (P12). The solver said 'optimal' at 1 1/s, the exact check refused it, and the
    next candidate was the floor 1e-6: the search now bisects again between the two, each step
    re-checked."""
    import proofs.certificates.issuers.sampled as sc

    scenario = dataclasses.replace(_sampled(10.0, 1000.0), switching=())
    problem, layout = sc.build_sampled_problem(scenario), None
    monkeypatch.setattr(sc, "_SectorLMI", _FakeLMI)
    result = sc.search_sampled(problem, layout, check=lambda sigma, sol: sol[0] <= 0.9)
    assert result.status == "certified"
    assert 0.8 <= result.sigma * problem.w <= 0.9, result.sigma * problem.w


@pytest.mark.slow  # one certificate: about 10 s
def test_the_constant_mass_sampled_loop_is_certified_near_its_true_rate() -> None:
    """The oracle: one mode, so the loop's exact rate is -ln(spectral radius) / T_s (0.9997 1/s)."""
    scenario = dataclasses.replace(_sampled(10.0, 1000.0), switching=())
    (mode,) = sampled_stability(scenario)
    true_rate = -math.log(mode.spectral_radius) * 1000.0
    cert = certify(scenario)
    assert cert.certified
    assert 0.5 * true_rate <= cert.document["rate"] <= true_rate, (cert.document["rate"], true_rate)
    assert "certified/simulated = " in cert.summary and "weak" not in cert.summary


def _bench_verify():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import bench_verify

    return bench_verify


def test_rays_bunched_around_an_eigen_direction_are_refused_before_any_condition(stable) -> None:
    """Issue 20, section 4: rays bunched within 1e-42 rad around an eigen-direction of an overdamped
    one-sample map (300 Hz, B_e = 1e4) make every bunched sector reach every other (2,209
    transitions at 128 sectors, 3.5 s): over the budget of 4 per sector, refused at once."""
    from proofs.certificates.checkers.exact_sampled import MAX_TRANSITIONS_PER_SECTOR

    _, doc = stable
    forged = _bench_verify()._bunched(doc, 300.0, 1.0e4)
    n = doc["sectors"]
    assert len(forged["transitions"]) > MAX_TRANSITIONS_PER_SECTOR * n  # the construction exceeds the budget
    start = time.perf_counter()
    check = verify_certificate(forged)
    elapsed = time.perf_counter() - start
    assert not check.ok  # not verified: exit 1
    assert any(f"make {len(forged['transitions'])} transitions, over the budget of {4 * n}" in f
               for f in check.failures), check.failures
    assert not any(c["condition"].startswith("decrease") for c in check.conditions)  # none was checked
    assert elapsed < 1.0, elapsed


def test_the_issuer_never_issues_a_layout_over_the_transition_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    """The honest layout of 50 kg at 300 Hz, B_e = K_e = 1e5, needs 2.9 transitions per sector
    (the most measured); with a budget of 2 the issuer refuses it (inconclusive, with the reason)."""
    import proofs.certificates.checkers.exact_sampled as es

    monkeypatch.setattr(es, "MAX_TRANSITIONS_PER_SECTOR", 2)
    scenario = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 1.0e5, 0.0),
                        (MassSwitching(10.0, 20.0),), 1.0, sampling=Sampling(300.0, 50.0))
    cert = certify(scenario, sectors=8)
    assert cert.status == "inconclusive", cert.summary
    assert "over the budget of 16 (2 per sector, 8 sectors" in cert.document["reason"]


def _scaled_sampled(doc: dict, factor: Fraction) -> dict:
    """The certificate with P and every multiplier multiplied by ``factor``: the same conditions
    (each is homogeneous in them), so still valid."""
    def q(x) -> str:
        v = Fraction(x) * factor
        return f"{v.numerator}/{v.denominator}"

    doc = copy.deepcopy(doc)
    for piece in doc["pieces"]:
        piece["P"] = [[q(x) for x in row] for row in piece["P"]]
        piece["t"] = q(piece["t"])
    for tr in doc["transitions"]:
        tr["t"] = [q(x) for x in tr["t"]]
    doc["P_float"] = [[[float(Fraction(x)) for x in row] for row in piece["P"]] for piece in doc["pieces"]]
    return doc


@pytest.mark.parametrize("factor", [Fraction(1, 10**35), Fraction(1, 10**160), Fraction(10**160)])
def test_a_valid_sampled_certificate_scaled_by_any_factor_still_verifies(stable, factor) -> None:
    """Issue 20, section 4: scaled down by 1e35 it failed 'V does not decrease ... 0 -> 0' (products
    rounded to the fixed grid 2^-110 became noise); the checker now normalises by a power of two."""
    _, doc = stable
    check = verify_certificate(_scaled_sampled(doc, factor))
    assert check.ok, check.failures[:2]


@pytest.mark.parametrize("factor", [Fraction(1, 10**35), Fraction(10**160)])
def test_a_scaled_sampled_certificate_with_one_entry_changed_is_refused(stable, factor) -> None:
    _, doc = stable
    bad = _scaled_sampled(doc, factor)
    P = bad["pieces"][0]["P"]
    P[0][0] = f"{-Fraction(P[0][0]).numerator}/{Fraction(P[0][0]).denominator}"  # P_00 < 0: not positive
    bad["P_float"][0][0][0] = float(Fraction(P[0][0]))
    check = verify_certificate(bad)
    assert not check.ok and any("positive" in f or "decrease" in f for f in check.failures), check.failures


def test_a_noise_bound_covers_a_scenario_only_where_it_stays_in_its_contact_region() -> None:
    """A noisy certificate issued at ff = 5000 N (static penetration ff / K_e = 0.05 m) with the bound
    |y - y*| <= 0.0199 m stays in contact there; at ff = 1000 N the penetration is 0.01 m and the same
    bound leaves the contact region (1.99 times it): not covered (P12, finding 3). The oracle is
    ff / K_e (K_d = 0, x_e = 0), not the checker's own number."""
    from proofs.certificates.checkers.checking import Collector
    from proofs.certificates.checkers.exact_sampled import covers_sampled
    from proofs.certificates.checkers.scope import point_box

    noise = AccelerometerNoise("x", 1.0e3, 2)

    def at(ff: float) -> Scenario:
        return Scenario(Impedance(10.0, 10.0, 0.0, ff), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                        0.5, sampling=Sampling(1000.0, 20.0), noise=noise)

    bound = 0.0199
    doc = {"noise_bound": {"position_bound": bound, "leaves_contact": False}, "rate_lower_bound": None}
    issued = at(5000.0)
    assert bound < 5000.0 / 1.0e5 and bound > 1000.0 / 1.0e5
    for ff, covered in ((5000.0, True), (4000.0, True), (1000.0, False)):
        out = Collector()
        covers_sampled(doc, issued, point_box(issued), at(ff), point_box(at(ff)), out)
        assert (not out.failures) is covered, (ff, out.failures)
        if not covered:
            assert any("leaves the contact region of SCENARIO" in f and "vacuous there" in f
                       for f in out.failures), out.failures
    # a document that already says "vacuous" (issued at ff = 1000 N) states no more for ff = 1000 N
    vacuous = {"noise_bound": {"position_bound": bound, "leaves_contact": True}, "rate_lower_bound": None}
    out = Collector()
    covers_sampled(vacuous, at(1000.0), point_box(at(1000.0)), at(1000.0), point_box(at(1000.0)), out)
    assert not out.failures, out.failures


def test_the_transitions_of_a_noise_bound_are_read_in_any_order_as_the_main_ones() -> None:
    """P12, finding 5: reversing the main ``transitions`` was accepted, reversing
    ``noise_bound.transitions`` failed. One rule: a set of transitions, each once, in any order."""
    from proofs.certificates.checkers.checking import Rejected
    from proofs.certificates.checkers.exact_sampled import PIECE_NAMES, PIECES, parse_pieces

    pieces = [{"previous": PIECE_NAMES[a], "current": PIECE_NAMES[b], "P": [["1/1", "0/1"], ["0/1", "1/1"]],
               "t": "0/1"} for a, b in PIECES]
    allowed = [(a, b) for a in range(4) for b in range(4) if PIECES[a][1] == PIECES[b][0]]
    trans = [{"from": a, "to": b, "t": [f"{a + 1}/7", f"{b + 1}/9"]} for a, b in allowed]
    _, _, in_order = parse_pieces({"pieces": pieces, "transitions": trans}, "noise_bound.")
    assert in_order == {(a, b): (Fraction(a + 1, 7), Fraction(b + 1, 9)) for a, b in allowed}
    _, _, reversed_ = parse_pieces({"pieces": pieces, "transitions": trans[::-1]}, "noise_bound.")
    assert reversed_ == in_order
    for bad in (trans[:-1] + [trans[0]], trans[:-1] + [{"from": 0, "to": 3, "t": ["0/1", "0/1"]}], trans[:-1]):
        with pytest.raises(Rejected, match="noise_bound.transitions"):
            parse_pieces({"pieces": pieces, "transitions": bad}, "noise_bound.")
