"""Sweeps: the grid syntax, invalid rows, metrics against the scalar engine, executors, certificates."""

from __future__ import annotations

import argparse
import csv
import math
import re
import sys
from dataclasses import replace
from pathlib import Path
from typing import NoReturn

import numpy as np
import pytest

from analysis.errors import UsageError
from analysis.sweep import (
    Axis,
    certificate_map,
    certified_rates,
    parse_vary,
    settling_times,
    sweep,
)
from analysis.sweep_cmd import add_sweep_parser
from hybrid import (
    MassSwitching,
    Scenario,
    ScenarioError,
    StiffnessSwitching,
    load_scenario,
    simulate,
    simulate_batch,
    simulate_grid,
)

ROOT = Path(__file__).resolve().parents[2]
FF = ROOT / "examples" / "fig09b_ffmax1200.toml"
MASS = ROOT / "examples" / "paper_mass.toml"
PNG = b"\x89PNG\r\n\x1a\n"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: {message}")


def impswitch(*argv: str) -> int:
    """``impswitch`` with the sweep subcommand: ``analysis.cli.main`` once it is wired there, else
    the same parser and exit codes (2 for bad input) around :func:`add_sweep_parser`."""
    from analysis import cli

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    if "sweep" in sub.choices:
        return cli.main(list(argv))
    parser = _Parser(prog="impswitch")
    add_sweep_parser(parser.add_subparsers(dest="command", required=True, parser_class=_Parser))
    try:
        args = parser.parse_args(list(argv))
        return int(args.func(args))
    except (UsageError, ScenarioError) as err:
        print(f"impswitch: error: {err}", file=sys.stderr)
        return 2


# -- the grid ----------------------------------------------------------------------------------------
def test_vary_parses_a_linear_grid_both_ends_included() -> None:
    axis = parse_vary("switching.feedforward.max=1000:2000:101", load_scenario(FF).to_dict())
    assert axis == Axis("switching.feedforward.max", 1000.0, 2000.0, 101)
    assert axis.values[0] == 1000.0 and axis.values[-1] == 2000.0 and axis.values[1] == 1010.0
    assert axis.label == "switching.feedforward.max [N]"


def test_vary_parses_a_log_grid_both_ends_included() -> None:
    """``KEY=START:STOP:NUM:log``: ``NUM`` values of constant ratio ``(STOP/START)^(1/(NUM-1))``, the
    ends exact (``K_e`` over four decades, 1e3 ... 1e7 N/m: the powers of ten)."""
    axis = parse_vary("environment.stiffness=1e3:1e7:5:log", load_scenario(FF).to_dict())
    assert axis == Axis("environment.stiffness", 1e3, 1e7, 5, "log")
    assert axis.values.tolist()[0] == 1e3 and axis.values.tolist()[-1] == 1e7
    assert np.allclose(axis.values, [1e3, 1e4, 1e5, 1e6, 1e7], rtol=1e-14, atol=0)
    fine = parse_vary("environment.stiffness=2e4:5e6:33:log", load_scenario(FF).to_dict()).values
    ratios = fine[1:] / fine[:-1]
    assert np.allclose(ratios, (5e6 / 2e4) ** (1 / 32), rtol=1e-13, atol=0)
    assert parse_vary("environment.stiffness=1e5:1e5:1:log", load_scenario(FF).to_dict()).values.tolist() == [1e5]
    linear = parse_vary("environment.stiffness=1e3:1e7:5", load_scenario(FF).to_dict())
    assert linear.scale == "linear" and linear.values[1] == 1e3 + 0.25 * (1e7 - 1e3)


