"""``impswitch tune`` (analysis.tune): the screening against closed forms, the chosen design inside the
region a theorem allows, its certificates re-checked, the misses named, bad specs refused."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import analysis.cli
from analysis.tune import candidate_values, screen
from analysis.tune_spec import load_spec, spec_from_dict, spec_names

K_E, M, FF = 1.0e4, 1.0, 100.0  # a point environment without damping, a fixed mass and feedforward

# the slowest decay of M s^2 + B s + K_E is B / 2 below critical damping (B < 2 sqrt(K_E M) = 200) and
# (B - sqrt(B^2 - 4 K_E M)) / 2 above: its largest value is 100 1/s at B = 200; it is >= 80 1/s
# exactly for B in [160, 205] (80^2 - 80 B + K_E = 0 at B = 205)
RATE_MIN, B_LO, B_HI, RATE_MAX = 80.0, 160.0, 205.0, 100.0


def oracle_spec(**requirements: Any) -> dict[str, Any]:
    """Only the damping is searched, over [10, 400] N s/m."""
    return {
        "environment": {"stiffness": K_E, "damping": 0.0, "contact": "linear"},
        "requirements": {"impact_velocity": 0.0, **requirements},
        "decision": {"m_min": M, "damping": [10.0, 400.0], "feedforward": FF},
        "search": {"maxiter": 3, "popsize": 4, "candidates": 2, "sectors": 8, "grid_velocity": 1, "duration": 0.3},
    }


def write_spec(tmp_path: Path, doc: dict[str, Any], name: str = "spec.toml") -> Path:
    def value(v: Any) -> str:
        return json.dumps(v) if not isinstance(v, list) else "[" + ", ".join(json.dumps(x) for x in v) + "]"

    lines = []
    for table, values in doc.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {value(v)}" for k, v in values.items()]
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_screened_peak_meets_force_max_exactly_above_the_closed_form_damping() -> None:
    """From rest at the surface (no environment damping) the force is K_E times the step response of
    M s^2 + B s + K_E: its peak is FF (1 + exp(-zeta pi / sqrt(1 - zeta^2))), so peak <= 1.2 FF exactly
    for zeta >= -ln 0.2 / sqrt(pi^2 + ln^2 0.2), B >= 2 zeta sqrt(K_E M)."""
    spec = spec_from_dict(oracle_spec(force_max=1.2 * FF))
    zeta = -math.log(0.2) / math.sqrt(math.pi**2 + math.log(0.2) ** 2)
    b_star = 2.0 * zeta * math.sqrt(K_E * M)
    dampings = np.linspace(20.0, 180.0, 321)
    res = screen(spec, [candidate_values(spec, [b]) for b in dampings])
    overshoot = np.exp(-(dampings / 200.0) * math.pi / np.sqrt(1.0 - (dampings / 200.0) ** 2))
    np.testing.assert_allclose(res.peak, FF * (1.0 + overshoot), rtol=1e-9)
    meets = res.ratios["force_max"] <= 1.0
    assert np.array_equal(meets, dampings >= b_star)


def test_screened_rate_estimate_is_the_slowest_root() -> None:
    spec = spec_from_dict(oracle_spec(rate_min=RATE_MIN))
    dampings = np.linspace(10.0, 400.0, 79)
    res = screen(spec, [candidate_values(spec, [b]) for b in dampings])
    slowest = [min(-r.real for r in np.roots([M, b, K_E])) for b in dampings]
    np.testing.assert_allclose(res.rate_estimate, slowest, rtol=1e-9)
    assert np.array_equal(res.score <= 1.0, (dampings >= B_LO) & (dampings <= B_HI))


def test_tune_meets_the_rate_inside_the_region_the_theorem_allows(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture) -> None:
    """A certified rate never exceeds the slowest root's decay, so a certified rate >= 80 1/s is possible
    only for B in [160, 205]; the chosen design is there, its certificate verifies, the files are written."""
    from hybrid import load_scenario_box
    from proofs import verify_certificate

    path = write_spec(tmp_path, oracle_spec(rate_min=RATE_MIN))
    out = tmp_path / "out"
    code = analysis.cli.main(["tune", str(path), "--out", str(out), "--json", str(tmp_path / "r.json"),
                              "--plot", str(tmp_path / "p.png"), "--quiet"])
    assert code == 0, capsys.readouterr()
    doc = json.loads((tmp_path / "r.json").read_text())
    chosen = doc["chosen"]
    assert B_LO <= chosen["values"]["damping"] <= B_HI
    assert RATE_MIN <= chosen["rate"] <= RATE_MAX
    # the least worst certified ratio: here (rate only) the highest certified rate of those that meet
    assert chosen["rate"] == max(c["rate"] for c in doc["candidates"] if c["meets"])
    assert sum(c["meets"] for c in doc["candidates"]) >= 2  # a choice was made
    cert = json.loads((out / "tuned.certificate.json").read_text())
    assert verify_certificate(cert).ok
    scenario, box = load_scenario_box(out / "tuned.toml")
    assert scenario.impedance.damping == chosen["values"]["damping"]
    assert box.stiffness == (K_E, K_E)
    assert (tmp_path / "p.png").stat().st_size > 0
    assert analysis.cli.main(["verify", str(out / "tuned.certificate.json"), str(out / "tuned.toml")]) == 0


def test_tune_names_the_missed_rate_beyond_the_theorem(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """No design has a certified rate above 100 1/s (the largest slowest-root decay): exit 1, rate_min named."""
    path = write_spec(tmp_path, oracle_spec(rate_min=1.2 * RATE_MAX))
    out = tmp_path / "out"
    assert analysis.cli.main(["tune", str(path), "--out", str(out), "--quiet"]) == 1
    text = capsys.readouterr().out
    assert "missed: " in text and "rate_min: certified rate" in text
    assert not (out / "tuned.toml").exists()


def test_an_arm_task_is_not_covered(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    doc = oracle_spec(rate_min=RATE_MIN)
    doc["robot"] = {"arm": "example:arm_panda_1khz"}
    assert analysis.cli.main(["tune", str(write_spec(tmp_path, doc)), "--quiet"]) == 3
    assert "robot.arm" in capsys.readouterr().out


@pytest.mark.parametrize(("edit", "field"), [
    (("requirements", "contact_loss", "never"), "requirements.contact_loss"),
    (("requirements", "impact_velocity", -1.0), "requirements.impact_velocity"),
    (("decision", "damping", [400.0, 10.0]), "decision.damping"),
    (("decision", "ff_min", 10.0), "decision.feedforward"),
    (("environment", "stiffness", "soft"), "environment.stiffness"),
    (("robot", "mass", 5.0), "robot.mass"),
    (("search", "sectors", 6), "search.sectors"),
    (("search", "colour", 1), "search.colour"),
    (("requirements", "final_force", [900.0]), "requirements.final_force"),
])
def test_bad_specs_exit_2_with_one_line_naming_the_field(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                         edit: tuple[str, str, Any], field: str) -> None:
    doc = oracle_spec(rate_min=RATE_MIN)
    table, key, value = edit
    doc.setdefault(table, {})[key] = value
    assert analysis.cli.main(["tune", str(write_spec(tmp_path, doc)), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"error: {field}:" in err[0] and "Traceback" not in err[0]


def test_missing_table_and_file(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    doc = oracle_spec(rate_min=RATE_MIN)
    del doc["decision"]
    assert analysis.cli.main(["tune", str(write_spec(tmp_path, doc)), "--quiet"]) == 2
    assert "[decision]: expected a table" in capsys.readouterr().err
    assert analysis.cli.main(["tune", str(tmp_path / "none.toml"), "--quiet"]) == 2
    assert analysis.cli.main(["tune", "spec:nothing", "--quiet"]) == 2


def test_a_foreign_file_in_out_is_never_overwritten(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "tuned.toml").write_text("mine\n")
    path = write_spec(tmp_path, oracle_spec(rate_min=RATE_MIN))
    assert analysis.cli.main(["tune", str(path), "--out", str(out), "--quiet"]) == 2
    assert (out / "tuned.toml").read_text() == "mine\n"


def test_shipped_specs_load_and_are_not_scenarios() -> None:
    """The three specs of section 3 ship under examples/specs (spec:NAME), outside `impswitch examples`."""
    from hybrid.example_files import example_names

    assert {"paper", "stiff", "soft"} <= set(spec_names())
    assert not {"paper", "stiff", "soft"} & set(example_names())
    stiff, soft = load_spec("spec:stiff"), load_spec("spec:soft")
    assert stiff.stiffness == (1.0e5, 1.0e7) and soft.stiffness == (1.0e3, 1.0e4)
    assert load_spec("spec:paper").requirements.impact_velocity == 0.3


@pytest.mark.slow
def test_workers_give_the_serial_result(tmp_path: Path) -> None:
    """Every evaluation of the optimiser, and the certified candidates, are those of the serial run."""
    from analysis import tune

    spec = spec_from_dict(oracle_spec(rate_min=RATE_MIN))
    serial, pooled = tune(spec), tune(spec, workers=2)
    assert len(serial.scores) > 4  # more than one generation
    assert np.array_equal(serial.evaluated, pooled.evaluated) and np.array_equal(serial.scores, pooled.scores)
    assert [c.to_dict() for c in serial.candidates] == [c.to_dict() for c in pooled.candidates]


def test_spec_file_is_toml_of_the_documented_tables() -> None:
    """Every shipped spec has only the documented tables (load_spec refuses the others)."""
    for name in spec_names():
        from analysis.tune_spec import spec_path

        data = tomllib.loads(spec_path(f"spec:{name}").read_text())
        assert set(data) <= {"robot", "environment", "requirements", "decision", "search"}


@pytest.mark.slow  # about a minute: the force bounds of impacts up to 0.5 m/s (the branch and bound over xdot_0)
def test_the_report_section_compares_tune_with_section_2_4(tmp_path: Path) -> None:
    """The report's table has tune's row and section 2.4's per spec, the same figures as the CSV, and a
    computed claim: section 2.4's design (a fixed mass, B_d = F / v) is certified like tune's."""
    import csv

    from analysis.report import TUNE_TABLE, Report, _tune_comparison

    doc = oracle_spec(rate_min=RATE_MIN)
    doc["requirements"]["impact_velocity"] = 0.5  # section 2.4: B_d = FF / 0.5 = 200 N s/m, M_d from (25)
    spec = spec_from_dict(doc, "oracle")
    rep = Report(tmp_path)
    _tune_comparison(rep, (spec,))
    head, rows = rep.tables[TUNE_TABLE]
    assert [r[:2] for r in rows] == [["oracle", "tune (chosen)"], ["oracle", "section 2.4"]]
    assert rows[1][3] == "200"  # B_d = F_ref / v_ref (eq. 24)
    with open(tmp_path / "tune" / "tune_comparison.csv", encoding="utf-8") as f:
        table = list(csv.DictReader(f))
    assert [f"{float(r['rate']):.5g}" for r in table] == [r[5] for r in rows]
    rules = table[1]
    expected = "confirmed" if rules["meets"] == "True" else "refined"  # no force_max: never contradicted
    assert rep.claims[-1].verdict == expected
    assert (tmp_path / "tune" / "pareto_oracle.png").stat().st_size > 0


def sampled_spec(**requirements: Any) -> dict[str, Any]:
    """The paper's set sampled at 1 kHz on a 5 kg robot, law (39) searched."""
    return {
        "robot": {"sample_rate": 1000.0, "mass": 5.0},
        "environment": {"stiffness": 1.0e5, "damping": 10.0, "contact": "linear"},
        "requirements": {"impact_velocity": 0.0, **requirements},
        "decision": {"m_min": [5.0, 20.0], "m_max": [20.0, 40.0], "damping": 10.0, "feedforward": 1000.0},
        "search": {"maxiter": 2, "popsize": 3, "candidates": 2, "sectors": 8, "grid_velocity": 1, "duration": 0.5},
    }


