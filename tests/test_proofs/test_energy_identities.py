"""``verify`` re-proves the identities of the energy certificates from the model, without sympy
(issue P12 section 5): ``contact`` and ``jump_slope`` for both band kinds, ``free``,
``free_inside`` and ``loss_contact`` when contact loss is covered. The check can fail: a wrong
model, a wrong stated right side, or a model whose identity does not hold is rejected."""

from __future__ import annotations

import copy
import json
import random
from fractions import Fraction

import pytest
from conftest import paper_scenario

from hybrid import Environment, FeedforwardSwitching, Impedance, MassSwitching, Scenario
from proofs.certificates.checkers import exact_energy
from proofs.certificates.checkers.exact_energy import IDENTITIES, energy_identities, exact_conditions
from proofs.certificates.checkers.polynomial import VARIABLES, Poly
from proofs.certificates.checkers.verify import verify_certificate
from proofs.certificates.issuers.certify import certify


def bouncing(K_d: float = 0.0) -> Scenario:
    """A light robot that leaves the surface and re-impacts (contact loss covered when K_d = 0)."""
    return Scenario(Impedance(1.0, 5.0, K_d, 20.0), Environment(1.0e6, 200.0, 0.0, "unilateral"),
                    (MassSwitching(1.0, 4.0), FeedforwardSwitching(20.0, 40.0)), 2.0, -0.001, 2.0)


def _doc(scenario: Scenario) -> dict:
    cert = certify(scenario, sectors=8)
    assert cert.certified, cert.summary
    return json.loads(json.dumps(cert.document))


@pytest.fixture(scope="module")
def loss_doc() -> dict:
    doc = _doc(bouncing())
    assert doc["covers_contact_loss"] is True
    return doc


@pytest.fixture(scope="module")
def ff_band_doc() -> dict:
    doc = _doc(paper_scenario(FeedforwardSwitching(1000.0, 1200.0)))
    assert doc["kind"] == "feedforward-band"
    return doc


# -- the polynomial type against an independent evaluation ---------------------------------------
def _value(p: Poly, point: dict[str, Fraction]) -> Fraction:
    total = Fraction(0)
    for mono, c in p.terms.items():
        term = c
        for name, e in zip(VARIABLES, mono, strict=True):
            term *= point[name] ** e
        total += term
    return total


def test_polynomial_arithmetic_agrees_with_rational_evaluation() -> None:
    rng = random.Random(7)
    x, v, K, B = (Poly.var(n) for n in VARIABLES)
    p = (x - Fraction(3, 7)) * K ** 2 + v * B / 5 - Poly.var("K", -1) * x
    q = (v + K * x - 2) ** 3 - B
    for _ in range(20):
        pt = {n: Fraction(rng.randint(-50, 50), rng.randint(1, 9)) for n in VARIABLES}
        pt["K"] = pt["K"] or Fraction(1)
        assert _value(p * q - p, pt) == _value(p, pt) * _value(q, pt) - _value(p, pt)
        assert _value(p.diff("x"), pt) == pt["K"] ** 2 - 1 / pt["K"]
        assert _value(q.diff("v"), pt) == 3 * (pt["v"] + pt["K"] * pt["x"] - 2) ** 2
    assert (p - p).is_zero() and not p.is_zero() and (x * Poly.var("K", -1) * K - x).is_zero()


# -- the identities hold for the model, and fail where it breaks them ----------------------------
@pytest.mark.parametrize("scenario", [bouncing(), paper_scenario(MassSwitching(10.0, 20.0),
                                                                 FeedforwardSwitching(1000.0, 1200.0))])
def test_every_identity_holds_for_a_model_with_K_d_zero(scenario: Scenario) -> None:
    found = energy_identities(scenario)
    assert len(found) == len(IDENTITIES) * 2 * 2  # two masses, two sides of law (56)
    assert all(holds and value == 0 for _, holds, value in found)


def test_a_model_whose_free_flight_identities_do_not_hold_is_caught() -> None:
    """With a spring K_d the free-flight energy lacks K_d x^2/2: the residual is -K_d x v exactly."""
    found = {name: (holds, value) for name, holds, value in energy_identities(bouncing(K_d=100.0))}
    for name, (holds, value) in found.items():
        if name.startswith(("identity free", "identity loss_contact")):
            assert not holds and value == 100, name
        else:
            assert holds and value == 0, name


