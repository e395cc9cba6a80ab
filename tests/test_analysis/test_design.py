"""The design rules of section 2.4 (analysis.design) against closed forms, the hybrid simulation and the CLI."""

from __future__ import annotations

import argparse
import cmath
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import analysis.cli
from analysis.cli import UsageError
from analysis.design import Damping, MassRule, analyse_contact, select_parameters
from analysis.design_cmd import add_design_parser, run_design
from hybrid import EventKind, ScenarioError, load_scenario, simulate

EXAMPLE = {"env_stiffness": 1.0e5, "env_damping": 10.0}  # F_ref = 100 N, v_ref = 0.05 m/s
forces = st.floats(1.0, 1.0e4)
speeds = st.floats(1.0e-3, 1.0)
stiffnesses = st.floats(1.0e3, 1.0e7)
dampings = st.floats(0.0, 1.0e3)
factors = st.floats(1.1, 10.0)


def roots_17(M: float, c: float, k: float) -> list[complex]:
    """Eq. (17): (-(B_d + B_e) +- sqrt((B_d + B_e)^2 - 4 (K_d + K_e) M_d)) / (2 M_d)."""
    root = cmath.sqrt(c * c - 4.0 * k * M)
    return [(-c + root) / (2.0 * M), (-c - root) / (2.0 * M)]


def step_peak(M: float, c: float, K_e: float, B_e: float) -> tuple[float, float] | None:
    """Closed-form overshoot peak (t*, y(t*)) of (B_e s + K_e) / (M s^2 + c s + K_e) for real distinct
    poles p1 > p2: y = 1 + r1/p1 e^{p1 t} + r2/p2 e^{p2 t}, y' = 0 at e^{(p1 - p2) t} = -r2 / r1."""
    p1, p2 = (r.real for r in roots_17(M, c, K_e))
    r1, r2 = (B_e * p1 + K_e) / (M * (p1 - p2)), (B_e * p2 + K_e) / (M * (p2 - p1))
    if -r2 / r1 <= 1.0:  # no root with t > 0: monotone
        return None
    t = math.log(-r2 / r1) / (p1 - p2)
    return t, 1.0 + r1 / p1 * math.exp(p1 * t) + r2 / p2 * math.exp(p2 * t)


# -- the rules -----------------------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(forces, speeds, stiffnesses, dampings, factors)
def test_rules_24_and_25(F: float, v: float, K_e: float, B_e: float, S: float) -> None:
    d = select_parameters(F, v, env_stiffness=K_e, env_damping=B_e, safety_factor=S)
    assert (d.feedforward, d.stiffness) == (F, 0.0)
    assert d.damping == F / v  # (24)
    M_crit = (F / v + B_e) ** 2 / (4.0 * K_e)  # (25) with K_d = 0
    assert d.critical_mass == M_crit and d.mass == M_crit / S and d.mass_rule is MassRule.EQ25
    # (25) guarantees OVERdamping: real distinct poles, damping ratio sqrt(S) > 1
    c = d.contact
    assert c is not None and c.regime is Damping.OVERDAMPED and c.overdamped
    assert all(p.imag == 0.0 for p in c.poles) and c.poles[0].real != c.poles[1].real
    assert c.damping_ratio > 1.0 and c.damping_ratio == pytest.approx(math.sqrt(S), rel=1e-12)


@pytest.mark.parametrize("B_e", [0.0, 10.0, 500.0])
def test_mass_above_critical_is_underdamped(B_e: float) -> None:
    d = select_parameters(100.0, 0.05, env_stiffness=1.0e5, env_damping=B_e)
    M_crit = d.critical_mass
    assert M_crit is not None
    below = analyse_contact(M_crit * (1.0 - 1.0e-6), d.damping, 1.0e5, B_e, 100.0)
    above = analyse_contact(M_crit * (1.0 + 1.0e-6), d.damping, 1.0e5, B_e, 100.0)
    assert below.regime is Damping.OVERDAMPED and below.damping_ratio > 1.0
    assert above.regime is Damping.UNDERDAMPED and above.damping_ratio < 1.0 and not above.overdamped
    assert above.poles[0] == above.poles[1].conjugate() and above.poles[0].imag > 0.0


