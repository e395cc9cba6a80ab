"""One name for the certified rate across kinds (issue P14 section 4): every certificate document has a
top-level ``rate`` [1/s], the float rounded toward zero of the rational lower bound the checker rebuilds
(``alpha_lower_bound`` of a piecewise-quadratic function, that of ``rate_to_band`` for the band kinds,
``rate_lower_bound`` of the sampled kinds), or null where the kind claims no rate; ``verify`` checks it
against what it rebuilds, so a tampered ``rate`` fails."""

from __future__ import annotations

import copy
import json
import math
import warnings
from fractions import Fraction

import pytest
from conftest import paper_scenario

from hybrid import (
    Environment,
    EnvironmentBox,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Sampling,
    Scenario,
)
from proofs.certificates.checkers.checking import float_toward_zero
from proofs.certificates.checkers.scope import (
    FEEDFORWARD_BAND,
    MASS_FEEDFORWARD_BAND,
    PIECEWISE_QUADRATIC,
    SAMPLED_FEEDFORWARD_BOUND,
    SAMPLED_PIECEWISE_QUADRATIC,
    SAMPLED_PIECEWISE_QUADRATIC_BOX,
    certificate_scope,
)
from proofs.certificates.checkers.verify import verify_certificate
from proofs.certificates.issuers.certify import certify, document_base


def _doc(scenario: Scenario, sectors: int = 8) -> dict:
    cert = certify(scenario, sectors=sectors)
    assert cert.certified, cert.summary
    return json.loads(json.dumps(cert.document))


def _box_doc() -> dict:
    """Two cells of the sampled loop over a box (as tests/test_proofs/test_sampled_box.py issues them)."""
    from proofs.certificates.issuers.sampled_box import BoxOptions, issue_sampled_box

    sc = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e4, 0.5, 0.0), (MassSwitching(10.0, 20.0),),
                  0.5, sampling=Sampling(1000.0, 20.0))
    box = EnvironmentBox((1.0e4, 1.01e4), (0.0, 1.0))
    scope = certificate_scope(sc, box)
    assert scope.kind == SAMPLED_PIECEWISE_QUADRATIC_BOX
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cert = issue_sampled_box(sc, box, scope, document_base(sc, box, scope), sectors=8,
                                 options=BoxOptions(sectors=8, initial=(2, 1), min_width=1.0))
    assert cert.status == "certified", cert.summary
    return json.loads(json.dumps(cert.document))


ISSUE = {
    PIECEWISE_QUADRATIC: lambda: _doc(paper_scenario(MassSwitching(10.0, 20.0))),
    FEEDFORWARD_BAND: lambda: _doc(paper_scenario(FeedforwardSwitching(1000.0, 1200.0))),
    MASS_FEEDFORWARD_BAND: lambda: _doc(paper_scenario(MassSwitching(10.0, 20.0),
                                                       FeedforwardSwitching(1000.0, 1200.0))),
    SAMPLED_PIECEWISE_QUADRATIC: lambda: _doc(Scenario(
        Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (MassSwitching(10.0, 20.0),), 3.0,
        initial_position=0.011, sampling=Sampling(1.0e4, 20.0))),
    SAMPLED_FEEDFORWARD_BOUND: lambda: _doc(Scenario(
        Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0),
        (FeedforwardSwitching(1000.0, 1200.0, "allow"),), 0.5, sampling=Sampling(1000.0, 10.0)), sectors=40),
    SAMPLED_PIECEWISE_QUADRATIC_BOX: _box_doc,
}


@pytest.fixture(scope="module", params=list(ISSUE))
def issued(request: pytest.FixtureRequest) -> tuple[str, dict]:
    doc = ISSUE[request.param]()
    assert doc["kind"] == request.param
    return request.param, doc


def _own_bound(kind: str, doc: dict) -> Fraction | None:
    """The rational bound of the kind's own rate field, the one the common ``rate`` names."""
    if kind == PIECEWISE_QUADRATIC:
        return Fraction(doc["alpha_lower_bound"])
    if kind in (FEEDFORWARD_BAND, MASS_FEEDFORWARD_BAND):
        return Fraction(doc["rate_to_band"]["alpha_lower_bound"])
    if kind == SAMPLED_FEEDFORWARD_BOUND:
        return None  # an ultimate bound: no rate
    return Fraction(doc["rate_lower_bound"])


def test_every_kind_states_one_rate_rounded_toward_zero_from_its_bound(issued: tuple[str, dict]) -> None:
    kind, doc = issued
    check = verify_certificate(doc)
    assert check.ok, check.failures
    assert "rate" in doc
    bound = _own_bound(kind, doc)
    if bound is None:
        assert doc["rate"] is None and check.rate is None
    else:
        assert check.rate == bound and doc["rate"] == float_toward_zero(bound) > 0
        assert doc["rate"] <= bound < Fraction(math.nextafter(doc["rate"], math.inf))
        own = (doc["alpha"] if kind == PIECEWISE_QUADRATIC else doc["rate_to_band"]["alpha"]
               if kind in (FEEDFORWARD_BAND, MASS_FEEDFORWARD_BAND) else doc["rate"])
        assert doc["rate"] == own  # the existing key of the kind, kept, says the same


def _tampered(issued: tuple[str, dict], value: object, *, drop: bool = False) -> list[str]:
    _, doc = issued
    forged = copy.deepcopy(doc)
    if drop:
        del forged["rate"]
    else:
        forged["rate"] = value
    check = verify_certificate(forged)
    assert not check.ok and check.rate is None
    return list(check.failures)


@pytest.mark.parametrize("how", ["one ulp up", "doubled", "halved", "missing", "a text"])
def test_a_tampered_rate_fails_verify(issued: tuple[str, dict], how: str) -> None:
    kind, doc = issued
    rate = doc["rate"]
    if rate is None:  # a kind that claims no rate: claiming one is a forgery
        value = {"one ulp up": 5e-324, "doubled": 1.0, "halved": 0.5, "missing": None, "a text": "1"}[how]
    else:
        value = {"one ulp up": math.nextafter(rate, math.inf), "doubled": 2 * rate, "halved": rate / 2,
                 "missing": None, "a text": str(rate)}[how]
    failures = _tampered(issued, value, drop=how == "missing")
    assert any(f.startswith("rate:") for f in failures), (kind, failures)
