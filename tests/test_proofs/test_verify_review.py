"""The adversarial review's findings, each a test: forged top-level claims, denial of service,
exact sums, alpha = 0, a band without a spring, magnitudes at the ends of double precision."""

from __future__ import annotations

import copy
import dataclasses
import json
import time
from fractions import Fraction

import pytest
from conftest import edited as _set
from conftest import paper_scenario

from hybrid import Environment, EnvironmentBox, FeedforwardSwitching, Impedance, MassSwitching, Scenario
from proofs.certificates.checkers.checking import CertificateFormatError, parse_document, sqrt_bounds
from proofs.certificates.checkers.exact import contact_intervals, encloses_zeta, zeta_enclosure
from proofs.certificates.checkers.scope import certificate_scope
from proofs.certificates.checkers.verify import verify_certificate
from proofs.certificates.issuers.certify import certify

PAPER = paper_scenario(MassSwitching(10.0, 20.0))


@pytest.fixture(scope="module")
def pwq() -> dict:
    return json.loads(json.dumps(certify(PAPER, sectors=8).document))


@pytest.fixture(scope="module")
def band() -> dict:
    return json.loads(json.dumps(certify(paper_scenario(FeedforwardSwitching(1000.0, 1200.0))).document))


@pytest.mark.parametrize("path,value", [
    ("status", "infeasible"), ("covers.loop", "sampled-data loop at 1000 Hz"), ("scope", "anything"),
    ("reason", "trust me"), ("coordinates", "polar"), ("alpha_lower_bound", "1000000/1"), ("exact_rate", 1e9),
    ("rate_ratio", 5.0), ("cqlf.verdict", "exists"), ("cqlf.analytic_verdict", "exists"),
    ("cqlf.sdp_verdict", "exists"), ("scenario.environment.stiffness", 2.0e5),
    ("exact_check.conditions", 10**6), ("margins.positive", 123.0), ("zeta_float", [0.0, 1.0]), ("extra", 1),
    ("alpha", KeyError), ("status", KeyError), ("covers", KeyError), ("cqlf", KeyError), ("margins", KeyError),
    ("environment_box.stiffness", [1.0e5, 1.0e5, 1.0e5]), ("environment_box.note", "x"),
])
def test_every_stated_field_is_rebuilt_or_rejected(pwq: dict, path: str, value) -> None:
    assert verify_certificate(pwq, PAPER).ok
    if path == "environment_box.stiffness" and isinstance(value, list) and len(value) == 3:
        # invalid as in a scenario file: bad input naming the field (exit 2), P12 finding 5
        with pytest.raises(CertificateFormatError, match=r"^environment_box\.stiffness: expected"):
            verify_certificate(_set(pwq, path, value))
        return
    assert not verify_certificate(_set(pwq, path, value)).ok, path


@pytest.mark.parametrize("path,value", [
    ("band.environment_box", {"stiffness": [0.0, 1e9], "damping": [10.0, 10.0]}), ("band.K_d", 5.0),
    ("band.set", "anything"), ("status", "infeasible"), ("covers.laws", []), ("lyapunov", {}), ("extra", 1),
])
def test_band_documents_are_rebuilt_too(band: dict, path: str, value) -> None:
    assert verify_certificate(band).ok
    assert not verify_certificate(_set(band, path, value)).ok, path


def test_a_band_without_a_spring_is_never_certified(band: dict) -> None:
    """K_d + K_e = 0: no equilibrium in contact, the robot drifts at ff / B (the review's k0band)."""
    drifting = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(0.0, 10.0, 0.0),
                        (FeedforwardSwitching(1000.0, 1000.0),), 0.5)
    assert not certificate_scope(drifting).covered
    assert certify(drifting).exit_code == 3
    forged = _set(band, "scenario.environment.stiffness", 0.0)
    forged["environment_box"]["stiffness"] = [0.0, 0.0]
    assert not verify_certificate(forged).ok
    assert not certificate_scope(paper_scenario(FeedforwardSwitching(1000.0, 1200.0)),
                                 EnvironmentBox((0.0, 1.0e5), (10.0, 10.0))).covered


