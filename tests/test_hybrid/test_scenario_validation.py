"""Every validator: the message names the field, what was expected and what was given."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from conftest import edited

from hybrid import (
    Environment,
    FeedforwardSwitching,
    Impedance,
    MassSwitching,
    Scenario,
    ScenarioError,
    StiffnessSwitching,
    load_scenario,
    load_scenario_box,
    scenario_box_from_dict,
    scenario_from_dict,
)

GOOD = {
    "impedance": {"mass": 10.0, "damping": 10.0, "stiffness": 0.0, "feedforward": 1000.0},
    "environment": {"stiffness": 1.0e5, "damping": 10.0, "surface": 0.0, "contact": "linear"},
    "switching": {"mass": {"min": 10.0, "max": 20.0},
                  "feedforward": {"min": 1000.0, "max": 1200.0, "sliding": "allow"}},
    "simulation": {"duration": 0.5, "initial_position": 0.0, "initial_velocity": 0.0},
}


def _with(path: str, value) -> dict:
    return edited(GOOD, path, value)


def test_good_document_round_trips() -> None:
    sc = scenario_from_dict(GOOD)
    assert sc.mass_law == MassSwitching(10.0, 20.0)
    assert scenario_from_dict(sc.to_dict()) == sc


@pytest.mark.parametrize("path,value,field,expected", [
    ("impedance.mass", 0.0, "impedance.mass", "> 0"),
    ("impedance.mass", -1.0, "impedance.mass", "> 0"),
    ("impedance.mass", math.nan, "impedance.mass", "finite"),
    ("impedance.damping", -0.1, "impedance.damping", ">= 0"),
    ("impedance.stiffness", math.inf, "impedance.stiffness", "finite"),
    ("impedance.feedforward", "1000", "impedance.feedforward", "finite number"),
    ("impedance.feedforward", True, "impedance.feedforward", "finite number"),
    ("environment.stiffness", -5.0, "environment.stiffness", ">= 0"),
    ("environment.contact", "sticky", "environment.contact", '"linear" | "unilateral"'),
    ("switching.mass.min", 30.0, "switching.mass.min", "<= switching.mass.max"),
    ("switching.mass.max", -1.0, "switching.mass.max", "> 0"),
    ("switching.feedforward.sliding", "maybe", "switching.feedforward.sliding", '"allow"'),
    ("switching.feedforward.min", 1300.0, "switching.feedforward.min", "<="),
    ("impedance.feedforward", 900.0, "impedance.feedforward", "inside the band of [switching.feedforward], 1000 <="),
    ("impedance.feedforward", 1200.5, "impedance.feedforward", "<= 1200 N"),
    ("switching.feedforward.min", 1100.0, "impedance.feedforward", "inside the band"),
    ("simulation.duration", 0.0, "simulation.duration", "> 0"),
    ("simulation.initial_velocity", -math.inf, "simulation.initial_velocity", "finite"),
    ("impedance.mass", KeyError, "impedance.mass", "a value"),
    ("simulation", KeyError, "[simulation]", "a table"),
    ("impedance", 3, "impedance", "a table"),
])
def test_invalid_field_is_named(path, value, field, expected) -> None:
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(_with(path, value))
    msg = str(info.value)
    assert msg.startswith(field + ":") and expected in msg and "got" in msg
    assert "\n" not in msg


@pytest.mark.parametrize("path,suggested", [
    ("impedance.masss", "mass"), ("environment.stifness", "stiffness"),
    ("switching.feedfoward", "feedforward"), ("simulaton", None)])
def test_unknown_keys_are_rejected_with_the_closest_name(path, suggested) -> None:
    doc = _with(path, 1.0)
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(doc)
    msg = str(info.value)
    assert msg.startswith(path + ":") and "unknown key" in msg
    if suggested:
        assert f"did you mean '{suggested}'" in msg


def test_dataclasses_validate_themselves() -> None:
    with pytest.raises(ScenarioError, match="impedance.mass"):
        Impedance(-1, 0, 0, 0)
    with pytest.raises(ScenarioError, match="environment.damping"):
        Environment(1.0, -1.0)
    with pytest.raises(ScenarioError, match="switching.stiffness.min"):
        StiffnessSwitching(2.0, 1.0)
    with pytest.raises(ScenarioError, match="switching.feedforward.sliding"):
        FeedforwardSwitching(1.0, 2.0, "never")
    with pytest.raises(ScenarioError, match="at most one law per parameter"):
        Scenario(Impedance(1, 0, 0, 0), Environment(1, 0), (MassSwitching(1, 2), MassSwitching(1, 3)))
    with pytest.raises(ScenarioError, match="switching"):
        Scenario(Impedance(1, 0, 0, 0), Environment(1, 0), ("mass",))
    with pytest.raises(ScenarioError, match="impedance.feedforward: expected the force reference inside the band"):
        Scenario(Impedance(1, 0, 0, 5000.0), Environment(1, 0), (FeedforwardSwitching(1000.0, 1200.0),))
    for ff in (1000.0, 1100.0, 1200.0):  # the band's ends included
        Scenario(Impedance(1, 0, 0, ff), Environment(1, 0), (FeedforwardSwitching(1000.0, 1200.0),))


def test_files(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="scenario file: expected a readable file"):
        load_scenario(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[impedance\nmass = 1\n")
    with pytest.raises(ScenarioError, match="valid TOML"):
        load_scenario(bad)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe[impedance]")
    with pytest.raises(ScenarioError, match="UTF-8"):
        load_scenario(binary)


def test_every_example_loads(examples_dir: Path) -> None:
    files = sorted(examples_dir.glob("*.toml"))
    assert len(files) >= 20
    for f in files:
        if "[robot]" in f.read_text().splitlines():  # the n-DOF task: a [robot] table on top of the scenario
            with pytest.raises(ScenarioError, match="robot"):
                load_scenario(f)
            from hybrid.arm import load_arm_task

            load_arm_task(f)
        elif f.stem.endswith("_robust"):
            with pytest.raises(ScenarioError, match="intervals are accepted by `impswitch certify` only"):
                load_scenario(f)
            _, box = load_scenario_box(f)
            assert not box.is_point and len(box.vertices) == 4
        else:
            load_scenario(f)


def test_interval_validation() -> None:
    import copy

    doc = copy.deepcopy(GOOD)
    doc["environment"]["stiffness"] = [1.0e6, 1.0e4]
    with pytest.raises(ScenarioError, match=r"environment.stiffness\[0\]: expected a value <="):
        scenario_box_from_dict(doc)
    doc["environment"]["stiffness"] = [1.0, 2.0, 3.0]
    with pytest.raises(ScenarioError, match="a list of 3 items"):
        scenario_box_from_dict(doc)
    doc["environment"]["stiffness"] = [1.0e4, 1.0e6]
    sc, box = scenario_box_from_dict(doc)
    assert sc.environment.stiffness == pytest.approx(1.0e5) and box.stiffness == (1.0e4, 1.0e6)
