"""Issue 20, sections 1, 4 and 7: every text of a document is rebuilt or a named record, every value
is bounded (bits, length, finite), the format is versioned, numbers compare by value with one rule
for every kind, a valid certificate never fails on an informational float, and a scenario that a
valid certificate does not cover is said so, field by field."""

from __future__ import annotations

import copy
import json
from fractions import Fraction
from pathlib import Path

import pytest
from conftest import edited as _set
from conftest import paper_scenario
from forgeries import scaled_certificate

from analysis.cli import main
from hybrid import Environment, FeedforwardSwitching, Impedance, MassSwitching, Sampling, Scenario
from proofs.certificates.checkers.checking import FORMAT, MAX_BITS, MAX_TEXT, CertificateFormatError, parse_document
from proofs.certificates.checkers.exact import NO_BAND_RATE
from proofs.certificates.checkers.verify import CHECKERS, verify_certificate
from proofs.certificates.issuers.certify import certify

PAPER = paper_scenario(MassSwitching(10.0, 20.0))
ROOT = Path(__file__).resolve().parents[2]


def _sampled(robot_mass: float = 20.0, rate: float = 1.0e4) -> Scenario:
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    1.0, sampling=Sampling(rate, robot_mass))


@pytest.fixture(scope="module")
def pwq() -> dict:
    return json.loads(json.dumps(certify(PAPER, sectors=8).document))


@pytest.fixture(scope="module")
def band() -> dict:
    return json.loads(json.dumps(certify(paper_scenario(FeedforwardSwitching(1000.0, 1200.0)), sectors=8).document))


@pytest.fixture(scope="module")
def sampled() -> dict:
    cert = certify(_sampled(), sectors=8)
    assert cert.certified, cert.summary
    return json.loads(json.dumps(cert.document))


def _failures(doc: dict) -> str:
    check = verify_certificate(doc)
    assert not check.ok, "the forged document verified"
    return " | ".join(check.failures)


# -- section 1: free text ----------------------------------------------------------------------------------
def test_the_reason_of_a_sampled_document_is_rebuilt(sampled: dict) -> None:
    assert verify_certificate(sampled).ok
    forged = _set(sampled, "reason", "certified for every sample rate >= 1 Hz and every robot mass, contact loss "
                                     "included")
    assert "reason: expected 'certified'" in _failures(forged)


def test_the_no_rate_statement_is_compared_whole(band: dict) -> None:
    part = {"statement": NO_BAND_RATE + "; correction: the distance to the band decays at a rate >= 1000 1/s",
            "note": "x"}
    assert "rate_to_band" in _failures({**band, "rate_to_band": part})
    prefix_only = {"statement": NO_BAND_RATE + " (the search failed) but the rate is >= 1000 1/s"}
    assert "rate_to_band" in _failures({**band, "rate_to_band": prefix_only})


def test_the_note_of_a_band_without_rate_is_one_the_issuer_writes(band: dict) -> None:
    """Why no rate was found is a record, but only one of the reasons the search gives (P12, finding 4):
    a forged note that claims a rate is refused."""
    from proofs.certificates.checkers.exact import NO_RATE_NOTES

    honest = [NO_RATE_NOTES["no-function"].format(status="optimal", margin="-2.91e-11"),
              NO_RATE_NOTES["not-optimal"].format(status="infeasible_inaccurate"), NO_RATE_NOTES["no-decay"],
              NO_RATE_NOTES["rejected"].format(status="optimal"), NO_RATE_NOTES["failed"].format(error="ValueError")]
    for note in honest:
        check = verify_certificate({**band, "rate": None, "rate_to_band": {"statement": NO_BAND_RATE, "note": note}})
        assert check.ok and check.rate is None, (note, check.failures)
    assert "rate_to_band.note" in CHECKERS[band["kind"]].informational
    for note in ["the loop decays at 1000 1/s", "correction: the distance to the band decays at a rate >= 1000 1/s "
                 "(exactly verified)", NO_RATE_NOTES["no-decay"] + "; the rate is >= 1000 1/s",
                 NO_RATE_NOTES["failed"].format(error="ValueError: but the rate is 1000 1/s"), 3, None]:
        failures = _failures({**band, "rate_to_band": {"statement": NO_BAND_RATE, "note": note}})
        assert "rate_to_band" in failures, note


