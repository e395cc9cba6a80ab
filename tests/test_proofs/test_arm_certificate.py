"""The certificate of an arm's contact axis (kind ``arm-contact-axis``, P15 section 3): issued over the
posture region of the scenario, re-checked without Pinocchio, its intervals recomputed with it
(``verify --robot``), and attacked: an interval narrowed, the region widened, the rate raised.

The arm is the planar 2-link of examples/arm_planar2*.toml (fast intervals); the Panda and UR5 figures
are in benchmarks/bench_arm_certify.py."""

from __future__ import annotations

import copy
import json
import re
from fractions import Fraction
from pathlib import Path

import pytest
from conftest import need_robot_extra

need_robot_extra()

from analysis.cli import main  # noqa: E402
from hybrid import ScenarioError  # noqa: E402
from hybrid.example_files import example_path  # noqa: E402
from proofs import certify_arm, verify_certificate  # noqa: E402
from proofs.certificates.checkers.exact_sampled import parse_mass_intervals  # noqa: E402

REGION = "[robot.region]\nradius = 0.01\n"
PAYLOAD = "[robot.model_error]\npayload = 0.1\n"


def _file(tmp: Path, name: str, *, example: str = "arm_planar2_1khz", extra: str = REGION,
          replace: tuple[str, str] | None = None) -> Path:
    text = example_path(example).read_text(encoding="utf-8")
    text = re.sub(r"\[robot\.region\][^\n]*\nradius = [^\n]*\n", "", text)  # the example's own region, replaced
    text = text.replace("[robot.tangential]", extra + "[robot.tangential]", 1)
    if replace is not None:
        assert replace[0] in text
        text = text.replace(*replace)
    path = tmp / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def sampled(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    path = _file(tmp_path_factory.mktemp("arm"), "planar")
    cert = certify_arm(path, sectors=16)
    assert cert.status == "certified", cert.summary
    return path, json.loads(json.dumps(cert.document))


def _robot(doc: dict, tmp: Path) -> int:
    path = tmp / "cert.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    return main(["verify", str(path), "--robot"])


def test_the_sampled_axis_is_certified_over_the_regions_intervals(sampled, tmp_path: Path) -> None:
    _, doc = sampled
    check = verify_certificate(doc)
    assert check.ok and check.checked > 50, check.failures
    iv = doc["intervals"]
    assert iv["gain"] == [1.0, 1.0] and iv["plant_mass"] == iv["model_mass"]  # no model error: exact
    assert parse_mass_intervals(doc["axis"]["mass_intervals"]) == (
        tuple(Fraction(x) for x in iv["plant_mass"]), (Fraction(1), Fraction(1)))
    lam = doc["axis"]["scenario"]["simulation"]["robot_mass"]  # lambda(q0), inside its interval
    assert iv["plant_mass"][0] < lam < iv["plant_mass"][1]
    assert doc["axis"]["kind"] == "sampled-piecewise-quadratic" and doc["rate"] == doc["axis"]["rate"] > 0
    assert "plant inertia along the normal is any value in" in doc["covers"]["arm"]
    assert _robot(doc, tmp_path) == 0


@pytest.fixture(scope="module")
def payload(tmp_path_factory: pytest.TempPathFactory) -> dict:
    cert = certify_arm(_file(tmp_path_factory.mktemp("arm"), "payload", extra=REGION + PAYLOAD), sectors=16)
    assert cert.status == "certified", cert.summary
    return json.loads(json.dumps(cert.document))


def test_a_payload_the_controller_does_not_know_is_certified_with_its_gain(payload, tmp_path: Path) -> None:
    doc = payload
    g_lo, g_hi = doc["intervals"]["gain"]
    assert 0.9 < g_lo <= g_hi < 1.0  # the plant is heavier than the model: the commanded acceleration falls short
    assert doc["intervals"]["plant_mass"][0] > doc["intervals"]["model_mass"][0]
    assert verify_certificate(doc).ok and _robot(doc, tmp_path) == 0
    assert doc["measured"]["payload_weight"] == pytest.approx(0.981)


def _fails(doc: dict, words: str) -> None:
    check = verify_certificate(doc)
    assert not check.ok and any(words in f for f in check.failures), check.failures


@pytest.mark.parametrize("where", ["wrapper", "both"])
def test_the_rate_raised_fails(sampled, where: str) -> None:
    _, doc = sampled
    bad = copy.deepcopy(doc)
    bad["rate"] *= 1.5
    if where == "both":
        bad["axis"]["rate"] = bad["rate"]
        bad["axis"]["rate_lower_bound"] = str(Fraction(bad["axis"]["rate_lower_bound"]) * Fraction(3, 2))
        _fails(bad, "axis:")
    else:
        _fails(bad, "rate: expected the axis' rate")


def test_the_wrappers_force_bound_is_the_axis_and_a_changed_one_fails(sampled) -> None:
    """The wrapper states its axis' certified force bound (the proof is the axis' force_bound_proof)."""
    _, doc = sampled
    assert doc["force_bound"] == doc["axis"]["force_bound"] and doc["axis"]["force_bound_proof"] is not None
    bad = copy.deepcopy(doc)
    bad["force_bound"] = 1.0 if doc["force_bound"] is None else doc["force_bound"] * 0.99
    _fails(bad, "force_bound: expected the axis' force bound")


def test_an_interval_narrowed_in_the_wrapper_alone_fails(sampled) -> None:
    _, doc = sampled
    bad = copy.deepcopy(doc)
    bad["intervals"]["plant_mass"][1] *= 0.99
    _fails(bad, "axis.mass_intervals: expected exactly")


def test_an_interval_narrowed_in_both_is_caught_by_the_robot(sampled, tmp_path: Path) -> None:
    """Narrowed consistently in the wrapper and the axis (to a quarter around lambda(q0)), the 1-DOF
    statement still holds (the function decreases for the narrower interval too: a weaker claim), so plain
    verify passes; the region's postures leave the narrowed interval, and --robot fails."""
    _, doc = sampled
    bad = copy.deepcopy(doc)
    lo, hi = bad["intervals"]["plant_mass"]
    lam = bad["axis"]["scenario"]["simulation"]["robot_mass"]
    new = [lam - 0.25 * (lam - lo), lam + 0.25 * (hi - lam)]
    bad["intervals"]["plant_mass"] = bad["intervals"]["model_mass"] = new
    bad["axis"]["mass_intervals"]["robot_mass"] = [str(Fraction(x)) for x in new]
    bad["covers"]["arm"] = bad["covers"]["arm"].replace(repr(lo), repr(new[0])).replace(repr(hi), repr(new[1]))
    assert verify_certificate(bad).ok, verify_certificate(bad).failures
    assert _robot(bad, tmp_path) == 1


def test_a_claim_the_axis_does_not_use_is_caught_by_the_robot_only(sampled, tmp_path: Path) -> None:
    """The task Jacobian's smallest singular value over the region is a statement the 1-DOF check cannot
    rebuild without Pinocchio: raised, plain verify passes (the rank is still above the threshold) and says
    the intervals are the document's; --robot fails. Without a model error the inertias and the gain are
    exact, so narrowing the model's inertia alone fails plain verify."""
    _, doc = sampled
    bad = copy.deepcopy(doc)
    bad["intervals"]["singular"] *= 1.5
    assert verify_certificate(bad).ok
    assert _robot(bad, tmp_path) == 1
    bad = copy.deepcopy(doc)
    lam = bad["axis"]["scenario"]["simulation"]["robot_mass"]
    bad["intervals"]["model_mass"] = [lam * 0.999, lam * 1.001]
    _fails(bad, "without a model error the controller's model is the plant")


@pytest.mark.parametrize("change, words", [
    (lambda d: d["intervals"].__setitem__("gain", [1.001, 1.002]), "without a model error"),
    (lambda d: d["intervals"].__setitem__("proof", "yes"), "intervals"),
    (lambda d: d["intervals"].__setitem__("samples", "x"), "intervals.samples"),
    (lambda d: d["arm_scenario"]["robot"].__setitem__("model_error", [0.5]), "robot.model_error"),
    (lambda d: d["arm_scenario"]["robot"].__setitem__("model_error", {"Payload": 0.5}), "robot.model_error"),
    (lambda d: d["arm_scenario"]["robot"].__setitem__("singular_threshold", -1), "singular_threshold"),
])
def test_forgeries_of_the_review_are_refused(sampled, change, words: str) -> None:
    """From the adversarial review: a gain excluding 1 on an arm without a model error, free or malformed
    interval fields, a malformed model-error table, a negative rank threshold."""
    _, doc = sampled
    bad = copy.deepcopy(doc)
    change(bad)
    _fails(bad, words)


def test_removing_the_model_error_from_a_payload_certificate_fails(payload) -> None:
    bad = copy.deepcopy(payload)
    del bad["arm_scenario"]["robot"]["model_error"]
    _fails(bad, "without a model error the controller's model is the plant")


def test_the_method_sentence_is_a_record_and_the_statement_says_not_a_proof(sampled) -> None:
    _, doc = sampled
    assert "not a proof" in doc["covers"]["arm"] and doc["intervals"]["method"] not in doc["covers"]["arm"]
    bad = copy.deepcopy(doc)
    bad["intervals"]["method"] = "Proved rigorously by interval arithmetic (a proof, no sampling)."
    check = verify_certificate(bad)
    assert check.ok and "not a proof" in check.covers["arm"]["arm"]  # the record changes nothing it states


def test_the_region_widened_is_caught_by_the_robot(sampled, tmp_path: Path) -> None:
    _, doc = sampled
    bad = copy.deepcopy(doc)
    bad["arm_scenario"]["robot"]["region"]["radius"] = 0.05
    bad["intervals"]["region"]["radius"] = 0.05
    bad["intervals"]["method"] = bad["intervals"]["method"].replace("0.01 rad", "0.05 rad")
    bad["covers"]["arm"] = bad["covers"]["arm"].replace("0.01 rad", "0.05 rad")
    assert verify_certificate(bad).ok  # consistent on paper: only the model can tell
    assert _robot(bad, tmp_path) == 1


def test_the_region_widened_in_the_file_alone_fails(sampled) -> None:
    _, doc = sampled
    bad = copy.deepcopy(doc)
    bad["arm_scenario"]["robot"]["region"]["radius"] = 0.05
    _fails(bad, "intervals.region: expected the file's robot.region")


@pytest.mark.parametrize("table, key, value, words", [
    ("environment", "stiffness", 3.0e4, "axis.scenario: not the 1-DOF part"),
    ("impedance", "damping", 10.0, "axis.scenario: not the 1-DOF part"),
])
def test_the_arm_file_changed_fails(sampled, table: str, key: str, value: float, words: str) -> None:
    _, doc = sampled
    bad = copy.deepcopy(doc)
    bad["arm_scenario"][table][key] = value
    _fails(bad, words)


def test_the_statement_changed_fails(sampled) -> None:
    _, doc = sampled
    bad = copy.deepcopy(doc)
    bad["covers"]["not_covered"] = bad["covers"]["not_covered"][:1]
    _fails(bad, "covers: not what the certificate covers")


def test_a_singular_region_is_refused(tmp_path: Path) -> None:
    """A box wide enough to reach the stretched elbow (q2 = 0: the planar arm's Jacobian is singular)."""
    cert = certify_arm(_file(tmp_path, "wide", extra="[robot.region]\nradius = 1.45\n"), sectors=16)
    assert cert.status == "not-covered" and cert.exit_code == 3
    assert "smallest singular value" in cert.summary


def test_the_continuous_axis_with_a_model_error_is_refused_with_the_reason(tmp_path: Path) -> None:
    path = _file(tmp_path, "cont", example="arm_planar2", extra=REGION + PAYLOAD)
    assert main(["certify", str(path)]) == 3
    cert = certify_arm(path, sectors=8)
    assert cert.status == "not-covered" and "time-varying gain" in cert.summary


def test_the_continuous_axis_without_a_model_error_is_the_1dof_certificate(tmp_path: Path) -> None:
    cert = certify_arm(_file(tmp_path, "cont", example="arm_planar2"), sectors=8)
    assert cert.status == "certified", cert.summary
    doc = json.loads(json.dumps(cert.document))
    assert doc["axis"]["kind"] == "piecewise-quadratic" and doc["intervals"]["gain"] == [1.0, 1.0]
    assert verify_certificate(doc).ok
    bad = copy.deepcopy(doc)
    bad["arm_scenario"]["robot"]["model_error"] = {"payload": 0.1}
    _fails(bad, "a continuous contact axis with a model error is not covered")


def test_a_sampled_law_56_axis_is_not_covered(tmp_path: Path) -> None:
    path = _file(tmp_path, "ff", replace=("[switching.mass]             # law (39)\nmin = 0.5\nmax = 2.0",
                                          "[switching.feedforward]\nmin = 10.0\nmax = 12.0\nsliding = \"allow\""))
    cert = certify_arm(path, sectors=8)
    assert cert.status == "not-covered" and "law (39) alone or no switching" in cert.summary


def test_without_a_region_certify_exits_2_naming_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _file(tmp_path, "noregion", extra="")
    with pytest.raises(ScenarioError, match="robot.region"):
        certify_arm(path)
    assert main(["certify", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "robot.region" in err


def test_robot_on_a_1dof_certificate_and_a_scenario_with_an_arm_certificate(sampled, tmp_path: Path,
                                                                           capsys: pytest.CaptureFixture[str]) -> None:
    one = tmp_path / "one.json"
    assert main(["certify", "example:paper_mass", "--sectors", "8", "--json", str(one)]) == 0
    assert main(["verify", str(one), "--robot"]) == 2
    assert "--robot: expected an arm-contact-axis certificate" in capsys.readouterr().err
    path, doc = sampled
    cert = tmp_path / "arm.json"
    cert.write_text(json.dumps(doc), encoding="utf-8")
    assert main(["verify", str(cert), "example:paper_mass"]) == 3  # valid, about its own arm task only


def test_a_stated_rank_below_the_threshold_fails(sampled) -> None:
    _, doc = sampled
    bad = copy.deepcopy(doc)
    bad["intervals"]["singular"] = 1e-4  # below robot.singular_threshold (1e-3): eq. (14) undefined there
    _fails(bad, "intervals.singular")


def test_a_tube_around_the_run_is_certified_and_rechecked(tmp_path: Path) -> None:
    """``around = "run"``: the postures within the radius of the scenario's own run; --robot re-simulates the
    run and recomputes; a widened tube (stated and in the file) passes verify and fails --robot."""
    cert = certify_arm(_file(tmp_path, "tube", extra='[robot.region]\naround = "run"\nradius = 0.001\n'), sectors=16)
    assert cert.status == "certified", cert.summary
    doc = json.loads(json.dumps(cert.document))
    assert doc["intervals"]["region"] == {"radius": 0.001, "around": "run"}
    assert "of the scenario's own run" in doc["covers"]["arm"] and "within 0.001 rad of its run" in cert.summary
    assert verify_certificate(doc).ok and _robot(doc, tmp_path) == 0
    bad = copy.deepcopy(doc)
    bad["arm_scenario"]["robot"]["region"]["radius"] = bad["intervals"]["region"]["radius"] = 0.01
    bad["intervals"]["method"] = bad["intervals"]["method"].replace("0.001 rad", "0.01 rad")
    bad["covers"]["arm"] = bad["covers"]["arm"].replace("0.001 rad", "0.01 rad")
    assert verify_certificate(bad).ok
    assert _robot(bad, tmp_path) == 1


def test_verify_with_an_arm_scenario_says_scenario_must_be_1dof(sampled, tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    path, doc = sampled
    cert = tmp_path / "arm.json"
    cert.write_text(json.dumps(doc), encoding="utf-8")
    assert main(["verify", str(cert), str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "SCENARIO: expected a 1-DOF scenario" in err


def test_a_radius_beyond_half_a_turn_is_bad_input(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="robot.region.radius"):
        certify_arm(_file(tmp_path, "huge", extra="[robot.region]\nradius = 1e300\n"))


def test_a_named_robot_states_no_urdf_digest(sampled) -> None:
    _, doc = sampled
    assert doc["urdf_sha256"] is None
    bad = copy.deepcopy(doc)
    bad["urdf_sha256"] = "0" * 64
    _fails(bad, "urdf_sha256")


@pytest.mark.slow  # one certificate of one's own robot: about 15 s
def test_ones_own_urdf_is_pinned_by_its_digest(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``verify --robot`` resolves ``robot.urdf`` from the current directory: another file there with the same
    name (a heavier robot) fails, naming the digest, instead of silently re-checking another robot."""
    import hashlib
    import shutil

    own = tmp_path / "own"
    own.mkdir()
    shutil.copy(example_path("template_own_robot").with_suffix(".urdf"), own / "template_own_robot.urdf")
    text = example_path("template_own_robot").read_text(encoding="utf-8")
    text = re.sub(r"radius = 0.02[^\n]*\npoints = 3[^\n]*\n", 'radius = 0.001\naround = "run"\n', text)
    text = text.replace("[simulation]", "[simulation]\nsample_rate = 1000.0", 1)
    (own / "own.toml").write_text(text, encoding="utf-8")
    cert = certify_arm(own / "own.toml", sectors=16)
    assert cert.status == "certified", cert.summary
    doc = json.loads(json.dumps(cert.document))
    assert doc["urdf_sha256"] == hashlib.sha256((own / "template_own_robot.urdf").read_bytes()).hexdigest()
    monkeypatch.chdir(own)
    assert _robot(doc, tmp_path) == 0
    other = tmp_path / "other"
    other.mkdir()
    heavier = re.sub(r'<mass value="', '<mass value="1', (own / "template_own_robot.urdf").read_text())
    (other / "template_own_robot.urdf").write_text(heavier, encoding="utf-8")
    monkeypatch.chdir(other)
    path = tmp_path / "cert.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    out = tmp_path / "report.json"
    assert main(["verify", str(path), "--robot", "--json", str(out)]) == 1
    report = json.loads(out.read_text(encoding="utf-8"))
    assert report["robot_recheck"]["ran"] and any("sha256" in f for f in report["robot_recheck"]["failures"])