@pytest.mark.parametrize("text,message", [
    ("switching.feedforward.max", "--vary: expected KEY=START:STOP:NUM or KEY=START:STOP:NUM:log, got "
                                 "'switching.feedforward.max'"),
    ("switching.feedforward.mx=1:2:3", "--vary: expected a numeric key of the base scenario, got "
                                       "'switching.feedforward.mx' (did you mean 'switching.feedforward.max'?)"),
    ("environment.contact=1:2:3", "--vary: expected a numeric key of the base scenario, got 'environment.contact'"),
    ("switching.mass.min=1:2:3", "--vary: expected a numeric key of the base scenario, got 'switching.mass.min'"),
    ("impedance.mass=1:2", "--vary: expected START:STOP:NUM or START:STOP:NUM:log after 'impedance.mass=', "
                           "got '1:2'"),
    ("impedance.mass=a:2:3", "--vary: expected a finite number for START in 'impedance.mass=a:2:3', got 'a'"),
    ("impedance.mass=1:inf:3", "--vary: expected a finite number for STOP in 'impedance.mass=1:inf:3', got 'inf'"),
    ("impedance.mass=1:2:0", "--vary: expected an integer NUM >= 1 in 'impedance.mass=1:2:0', got 0"),
    ("impedance.mass=1:2:2.5", "--vary: expected an integer NUM >= 1 in 'impedance.mass=1:2:2.5', got '2.5'"),
    ("impedance.mass=1:2:1", "--vary: expected START == STOP with NUM = 1 in 'impedance.mass=1:2:1', got 1 and 2"),
    ("impedance.mass=1:2:3:lg", "--vary: expected SCALE 'log' (or nothing, a linear grid) in "
                                "'impedance.mass=1:2:3:lg', got 'lg'"),
    ("impedance.mass=0:2:3:log", "--vary: expected START > 0 for a log grid in 'impedance.mass=0:2:3:log', got 0"),
    ("impedance.mass=1:-2:3:log", "--vary: expected STOP > 0 for a log grid in 'impedance.mass=1:-2:3:log', got -2"),
    ("impedance.mass=1:2:3:log:x", "--vary: expected START:STOP:NUM or START:STOP:NUM:log after 'impedance.mass=', "
                                   "got '1:2:3:log:x'"),
])
def test_vary_errors_are_one_line(text: str, message: str) -> None:
    with pytest.raises(ValueError) as err:
        parse_vary(text, load_scenario(FF).to_dict())
    assert str(err.value).startswith(message) and "\n" not in str(err.value)


def test_invalid_combinations_are_nan_rows_with_the_reason() -> None:
    base = load_scenario(FF)
    res = sweep(base, [Axis("switching.feedforward.min", 700.0, 1300.0, 4)], progress=False)
    assert res.status[:2] == ("ok", "ok")
    # the force reference impedance.feedforward = 1000 N leaves the band [1100, 1200]
    assert res.status[2].startswith("invalid: impedance.feedforward: expected the force reference inside the band "
                                    "of [switching.feedforward], 1100 <= feedforward <= 1200 N")
    assert res.status[3].startswith("invalid: switching.feedforward.min: expected a value <= "
                                    "switching.feedforward.max = 1200.0, got 1300.0")
    assert np.isnan(res.values[2:]).all() and np.isfinite(res.column("first_peak")[:2]).all()


def test_sweep_rows_equal_the_scalar_engine() -> None:
    """Every metric of a row is the one of ``simulate`` for the same edited scenario."""
    base = load_scenario(FF)
    axes = [Axis("switching.feedforward.max", 1000.0, 2000.0, 4), Axis("switching.feedforward.min", 600.0, 1000.0, 3)]
    res = sweep(base, axes, chunk_size=5, progress=False)
    assert res.status == ("ok",) * 12
    for (ff_max, ff_min), row in zip(res.points, res.values, strict=True):
        law = base.feedforward_law
        sc = Scenario(base.impedance, base.environment, (type(law)(ff_min, ff_max, law.sliding),), base.duration)
        traj = simulate(sc)
        peak, sliding, settling, error = row
        assert peak == pytest.approx(traj.peaks[0].force, rel=1e-9)
        assert (math.isnan(sliding) and traj.sliding is None) or sliding == pytest.approx(traj.sliding.t, abs=1e-12)
        assert error == pytest.approx(abs(traj.final.force - 1000.0) / 1000.0, rel=1e-9, abs=1e-12)
        assert 0.0 <= settling <= sc.duration