@settings(max_examples=25, deadline=None)
@given(forces, speeds, stiffnesses, dampings, st.floats(0.1, 0.9) | st.floats(1.1, 10.0))
def test_poles_equal_closed_form_17(F: float, v: float, K_e: float, B_e: float, ratio: float) -> None:
    d = select_parameters(F, v, env_stiffness=K_e, env_damping=B_e)
    assert d.critical_mass is not None
    M = d.critical_mass * ratio  # overdamped for ratio < 1, underdamped for ratio > 1
    c = analyse_contact(M, d.damping, K_e, B_e, F)
    expected = sorted(roots_17(M, d.damping + B_e, K_e), key=lambda p: (-p.real, -p.imag))
    for got, want in zip(c.poles, expected, strict=True):
        assert abs(got - want) <= 1e-12 * abs(want)
    assert c.discriminant == (d.damping + B_e) ** 2 - 4.0 * K_e * M  # (18)
    free = d.free.poles
    assert free[0] == 0.0 and abs(free[1] - (-d.damping / d.mass)) <= 1e-12 * d.damping / d.mass  # (22), K_d = 0


def test_critical_mass_is_a_double_pole() -> None:
    # away from it the roots are well conditioned (above, to 1e-12); at it only to ~sqrt(eps)
    c = analyse_contact(0.25e-3, 1.0, 1.0e3, 0.0, 1.0)  # (B_d + B_e)^2 = 4 K_e M_d exactly
    assert c.discriminant == 0.0 and c.regime is Damping.CRITICAL and c.damping_ratio == 1.0
    assert all(abs(p - (-2000.0)) <= 1e-7 * 2000.0 for p in c.poles)


@settings(max_examples=15, deadline=None)
@given(forces, speeds, stiffnesses, st.floats(0.0, 1.0e5), st.floats(0.1, 10.0))
def test_steady_state_force_is_feedforward_21(F: float, v: float, K_e: float, B_e: float, ratio: float) -> None:
    d = select_parameters(F, v, env_stiffness=K_e, env_damping=B_e)
    assert d.critical_mass is not None
    for c in (d.contact, analyse_contact(d.critical_mass * ratio, d.damping, K_e, B_e, F, impact_velocity=v)):
        assert c is not None and c.impact is not None
        assert c.step.steady_state_ratio == pytest.approx(1.0, rel=1e-12)  # (21) with K_d = 0
        assert c.step.final_value == pytest.approx(F, rel=1e-12) == c.impact.final_value


@settings(max_examples=15, deadline=None)
@given(forces, speeds, stiffnesses, st.floats(0.0, 1.0e5))
def test_overshoot_is_what_the_closed_form_says(F: float, v: float, K_e: float, B_e: float) -> None:
    d = select_parameters(F, v, env_stiffness=K_e, env_damping=B_e)
    c = d.contact
    assert c is not None and c.overdamped
    peak = step_peak(d.mass, d.damping + B_e, K_e, B_e)
    if peak is None:  # the zero -K_e/B_e lies left of the slow pole: monotone
        assert c.step.overshoot == 0.0 and c.step.peak_time is None
        return
    t, y = peak
    assert B_e > d.damping  # the slow pole lies in (-2 K_e / (B_d + B_e), -K_e / (B_d + B_e))
    dt = c.step.horizon / 4000.0
    assert c.step.overshoot == pytest.approx(100.0 * (y - 1.0), rel=1e-3, abs=1e-9)
    if c.step.overshoot > 1e-6:
        assert c.step.peak_time == pytest.approx(t, abs=dt)


