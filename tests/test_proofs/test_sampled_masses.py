"""The sampled-data certificate over intervals of the plant's inertia and of the gain (P15 section 3):
the loop of an arm's contact axis whose controller's model is not its plant, ``tau = g m_r u + f``,
with ``m_r`` and ``g`` free to change from one sample to the next.

Oracles: the point case is the existing enclosure exactly; the controller that assigns the robot the
impedance's own mass cancels the force compensation (a closed form of ``L``); the first-order forms
hold scipy's maps at random inertias (and fail without their remainder); ``V`` of the issued document
decreases by the certified rate along runs whose inertias are drawn afresh at every sample."""

from __future__ import annotations

import copy
import dataclasses
import json
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from hybrid import Environment, Impedance, MassSwitching, Sampling, Scenario
from hybrid.sampled import contact_step
from proofs import verify_certificate
from proofs.certificates.checkers import exact_sampled as X
from proofs.certificates.checkers.scope import certificate_scope, point_box
from proofs.certificates.issuers.certify import document_base
from proofs.certificates.issuers.sampled import issue_sampled

MASS = (Fraction(396, 100), Fraction(404, 100))  # the plant's inertia along the normal [kg]
GAIN = (Fraction(89, 100), Fraction(90, 100))  # the normal gain (Lambda^-1 Lambda_hat)_nn


def _scenario(robot_mass: float = 4.0, rate: float = 1000.0) -> Scenario:
    """The contact axis of examples/arm_panda_1khz_payload.toml, noise-free: M_d in [4, 8] kg by law (39)."""
    return Scenario(Impedance(4.0, 20.0, 0.0, 20.0), Environment(1.0e4, 1.0, 0.0), (MassSwitching(4.0, 8.0),), 0.2,
                    sampling=Sampling(rate, robot_mass))


def _at(sc: Scenario, m_r: float) -> Scenario:
    return dataclasses.replace(sc, sampling=dataclasses.replace(sc.sampling, robot_mass=m_r))


def _f(M: list[list[Fraction]]) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in M])


def _scaled(sc: Scenario, m_r: float, g: float, M: float) -> tuple[np.ndarray, np.ndarray]:
    """scipy's map of the loop with plant m_r and controller g m_r, in the checker's scaled coordinates."""
    w = X.scale_of(sc)
    A, c = contact_step(_at(sc, m_r), M, sc.sampling.rate, g * m_r)
    S, Si = np.diag([w, 1.0]), np.diag([1.0 / w, 1.0])
    return S @ A @ Si, (c @ Si) / w


@pytest.fixture(scope="module")
def issued() -> tuple[Scenario, dict]:
    sc = _scenario()
    box = point_box(sc)
    scope = certificate_scope(sc, box)
    cert = issue_sampled(sc, box, scope, document_base(sc, box, scope), sectors=16, masses=(MASS, GAIN))
    assert cert.status == "certified", cert.summary
    return sc, json.loads(json.dumps(cert.document))


def test_the_point_intervals_are_the_point_enclosure_exactly() -> None:
    sc = _scenario()
    m = Fraction(sc.sampling.robot_mass)
    assert X.enclosed_maps(sc, masses=((m, m), (Fraction(1), Fraction(1)))) == X.enclosed_maps(sc)


def test_a_controller_with_the_impedance_mass_cancels_the_force_compensation() -> None:
    """``m_hat = M`` makes ``tau = M u + f = ff - B_d v - K_d x``: ``L = -(K_d, B_d)`` whatever ``K_e``."""
    sc = dataclasses.replace(_scenario(), impedance=Impedance(4.0, 20.0, 50.0, 20.0))
    h = 1.0 / sc.sampling.rate
    A, _ = contact_step(sc, 8.0, sc.sampling.rate, 8.0)
    from scipy.linalg import expm

    m_r, ke, be = sc.sampling.robot_mass, sc.environment.stiffness, sc.environment.damping
    E = expm(np.array([[0.0, h, 0.0], [-ke / m_r * h, -be / m_r * h, h / m_r], [0.0, 0.0, 0.0]]))
    expected = E[:2, :2] + np.outer(E[:2, 2], [-50.0, -20.0])
    assert np.allclose(A, expected, rtol=1e-12, atol=1e-15)
    assert not np.allclose(contact_step(sc, 8.0, sc.sampling.rate)[0], expected, rtol=1e-6)  # m_hat = m_r differs