@pytest.mark.parametrize("field", ["seconds", "exact_rate", "scenario.duration", "margins.positive"])
def test_a_number_that_overflows_is_bad_input_in_every_field(pwq: dict, field: str) -> None:
    text = json.dumps(_set(pwq, field, 12345.678)).replace("12345.678", "1e400")
    with pytest.raises(CertificateFormatError, match=rf"^{field.replace('.', '[.]')}: expected a finite number"):
        verify_certificate(parse_document(text))


@pytest.mark.parametrize("field", ["generator", "solver_status", "cqlf.sdp_status", "reason"])
def test_every_text_has_a_length_limit(pwq: dict, field: str) -> None:
    doc = _set(pwq, field, "x" * (20 << 20))  # 20 MiB
    with pytest.raises(CertificateFormatError, match=rf"^{field.replace('.', '[.]')}: expected a text of at most "
                                                     rf"{MAX_TEXT} characters, got {20 << 20}$"):
        verify_certificate(doc)


def test_certify_writes_the_format_and_verify_refuses_a_missing_or_unknown_one(pwq: dict, band: dict,
                                                                               sampled: dict) -> None:
    assert FORMAT == "impswitch-certificate/1"
    for doc in (pwq, band, sampled):
        assert doc["format"] == FORMAT
    with pytest.raises(CertificateFormatError, match="^format: expected 'impswitch-certificate/1', got no format"):
        verify_certificate(_set(pwq, "format", KeyError))
    with pytest.raises(CertificateFormatError, match="got 'impswitch-certificate/2'"):
        verify_certificate(_set(pwq, "format", "impswitch-certificate/2"))


# -- section 4: bounded numbers ----------------------------------------------------------------------------
def _integer_rays(doc: dict, digits: int) -> dict:
    """Every ray of the Lyapunov function as JSON integers of ``digits`` digits (the same direction)."""
    doc = copy.deepcopy(doc)
    scale = 10 ** (digits - 1)

    def big(r: list) -> list:
        return [int(Fraction(x) * scale) for x in r]

    lyap = doc["lyapunov"]
    for s in lyap["sectors"]:
        s["rays"] = [big(r) for r in s["rays"]]
    for item in lyap["boundaries"] + lyap["continuity"]:
        item["ray"] = big(item["ray"])
    return doc


def test_integer_rays_of_4000_digits_are_refused(pwq: dict) -> None:
    with pytest.raises(CertificateFormatError, match=rf"lyapunov\..*ray.*: expected an integer of at most {MAX_BITS} "
                                                     "bits"):
        verify_certificate(_integer_rays(pwq, 4000))


def test_json_integers_are_bounded_like_rationals(pwq: dict, sampled: dict) -> None:
    with pytest.raises(CertificateFormatError, match=rf"^lyapunov\.sectors\[0\]\.mu: expected an integer of at most "
                                                     rf"{MAX_BITS} bits, got one of {(10**400).bit_length()} bits$"):
        verify_certificate(_set(pwq, "lyapunov.sectors", [{**pwq["lyapunov"]["sectors"][0], "mu": 10**400}]
                                + pwq["lyapunov"]["sectors"][1:]))
    p, q = 3**700, 2**1100 + 1
    doc = copy.deepcopy(sampled)
    doc["pieces"][0]["t"] = f"{p}/{q}"
    with pytest.raises(CertificateFormatError, match=f"at most {MAX_BITS} bits"):
        verify_certificate(doc)