def test_the_sampled_loop_is_certified_as_sampled(tmp_path: Path) -> None:
    """With a sample rate the certificate is the sampled loop's, and its rate is the one compared."""
    from analysis import tune

    result = tune(spec_from_dict(sampled_spec(rate_min=2.0)))
    assert result.exit_code == 0
    assert result.chosen.kind == "sampled-piecewise-quadratic"
    assert result.chosen.document["scenario"]["simulation"]["sample_rate"] == 1000.0
    assert result.chosen.rate >= 2.0


def test_the_sampled_loops_force_bound_is_the_one_compared() -> None:
    """The sampled certificate states a force bound (at the samples and between them, for the loop started at a
    sample on the surface): force_max is met or missed on it, never 'not covered'; a force_max below the
    certified bound is named as missed."""
    from analysis import tune

    result = tune(spec_from_dict(sampled_spec(force_max=5000.0)))
    assert result.exit_code == 0 and result.chosen.kind == "sampled-piecewise-quadratic"
    assert result.chosen.force_bound is not None and result.chosen.force_bound <= 5000.0
    assert result.chosen.force_bound == result.chosen.document["force_bound"]
    low = tune(spec_from_dict(sampled_spec(force_max=500.0)))  # below the rest force ff = 1000 N: never met
    assert low.exit_code == 1 and all(any(m.startswith("force_max: certified force bound") for m in c.misses)
                                      for c in low.candidates)