def test_example_has_overshoot_from_the_zero_when_environment_damping_dominates() -> None:
    d = select_parameters(100.0, 0.05, env_stiffness=1.0e5, env_damping=1.0e5)
    c = d.contact
    assert c is not None and c.overdamped
    t, y = step_peak(d.mass, d.damping + 1.0e5, 1.0e5, 1.0e5) or (math.nan, math.nan)
    assert 100.0 * (y - 1.0) > 5.0 and c.step.overshoot == pytest.approx(100.0 * (y - 1.0), rel=1e-4)
    # the exact simulation, from rest at the surface, has its force peak at the same place
    traj = simulate(d.to_scenario(initial_position=0.0, duration=5.0))
    assert traj.peaks[0].t == pytest.approx(t, rel=1e-9) and traj.peaks[0].force == pytest.approx(100.0 * y, rel=1e-9)


def test_free_motion_reaches_the_reference_velocity_23_24() -> None:
    d = select_parameters(100.0, 0.05, **EXAMPLE)
    f = d.free
    assert f.step.final_value == pytest.approx(0.05, rel=1e-14)  # ff / B_d = v_ref
    assert f.time_constants == (pytest.approx(d.mass / d.damping, rel=1e-12),)
    assert f.step.settling_time == pytest.approx(math.log(50.0) * d.mass / d.damping, abs=f.step.horizon / 4000)
    assert f.step.overshoot == 0.0 and math.isinf(f.damping_ratio)


# -- the scenario ----------------------------------------------------------------------------------


def test_written_scenario_round_trips_and_runs_the_full_task(tmp_path: Path) -> None:
    d = select_parameters(100.0, 0.05, **EXAMPLE)
    path = tmp_path / "task.toml"
    path.write_text(d.to_toml(), encoding="utf-8")
    sc = load_scenario(path)
    assert sc == d.to_scenario()
    assert sc.initial_position == -0.02 and sc.initial_velocity == 0.0 and sc.environment.contact == "unilateral"
    assert d.contact is not None and d.contact.impact is not None
    settling = max(d.contact.step.settling_time, d.contact.impact.settling_time)
    assert 3.0 * 0.02 / 0.05 + 10.0 * settling <= sc.duration <= (3.0 * 0.02 / 0.05 + 10.0 * settling) * 1.01
    traj = simulate(sc)
    contact = [e for e in traj.events if e.kind is EventKind.CONTACT]
    assert len(contact) == 1 and not [e for e in traj.events if e.kind is EventKind.SEPARATION]
    assert contact[0].velocity == pytest.approx(0.05, rel=1e-6)  # v_ref just before contact (23, 24)
    assert traj.final.force == pytest.approx(100.0, rel=1e-6)  # F_ref at the end (21)
    assert not traj.peaks and d.contact.impact.overshoot == 0.0  # the monotone force the analysis reports


def test_scenario_without_env_stiffness_needs_it(tmp_path: Path) -> None:
    d = select_parameters(100.0, 0.05, min_mass=5.0)
    assert d.contact is None and d.mass == 5.0 and d.mass_rule is MassRule.MIN_MASS and d.critical_mass is None
    with pytest.raises(ScenarioError, match=r"^env_stiffness: expected a value to build a scenario"):
        d.to_scenario()
    path = tmp_path / "task.toml"
    path.write_text(d.to_toml(env_stiffness=1.0e5, env_damping=5.0), encoding="utf-8")
    sc = load_scenario(path)
    assert sc == d.to_scenario(env_stiffness=1.0e5, env_damping=5.0)
    assert (sc.environment.stiffness, sc.environment.damping) == (1.0e5, 5.0)
    traj = simulate(sc)
    assert traj.final.force == pytest.approx(100.0, rel=1e-6)


def test_stiff_environment_design_runs_in_hybrid() -> None:
    """A long strongly overdamped contact (m = 1407 1/s over ~1 s): once overflowed cosh(m t)."""
    d = select_parameters(100.0, 0.05, env_stiffness=1.0e6, env_damping=10.0)
    traj = simulate(d.to_scenario())
    assert traj.final.force == pytest.approx(100.0, rel=1e-6)


