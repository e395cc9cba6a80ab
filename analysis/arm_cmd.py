"""``impswitch arm``: the contact task on a robot arm under eq. (14), with its two checks.

Wiring (to be done in :mod:`analysis.cli`)::

    from .arm_cmd import add_arm_parser
    add_arm_parser(sub)

The scenario is a TOML file (or ``example:NAME``) with the tables of :func:`hybrid.load_scenario`
plus a ``[robot]`` table, read by :func:`hybrid.arm.arm_task_from_dict`::

    [robot]
    name = "planar2"              # planar2 | panda | ur5 (or --robot)
    q0 = [0.2, 1.4]               # initial configuration [rad]
    normal = [0.0, 0.0, -1.0]     # plane normal, pointing into the environment
    point = [0.48, 0.0, -0.5]     # optional: a point of the plane
    [robot.tangential]            # optional: mass, damping, stiffness of the tangential hold
    [robot.nullspace]             # optional: stiffness, damping of the posture term (redundant arms)

or, for one's own robot, ``urdf = "my_arm.urdf"`` (relative to the scenario file), ``frame``
(the end-effector link), ``q0`` (both required), ``task_axes`` and ``locked`` (optional), with
``name`` a label: ``examples/template_own_robot.toml``.

Exit codes: 0 both checks passed; 1 a check failed (decoupling beyond 1e-6, MuJoCo beyond its
tolerance) or the run could not finish (singular configuration); 2 bad input, or the ``robot``
extra is not installed; 3 the end effector never reached the surface, so the contact phase was not
checked (a check that did not happen is not a pass). ``analysis.cli`` is imported lazily, so
this module can be imported by ``analysis.cli`` itself without an import cycle.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .outputs import add_overwrite_option

__all__ = ["add_arm_parser", "run_arm", "format_arm", "document", "plot_arm"]


def add_arm_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``arm`` subcommand to ``subparsers``.

    ``impswitch arm SCENARIO.toml [--robot planar2|ur5|panda] [--json OUT|-] [--plot OUT.png]
    [--mujoco] [--timestep DT] [--overwrite]``

    Parameters
    ----------
    subparsers
        The object returned by ``ArgumentParser.add_subparsers``.

    Returns
    -------
    argparse.ArgumentParser
        The new subparser (its ``func`` default is :func:`run_arm`).
    """
    p = subparsers.add_parser(
        "arm",
        help="the contact task on a robot arm (Pinocchio) under eq. (14): decoupling check against the "
        "1-DOF model, optionally the same task in MuJoCo; exit 1 when a check fails",
    )
    p.add_argument("scenario", help="scenario TOML file with a [robot] table, or example:NAME")
    p.add_argument("--robot", choices=("planar2", "ur5", "panda"),
                   help="the robot (default: the scenario's robot.name; both given must agree)")
    p.add_argument("--json", metavar="OUT", help="write the JSON result to OUT ('-' for stdout)")
    p.add_argument("--plot", metavar="OUT.png", help="write a figure (.png, .svg or .pdf, by the extension)")
    p.add_argument("--mujoco", action="store_true", help="also run the task in MuJoCo and compare (check 2)")
    p.add_argument("--timestep", type=float, default=1.0e-5, metavar="DT",
                   help="MuJoCo time step [s] (default 1e-5)")
    add_overwrite_option(p)
    p.set_defaults(func=run_arm)
    return p


def _task(arg: str, robot: str | None) -> Any:
    from hybrid.arm import load_arm_task

    return load_arm_task(arg, robot=robot)  # a file or example:NAME


def run_arm(args: argparse.Namespace) -> int:
    """Simulate the arm, check it against :func:`hybrid.simulate` (and MuJoCo), print and write.

    Returns
    -------
    int
        0 when every check passed, 1 when one failed, 3 when the surface was never reached.

    Raises
    ------
    analysis.cli.UsageError
        For a non-positive ``--timestep`` or a missing ``robot`` extra.
    analysis.errors.OutputError
        For bad output paths (an existing file that is not an unchanged earlier output of ``arm``,
        a symbolic link: refused unless ``--overwrite``; the scenario itself: always refused).
    """
    from .errors import UsageError
    from .outputs import file_outputs, write_json

    outs = file_outputs("arm", args, ("--json", args.json), ("--plot", args.plot), inputs=[args.scenario])
    if not args.timestep > 0.0:
        raise UsageError(f"--timestep: expected a number > 0, got {args.timestep}")
    try:
        from hybrid.arm import MujocoSettings, run_checks

        task = _task(args.scenario, args.robot)
        result = run_checks(task, mujoco=MujocoSettings(timestep=args.timestep) if args.mujoco else None)
    except ImportError as err:
        raise UsageError(str(err)) from err
    from hybrid.records import EventKind

    arm = result["arm"]  # in contact from the start (at rest on the plane) or a contact event
    if "sampled_decoupling" in result:
        touched = arm.touched
    else:
        touched = bool(arm.segments and arm.segments[0].mode.contact) or any(
            e.kind is EventKind.CONTACT for e in arm.events)
    if args.json != "-":
        print(format_arm(result))
        if not touched:
            duration = result["arm"].task.scenario.duration
            print(f"cannot decide: the end effector never reached the surface in {duration:g} s "
                  "(no contact event): the checks compared free motion only, so the contact phase was not checked")
    with outs:  # written next to each target, moved into place when every target may be replaced
        if args.json:
            write_json(document(result), outs.target("--json"))
        if args.plot:
            plot_arm(result, outs.target("--plot"))
    if "model_error" in result:  # the plant is not the controller's model: nothing to check it against
        if args.json != "-":
            print("cannot decide: with robot.model_error the plant is not the controller's model, so the "
                  "comparisons with the nominal 1-DOF loop measure the error's effect and decide nothing")
        return 3
    check = result.get("decoupling") or result["sampled_decoupling"]
    ok = check.passed and ("mujoco_comparison" not in result or result["mujoco_comparison"].passed)
    if not ok:
        return 1
    return 0 if touched else 3  # a check that did not happen is not a pass