def test_the_first_order_forms_hold_scipys_maps_at_random_inertias() -> None:
    """Every map of the intervals is ``C + e_p G_p + e_g G_g + z``, z in the remainder: at random ``(m_r, g)``
    of wide intervals (and their corners) scipy's map lies in it."""
    sc = _scenario()
    wide = ((Fraction(3), Fraction(5)), (Fraction(7, 10), Fraction(1)))
    As, Cs = X.first_order_mass_maps(sc, wide)
    (r_lo, r_hi), (g_lo, g_hi) = ((float(a), float(b)) for a, b in wide)
    pc, rp = 0.5 * (1 / r_lo + 1 / r_hi), 0.5 * (1 / r_lo - 1 / r_hi)
    gc, rg = 0.5 * (g_lo + g_hi), 0.5 * (g_hi - g_lo)
    rng = np.random.default_rng(3)
    points = [(r, g) for r in (r_lo, r_hi) for g in (g_lo, g_hi)] + [
        (1.0 / rng.uniform(1 / r_hi, 1 / r_lo), rng.uniform(g_lo, g_hi)) for _ in range(40)]
    for m_r, g in points:
        e = ((1 / m_r - pc) / rp, (g - gc) / rg)
        s = 2 * e[0] ** 2 - 1  # the square's symbol (SQUARE_SYMBOL)
        for k, M in enumerate((8.0, 4.0)):
            A, c = _scaled(sc, m_r, g, M)
            for form, value in ((As[k], A), (Cs[k], c.reshape(1, 2))):
                C, G, (Zc, Zr) = form
                assert len(G) == 3
                affine = _f(C) + e[0] * _f(G[0]) + e[1] * _f(G[1]) + s * _f(G[2]) + _f(Zc)
                assert np.all(np.abs(value - affine) <= _f(Zr) + 1e-12 * (1 + np.abs(value))), (m_r, g)


def test_the_inverse_form_holds_1_over_p_and_its_remainder_is_attained() -> None:
    """``m_r = 1/p`` as a form (its square as the symbol ``s = 2 e_p^2 - 1``): the exact value at every ``p``
    of the interval, and the remainder bound is the exact error at ``e_p = -1`` (tight: a smaller one would
    be wrong there)."""
    pc, rp = Fraction(4, 15), Fraction(1, 15)  # p in [1/5, 1/3]: m_r in [3, 5]
    C, G, (_, Zr) = X.inverse_form(pc, rp)

    def affine(e: Fraction) -> Fraction:
        return C[0][0] + e * G[0][0][0] + (2 * e * e - 1) * G[2][0][0]

    for e in [Fraction(k, 8) for k in range(-8, 9)]:
        assert abs(1 / (pc + rp * e) - affine(e)) <= Zr[0][0]
    assert 1 / (pc - rp) - affine(Fraction(-1)) == Zr[0][0]


def test_the_interval_enclosure_holds_scipys_maps_at_random_inertias() -> None:
    sc = _scenario()
    As, _, _, Cs = X.enclosed_maps(sc, masses=(MASS, GAIN))
    rng = np.random.default_rng(4)
    for _ in range(20):
        m_r, g = rng.uniform(*map(float, MASS)), rng.uniform(*map(float, GAIN))
        for k, M in enumerate((8.0, 4.0)):
            A, c = _scaled(sc, m_r, g, M)
            assert np.all(np.abs(A - _f(As[k][0])) <= _f(As[k][1]) + 1e-12)
            assert np.all(np.abs(c - _f(Cs[k][0])[0]) <= _f(Cs[k][1])[0] + 1e-12)