def test_settling_time_is_the_last_exit_from_the_band() -> None:
    """Against a dense sampling of the scalar trajectory: the exact time lies between the last
    sample outside the 5 % band and the next sample."""
    scs = [load_scenario(ROOT / "examples" / f"{n}.toml") for n in ("paper_mass", "fig05c_mmin1", "fig06c_mmax50")]
    scs.append(Scenario(scs[0].impedance, scs[0].environment, (MassSwitching(10.0, 20.0),), 0.5, 0.0, -0.8))
    res = simulate_batch(scs)
    exact = settling_times(res)
    in_run = simulate_batch(scs, record=False, settling_band=0.05).settling_time  # the same kernel in the run
    assert exact.tolist() == in_run.tolist()
    for sc, ts in zip(scs, exact, strict=True):
        traj = simulate(sc)
        t = np.union1d(np.linspace(0.0, sc.duration, 100_001), [e.t for e in traj.events])
        f = traj.sample(t)["force"]
        k = np.flatnonzero(np.abs(f - traj.final.force) > 0.05 * abs(traj.final.force))[-1]
        assert t[k] - 1e-12 <= ts <= t[k + 1] + 1e-12
    with pytest.raises(ValueError, match=r"band: expected a number in \(0, 1\), got 1.5"):
        settling_times(res, 1.5)


def test_grid_rows_are_the_runs_of_their_scenarios() -> None:
    """simulate_grid over columns: each valid row is simulate of the scenario the row stands for,
    bit for bit; invalid rows carry the scenario's own message; no scenario is built to run."""
    base = load_scenario(ROOT / "examples" / "fig09b_ffmax1200.toml")
    values = {"switching.feedforward.max": np.array([1100.0, 1500.0, 900.0, 2000.0]),
              "environment.stiffness": np.array([1.0e5, 3.0e5, 1.0e5, -1.0])}
    res = simulate_grid(base, values)
    assert res.status[2].startswith("invalid: switching.feedforward.min: expected a value <= switching.feedforward.max")
    assert res.status[3] == "invalid: environment.stiffness: expected a finite number >= 0, got -1.0"
    for i in (0, 1):
        assert res.status[i] == "ok"
        traj = simulate(res.scenario(i))
        assert res[i].to_dict() == traj.to_dict()
        assert res.first_peak(i) == traj.peaks[0] and res.settling_time[i] == traj.settling_time(0.05)
    assert np.isnan(res.final_force[2:]).all()
    with pytest.raises(ScenarioError, match=r"^environment.stiffness: expected a finite number >= 0, got -1.0$"):
        simulate_grid(base, {k: v[3:] for k, v in values.items()}, errors="raise")
    with pytest.raises(ValueError, match="values: expected columns of at least one value"):
        simulate_grid(base, {k: v[:0] for k, v in values.items()})
    with pytest.raises(ScenarioError, match=r"^impedance.stiffness: expected a parameter the run uses, got one that "
                                            r"law \(52\) of the base scenario replaces \(vary switching.stiffness.min"):
        simulate_grid(replace(base, switching=base.switching + (StiffnessSwitching(0.0, 10.0),)),
                      {"impedance.stiffness": np.array([1.0])})
    full = simulate_grid(base, {k: v[:2] for k, v in values.items()}, record=True)  # all valid: no row copies
    for i in (0, 1):
        assert full[i].to_dict() == res[i].to_dict() and full.settling_time[i] == res.settling_time[i]


def test_a_grid_result_does_not_follow_the_callers_arrays() -> None:
    """The rows are the values at the call: a caller that reuses its array afterwards changes
    neither ``scenario(i)`` nor the runs ``result[i]`` and ``settling_times`` make again (they
    read the caller's array: another scenario than the one the summary is of)."""
    base = load_scenario(ROOT / "examples" / "paper_mass.toml")
    damping = np.array([10.0, 2000.0])
    res = simulate_grid(base, {"impedance.damping": damping})
    damping[:] = 500.0
    for i, d in enumerate((10.0, 2000.0)):
        traj = simulate(res.scenario(i))
        assert res.scenario(i).impedance.damping == d
        assert res[i].final.force == res.final_force[i] == traj.final.force
        assert res.settling_times(0.1)[i] == traj.settling_time(0.1)

