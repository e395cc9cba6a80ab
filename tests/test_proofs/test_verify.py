"""The model-bound checker: every tampering of the review is rejected, and random perturbations
are rejected exactly where a condition breaks (judged by an independent float evaluation)."""

from __future__ import annotations

import copy
import json
import math
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from conftest import paper_scenario
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid import EnvironmentBox, MassSwitching
from proofs.certificates.checkers.checking import CertificateFormatError
from proofs.certificates.checkers.exact import check_lyapunov
from proofs.certificates.checkers.verify import verify_certificate
from proofs.certificates.issuers.certify import certify

PAPER = paper_scenario(MassSwitching(10.0, 20.0))


@pytest.fixture(scope="module")
def cert32() -> dict[str, Any]:
    cert = certify(PAPER, sectors=32)
    assert cert.certified
    return cert.document


@pytest.fixture(scope="module")
def cert8() -> dict[str, Any]:
    cert = certify(PAPER, sectors=8)
    assert cert.certified
    return cert.document


def _q(x: Any) -> Fraction:
    return Fraction(x)


def _s(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


# -- the review's tamperings ----------------------------------------------------------------------
def _empty_sectors(doc):
    doc["lyapunov"]["sectors"] = []


def _four_of_32(doc):
    doc["lyapunov"]["sectors"] = doc["lyapunov"]["sectors"][:4]


def _no_boundaries(doc):
    doc["lyapunov"]["boundaries"] = []


def _boundaries_key_removed(doc):
    del doc["lyapunov"]["boundaries"]


def _no_continuity(doc):
    doc["lyapunov"]["continuity"] = []


def _continuity_key_removed(doc):
    del doc["lyapunov"]["continuity"]


def _slivers(doc):
    """Every sector shrunk to a sliver at its start ray (P kept per sector)."""
    for s in doc["lyapunov"]["sectors"]:
        (a, b), (c, d) = ([_q(x) for x in r] for r in s["rays"])
        eps = Fraction(1, 1000)
        s["rays"][1] = [_s(a + eps * (c - a)), _s(b + eps * (d - b))]


def _lowest_damping_vertex_dropped(doc):
    for s in doc["lyapunov"]["sectors"]:
        del s["vertices"][0]
        del s["lambda"][0]


def _jump_killed(doc):
    for b in doc["lyapunov"]["boundaries"]:
        if _q(b["ray"][0]) == 0:
            b["J"] = [["1", "0"], ["0", "0"]]


def _internal_ray_moved_in_both_sectors(doc):
    lyap = doc["lyapunov"]
    c = lyap["continuity"][1]
    moved = [_s(_q(c["ray"][0]) + Fraction(1, 10**6)), c["ray"][1]]
    lyap["sectors"][c["left"]]["rays"][1] = moved
    lyap["sectors"][c["right"]]["rays"][0] = moved


def _internal_ray_moved_everywhere(doc):
    _internal_ray_moved_in_both_sectors(doc)
    lyap = doc["lyapunov"]
    lyap["continuity"][1]["ray"] = lyap["sectors"][lyap["continuity"][1]["right"]]["rays"][0]


def _alpha_inflated(doc):
    doc["alpha"] = doc["alpha"] * 1.5


def _normalised_alpha_inflated(doc):
    doc["lyapunov"]["alpha"] = _s(_q(doc["lyapunov"]["alpha"]) * 3)


def _zeta_narrowed(doc):
    lo, hi = (_q(z) for z in doc["zeta"])
    doc["zeta"] = [_s(lo * Fraction(11, 10)), _s(hi)]


def _masses_changed(doc):
    doc["m_max"] = 40.0


def _scenario_changed(doc):
    doc["scenario"]["impedance"]["damping"] = 1.0  # zeta of the document no longer encloses its scenario's


def _P_float_forged(doc):
    doc["lyapunov"]["sectors"][5]["P_float"][0][0] *= 2


def _mode_swapped(doc):
    doc["lyapunov"]["sectors"][0]["mode"] = "m_min"


def _boundary_pair_swapped(doc):
    b = doc["lyapunov"]["boundaries"][0]
    b["before"], b["after"] = b["after"], b["before"]


def _extra_key(doc):
    doc["lyapunov"]["sectors"][0]["note"] = "trust me"


def _sectors_turn_twice(doc):
    doc["lyapunov"]["sectors"] = doc["lyapunov"]["sectors"] * 2


TAMPERINGS = [_empty_sectors, _four_of_32, _no_boundaries, _boundaries_key_removed, _no_continuity,
              _continuity_key_removed, _slivers, _lowest_damping_vertex_dropped, _jump_killed,
              _internal_ray_moved_in_both_sectors, _internal_ray_moved_everywhere, _alpha_inflated,
              _normalised_alpha_inflated, _zeta_narrowed, _masses_changed, _scenario_changed, _P_float_forged,
              _mode_swapped, _boundary_pair_swapped, _extra_key, _sectors_turn_twice]


def test_the_untampered_certificate_is_verified(cert32) -> None:
    check = verify_certificate(cert32, PAPER)
    assert check.ok, check.failures
    # sectors, decrease at two zeta ends, switching rays, continuity rays; and contact loss (K_d = 0, ff > 0):
    # 5 preconditions, 3 flows x 2 energy masses x 2 active masses, the factor's and the threshold's floats;
    # the force bound from its initial state at the surface, rebuilt
    assert check.checked == 32 + 2 * 32 + 4 + 28 + (5 + 12 + 2) + 1
    assert check.rate is not None and float(check.rate) <= cert32["exact_rate"]
    assert Fraction(cert32["alpha"]) <= check.rate  # the document's float never exceeds the exact bound


@pytest.mark.parametrize("tamper", TAMPERINGS, ids=lambda f: f.__name__.strip("_"))
def test_every_tampering_is_rejected(cert32, tamper) -> None:
    doc = copy.deepcopy(cert32)
    tamper(doc)
    check = verify_certificate(doc)
    assert not check.ok
    assert check.failures and all(isinstance(f, str) and f for f in check.failures)
    assert check.rate is None  # no rate is claimed from a rejected document


def test_slivers_are_refused_as_sectors_that_do_not_cover_the_plane(cert32) -> None:
    """On slivers, with P chosen per sector, the LMIs hold at ten times the exact rate: the
    checker must refuse the geometry before it looks at a single LMI."""
    doc = copy.deepcopy(cert32)
    _slivers(doc)
    check = verify_certificate(doc)
    assert any("consecutive" in f for f in check.failures)


def test_the_internal_ray_moved_everywhere_fails_continuity(cert32) -> None:
    doc = copy.deepcopy(cert32)
    _internal_ray_moved_everywhere(doc)
    check = verify_certificate(doc)
    assert any("not continuous" in f for f in check.failures), check.failures


def test_a_point_certificate_does_not_cover_a_wider_box(cert32) -> None:
    check = verify_certificate(cert32, PAPER, EnvironmentBox((1.0e4, 1.0e6), (10.0, 10.0)))
    assert not check.ok and any("SCENARIO" in f and "normalised damping" in f for f in check.failures)
    assert verify_certificate(cert32, PAPER, EnvironmentBox((1.0e5, 1.0e5), (10.0, 10.0))).ok


def test_scenarios_of_another_system_are_not_covered(cert32) -> None:
    from conftest import edited

    from hybrid import scenario_from_dict

    base = PAPER.to_dict()
    base["switching"] = {"mass": {"min": 10.0, "max": 20.0}}
    for path, value, word in (("switching.mass.max", 30.0, "m_max: the certificate's 20 kg, SCENARIO's 30 kg"),
                              ("simulation.sample_rate", 1000.0, "needs a sampled-piecewise-quadratic"),
                              ("switching.feedforward", {"min": 1000.0, "max": 1200.0},
                               "needs a mass-feedforward-band")):
        doc = edited(base, path, value)
        if path == "simulation.sample_rate":
            doc["simulation"]["robot_mass"] = 50.0
        check = verify_certificate(cert32, scenario_from_dict(doc))
        assert not check.ok and any(word in f for f in check.failures), (word, check.failures)


def test_the_lyapunov_part_alone_is_not_a_document(cert32) -> None:
    with pytest.raises(CertificateFormatError, match="whole certificate document"):
        verify_certificate(cert32["lyapunov"])
    for junk in ([], "x", {"kind": "magic"}, {}):
        with pytest.raises(CertificateFormatError):
            verify_certificate(junk)


def test_a_stored_document_round_trips_through_json(cert32) -> None:
    assert verify_certificate(json.loads(json.dumps(cert32)), PAPER).ok


# -- random perturbations ---------------------------------------------------------------------------
def _float_conditions(doc: dict[str, Any]) -> list[float]:
    """An independent float evaluation of every condition of the document (its own data):
    the smallest eigenvalue of each LMI, the boundary gaps, and -|gap| on internal rays."""
    lyap = doc["lyapunov"]
    alpha = float(_q(lyap["alpha"]))
    sectors = lyap["sectors"]
    P = [np.array([[float(_q(x)) for x in row] for row in s["P"]]) for s in sectors]
    out = []
    for i, s in enumerate(sectors):
        r1, r2 = (np.array([float(_q(x)) for x in r]) for r in s["rays"])
        n1, n2 = np.array([-r1[1], r1[0]]), np.array([r2[1], -r2[0]])
        E = 0.5 * (np.outer(n1, n2) + np.outer(n2, n1))
        out.append(np.linalg.eigvalsh(P[i] - float(_q(s["mu"])) * E)[0] if float(_q(s["mu"])) >= 0 else -1.0)
        for A_rows, lam in zip(s["vertices"], s["lambda"], strict=True):
            A = np.array([[float(_q(x)) for x in row] for row in A_rows])
            L = A.T @ P[i] + P[i] @ A + 2 * alpha * P[i]
            out.append(np.linalg.eigvalsh(-L - float(_q(lam)) * E)[0] if float(_q(lam)) >= 0 else -1.0)
    for b in lyap["boundaries"]:
        r = np.array([float(_q(x)) for x in b["ray"]])
        J = np.array([[float(_q(x)) for x in row] for row in b["J"]])
        out.append(r @ P[b["before"]] @ r - (J @ r) @ P[b["after"]] @ (J @ r))
    for c in lyap["continuity"]:
        r = np.array([float(_q(x)) for x in c["ray"]])
        out.append(-abs(r @ P[c["left"]] @ r - r @ P[c["right"]] @ r))
    return out


@settings(max_examples=60, deadline=None)
@given(sector=st.integers(0, 7), entry=st.sampled_from(["P00", "P01", "P11", "mu", "lambda0", "lambda1"]),
       factor=st.floats(-1.0, 1.0), alpha_factor=st.floats(0.5, 1.6))
def test_random_perturbations_are_rejected_exactly_where_a_condition_breaks(cert8, sector, entry, factor,
                                                                             alpha_factor) -> None:
    doc = copy.deepcopy(cert8)
    lyap = doc["lyapunov"]
    s = lyap["sectors"][sector]
    scale = Fraction(factor).limit_denominator(10**6) / 10
    if entry.startswith("P"):
        i, j = int(entry[1]), int(entry[2])
        value = _q(s["P"][i][j]) * (1 + scale)
        s["P"][i][j] = s["P"][j][i] = _s(value)
        s["P_float"][i][j] = s["P_float"][j][i] = float(value)
    elif entry == "mu":
        s["mu"] = _s(_q(s["mu"]) * (1 + 10 * scale))
    else:
        k = int(entry[-1]) % len(s["lambda"])
        s["lambda"][k] = _s(_q(s["lambda"][k]) * (1 + 10 * scale))
    lyap["alpha"] = _s(_q(lyap["alpha"]) * Fraction(alpha_factor).limit_denominator(10**6))
    # the LMI part against the rebuilt model (the top-level claims that follow alpha are other tests' business)
    check = check_lyapunov(lyap, Fraction(10), Fraction(20), tuple(_q(z) for z in doc["zeta"]))
    conditions = _float_conditions(doc)
    worst = min(conditions)
    P_scale = max(abs(float(_q(x))) for t in lyap["sectors"] for row in t["P"] for x in row)
    if check.ok:
        assert worst >= -1e-9 * P_scale, (entry, factor, alpha_factor, worst)
    if worst < -1e-7 * P_scale:
        assert not check.ok, (entry, factor, alpha_factor, worst)


@settings(max_examples=60, deadline=None)
@given(what=st.sampled_from(["ray", "before", "after", "J", "vertex", "zeta_hi", "m_min", "drop_sector",
                             "swap_sectors", "drop_continuity", "duplicate_boundary"]),
       index=st.integers(0, 100), amount=st.integers(1, 10**6))
def test_random_structural_changes_are_always_rejected(cert8, what, index, amount) -> None:
    doc = copy.deepcopy(cert8)
    lyap = doc["lyapunov"]
    sectors, n = lyap["sectors"], len(lyap["sectors"])
    i = index % n
    delta = Fraction(amount, 10**7)
    if what == "ray":
        r = sectors[i]["rays"][index % 2]
        r[0] = _s(_q(r[0]) + delta)
    elif what in ("before", "after"):
        b = lyap["boundaries"][index % 4]
        b[what] = (b[what] + 1 + index % (n - 1)) % n
    elif what == "J":
        b = lyap["boundaries"][index % 4]
        b["J"][1][1] = _s(_q(b["J"][1][1]) + delta)
    elif what == "vertex":
        A = sectors[i]["vertices"][index % len(sectors[i]["vertices"])]
        A[1][1] = _s(_q(A[1][1]) + delta)  # less damping than the model has
    elif what == "zeta_hi":
        lo, hi = (_q(z) for z in doc["zeta"])
        bound = (10.0 + 10.0) / (2 * math.sqrt(1e5 * 10.0))
        doc["zeta"][1] = _s(Fraction(bound) * (1 - delta))  # just inside the true damping range
    elif what == "m_min":
        doc["m_min"] = doc["m_min"] * (1 + float(delta))
    elif what == "drop_sector":
        del sectors[i]
    elif what == "swap_sectors":
        j = (i + 1 + index % (n - 1)) % n
        sectors[i], sectors[j] = sectors[j], sectors[i]
    elif what == "drop_continuity":
        del lyap["continuity"][index % len(lyap["continuity"])]
    else:
        lyap["boundaries"].append(copy.deepcopy(lyap["boundaries"][index % 4]))
    assert not verify_certificate(doc).ok, what