def _V_along_varying_run(doc: dict, sc: Scenario, x0: np.ndarray, samples: int, rng: np.random.Generator
                         ) -> np.ndarray:
    """``V`` of the document's pieces along a run whose plant inertia and gain are drawn afresh at every
    sample from the intervals (scipy's maps; the piece: previous mode, sector of the measured u_k)."""
    w, n = doc["w_K"], doc["sectors"]
    half = n // 2
    rays = [np.array([float(Fraction(a)), float(Fraction(b))]) for a, b in doc["rays"]]
    rays = rays + [-r for r in rays]
    P = [_f([[Fraction(x) for x in row] for row in pc["P"]]) for pc in doc["pieces"]]
    idx = {8.0: 0, 4.0: 1}
    S = np.diag([w, 1.0])
    x, M, Mprev, out = x0.copy(), 4.0, None, []
    for _ in range(samples):
        if Mprev is not None:
            m_r = float(rng.choice([float(MASS[0]), float(MASS[1]), rng.uniform(*map(float, MASS))]))
            g = float(rng.choice([float(GAIN[0]), float(GAIN[1]), rng.uniform(*map(float, GAIN))]))
            A, c = contact_step(_at(sc, m_r), Mprev, sc.sampling.rate, g * m_r)
            xn = A @ x
            u = np.array([xn[1], (c @ x) / w])
            M = 8.0 if u[0] * u[1] > 0 else (4.0 if u[0] * u[1] < 0 else M)
            cands = [j for j in range(n) if float(rays[j][0] * u[1] - rays[j][1] * u[0]) >= -1e-15 * np.linalg.norm(u)
                     and float(u[0] * rays[(j + 1) % n][1] - u[1] * rays[(j + 1) % n][0]) >= -1e-15 * np.linalg.norm(u)
                     and (0 if (j % half) < n // 4 else 1) == idx[M]]
            assert cands
            ws = S @ x
            out.append(ws @ P[idx[Mprev] * half + cands[0] % half] @ ws)
            x = xn
        Mprev = M
    return np.array(out)


def test_the_certificate_is_exactly_verified_and_V_decreases_with_inertias_varying_per_sample(issued) -> None:
    sc, doc = issued
    assert verify_certificate(doc).ok
    assert doc["mass_intervals"] == {"robot_mass": ["99/25", "101/25"], "gain": ["89/100", "9/10"]}
    rho2 = 1 - 2 * doc["rate"] / sc.sampling.rate
    rng = np.random.default_rng(5)
    for _ in range(4):
        V = _V_along_varying_run(doc, sc, rng.normal(size=2) * np.array([1e-3, 0.1]), 150, rng)
        assert np.all(V[1:] <= rho2 * V[:-1] * (1 + 1e-9) + 1e-300)


def _retagged(doc: dict, mass: tuple[Fraction, Fraction], gain: tuple[Fraction, Fraction]) -> dict:
    out = copy.deepcopy(doc)
    out["mass_intervals"] = {"robot_mass": [f"{mass[0]}", f"{mass[1]}"], "gain": [f"{gain[0]}", f"{gain[1]}"]}
    return out


def test_widened_or_narrowed_intervals_fail(issued) -> None:
    """The document is about its own intervals: re-checked for wider ones its conditions fail (the gain up
    to 1.6 overcompensates the force), for narrower ones its list of transitions is no longer the one
    their maps make (a claim about other intervals is issued for them)."""
    _, doc = issued
    wide = verify_certificate(_retagged(doc, MASS, (GAIN[0], Fraction(16, 10))))
    assert not wide.ok and any("decrease" in f or "positive" in f or "transition" in f for f in wide.failures)
    narrow = verify_certificate(_retagged(doc, (Fraction(398, 100), Fraction(402, 100)), GAIN))
    assert not narrow.ok and any("transitions" in f for f in narrow.failures), narrow.failures


@pytest.mark.parametrize("value, message", [
    ({"robot_mass": ["4", "3"], "gain": ["1", "1"]}, "0 < lo <= hi"),
    ({"robot_mass": ["4"], "gain": ["1", "1"]}, "[lo, hi]"),
    ({"robot_mass": ["4", "5"]}, "expected null or"),
    ("4", "expected null or"),
])
def test_malformed_mass_intervals_are_rejected_naming_the_field(issued, value, message) -> None:
    _, doc = issued
    bad = copy.deepcopy(doc)
    bad["mass_intervals"] = value
    check = verify_certificate(bad)
    assert not check.ok and any("mass_intervals" in f and message in f for f in check.failures), check.failures


def test_a_point_document_without_the_field_is_still_read(issued) -> None:
    """Documents written before P15 have no ``mass_intervals``: absent is null (the scenario's own mass)."""
    sc = _scenario()
    box = point_box(sc)
    scope = certificate_scope(sc, box)
    cert = issue_sampled(sc, box, scope, document_base(sc, box, scope), sectors=8)
    doc = json.loads(json.dumps(cert.document))
    assert cert.status == "certified" and doc["mass_intervals"] is None and verify_certificate(doc).ok
    del doc["mass_intervals"]
    assert verify_certificate(doc).ok


DATA = Path(__file__).resolve().parent / "data"


def test_the_next_samples_inertias_are_independent_of_this_samples(monkeypatch: pytest.MonkeyPatch) -> None:
    """The next piece's cone belongs to the next sample, whose inertia may differ. A document whose function
    decreases only when two consecutive samples have the same inertia (the planar arm's axis, issued before
    the fix; the review found the decrease matrix of transition 7 -> 8 at -1.6e-3 |P| in floats with m_r =
    1.6455 kg on one sample and 1.7186 kg on the next) is refused, at that transition; with the next sample's
    symbols merged into this sample's (the defect) it is accepted."""
    axis = json.loads((DATA / "axis_same_sample_inertias.json").read_text(encoding="utf-8"))
    check = verify_certificate(axis)
    assert not check.ok and any("decrease" in f and "7 -> 8" in f for f in check.failures), check.failures
    monkeypatch.setattr(X, "next_sample", lambda form: form)
    assert verify_certificate(axis).ok
