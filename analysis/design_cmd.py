"""``impswitch design``: impedance parameters by the rules of section 2.4 (:mod:`analysis.design`).

Wiring (done in :mod:`analysis.cli`)::

    from .design_cmd import add_design_parser
    add_design_parser(sub)

``analysis.cli`` is imported lazily inside the functions, so this module can be imported
by ``analysis.cli`` itself without an import cycle.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hybrid.errors import ScenarioError

if TYPE_CHECKING:
    from .design import Design, ModeAnalysis, StepResponse
from .outputs import add_overwrite_option

__all__ = ["add_design_parser", "run_design", "format_design"]

# argument names of select_parameters / Design.to_scenario -> command-line options
_OPTIONS = {"force_ref": "--force-ref", "velocity_ref": "--velocity", "env_stiffness": "--env-stiffness",
            "env_damping": "--env-damping", "safety_factor": "--safety-factor", "min_mass": "--min-mass"}


def add_design_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``design`` subcommand to ``subparsers``.

    ``impswitch design --force-ref F --velocity V [--env-stiffness K] [--env-damping B]
    [--safety-factor S] [--min-mass M] [--json OUT|-] [--scenario OUT.toml|-]``

    Parameters
    ----------
    subparsers
        The object returned by ``ArgumentParser.add_subparsers``.

    Returns
    -------
    argparse.ArgumentParser
        The new subparser (its ``func`` default is :func:`run_design`).
    """
    p = subparsers.add_parser(
        "design",
        help="impedance parameters by the rules of section 2.4 (ff, K_d = 0, B_d by eq. 24, M_d by eq. 25), "
        "with the linear analysis of free motion and contact; optionally a scenario TOML of the full task",
    )
    p.add_argument("--force-ref", type=float, metavar="F", help="force reference F_ref > 0 [N] (required)")
    p.add_argument("--force", type=float, dest="force_deprecated", metavar="F",
                   help="deprecated spelling of --force-ref (elsewhere --force means --overwrite; it will here too)")
    p.add_argument("--velocity", type=float, required=True, metavar="V",
                   help="approach speed v_ref > 0 [m/s] (B_d = F_ref / v_ref, eq. 24)")
    p.add_argument("--env-stiffness", type=float, metavar="K",
                   help="environment stiffness K_e > 0 [N/m]; without it --min-mass is required")
    p.add_argument("--env-damping", type=float, default=0.0, metavar="B",
                   help="environment damping B_e >= 0 [N s/m] (default 0, the conservative value)")
    p.add_argument("--safety-factor", type=float, default=2.0, metavar="S",
                   help="M_d = M_crit / S with S > 1 (default 2), M_crit = (B_d + B_e)^2 / (4 K_e) (eq. 25)")
    p.add_argument("--min-mass", type=float, metavar="M",
                   help="smallest admissible M_d > 0 [kg]: M_d when K_e is unknown, a lower bound otherwise")
    p.add_argument("--json", metavar="OUT", help="write the design as JSON to OUT ('-' for stdout)")
    p.add_argument("--scenario", metavar="OUT.toml",
                   help="write the scenario of the full task (approach, impact, force regulation) to OUT.toml "
                   "('-' for stdout); needs --env-stiffness")
    add_overwrite_option(p, force_alias=False, help="replace an existing file that is not an unchanged earlier "
                         "output of this command, or a symbolic link")
    p.set_defaults(func=run_design)
    return p


def _usage(err: ScenarioError) -> Exception:
    """The error with the argument names replaced by the command-line options."""
    from .errors import UsageError

    text = str(err)
    for name, option in _OPTIONS.items():
        text = re.sub(rf"\b{name}\b", option, text)
    return UsageError(text)


def _complex(p: complex) -> str:
    return f"{p.real:.6g}" if p.imag == 0.0 else f"{p.real:.6g} {'+-'[p.imag < 0]} {abs(p.imag):.6g}j"


def _response_line(label: str, r: StepResponse) -> str:
    peak = "no overshoot" if r.peak_time is None else f"overshoot {r.overshoot:.4g} % (peak {r.peak:.6g} {r.unit} " \
        f"at {r.peak_time:.4g} s)"
    return (f"  {label}: final {r.final_value:.6g} {r.unit} (ratio {r.steady_state_ratio:.6g}), {peak}, "
            f"settling (2 %) {r.settling_time:.4g} s, rise {r.rise_time:.4g} s")