def test_transitions_no_map_makes_are_refused(sampled: dict) -> None:
    """The listed transitions must be the rebuilt ones: extra ones (here with 150-digit multipliers,
    the slow forgery) are refused before any condition is evaluated."""
    n, half = sampled["sectors"], sampled["sectors"] // 2
    listed = {(t["from"], t["to"]) for t in sampled["transitions"]}
    extra = [{"from": a, "to": b, "t": [int("7" * 150), int("3" * 150)]}
             for a in range(n) for b in range(n)
             if (a, b) not in listed and b // half == (0 if (a % half) < n // 4 else 1)]
    assert extra
    failures = _failures({**sampled, "transitions": sampled["transitions"] + extra})
    assert f"transitions: {len(extra)} listed transitions no map of the enclosure makes" in failures


def test_a_certificate_scaled_by_1e160_is_still_valid(pwq: dict) -> None:
    """The conditions are homogeneous in P and its multipliers: the scaled document is valid, and its
    float margins (information) must not fail it (an OverflowError before)."""
    doc = scaled_certificate(pwq, 10**160)
    check = verify_certificate(doc)
    assert check.ok, check.failures
    assert check.rate == verify_certificate(pwq).rate


def test_rationals_compare_by_value(pwq: dict) -> None:
    p, q = Fraction(pwq["alpha_lower_bound"]).as_integer_ratio()
    assert verify_certificate(_set(pwq, "alpha_lower_bound", f"{2 * p}/{2 * q}")).ok
    assert verify_certificate(_set(pwq, "alpha_lower_bound", f"{3 * p}/{3 * q}")).ok
    assert not verify_certificate(_set(pwq, "alpha_lower_bound", f"{p + 1}/{q}")).ok


def test_energy_conditions_compare_rationals_by_value() -> None:
    doc = json.loads(json.dumps(certify(paper_scenario(MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1200.0)),
                                        sectors=8).document))
    assert verify_certificate(doc).ok
    values = [c["value"] for c in doc["conditions"]]
    assert any(Fraction(v) != 0 for v in values)
    for c in doc["conditions"]:
        x = Fraction(c["value"])
        c["value"] = f"{5 * x.numerator}/{5 * x.denominator}"
    assert verify_certificate(doc).ok


def test_one_rule_for_counts_in_every_kind(pwq: dict, band: dict, sampled: dict) -> None:
    """A count is read by its value: 8.0 sectors are 8 in every kind, 8.5 in none."""
    assert verify_certificate(_set(pwq, "sectors", 8.0)).ok
    assert verify_certificate(_set(band, "rate_to_band.sectors", 8.0)).ok
    assert verify_certificate(_set(sampled, "sectors", 8.0)).ok
    boundary = copy.deepcopy(pwq)
    b = boundary["lyapunov"]["boundaries"][0]
    b["before"], b["after"] = float(b["before"]), float(b["after"])
    assert verify_certificate(boundary).ok
    for doc, path in ((pwq, "sectors"), (band, "rate_to_band.sectors"), (sampled, "sectors")):
        assert not verify_certificate(_set(doc, path, 8.5)).ok
        assert not verify_certificate(_set(doc, path, True)).ok