def test_alpha_zero_proves_no_decay(pwq: dict) -> None:
    check = verify_certificate(_set(pwq, "lyapunov.alpha", "0"))
    assert not check.ok and any("decay rate > 0" in f for f in check.failures)


@pytest.mark.parametrize("text", ["1e-10000000", "1e5", "0x10", "1_000", " 1", "1/0", "nan", "1." + "0" * 5000])
def test_rational_strings_are_plain_and_fast(pwq: dict, text: str) -> None:
    """A string that is not a plain ``p/q`` is bad input (verify exits 2), refused at once (issue 20 s. 4)."""
    start = time.perf_counter()
    with pytest.raises(CertificateFormatError, match="rational number 'p/q'"):
        verify_certificate(_set(pwq, "lyapunov.alpha", text))
    assert time.perf_counter() - start < 2.0


def test_many_sectors_are_refused_quickly(pwq: dict) -> None:
    doc = copy.deepcopy(pwq)
    doc["lyapunov"]["sectors"] = doc["lyapunov"]["sectors"] * 700  # 5,600 sectors
    start = time.perf_counter()
    assert not verify_certificate(doc).ok
    assert time.perf_counter() - start < 2.0


def test_sums_of_the_model_are_exact_not_float() -> None:
    """B_d = 0.1, B_e = 0.2: the float sum 0.30000000000000004 is above the exact one; a zeta that
    encloses only the float sum must be rejected (the review's forge_round)."""
    sc = Scenario(Impedance(1.0, 0.1, 0.0, 1.0), Environment(1.0, 0.2, 0.0), (), 1.0)
    K, B = contact_intervals(sc, EnvironmentBox((1.0, 1.0), (0.2, 0.2)))
    assert B[0] == Fraction(0.1) + Fraction(0.2) != Fraction(0.1 + 0.2)
    z_float = Fraction(0.1 + 0.2) / 2
    assert not encloses_zeta((z_float, z_float), K, B, 1.0)
    assert encloses_zeta(zeta_enclosure(K, B, 1.0), K, B, 1.0)


@pytest.mark.parametrize("q", [Fraction(10) ** -300 * 3, Fraction(2), Fraction(10) ** 300 * 7, Fraction(1, 3)])
def test_square_root_bounds_hold_at_every_magnitude(q: Fraction) -> None:
    lo, hi = sqrt_bounds(q)
    assert lo * lo <= q <= hi * hi and (hi - lo) <= hi * Fraction(1, 10**19)


def test_repeated_keys_and_non_finite_constants_are_not_a_document() -> None:
    with pytest.raises(CertificateFormatError, match="twice"):
        parse_document('{"kind": "piecewise-quadratic", "kind": "feedforward-band"}')
    with pytest.raises(CertificateFormatError, match="finite"):
        parse_document('{"alpha": NaN}')
    with pytest.raises(CertificateFormatError, match="JSON"):
        parse_document('{"m_min": ' + "1" * 5000 + "}")


@pytest.mark.parametrize("scenario", [
    Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(1e-300, 20.0),), 0.5),
    Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 1e300, 0.0), (MassSwitching(10.0, 20.0),), 0.5),
])
def test_magnitudes_at_the_ends_of_double_precision_give_a_verdict_not_a_crash(scenario: Scenario) -> None:
    cert = certify(scenario, sectors=8)
    assert cert.exit_code in (0, 1, 3)
    if cert.certified:
        assert verify_certificate(json.loads(json.dumps(cert.document)), scenario).ok


# -- the second review ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def heavy_damping() -> tuple[dict, Scenario, EnvironmentBox]:
    """A box where an SDP finds a common quadratic function and the pairwise exact test is undecided."""
    box = EnvironmentBox((1.0e5, 2.0e5), (1000.0, 1500.0))
    cert = certify(PAPER, box, sectors=8)
    assert cert.certified
    return json.loads(json.dumps(cert.document)), PAPER, box