def document(result: dict[str, Any]) -> dict[str, Any]:
    """The JSON document of ``impswitch arm``."""
    arm = result["arm"]
    doc = arm.to_dict()
    if "model_error" in result:
        err = arm.task.model_error
        doc["model_error"] = {"payload": err.payload, "offset": list(err.offset), "inertia_scale": err.inertia_scale,
                              **result["model_error"].to_dict()}
    if "sampled_decoupling" in result:
        doc["sampled_decoupling"] = result["sampled_decoupling"].to_dict()
    else:
        doc["tangential_deviation"] = result["decoupling"].tangential_deviation
        doc["decoupling"] = result["decoupling"].to_dict()
    if "mujoco" in result:
        run = result["mujoco"]
        doc["mujoco"] = {
            "settings": {"timestep": run.settings.timestep, "impedance": run.settings.impedance,
                         "radius": run.settings.radius, "integrator": run.settings.integrator},
            "comparison": result["mujoco_comparison"].to_dict(),
            "inertia_mismatch": run.inertia_mismatch, "bias_mismatch": run.bias_mismatch,
            "force_law_error": run.force_law_error, "solref_calibration": run.calibration,
            "tangential_deviation": run.tangential_deviation, "switches": len(run.switch_times),
            "time_per_simulated_second": run.time_per_simulated_second,
        }
    return doc


def format_arm(result: dict[str, Any]) -> str:
    """A short text summary of the run and its checks."""
    if "sampled_decoupling" in result:
        return _format_sampled(result) + _model_error_line(result)
    arm, dec = result["arm"], result["decoupling"]
    lines = [f"robot {arm.task.robot_name}: {len(arm.events)} events, {len(arm.peaks)} force peaks"
             + (f" (first {arm.peaks[0].force:.6g} N at {arm.peaks[0].t * 1e3:.4f} ms)" if arm.peaks else ""),
             f"final force {arm.final.force:.6g} N"
             + ("" if arm.sliding is None else f"; sliding from {arm.sliding.t * 1e3:.4f} ms"),
             f"decoupling vs the 1-DOF model: position {dec.position_error:.2e}, velocity {dec.velocity_error:.2e}, "
             f"event times {dec.event_time_error:.2e}, peaks {dec.peak_force_error:.2e} (relative; tolerance "
             f"{dec.tolerance:g}), events {'match' if dec.events_matched else 'DIFFER'} "
             f"({dec.events_arm} vs {dec.events_reference}"
             + (f"; {dec.events_beyond_resolution} below the resolution not compared" if dec.events_beyond_resolution
                else "") + f"): {_verdict(result, dec.passed)}",
             f"tangential deviation {dec.tangential_deviation:.2e} m; "
             f"{arm.time_per_simulated_second:.3g} s per simulated second"]
    lines += _mujoco_line(result)
    return "\n".join(lines) + _model_error_line(result)


def _verdict(result: dict[str, Any], passed: bool) -> str:
    """``passed`` or ``FAILED``; with a model error, not a check (the plant is not the nominal model)."""
    if "model_error" in result:
        return "not a check (model error: the difference is its effect)"
    return "passed" if passed else "FAILED"


def _model_error_line(result: dict[str, Any]) -> str:
    """The model error's line of the summary (empty without ``robot.model_error``)."""
    if "model_error" not in result:
        return ""
    rep, err = result["model_error"], result["arm"].task.model_error
    return (f"\nmodel error (payload {err.payload:g} kg, inertia scale {err.inertia_scale:g}; the controller keeps "
            f"the nominal model): gamma = lambda_hat/lambda {rep.gamma.min():.4g} to {rep.gamma.max():.4g}, normal "
            f"gain (Lambda^-1 Lambda_hat)_nn {rep.normal_gain.min():.4g} to {rep.normal_gain.max():.4g}, off-axis "
            f"coupling up to {rep.coupling.max():.3g}")