def _wrong_model(kind: str):  # noqa: ANN202
    right = exact_energy.mass_times_acceleration

    def model(scenario: Scenario, ff: Fraction, contact: bool) -> Poly:
        g = right(scenario, ff, contact)
        x, v, K = Poly.var("x"), Poly.var("v"), Poly.var("K")
        if kind == "environment damping dropped" and contact:
            return g + (Poly.var("B") - Fraction(scenario.impedance.damping)) * v
        if kind == "feedforward of the other side":
            fl = scenario.feedforward_law
            return g - ff + (fl.ff_min + fl.ff_max - ff)
        if kind == "stiffness 1 % off" and contact:
            return g - K * x / 100
        if kind == "damping sign flipped" and not contact:
            return g + 2 * Fraction(scenario.impedance.damping) * v
        return g
    return model


@pytest.mark.parametrize(("kind", "broken"), [
    ("environment damping dropped", {"contact", "jump_slope", "loss_contact"}),
    ("feedforward of the other side", {"contact", "free", "free_inside", "loss_contact"}),
    ("stiffness 1 % off", {"contact", "jump_slope", "loss_contact"}),
    ("damping sign flipped", {"free", "free_inside"}),
])
def test_a_wrong_model_breaks_exactly_the_identities_it_enters(monkeypatch, loss_doc: dict, kind: str,
                                                               broken: set) -> None:
    assert verify_certificate(loss_doc).ok
    monkeypatch.setattr(exact_energy, "mass_times_acceleration", _wrong_model(kind))
    failed = {name.split(":")[0].removeprefix("identity ") for name, holds, _ in energy_identities(bouncing())
              if not holds}
    assert failed == broken
    check = verify_certificate(loss_doc)  # the honest document no longer matches the (wrong) model
    assert not check.ok
    assert any("identity " in f for f in check.failures), check.failures


def test_the_feedforward_band_kind_re_proves_its_identity(monkeypatch, ff_band_doc: dict) -> None:
    check = verify_certificate(ff_band_doc)
    assert check.ok and any(c["condition"].startswith("identity contact:") for c in check.conditions), check.failures
    monkeypatch.setattr(exact_energy, "mass_times_acceleration", _wrong_model("stiffness 1 % off"))
    check = verify_certificate(ff_band_doc)
    assert not check.ok and any(f.startswith("identity fails exactly: identity contact") for f in check.failures)


@pytest.mark.parametrize("name", ["contact", "jump_slope", "free", "free_inside", "loss_contact"])
def test_a_wrong_stated_right_side_is_caught(monkeypatch, loss_doc: dict, name: str) -> None:
    """The comparison is not zero by construction: claim a dissipation 1 % too large."""
    right = exact_energy.identity_claims

    def claims(scenario: Scenario) -> dict:
        out = dict(right(scenario))
        energy, contact, stated, text = out[name]
        out[name] = (energy, contact, lambda side, g, M: stated(side, g, M) * Fraction(101, 100), text)
        return out

    monkeypatch.setattr(exact_energy, "identity_claims", claims)
    failed = {n.split(":")[0].removeprefix("identity ") for n, holds, _ in energy_identities(bouncing())
              if not holds}
    assert failed == {name}
    assert not verify_certificate(loss_doc).ok


def test_the_identities_of_the_document_are_rebuilt_not_read(loss_doc: dict) -> None:
    conditions = loss_doc["conditions"]
    names = [c["condition"] for c in conditions]
    for ident in IDENTITIES:
        assert any(f"identity {ident}:" in n for n in names), ident
    assert conditions == json.loads(json.dumps(exact_conditions(bouncing(), _box(bouncing()))))
    for i, c in enumerate(conditions):
        if "identity" not in c["condition"]:
            continue
        for key, value in (("holds", False), ("value", "1/1"), ("condition", c["condition"] + " (forged)")):
            forged = copy.deepcopy(loss_doc)
            forged["conditions"][i][key] = value
            assert not verify_certificate(forged).ok, (i, key)
        forged = copy.deepcopy(loss_doc)
        del forged["conditions"][i]
        assert not verify_certificate(forged).ok, i


def _box(scenario: Scenario):  # noqa: ANN202
    from proofs.certificates.checkers.scope import point_box

    return point_box(scenario)


def test_the_checker_still_imports_no_symbolic_algebra() -> None:
    import subprocess
    import sys

    code = ("import sys, proofs.certificates.checkers.exact_energy, proofs.certificates.checkers.polynomial, "
            "proofs.certificates.checkers.verify; "
            "bad = [m for m in ('sympy', 'cvxpy', 'scipy') if m in sys.modules]; assert not bad, bad")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr


def test_the_old_corner_residual_is_gone_a_scenario_change_shows_in_the_identities() -> None:
    """Today's corner residual was zero for every scenario; the rebuilt identities depend on it."""
    a = {n: v for n, _, v in energy_identities(bouncing(K_d=0.0), ("free",))}
    b = {n: v for n, _, v in energy_identities(bouncing(K_d=3.0), ("free",))}
    assert set(a.values()) == {0} and set(b.values()) == {3}