def test_a_false_no_common_quadratic_verdict_is_rejected(heavy_damping) -> None:
    doc, scenario, box = heavy_damping
    assert doc["cqlf"]["analytic_verdict"] == "undecided" and doc["cqlf"]["verdict"] == "exists"
    assert verify_certificate(doc, scenario, box).ok
    forged = copy.deepcopy(doc)
    forged["cqlf"].update(verdict="none", sdp_verdict="none", margin=-0.5, P=None)
    assert not verify_certificate(forged, scenario, box).ok  # an SDP margin is not a proof of "none"
    forged = copy.deepcopy(doc)
    forged["cqlf"].update(verdict="undecided", sdp_verdict="undecided", P=[["-1", "0"], ["0", "-1"]])
    assert not verify_certificate(forged, scenario, box).ok  # P without an "exists" to back
    forged = copy.deepcopy(doc)
    forged["cqlf"]["analytic"] = "anything"
    assert not verify_certificate(forged, scenario, box).ok


@pytest.mark.parametrize("field,value", [("energy", "E = 0"), ("dEdt", {"x": "+v**2"}), ("reason", "no proof")])
def test_the_band_energy_argument_is_compared_too(band: dict, field: str, value) -> None:
    assert not verify_certificate(_set(band, field, value)).ok


def test_rationals_too_long_to_check_quickly_are_refused(pwq: dict) -> None:
    doc = copy.deepcopy(pwq)
    big = "1" * 3900 + "/" + "3" * 90
    for s in doc["lyapunov"]["sectors"]:
        s["mu"] = big
        s["lambda"] = [big for _ in s["lambda"]]
    start = time.perf_counter()
    check = verify_certificate(doc)
    assert not check.ok and time.perf_counter() - start < 2.0


# -- the third review (P9: the energy certificates) ------------------------------------------------
@pytest.mark.parametrize("change", [
    {"impedance": Impedance(10.0, 10.0, 5000.0, 1000.0)},  # K_d > 0: contact loss no longer covered
    {"impedance": Impedance(10.0, 30.0, 0.0, 1000.0)},  # another B_d
    {"environment": Environment(1.0e5, 10.0, 0.0, "unilateral")},  # another contact model
    {"environment": Environment(1.0e5, 10.0, 1.0)},  # moved surface: same system, covered (control case)
])
def test_a_band_certificate_covers_a_scenario_only_with_its_own_parameters(band: dict, change: dict) -> None:
    """The review's ffother2: a feedforward-band certificate was carried over to another K_d (and its
    claim over contact loss with it): only ff_min, ff_max were compared."""
    other = dataclasses.replace(paper_scenario(FeedforwardSwitching(1000.0, 1200.0)), **change)
    check = verify_certificate(band, other)
    if "environment" in change and change["environment"].surface == 1.0:
        assert check.ok and check.scenario_rate == check.rate  # the same system, moved: the same rate
    else:
        assert not check.ok and any(f.startswith("SCENARIO") for f in check.failures), check.failures


def test_a_band_certificate_does_not_cover_a_wider_box(band: dict) -> None:
    wide = EnvironmentBox((1.0, 1.0e9), (10.0, 10.0))
    check = verify_certificate(band, paper_scenario(FeedforwardSwitching(1000.0, 1200.0)), wide)
    assert not check.ok and "not inside the certificate's" in " ".join(check.failures)


@pytest.mark.parametrize("path,value", [("covers.K_d", False), ("band.K_d", False), ("covers_contact_loss", 1)])
def test_json_types_count_in_rebuilt_fields(band: dict, path: str, value) -> None:
    """``false`` is not ``0`` and ``1`` is not ``true`` in a rebuilt field (Python's ``==`` says they are)."""
    assert not verify_certificate(_set(band, path, value)).ok, path


def test_an_integer_beyond_double_precision_is_bad_input_not_a_traceback(band: dict) -> None:
    doc = _set(band, "scenario.impedance.mass", 10**400)
    with pytest.raises(CertificateFormatError, match=r"^scenario\.impedance\.mass: expected an integer of at most "
                                                     r"1100 bits, got one of 1329 bits$"):
        verify_certificate(doc)