def test_to_dict_is_strict_json() -> None:
    for d in (select_parameters(100.0, 0.05, **EXAMPLE), select_parameters(100.0, 0.05, min_mass=2.0)):
        doc = json.loads(json.dumps(d.to_dict(), allow_nan=False))
        assert doc["impedance"] == {"mass": d.mass, "damping": 2000.0, "stiffness": 0.0, "feedforward": 100.0}
        assert doc["modes"]["free"]["damping_ratio"] is None  # inf: K_d = 0


# -- validation --------------------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs,message", [
    ({"force_ref": 0.0}, "force_ref: expected a finite number > 0, got 0.0"),
    ({"force_ref": math.nan}, "force_ref: expected a finite number > 0, got nan"),
    ({"force_ref": True}, "force_ref: expected a finite number > 0, got bool True"),
    ({"velocity_ref": 0.0}, "velocity_ref: expected a finite number > 0 (the approach speed"),
    ({"velocity_ref": -0.05}, "velocity_ref: expected a finite number > 0"),
    ({"env_stiffness": 0.0}, "env_stiffness: expected a finite number > 0, or None if unknown, got 0.0"),
    ({"env_stiffness": math.inf}, "env_stiffness: expected a finite number > 0"),
    ({"env_damping": -1.0}, "env_damping: expected a finite number >= 0, got -1.0"),
    ({"safety_factor": 1.0}, "safety_factor: expected a finite number > 1, got 1.0"),
    ({"safety_factor": "2"}, "safety_factor: expected a finite number > 1, got str '2'"),
    ({"min_mass": -1.0}, "min_mass: expected a finite number > 0, or None, got -1.0"),
    ({"env_stiffness": None}, "min_mass: expected a value when env_stiffness is unknown"),
    ({"min_mass": 6.0}, "min_mass: expected a value <= M_crit / safety_factor = 5.05013 kg (eq. 25), got 6.0"),
    # values each valid alone whose derived B_d or M_d is not (the inputs are named, not the derived mass)
    ({"force_ref": 1e-300, "velocity_ref": 1e300}, "force_ref: expected force_ref / velocity_ref (= B_d, eq. 24)"),
    ({"force_ref": 1e200, "velocity_ref": 1e-200}, "force_ref: expected force_ref / velocity_ref (= B_d, eq. 24)"),
    ({"force_ref": 1e-150, "velocity_ref": 1e150, "env_stiffness": 1e300},
     "env_stiffness: expected values that give a finite model: M_d = "),
    ({"force_ref": 1e-150, "velocity_ref": 1e150, "env_stiffness": 1e300, "env_damping": 0.0},
     "env_stiffness: expected values that give a finite model: M_d = 0 kg"),
])
def test_validation_names_the_argument(kwargs: dict, message: str) -> None:
    args = {"force_ref": 100.0, "velocity_ref": 0.05, **EXAMPLE, **kwargs}
    with pytest.raises(ScenarioError) as err:
        select_parameters(args.pop("force_ref"), args.pop("velocity_ref"), **args)
    assert str(err.value).startswith(message) and "\n" not in str(err.value)
    assert isinstance(err.value, ValueError)


def test_min_mass_below_the_eq25_mass_is_accepted() -> None:
    d = select_parameters(100.0, 0.05, min_mass=1.0, **EXAMPLE)
    assert d.mass == d.critical_mass / 2.0 and d.mass_rule is MassRule.EQ25 and d.min_mass == 1.0


# -- the command -------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = analysis.cli._Parser(prog="impswitch")
    add_design_parser(parser.add_subparsers(dest="command", required=True, parser_class=analysis.cli._Parser))
    return parser


def _run(*argv: str) -> int:
    args = _parser().parse_args(["design", *argv])
    return run_design(args)