def _mode_lines(m: ModeAnalysis) -> list[str]:
    zeta = "inf (K = 0)" if m.damping_ratio == float("inf") else f"{m.damping_ratio:.6g}"
    lines = [
        f"{m.phase.value}, eq. {m.equation}: {m.mass:.6g} s^2 + {m.damping:.6g} s + {m.stiffness:.6g}",
        f"  poles: {', '.join(_complex(p) for p in m.poles)}  ({m.regime.value}, discriminant (18) "
        f"{m.discriminant:.6g})",
        f"  damping ratio {zeta}, natural frequency {m.natural_frequency:.6g} rad/s, time constants "
        + ", ".join(f"{t:.4g} s" for t in m.time_constants),
        _response_line("step of ff from rest" if m.impact is None else "force, step of ff from rest at x_e", m.step),
    ]
    if m.impact is not None:
        lines.append(_response_line(f"force, impact at {m.impact.initial_velocity:.6g} m/s", m.impact))
    return lines


def format_design(design: Design) -> str:
    """A short human-readable table: the parameters, their rules and the analysis of each mode."""
    d = design
    if d.critical_mass is not None:
        mass_rule = (f"M_crit / S = {d.critical_mass:.6g} / {d.safety_factor:.6g}, M_crit = (B_d + B_e)^2 / (4 K_e) "
                     "(eq. 25: overdamped below M_crit)")
    else:
        mass_rule = "min_mass (K_e unknown: as small as allowed; the contact is not analysed)"
    lines = [
        f"{'ff':4} = {d.feedforward:12.6g} N      F_ref (eq. 21 with K_d = 0)",
        f"{'K_d':4} = {d.stiffness:12.6g} N/m    velocity control in free motion (eq. 23)",
        f"{'B_d':4} = {d.damping:12.6g} N s/m  F_ref / v_ref (eq. 24)",
        f"{'M_d':4} = {d.mass:12.6g} kg     {mass_rule}",
        "",
        *_mode_lines(d.free),
    ]
    if d.contact is not None:
        lines += ["", *_mode_lines(d.contact)]
    return "\n".join(lines)


def run_design(args: argparse.Namespace) -> int:
    """Choose the parameters, print the table, write the JSON and the scenario TOML.

    Returns
    -------
    int
        0.

    Raises
    ------
    analysis.cli.UsageError
        On invalid input (one line naming the option), ``--scenario`` without ``--env-stiffness``,
        both outputs on stdout.
    analysis.errors.OutputError
        For an output path in a missing directory, an existing file that is not an unchanged earlier
        output of ``design`` or a symbolic link (unless ``--overwrite``), or both outputs at one path.
    """
    from .errors import UsageError
    from .outputs import file_outputs, write_json

    if args.force_deprecated is not None:
        if args.force_ref is not None:
            raise UsageError("--force: expected only --force-ref (--force is its deprecated spelling), got both")
        print("impswitch: warning: design --force is deprecated, use --force-ref (in every other command --force "
              "means --overwrite, and it will here too)", file=sys.stderr)
        args.force_ref = args.force_deprecated
    if args.force_ref is None:
        raise UsageError("--force-ref: expected the force reference F_ref > 0 [N], got nothing")
    if args.json == "-" and args.scenario == "-":
        raise UsageError("--scenario: expected a file when --json writes to stdout, got '-'")
    outs = file_outputs("design", args, ("--json", args.json), ("--scenario", args.scenario))
    if args.scenario is not None and args.env_stiffness is None:
        raise UsageError("--env-stiffness: expected a value to write --scenario (the run needs K_e), got nothing")
    try:
        from .design import select_parameters  # here: building the CLI parser must not import python-control

        design = select_parameters(args.force_ref, args.velocity, env_stiffness=args.env_stiffness,
                                   env_damping=args.env_damping, safety_factor=args.safety_factor,
                                   min_mass=args.min_mass)
        toml = None if args.scenario is None else design.to_toml()
    except ScenarioError as err:
        raise _usage(err) from err
    quiet = "-" in (args.json, args.scenario)
    if not quiet:
        print(format_design(design))
    with outs:  # written next to each target, moved into place when every target may be replaced
        if args.json:
            write_json(design.to_dict(), outs.target("--json"))
        if toml is not None:
            if args.scenario == "-":
                sys.stdout.write(toml)
            else:
                Path(outs.target("--scenario")).write_text(toml, encoding="utf-8")
    if toml is not None and args.scenario != "-" and not quiet:
        print(f"\nwrote {args.scenario} (run it with `impswitch simulate {args.scenario}`)")
    return 0