def test_a_grid_of_invalid_rows_is_recorded_when_asked() -> None:
    """record=True keeps the (empty) event arrays even when no row is valid (they were None: the
    result said it was one "without its events recorded (record=True)")."""
    base = load_scenario(ROOT / "examples" / "fig09b_ffmax1200.toml")
    res = simulate_grid(base, {"environment.stiffness": np.array([-1.0, -2.0])}, record=True)
    assert all(s.startswith("invalid: environment.stiffness") for s in res.status)
    assert res.t.shape == (2, 1) and np.isnan(res.t).all() and (res.counts == 0).all()
    assert (res.kind == -1).all() and np.isnan(res.segment_t0).all()
    for i in (0, 1):  # the records of a row that is not a scenario: its error, as without record
        with pytest.raises(ScenarioError, match=r"^environment.stiffness: expected a finite number >= 0"):
            res.events(i)


# -- the command -------------------------------------------------------------------------------------
def test_sweep_command_writes_csv_and_heatmaps(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "out"
    assert impswitch("sweep", str(FF), "--vary", "switching.feedforward.max=1000:2000:11",
                     "--vary", "switching.feedforward.min=500:1300:5", "--out", str(out), "--quiet") == 0
    lines = (out / "sweep.csv").read_text().splitlines()
    assert lines[0] == ("switching_feedforward_max_N,switching_feedforward_min_N,first_peak_N,sliding_time_s,"
                        "settling_time_s,final_force_error,status")  # analysis.columns: the unit as suffix
    assert len(lines) == 1 + 55
    assert lines[1].startswith("1000.0,500.0,") and lines[1].endswith(",ok")
    rows = list(csv.reader(lines[1:]))
    assert sum(r[-1].startswith("invalid: switching.feedforward.min: expected a value <=") for r in rows) == 4
    assert all(r[2:6] == ["nan"] * 4 for r in rows if r[-1].startswith("invalid"))
    for metric in ("first_peak", "sliding_time", "settling_time", "final_force_error"):
        assert (out / f"{metric}.png").read_bytes().startswith(PNG)
    assert "55 parameter sets" in capsys.readouterr().out


def test_a_log_axis_sweeps_its_values(tmp_path: Path) -> None:
    """A log axis runs the geometric grid (the CSV's values) and plots it on a log scale."""
    out = tmp_path / "log"
    assert impswitch("sweep", str(MASS), "--vary", "environment.stiffness=1e4:1e6:3:log", "--metric", "first_peak",
                     "--out", str(out), "--quiet") == 0
    rows = list(csv.reader((out / "sweep.csv").read_text().splitlines()[1:]))
    assert [float(r[0]) for r in rows] == pytest.approx([1e4, 1e5, 1e6], rel=1e-14)
    assert (out / "first_peak.png").read_bytes().startswith(PNG)
    two = tmp_path / "two"
    assert impswitch("sweep", str(MASS), "--vary", "environment.stiffness=1e4:1e6:3:log",
                     "--vary", "switching.mass.max=20:40:2", "--metric", "first_peak",
                     "--out", str(two), "--quiet") == 0
    assert (two / "first_peak.png").read_bytes().startswith(PNG)


def test_one_axis_gives_line_plots(tmp_path: Path) -> None:
    assert impswitch("sweep", str(MASS), "--vary", "switching.mass.max=10:50:5", "--metric", "first_peak",
                     "--out", str(tmp_path), "--quiet") == 0
    assert (tmp_path / "first_peak.png").read_bytes().startswith(PNG)
    assert not (tmp_path / "sliding_time.png").exists()


@pytest.mark.parametrize("args,message", [
    (["--vary", "switching.feedforward.mx=1:2:3"], "did you mean 'switching.feedforward.max'"),
    (["--vary", "switching.stiffness.max=1:2:3"], "got 'switching.stiffness.max', a field the base scenario does "
                                                  "not have"),
    (["--vary", "impedance.mass=1:2:0"], "--vary: expected an integer NUM >= 1"),
    (["--vary", "environment.stiffness=0:1e6:3:log"], "--vary: expected START > 0 for a log grid"),
    (["--vary", "switching.feedforward.max=1_000:2000:3"], "--vary: expected a finite number for START in"),
    (["--vary", "impedance.mass=1:2:3", "--vary", "impedance.mass=1:2:3"], "--vary: expected distinct keys"),
    (["--vary", "impedance.mass=1:2:3", "--workers", "0"], "--workers: expected an integer >= 1, got 0"),
    (["--vary", "impedance.mass=1:2:3", "--metric", "peak"], "argument --metric: invalid choice: 'peak'"),
    (["--vary", "impedance.mass=1:2:3", "--workers", "2", "--dask", "tcp://127.0.0.1:1"], "not allowed with"),
    (["--vary", "impedance.mass=1:2:3", "--sectors", "6"], "--sectors: expected a multiple of 4"),
])
def test_bad_input_exits_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture, args: list[str],
                                         message: str) -> None:
    assert impswitch("sweep", str(FF), *args, "--out", str(tmp_path / "o")) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_unsupported_or_missing_base_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    sampled = tmp_path / "sampled.toml"
    sampled.write_text((ROOT / "examples" / "paper_mass.toml").read_text(encoding="utf-8").replace(
        "[simulation]", "[simulation]\nsample_rate = 10000.0\nrobot_mass = 10.0"), encoding="utf-8")
    assert impswitch("sweep", str(sampled), "--vary", "impedance.mass=1:2:3", "--out", str(tmp_path)) == 2
    assert "without simulation.sample_rate" in capsys.readouterr().err