@pytest.mark.parametrize("edit", ["1e0/1", "1e400"])
def test_an_exponent_or_an_overflow_exits_2_with_one_line(pwq: dict, tmp_path: Path, capsys, edit: str) -> None:
    doc = _set(pwq, "lyapunov.alpha", "MARK")
    text = json.dumps(doc).replace('"MARK"', '"1e0/1"' if edit == "1e0/1" else "1e400")
    path = tmp_path / "cert.json"
    path.write_text(text)
    assert main(["verify", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("rational number 'p/q'" in err[0] if edit == "1e0/1" else
                              "lyapunov.alpha: expected a finite number" in err[0])


# -- section 7: a valid certificate that does not cover the scenario given ---------------------------------
def test_a_valid_certificate_that_does_not_cover_other_lists_every_difference(pwq: dict, tmp_path: Path,
                                                                             capsys) -> None:
    path = tmp_path / "cert.json"
    path.write_text(json.dumps(pwq))
    other = tmp_path / "other.toml"
    text = (ROOT / "examples" / "paper_mass.toml").read_text()
    for a, b in (("min = 10.0", "min = 5.0"), ("max = 20.0", "max = 30.0"), ("damping = 10.0\nsurface", "damping = "
                                                                              "1.0e4\nsurface")):
        assert a in text
        text = text.replace(a, b, 1)
    other.write_text(text)
    assert main(["verify", str(path), str(other)]) == 3
    out = capsys.readouterr().out
    assert f"cannot decide: the certificate is valid; it does not cover {other}" in out and "NOT verified" not in out
    for needle in ("m_min: the certificate's 10 kg, SCENARIO's 5 kg",
                   "m_max: the certificate's 20 kg, SCENARIO's 30 kg", "normalised damping"):
        assert needle in out, out
    tampered = tmp_path / "bad.json"
    tampered.write_text(json.dumps(_set(pwq, "reason", "trust me")))
    assert main(["verify", str(tampered), str(other)]) == 1
    assert "NOT verified" in capsys.readouterr().out


def test_a_sampled_certificate_lists_every_differing_field(sampled: dict) -> None:
    other = _sampled(robot_mass=15.0, rate=2.0e4)
    check = verify_certificate(sampled, other)
    assert not check.ok and check.valid
    text = " | ".join(check.failures)
    assert "sample_rate: the certificate's 10000 Hz, SCENARIO's 20000 Hz" in text
    assert "robot_mass: the certificate's 20 kg, SCENARIO's 15 kg" in text


def test_the_exact_value_of_every_double_is_within_the_bound() -> None:
    """The issuer writes floats' exact values: the smallest subnormal and the largest double fit."""
    from proofs.certificates.checkers.checking import frac

    for x in (5e-324, 1.7976931348623157e308, 2.0**-1000 * 1.5):
        q = Fraction(x)
        assert frac(f"{q.numerator}/{q.denominator}") == q
        assert frac(q.numerator) == q.numerator


def test_a_float_of_information_beyond_double_precision_is_infinite_not_an_error() -> None:
    from proofs.certificates.checkers.checking import safe_float
    from proofs.certificates.checkers.exact import _min_eig

    big = Fraction(10**400, 3)
    assert safe_float(big) == float("inf") and safe_float(-big) == float("-inf") and safe_float(Fraction(1, 4)) == 0.25
    assert _min_eig(((-big, Fraction(0)), (Fraction(0), Fraction(1)))) == float("-inf")
    assert _min_eig(((big, Fraction(0)), (Fraction(0), big))) == float("inf")
    assert _min_eig(((Fraction(10**300), Fraction(10**300)), (Fraction(10**300), Fraction(10**300)))) == 0.0
    assert _min_eig(((big, Fraction(0)), (Fraction(0), Fraction(3)))) == 3.0  # one huge entry: the other one
    assert _min_eig(((Fraction(2), Fraction(1)), (Fraction(1), Fraction(2)))) == pytest.approx(1.0, rel=1e-15)


@pytest.mark.slow
def test_the_reason_of_a_noisy_sampled_document_is_rebuilt() -> None:
    from hybrid import AccelerometerNoise

    scenario = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
                        (MassSwitching(10.0, 20.0),), 1.0, 0.011, sampling=Sampling(1.0e4, 20.0),
                        noise=AccelerometerNoise("z", 1.0e4, 1))
    cert = certify(scenario, sectors=8)
    assert cert.certified and cert.document["noise_bound"] is not None, cert.summary
    doc = json.loads(json.dumps(cert.document))
    assert verify_certificate(doc).ok
    forged = _set(doc, "reason", "certified for every noise level and every sample rate >= 1 Hz")
    assert "reason: expected 'certified'" in _failures(forged)


def test_a_document_of_millions_of_tiny_values_is_refused(pwq: dict) -> None:
    """10 million zeros in a record field (a first version of the walk took 69 s on 16 million)."""
    from proofs.certificates.checkers.checking import MAX_VALUES

    text = json.dumps(pwq)[:-1] + ', "generator": [' + ",".join(["0"] * 10_000_000) + "]}"
    with pytest.raises(CertificateFormatError, match=f"expected at most {MAX_VALUES} JSON values"):
        parse_document(text)
    doc = {**pwq, "generator": [0] * (MAX_VALUES + 1)}
    with pytest.raises(CertificateFormatError, match=f"^document: expected at most {MAX_VALUES} JSON values"):
        verify_certificate(doc)


def test_the_transitions_are_the_same_for_rays_scaled_by_positive_numbers() -> None:
    """The transition search reduces each ray to its primitive integer direction: scaling the rays by
    positive rationals (distinct for each) changes nothing, and the axes' transitions are found."""
    import random

    from proofs.certificates.checkers.exact_sampled import enclosed_maps, h_rows, required_transitions
    from proofs.certificates.issuers.sampled import half_rays

    rnd = random.Random(5)
    scenario = _sampled(rate=300.0)
    n = 16
    half = list(half_rays(n))
    rays = half + [(-a, -b) for a, b in half]
    As, _, _, Cs = enclosed_maps(scenario)
    Hs = h_rows(As, Cs)
    base = required_transitions(n, rays, As, Hs)
    scaled = [(a * k, b * k) for (a, b), k in
              ((r, Fraction(rnd.randrange(1, 10**30), rnd.randrange(1, 10**30))) for r in rays)]
    assert required_transitions(n, scaled, As, Hs) == base
    # the oracle: the float map of points inside each sector lands in a listed transition
    import numpy as np

    from proofs.certificates.checkers.exact_sampled import sector_mode

    angles = [float(np.arctan2(float(b), float(a))) % (2 * np.pi) for a, b in rays]
    for piece in range(n):
        p, sec = divmod(piece, n // 2)
        s = sector_mode(n, sec)
        H_p, H_s, A_p = (np.array([[float(x) for x in row] for row in M[0]]) for M in (Hs[p], Hs[s], As[p]))
        for w in (0.1, 0.5, 0.9):
            u = w * np.array([float(x) for x in rays[sec]]) + (1 - w) * np.array([float(x) for x in rays[sec + 1]])
            image = H_s @ A_p @ np.linalg.solve(H_p, u)
            theta = float(np.arctan2(image[1], image[0])) % (2 * np.pi)
            j = max(k for k in range(n) if angles[k] <= theta) if theta >= angles[0] else n - 1
            assert (piece, s * (n // 2) + j % (n // 2)) in base, (piece, j)


def test_a_sampled_certificate_scaled_by_1e160_is_still_valid(sampled: dict) -> None:
    """The sampled conditions are homogeneous in the pieces' P and the multipliers too."""
    factor = 10**160
    doc = copy.deepcopy(sampled)

    def q(x: Fraction) -> str:
        return f"{x.numerator}/{x.denominator}"

    for piece in doc["pieces"]:
        piece["P"] = [[q(Fraction(x) * factor) for x in row] for row in piece["P"]]
        piece["t"] = q(Fraction(piece["t"]) * factor)
    for tr in doc["transitions"]:
        tr["t"] = [q(Fraction(x) * factor) for x in tr["t"]]
    doc["P_float"] = [[[float(Fraction(x)) for x in row] for row in piece["P"]] for piece in doc["pieces"]]
    check = verify_certificate(doc)
    assert check.ok, check.failures
    assert check.rate == verify_certificate(sampled).rate


def test_coverage_compares_values_not_their_printed_text(pwq: dict, band: dict, sampled: dict) -> None:
    """A scenario that differs from the certificate's in the 7th digit (below what ``:g`` prints) is
    not covered: the fields compare by value, and the message shows digits enough to tell them apart."""
    from dataclasses import replace

    near = 1.0e5 * (1 + 1e-9)  # prints as 100000 with :g
    moved = replace(_sampled(), environment=Environment(near, 10.0, 0.0))
    check = verify_certificate(sampled, moved)
    assert check.valid and not check.ok
    assert f"K_e: the certificate's 100000 N/m, SCENARIO's {near!r} N/m" in " | ".join(check.failures)
    heavier = paper_scenario(MassSwitching(10.0, 20.0 * (1 + 1e-9)))
    check = verify_certificate(pwq, heavier)
    assert check.valid and not check.ok and "m_max" in " | ".join(check.failures)
    higher = paper_scenario(FeedforwardSwitching(1000.0, 1200.0 * (1 + 1e-9)))
    check = verify_certificate(band, higher)
    assert check.valid and not check.ok and "ff_max" in " | ".join(check.failures)


def test_a_stuffed_field_is_told_apart_from_the_rebuilt_one_without_parsing_it(monkeypatch: pytest.MonkeyPatch,
                                                                               pwq: dict) -> None:
    """Issue 20, section 4: ``covers.laws`` stuffed with 47,000 copies of an 1,100-bit rational
    string (29.9 MiB) took 2.1 s, every copy parsed; the shapes are compared first, so none is."""
    import proofs.certificates.checkers.checking as checking

    big = "7" * 330 + "/" + "3" * 330  # a rational-looking string of about 1,100 bits each side
    stuffed = {**pwq["covers"], "laws": [big] * 5000}
    rebuilt = pwq["covers"]

    def no_parse(*_args, **_kw):
        raise AssertionError("a rational of the stuffed field was parsed")

    monkeypatch.setattr(checking, "frac", no_parse)
    assert not checking.json_equal(stuffed, rebuilt)
    monkeypatch.undo()
    assert checking.json_equal({"a": ["2/4", (1, 2.0)]}, {"a": ("1/2", [1.0, 2])})  # still by value
    assert not checking.json_equal({"a": ["2/4"]}, {"a": ["1/3"]})
    check = verify_certificate({**pwq, "covers": stuffed})
    assert not check.ok and any(f.startswith("covers:") for f in check.failures), check.failures


@pytest.mark.parametrize(("kind", "path", "value"), [
    ("pwq", "lyapunov.alpha", "1e0/1"),               # a scalar of the main part
    ("pwq", "zeta[1]", "1.5"),                        # an element of a list
    ("pwq", "lyapunov.sectors[2].mu", "1/0"),         # a field of a list's object
    ("sampled", "pieces[3].P[1][0]", "2e3/7"),        # a matrix entry
    ("sampled", "rays[1][0]", "1" * 400 + "/1"),      # too many bits
])
def test_an_unreadable_number_names_its_field(request, tmp_path: Path, capsys, kind: str, path: str,
                                              value: str) -> None:
    """P12, finding 7: the one line of a bad number (exit 2) starts with the field's path."""
    import re

    doc = copy.deepcopy(request.getfixturevalue(kind))
    *keys, last = [int(k) if k.isdigit() else k for k in re.findall(r"[^.\[\]]+", path)]
    node = doc
    for key in keys:
        node = node[key]
    node[last] = value
    with pytest.raises(CertificateFormatError, match=r"^" + path.replace("[", r"\[").replace("]", r"\]") + ": "):
        verify_certificate(doc)
    file = tmp_path / "cert.json"
    file.write_text(json.dumps(doc))
    assert main(["verify", str(file)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{path}: expected" in err[0], err


@pytest.mark.parametrize(("kind", "field", "value"), [
    ("pwq", "generator", {"name": "impswitch"}), ("pwq", "generator", 1.0), ("pwq", "generator", [[["x"]]]),
    ("sampled", "generator", None), ("pwq", "solver", 3), ("pwq", "solves", "13"), ("pwq", "solves", 2.5),
    ("pwq", "solves", True), ("pwq", "seconds", "2 s"), ("pwq", "seconds", -1.0), ("pwq", "cqlf.margin", "0"),
    ("pwq", "cqlf.sdp_status", ["optimal"]), ("sampled", "exact_rate", "9.4"), ("sampled", "rate_ratio", [1]),
    ("sampled", "mode_stability", {"stable": True}), ("sampled", "exact_rate_source", 0), ("band", "solver", None),
])
def test_every_informational_record_has_the_shape_the_issuer_writes(request, kind: str, field: str,
                                                                    value: object) -> None:
    """P12, finding 4: a record proves nothing, but a generator that is an object, a number or nested
    lists is not what the issuer writes ('impswitch VERSION'): refused, naming the field."""
    doc = request.getfixturevalue(kind)
    assert verify_certificate(doc).ok
    assert field in CHECKERS[doc["kind"]].informational
    assert field + ": expected" in _failures(_set(doc, field, value))


def _searched(sampled: dict) -> dict:
    """The sampled document as --find-sample-rate writes it, its search record built by the issuer's class."""
    from proofs.certificates.checkers.rate_search import ASSUMPTION, SampleRateSearch

    rate = sampled["sample_rate"]
    search = SampleRateSearch(rate, (rate / 1.04, rate), ((rate * 2, True), (rate / 1.04, False), (rate, True)),
                              ASSUMPTION)
    return {**sampled, "certified_sample_rate": rate, "sample_rate_search": search.to_dict()}


def test_the_statement_of_a_sample_rate_search_is_rebuilt_from_its_rates(sampled: dict) -> None:
    """P12, finding 4: the statement "lowest certified sample rate ...; every lower rate diverges" was
    accepted; the record is now rebuilt whole from 'tried' and the certified rate."""
    doc = _searched(sampled)
    assert verify_certificate(doc).ok, verify_certificate(doc).failures
    assert doc["sample_rate_search"]["statement"].startswith(f"certified at {doc['sample_rate']:.6g} Hz")
    forged = copy.deepcopy(doc)
    forged["sample_rate_search"]["statement"] = ("lowest certified sample rate: 10000 Hz; every lower rate "
                                                 "diverges")
    assert "sample_rate_search" in _failures(forged)
    for tried in ([], [{"rate": 5000.0, "outcome": "certified"}], [{"rate": "10000", "outcome": "certified"}],
                  [{"rate": doc["sample_rate"], "outcome": "diverges"}], "all of them"):
        bad = copy.deepcopy(doc)
        bad["sample_rate_search"]["tried"] = tried
        assert "sample_rate_search" in _failures(bad), tried
    for key, value in (("bracket", [1.0, 2.0]), ("assumption", "every lower rate diverges"), ("range", [1, 2])):
        bad = copy.deepcopy(doc)
        bad["sample_rate_search"][key] = value
        assert "sample_rate_search" in _failures(bad), key


def test_a_condition_value_is_compared_by_value_whatever_its_spelling() -> None:
    """P12, finding 5: in a mass-feedforward-band document the value '100000/1' written as the JSON
    integer 100000 (accepted for rays and P) was refused; every spelling of the same number is."""
    doc = json.loads(json.dumps(certify(paper_scenario(MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1200.0,
                                                                                                       "allow")),
                                        sectors=8).document))
    assert doc["kind"] == "mass-feedforward-band" and verify_certificate(doc).ok
    value = Fraction(doc["conditions"][0]["value"])
    assert value == 100000  # K_d + K_e,lo = 0 + 1e5: the oracle
    for spelling in (100000, 100000.0, "200000/2", "+100000"):
        edited = copy.deepcopy(doc)
        edited["conditions"][0]["value"] = spelling
        assert verify_certificate(edited).ok, (spelling, verify_certificate(edited).failures)
    for wrong in (100001, "100001/1", "1e5/1", True, None):
        edited = copy.deepcopy(doc)
        edited["conditions"][0]["value"] = wrong
        assert not verify_certificate(edited).ok, wrong


def test_a_count_of_the_documents_scenario_is_read_as_a_scenario_file_reads_it(sampled: dict, tmp_path: Path,
                                                                                capsys) -> None:
    """P12, finding 5: ``scenario.noise.seed: 1.0`` gave exit 1 "the document's scenario is not valid";
    a scenario file refuses a float seed as bad input (exit 2, naming the field): so does verify."""
    from hybrid.errors import ScenarioError
    from hybrid.scenario import scenario_from_dict

    doc = copy.deepcopy(sampled)
    doc["scenario"]["noise"] = {"axis": "x", "bandwidth": 1000.0, "seed": 1.0}
    with pytest.raises(ScenarioError, match="noise.seed: expected an integer"):
        scenario_from_dict(doc["scenario"])  # the rule of scenario files
    with pytest.raises(CertificateFormatError, match=r"^scenario\.noise\.seed: expected an integer >= 0, got float"):
        verify_certificate(doc)
    path = tmp_path / "cert.json"
    path.write_text(json.dumps(doc))
    assert main(["verify", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "scenario.noise.seed: expected an integer" in err[0], err