EX_ARGS = ("--force-ref", "100", "--velocity", "0.05", "--env-stiffness", "1e5", "--env-damping", "10")


def test_design_command_prints_writes_json_and_scenario(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out, toml = tmp_path / "d.json", tmp_path / "d.toml"
    assert _run(*EX_ARGS, "--json", str(out), "--scenario", str(toml)) == 0
    text = capsys.readouterr().out
    assert "B_d  =         2000 N s/m" in text and "overdamped" in text and f"wrote {toml}" in text
    doc = json.loads(out.read_text())
    assert doc["impedance"]["mass"] == 5.050125 and doc["critical_mass"] == 10.10025
    assert load_scenario(toml) == select_parameters(100.0, 0.05, **EXAMPLE).to_scenario()


def test_design_command_json_to_stdout_is_only_json(capsys: pytest.CaptureFixture) -> None:
    assert _run(*EX_ARGS, "--json", "-") == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["modes"]["contact"]["regime"] == "overdamped"


@pytest.mark.parametrize("argv,needle", [
    (("--force-ref", "100", "--velocity", "0"), "--velocity: expected a finite number > 0"),
    (("--force-ref", "100", "--velocity", "0.05"), "--min-mass: expected a value when --env-stiffness is unknown"),
    (("--force-ref", "100", "--velocity", "0.05", "--min-mass", "1", "--scenario", "x.toml"),
     "--env-stiffness: expected a value to write --scenario"),
    ((*EX_ARGS, "--safety-factor", "0.5"), "--safety-factor: expected a finite number > 1, got 0.5"),
    ((*EX_ARGS, "--json", "-", "--scenario", "-"), "--scenario: expected a file"),
    ((*EX_ARGS, "--json", "/nonexistent-dir/d.json"), "--json"),
    (("--force-ref", "abc", "--velocity", "0.05"), "invalid float value"),
    (("--velocity", "0.05",), "--force-ref: expected the force reference"),
])
def test_design_command_bad_input_is_a_usage_error(argv: tuple[str, ...], needle: str) -> None:
    with pytest.raises(UsageError) as err:
        _run(*argv)
    assert needle in str(err.value) and "\n" not in str(err.value)


def _wired() -> bool:
    return "design" in analysis.cli.build_parser()._subparsers._group_actions[0].choices


@pytest.mark.skipif(not _wired(), reason="`design` is not wired into analysis.cli.build_parser yet")
def test_main_maps_design_errors_to_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert analysis.cli.main(["design", "--force-ref", "100", "--velocity", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--velocity" in err[0]
    toml = tmp_path / "d.toml"
    assert analysis.cli.main(["design", *EX_ARGS, "--scenario", str(toml)]) == 0
    assert analysis.cli.main(["simulate", str(toml)]) == 0


def test_force_is_a_deprecated_spelling_of_force_ref() -> None:
    """``--force`` means ``--overwrite`` everywhere else; in design it is kept for one release."""
    new = subprocess.run([sys.executable, "-m", "analysis.cli", "design", "--force-ref", "100", "--velocity", "0.05",
                          "--min-mass", "1"], capture_output=True, text=True)
    old = subprocess.run([sys.executable, "-m", "analysis.cli", "design", "--force", "100", "--velocity", "0.05",
                          "--min-mass", "1"], capture_output=True, text=True)
    assert new.returncode == old.returncode == 0 and new.stdout == old.stdout and new.stderr == ""
    assert old.stderr.strip().splitlines() == ["impswitch: warning: design --force is deprecated, use --force-ref "
                                               "(in every other command --force means --overwrite, and it will "
                                               "here too)"]
    both = subprocess.run([sys.executable, "-m", "analysis.cli", "design", "--force", "1", "--force-ref", "1",
                           "--velocity", "1", "--min-mass", "1"], capture_output=True, text=True)
    assert both.returncode == 2 and "got both" in both.stderr and "Traceback" not in both.stderr