def test_every_policy_and_the_stiffness_law_sweep(tmp_path: Path) -> None:
    """The sweep runs the features the old batch engine refused (the skip policy of Fig. 11)."""
    skip = ROOT / "examples" / "fig11_skip.toml"
    assert impswitch("sweep", str(skip), "--vary", "impedance.mass=5:15:3", "--out", str(tmp_path), "--quiet") == 0
    rows = (tmp_path / "sweep.csv").read_text(encoding="utf-8").splitlines()
    assert len(rows) == 4 and all(",ok," in r or r.endswith(",ok") or ",ok" in r for r in rows[1:])
    assert impswitch("sweep", str(tmp_path / "none.toml"), "--vary", "impedance.mass=1:2:3",
                     "--out", str(tmp_path)) == 2


def _csv(tmp_path: Path, name: str, *executor: str) -> bytes:
    out = tmp_path / name
    assert impswitch("sweep", str(FF), "--vary", "switching.feedforward.max=1000:2000:9",
                     "--vary", "switching.feedforward.min=600:1100:6", "--chunk-size", "7", "--quiet",
                     *executor, "--out", str(out)) == 0
    return (out / "sweep.csv").read_bytes()


def test_results_do_not_depend_on_the_executor(tmp_path: Path) -> None:
    serial = _csv(tmp_path, "serial")
    assert _csv(tmp_path, "workers", "--workers", "2") == serial


@pytest.mark.slow
def test_dask_cluster_gives_the_same_bytes(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    serial = _csv(tmp_path, "serial")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert _csv(tmp_path, "dask", "--dask", cluster.scheduler_address) == serial


def test_unreachable_dask_scheduler_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch) -> None:
    def refuse(*_args, **_kwargs):
        raise OSError("Timed out trying to connect to tcp://127.0.0.1:9")

    pytest.importorskip("distributed")
    monkeypatch.setattr("distributed.Client", refuse)
    assert impswitch("sweep", str(FF), "--vary", "impedance.mass=1:2:2", "--dask", "tcp://127.0.0.1:9",
                     "--out", str(tmp_path), "--quiet") == 2
    assert "--dask: expected a reachable dask scheduler, got 'tcp://127.0.0.1:9'" in capsys.readouterr().err


# -- certificates ---------------------------------------------------------------------------------------
def test_certificate_map_equals_search_pwq_point_by_point() -> None:
    """One compiled problem for the grid gives the alpha of a fresh search per point, within the
    bisection tolerance (rel_tol 1e-3 of the initial bracket)."""
    from proofs.certificates.issuers.search import build_problem, search_pwq

    base = load_scenario(MASS)
    m_min, m_max = [2.0, 5.0, 10.0], [10.0, 20.0, 50.0]
    alpha = certificate_map(base, m_min, m_max, sectors=8)
    for i, a in enumerate(m_min):
        for j, b in enumerate(m_max):
            sc = Scenario(base.impedance, base.environment, (MassSwitching(a, b),), base.duration)
            problem = build_problem(sc, sectors=8)
            ref = search_pwq(problem)
            assert ref.status == "certified"
            hi = 1.05 * half_cycle_rate(problem) / problem.worst_time_scale
            assert abs(alpha[i, j] - ref.alpha) <= 2e-3 * hi
    assert np.isnan(certificate_map(base, [20.0], [10.0], sectors=8)).all()  # m_min > m_max