def _mujoco_line(result: dict[str, Any]) -> list[str]:
    """The MuJoCo line of the summary (none without ``--mujoco``)."""
    lines = []
    if "mujoco" in result:
        run, cmp = result["mujoco"], result["mujoco_comparison"]
        onset = "no sliding" if cmp.sliding_onset_reference is None and cmp.sliding_onset_mujoco is None else (
            f"sliding onset {_ms(cmp.sliding_onset_mujoco)} vs {_ms(cmp.sliding_onset_reference)} ms")
        lines.append(f"MuJoCo (dt = {run.settings.timestep:g} s): peak forces within {cmp.peak_error:.2e} "
                     f"(tolerance {cmp.peak_tolerance:g}), {onset}: {'passed' if cmp.passed else 'FAILED'}; "
                     f"{run.time_per_simulated_second:.3g} s per simulated second")
    return lines


def _format_sampled(result: dict[str, Any]) -> str:
    """The summary of a sampled run (``simulation.sample_rate``) and its comparison with the 1-DOF loop."""
    arm, ref, rep = result["arm"], result["reference"], result["sampled_decoupling"]
    sc = arm.task.scenario
    noise = "" if sc.noise is None else f", accelerometer noise {sc.noise.rms:.3g} m/s^2 r.m.s."
    first = (f" (first {arm.peaks[0].force:.6g} N at {arm.peaks[0].t * 1e3:.4f} ms)" if arm.peaks else "")
    ref_first = (f"{ref.peaks[0].force:.6g} N at {ref.peaks[0].t * 1e3:.4f} ms" if ref.peaks else "no peak")
    return "\n".join([
        f"robot {arm.task.robot_name}: controller of eq. (14) at {sc.sampling.rate:g} Hz, torque held between "
        f"samples{noise}; lambda(q) along the normal {arm.task_masses.min():.6g} to {arm.task_masses.max():.6g} kg",
        f"{len(arm.changes)} contact changes, {len(arm.peaks)} force peaks{first}; final force {arm.final.force:.6g} N",
        f"1-DOF sampled loop (robot_mass = lambda(q0) = {sc.sampling.robot_mass:.6g} kg): first peak {ref_first}; "
        f"first peak {rep.first_peak_force_error:.2e}, forces at the samples {rep.force_error:.2e} (relative; "
        f"tolerance {rep.tolerance:.3g}, the spread of lambda), settling {rep.settling_error * 1e3:.3g} ms: "
        f"{_verdict(result, rep.passed)}",
        f"{arm.wall_time / sc.duration:.3g} s per simulated second"] + _mujoco_line(result))


def _ms(t: float | None) -> str:
    return "-" if t is None else f"{t * 1e3:.4f}"


def plot_arm(result: dict[str, Any], path: str | Path, *, points: int = 1500) -> Path:
    """Normal position and force of the arm, the 1-DOF model (and MuJoCo), tangential deviation; PNG, SVG
    or PDF by the extension of ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    arm, ref = result["arm"], result["reference"]
    t = np.linspace(0.0, arm.task.scenario.duration, points)
    a, r = arm.sample(t), ref.sample(t)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
    run = result.get("mujoco")
    for ax, key, unit, scale in ((axes[0], "position", "mm", 1e3), (axes[1], "force", "N", 1.0)):
        ax.plot(t * 1e3, r[key] * scale, lw=2.5, color="0.75", label="1-DOF sampled loop (hybrid.simulate_sampled)"
                if "sampled_decoupling" in result else "1-DOF model (hybrid.simulate)")
        ax.plot(t * 1e3, a[key] * scale, lw=1.0, label=f"{arm.task.robot_name} (eq. 14)")
        if run is not None:
            ax.plot(run.t * 1e3, getattr(run, key) * scale, lw=0.8, ls="--", label="MuJoCo")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel(f"normal {key} [{unit}]")
        ax.legend(fontsize=8)
    ax = axes[2]
    if "tangential" not in a:  # the sampled run: the controller's mass at the samples instead
        ax.step(arm.sample_times * 1e3, arm.masses, where="post", lw=1.0)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("M_k [kg] (law (39) at the samples)")
        from .outputs import save_figure

        try:
            return save_figure(fig, path)
        finally:
            plt.close(fig)
    dev = np.linalg.norm(a["tangential"], axis=1) if a["tangential"].size else np.zeros_like(t)
    ax.semilogy(t * 1e3, np.maximum(dev, 1e-18), lw=1.0)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("tangential deviation [m]")
    from .outputs import save_figure

    try:
        return save_figure(fig, path)  # png, svg or pdf by the extension of the name as given
    finally:
        plt.close(fig)
