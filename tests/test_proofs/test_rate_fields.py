"""Every rate field of every certificate kind is > 0 and is the float of its rational bound (issue
P12 section 5): ``alpha``, ``alpha_normalized`` (piecewise-quadratic and ``rate_to_band`` of both
band kinds), ``rate`` / ``rate_without_noise`` and the ``rate_lower_bound`` rationals (sampled),
``noise_bound.rate_lower_bound`` (the ultimate bound needs ``rho^2 < 1``)."""

from __future__ import annotations

import copy
import json
from fractions import Fraction

import pytest
from conftest import paper_scenario

from hybrid import (
    AccelerometerNoise,
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
)
from proofs.certificates.checkers.checking import float_toward_zero
from proofs.certificates.checkers.verify import verify_certificate
from proofs.certificates.issuers.certify import certify


def _doc(scenario: Scenario, sectors: int = 8) -> dict:
    cert = certify(scenario, sectors=sectors)
    assert cert.certified, cert.summary
    return json.loads(json.dumps(cert.document))


@pytest.fixture(scope="module")
def pwq() -> dict:
    return _doc(paper_scenario(MassSwitching(10.0, 20.0)))


@pytest.fixture(scope="module")
def band() -> dict:
    return _doc(paper_scenario(MassSwitching(10.0, 20.0), FeedforwardSwitching(1000.0, 1200.0)))


@pytest.fixture(scope="module")
def ff_band() -> dict:
    return _doc(paper_scenario(FeedforwardSwitching(1000.0, 1200.0)))


def _sampled(noise: AccelerometerNoise | None = None) -> Scenario:
    return Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),),
                    3.0, initial_position=0.011, sampling=Sampling(1.0e4, 20.0), noise=noise)


@pytest.fixture(scope="module")
def sampled() -> dict:
    return _doc(_sampled())


def _forge(doc: dict, part: str | None, key: str, value: object) -> dict:
    out = copy.deepcopy(doc)
    (out if part is None else out[part])[key] = value
    return out


def _half(doc: dict, part: str | None, key: str) -> object:
    node = doc if part is None else doc[part]
    return node[key] / 2


PWQ_FORGERIES = [("alpha", 0.0), ("alpha", 0), ("alpha", -1.0), ("alpha_normalized", -1.0),
                 ("alpha_normalized", 0.0), ("alpha", "half"), ("alpha_normalized", "half")]


@pytest.mark.parametrize(("key", "value"), PWQ_FORGERIES)
@pytest.mark.parametrize("kind", ["pwq", "band", "ff_band"])
def test_every_forged_alpha_field_is_rejected(request, kind: str, key: str, value: object) -> None:
    doc = request.getfixturevalue(kind)
    part = None if kind == "pwq" else "rate_to_band"
    assert verify_certificate(doc).ok
    value = _half(doc, part, key) if value == "half" else value
    check = verify_certificate(_forge(doc, part, key, value))
    assert not check.ok and check.rate is None
    assert any(f.startswith(f"{key}:") for f in check.failures), check.failures


@pytest.mark.parametrize("kind", ["pwq", "band", "ff_band"])
def test_the_alpha_fields_are_the_floats_of_the_rational_bounds(request, kind: str) -> None:
    doc = request.getfixturevalue(kind)
    part = doc if kind == "pwq" else doc["rate_to_band"]
    bound = Fraction(part["alpha_lower_bound"])
    assert bound > 0 and part["alpha"] == float_toward_zero(bound)
    assert part["alpha_normalized"] == float_toward_zero(Fraction(part["lyapunov"]["alpha"]))
    assert verify_certificate(doc).rate == bound


@pytest.mark.parametrize(("key", "value"), [("rate", 0.0), ("rate", -1.0), ("rate", "half"),
                                            ("rate_lower_bound", "0"), ("rate_lower_bound", "-1/2"),
                                            ("rate_lower_bound", 0)])
def test_every_forged_sampled_rate_field_is_rejected(sampled: dict, key: str, value: object) -> None:
    assert verify_certificate(sampled).ok
    value = _half(sampled, None, key) if value == "half" else value
    check = verify_certificate(_forge(sampled, None, key, value))
    assert not check.ok and check.rate is None
    assert any(key in f for f in check.failures), check.failures


@pytest.fixture(scope="module")
def noisy() -> dict:
    return _doc(_sampled(AccelerometerNoise("z", 1.0e4, 1)))


@pytest.mark.slow
@pytest.mark.parametrize("value", ["0", 0, "0/1", "-1/2"])
def test_a_noise_bound_at_rate_zero_or_below_is_rejected(noisy: dict, value: object) -> None:
    """``rho^2 = 1`` gives ``V_k+1 <= max(V_k, level)``: boundedness, no ultimate bound."""
    doc = noisy
    assert verify_certificate(doc).ok
    forged = copy.deepcopy(doc)
    forged["noise_bound"]["rate_lower_bound"] = value
    check = verify_certificate(forged)
    assert not check.ok
    assert any("noise_bound" in f and "rate_lower_bound" in f for f in check.failures), check.failures
    for key in ("rate_without_noise", "rate_lower_bound_without_noise"):
        forged = _forge(doc, None, key, 0 if key == "rate_without_noise" else "0")
        assert not verify_certificate(forged).ok, key


def test_the_exact_rate_of_a_box_is_labelled_estimated_and_of_a_point_is_not() -> None:
    """The box's exact rate is the least over a grid: an estimate, said where it is printed."""
    from hybrid import EnvironmentBox

    box = certify(paper_scenario(MassSwitching(10.0, 20.0)), EnvironmentBox((1.0e4, 1.0e6), (5.0, 50.0)), sectors=8)
    point = certify(paper_scenario(MassSwitching(10.0, 20.0)), sectors=8)
    assert box.certified and "exact rate" in box.summary and "estimated: the least over a 9 x 9 grid" in box.summary
    lo, hi = (float(x) for x in box.summary.split("the box's least rate is proven in [")[1].split("]")[0].split(", "))
    assert lo <= box.document["exact_rate"] * (1 + 1e-6) and lo <= hi and hi >= box.document["alpha"]
    assert point.certified and "exact rate" in point.summary and "estimated" not in point.summary