def half_cycle_rate(problem) -> float:
    from proofs.certificates.issuers.search import exact_rate

    return exact_rate(problem)


def test_certified_rate_metric_is_alpha_times_the_time_scale() -> None:
    from proofs.certificates.issuers.certify import certify
    from proofs.certificates.issuers.search import build_problem, search_pwq

    base = load_scenario(MASS)
    rates = certified_rates([base, load_scenario(FF)], sectors=8)
    problem = build_problem(base, sectors=8)
    assert rates[0] == pytest.approx(search_pwq(problem).alpha * problem.worst_time_scale, rel=2e-3)
    ff = load_scenario(FF)  # law (56) alone: the rate toward the band, of the constant mass M_d
    assert rates[1] == pytest.approx(certify(ff, sectors=8).document["rate_to_band"]["alpha"], rel=2e-3)
    res = sweep(base, [Axis("switching.mass.max", 20.0, 20.0, 1)], metrics=("certified_rate",), sectors=8,
                progress=False)
    assert res.column("certified_rate")[0] == rates[0]


def test_certified_rates_do_not_depend_on_the_executor(tmp_path: Path) -> None:
    """Each process compiles its own problem; the solves, hence the bytes, are the same."""
    args = ("sweep", str(MASS), "--vary", "switching.mass.min=5:10:2", "--vary", "switching.mass.max=20:30:2",
            "--metric", "certified_rate", "--metric", "first_peak", "--sectors", "8", "--chunk-size", "2", "--quiet")
    assert impswitch(*args, "--out", str(tmp_path / "a")) == 0
    assert impswitch(*args, "--workers", "2", "--out", str(tmp_path / "b")) == 0
    a, b = (tmp_path / "a" / "sweep.csv").read_bytes(), (tmp_path / "b" / "sweep.csv").read_bytes()
    assert a == b
    rates = [float(r[2]) for r in csv.reader(a.decode().splitlines()[1:])]
    assert all(r > 0 for r in rates)


def test_certificate_map_compiles_one_problem() -> None:
    """Every point of a map reuses the compiled problem of its sector count (Parameters)."""
    from analysis.sweep import certificate_map
    from hybrid import Environment, Impedance, Scenario
    from proofs.certificates.issuers.search import compiled_problem

    base = Scenario(Impedance(10.0, 10.0, 0.0, 1000.0), Environment(1.0e5, 10.0, 0.0), (), 0.5)
    from analysis import sweep

    compiled_problem.cache_clear()
    sweep._SOLVERS.clear()  # the per-problem memo of earlier tests
    grid = certificate_map(base, [5.0, 10.0], [20.0, 40.0], sectors=8)
    assert grid.shape == (2, 2) and (grid > 0).all()
    info = compiled_problem.cache_info()
    assert info.misses == 1 and info.hits >= 3


def test_heatmap_titles_name_the_metric_with_its_unit_and_the_base(tmp_path: Path, monkeypatch) -> None:
    """Each heatmap's title is its metric with the unit and the base scenario as the command was given it
    (a file by its name, an example as example:NAME), and the value of a further axis."""
    import matplotlib.axes

    titles: list[str] = []
    original = matplotlib.axes.Axes.set_title
    monkeypatch.setattr(matplotlib.axes.Axes, "set_title",
                        lambda self, label, *a, **k: (titles.append(label), original(self, label, *a, **k))[1])
    assert impswitch("sweep", str(FF), "--vary", "switching.feedforward.max=1100:1300:3",
                     "--vary", "switching.feedforward.min=900:1000:2", "--vary", "environment.damping=10:20:2",
                     "--metric", "first_peak", "--metric", "sliding_time", "--out", str(tmp_path / "a"),
                     "--quiet") == 0
    assert titles == ["first_peak [N], base scenario fig09b_ffmax1200.toml at environment.damping = 10 N s/m",
                      "sliding_time [s], base scenario fig09b_ffmax1200.toml at environment.damping = 10 N s/m"]
    titles.clear()
    assert impswitch("sweep", "example:paper_mass", "--vary", "switching.mass.max=20:30:2", "--metric",
                     "final_force_error", "--out", str(tmp_path / "b"), "--quiet") == 0
    assert titles == ["final_force_error [1], base scenario example:paper_mass"]
    res = sweep(load_scenario(MASS), [Axis("switching.mass.max", 20.0, 30.0, 2)], metrics=["first_peak"],
                progress=False)
    assert res.title("first_peak") == "first_peak [N], base scenario (unnamed)"