def test_a_candidate_scores_the_same_in_any_batch() -> None:
    """A batch mixing one-mass candidates (m_max clipped to m_min) with law (39) ones: each is screened
    with its own structure, so its score is the one it gets alone (regression: the first candidate's
    structure was applied to the whole batch)."""
    doc = oracle_spec(force_max=1.2 * FF)
    doc["decision"] = {"m_min": [1.0, 2.0], "m_max": [1.0, 4.0], "damping": [20.0, 180.0], "feedforward": FF}
    spec = spec_from_dict(doc)
    xs = [[1.5, 1.0, 60.0], [1.0, 4.0, 60.0], [1.2, 3.0, 100.0]]  # the first has one mass (m_max < m_min)
    values = [candidate_values(spec, x) for x in xs]
    batch = screen(spec, values)
    alone = [screen(spec, [v]).score[0] for v in values]
    assert values[0]["m_max"] == values[0]["m_min"] and batch.score.tolist() == alone
    assert batch.score[1] != screen(spec, [candidate_values(spec, [1.0, 1.0, 60.0])]).score[0]  # law (39) matters


def test_a_settling_time_shorter_than_possible_is_named(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """The slowest root decays at most at 100 1/s (a time constant of 10 ms for every B_d), so no design
    settles to 5 % in 1 ms: exit 1, settling_time named."""
    path = write_spec(tmp_path, oracle_spec(rate_min=RATE_MIN, settling_time=1.0e-3))
    assert analysis.cli.main(["tune", str(path), "--quiet"]) == 1
    assert "settling_time: simulated settling time" in capsys.readouterr().out


def test_a_missed_spec_gets_another_round_of_candidates() -> None:
    """While no candidate meets the spec, ``rounds`` batches of ``candidates`` are certified, each new one
    away from those certified before."""
    from analysis import tune

    doc = oracle_spec(rate_min=1.2 * RATE_MAX)  # no design meets it (the rate theorem)
    one = tune(spec_from_dict({**doc, "search": {**doc["search"], "rounds": 1}}))
    two = tune(spec_from_dict({**doc, "search": {**doc["search"], "rounds": 2}}))
    assert one.exit_code == two.exit_code == 1
    assert len(one.candidates) == 2 and len(two.candidates) == 4
    assert [c.values for c in two.candidates[:2]] == [c.values for c in one.candidates]
    assert len({c.values["damping"] for c in two.candidates}) == 4