def test_certified_rate_shows_its_cost_in_a_bar_with_an_eta(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                            monkeypatch) -> None:
    """certified_rate costs an LMI search a point: the bar says so, advances point by point within a
    chunk (here one chunk of 3 points) and shows the time left."""
    monkeypatch.setattr("analysis.progress.DELAY", 0.0)
    assert impswitch("sweep", str(MASS), "--vary", "switching.mass.max=15:25:3", "--metric", "certified_rate",
                     "--sectors", "8", "--chunk-size", "1024", "--out", str(tmp_path)) == 0
    err = capsys.readouterr().err
    assert "certified_rate: an LMI search a point, about 0.2 s each" in err
    assert re.search(r"\b1/3 \[", err) and re.search(r"\b3/3 \[", err), err  # inside the one chunk
    assert re.search(r"<\d\d:\d\d", err)  # tqdm's time left
    capsys.readouterr()
    assert impswitch("sweep", str(MASS), "--vary", "switching.mass.max=15:25:3", "--metric", "first_peak",
                     "--out", str(tmp_path / "q"), "--quiet") == 0
    assert capsys.readouterr().err == ""


def test_certified_rate_names_its_sectors_and_why_certify_gives_more(tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture) -> None:
    """The same scenario gives a lower certified rate in a sweep (16 sectors) than from ``certify`` (40):
    the note says the sector count, and the sweep's rate is certify's at the same sector count."""
    import json

    from analysis.cli import main

    assert impswitch("sweep", "example:paper_mass", "--vary", "switching.mass.max=20:20:1", "--metric",
                     "certified_rate", "--out", str(tmp_path / "s"), "--quiet") == 0
    out = capsys.readouterr().out
    row = next(csv.DictReader((tmp_path / "s" / "sweep.csv").read_text().splitlines()))
    assert "16 sectors" in row["certified_rate_note"], row
    swept = float(row["certified_rate_per_s"])
    assert ("certified_rate: certificates of 16 sectors (--sectors); impswitch certify uses 40 by default, "
            "and more sectors certify a higher rate (closer to the exact one): so certify's rate of the same scenario "
            "is higher") in out
    rates = {}
    for sectors in (16, 40):
        assert main(["certify", "example:paper_mass", "--sectors", str(sectors), "--json",
                     str(tmp_path / f"c{sectors}.json")]) == 0
        rates[sectors] = json.loads((tmp_path / f"c{sectors}.json").read_text())["alpha"]
    capsys.readouterr()
    # the sweep's compiled problem and certify's own search agree to the bisection's last digits
    assert swept == pytest.approx(rates[16], rel=1e-9) and rates[40] > 1.01 * swept, (swept, rates)


def test_a_bar_of_costly_steps_redraws_at_every_step() -> None:
    """``progress_bar(every_step=True)`` (certified_rate: an LMI search a point) draws each step even when
    steps come faster than tqdm's 0.1 s refresh; the default bar skips them (why the sweep asks for it)."""
    import io

    from analysis.progress import progress_bar

    def drawn(every_step: bool) -> str:
        out = io.StringIO()
        with progress_bar(3, "sweep", unit="points", stream=out, delay=0.0, every_step=every_step) as bar:
            for _ in range(3):
                bar.update(1)
        return out.getvalue()

    assert all(f"{k}/3 [" in drawn(True) for k in (1, 2, 3))
    assert "1/3 [" not in drawn(False)
