"""``impswitch``: the command line. The only module that knows argv, output files and exit codes.

Exit codes, for every command: 0 the check passed; 1 the check failed (a sliding regime, not
certified, not verified); 2 bad input (one line on stderr naming the field, no traceback);
3 could not decide (the run failed, the solver failed, or the question is out of scope).

Each command imports what it needs when it runs: ``impswitch verify`` never imports scipy,
sympy, cvxpy or matplotlib.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from hybrid.errors import EventLimitError, HybridModelError, ScenarioError, one_line

from .errors import OutputError, UsageError
from .outputs import file_outputs, write_json

if TYPE_CHECKING:
    from hybrid import EnvironmentBox, Scenario

__all__ = ["main", "EXIT_OK", "EXIT_CHECK_FAILED", "EXIT_BAD_INPUT", "EXIT_UNDECIDED"]

EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT, EXIT_UNDECIDED = 0, 1, 2, 3
MAX_CERTIFICATE_BYTES = 32 << 20  # a 128-sector certificate is well under 1 MiB


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage block, no second "impswitch:" prefix
        command = self.prog.removeprefix("impswitch").strip()
        raise UsageError(f"{command}: {message}" if command else message)

    def _check_value(self, action: argparse.Action, value: Any) -> None:  # a mistyped command: as keys are
        if isinstance(action, argparse._SubParsersAction) and value not in action.choices:
            import difflib

            close = difflib.get_close_matches(value, list(action.choices), n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise argparse.ArgumentError(None, f"command: expected one of {', '.join(action.choices)}, "
                                         f"got '{value}'{hint}")
        super()._check_value(action, value)


def _scenario(arg: str) -> Scenario:
    """A scenario file, or ``example:NAME``."""
    from hybrid.scenario import load_scenario

    return load_scenario(arg)


def _scenario_box(arg: str) -> tuple[Scenario, EnvironmentBox]:
    """A scenario whose environment may be intervals (certify, verify), or ``example:NAME``."""
    from hybrid.scenario import load_scenario_box

    return load_scenario_box(arg)


def _add_overwrite(p: argparse.ArgumentParser, *, force_alias: bool = True) -> None:
    """``--overwrite`` (and ``--force``): :func:`analysis.outputs.add_overwrite_option`."""
    from .outputs import add_overwrite_option

    add_overwrite_option(p, force_alias=force_alias)


def _say_compiling(kernel: object) -> None:
    """The note on stderr just before a command compiles its first kernel (one numba's cache does
    not hold, called once the interpreted budget of :mod:`hybrid.jit` is spent): the compile time
    of the kernel's entry point."""
    from hybrid.warmup import compile_message, entry_of

    print(compile_message(entry_of(kernel)), file=sys.stderr, flush=True)


def _add_quiet(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", action="store_true", help="no note on stderr when the engine is compiled")


def _cmd_simulate(args: argparse.Namespace) -> int:
    outs = file_outputs("simulate", args, ("--json", args.json), ("--plot", args.plot), inputs=[args.scenario])
    from hybrid.simulate import simulate

    from .tables import summary

    scenario = _scenario(args.scenario)
    traj = simulate(scenario)
    if args.json != "-":
        print(summary(traj))
    with outs:  # written next to each target, moved into place when every target may be replaced
        if args.json:
            write_json(traj.to_dict(), outs.target("--json"))
        if args.plot:
            from .plotting import plot_trajectory

            plot_trajectory(traj, outs.target("--plot"))
    return EXIT_OK


def _cmd_sliding(args: argparse.Namespace) -> int:
    from hybrid.simulate import simulate

    from .tables import sliding_table, summary

    outs = file_outputs("sliding", args, ("--json", args.json), inputs=[args.scenario])
    scenario = _scenario(args.scenario)
    traj = simulate(scenario)
    if args.json != "-":
        if scenario.stiffness_law:
            print("note: law (52) needs K_e and is analysis only: a real controller cannot run it")
        print(sliding_table(traj))
        disagree = [e for e in traj.events if e.predicted_sliding is not None
                    and e.predicted_sliding != e.filippov_sliding]
        if disagree:
            print(f"analytic and Filippov verdicts DISAGREE at {len(disagree)} instants")
        else:
            print("analytic and Filippov verdicts agree at every instant")
        print(summary(traj))
    with outs:
        if args.json:
            write_json(traj.to_dict(), outs.target("--json"))
    return EXIT_CHECK_FAILED if traj.sliding is not None else EXIT_OK


def _cmd_certify(args: argparse.Namespace) -> int:
    outs = file_outputs("certify", args, ("--json", args.json), ("--plot", args.plot), inputs=[args.scenario])
    _executor_args(args)
    from proofs.certificates.checkers.exact import DEFAULT_SECTORS, MAX_SECTORS

    args.sectors = DEFAULT_SECTORS if args.sectors is None else args.sectors
    if args.sectors < 4 or args.sectors % 4 or args.sectors > MAX_SECTORS:
        raise UsageError(f"--sectors: expected a multiple of 4 from 4 to {MAX_SECTORS} (what impswitch verify "
                         f"re-checks), got {args.sectors}")
    if _is_arm_file(args.scenario):
        return _certify_arm(args, outs)
    scenario, box = _scenario_box(args.scenario)

    if args.find_sample_rate:
        return _find_sample_rate(args, outs, scenario, box)
    cert = _certify_box_aware(args, scenario, box)
    if args.json != "-":
        print(cert.summary)
    with outs:
        if args.json:
            write_json(cert.document, outs.target("--json"))
        if args.plot:
            _plot_certificate(args, cert, outs.target("--plot"))
    return cert.exit_code


def _is_arm_file(arg: str) -> bool:
    """Whether the scenario file (or example) ``arg`` is an arm's: it has a ``[robot]`` table."""
    from hybrid.scenario import read_toml, scenario_source

    return "robot" in read_toml(scenario_source(arg))


def _certify_arm(args: argparse.Namespace, outs: Any) -> int:
    """``certify ARM.toml``: the contact-axis certificate of an arm (:func:`proofs.certify_arm`)."""
    for flag, given in (("--find-sample-rate", args.find_sample_rate), ("--plot", args.plot),
                        ("--workers", args.workers), ("--dask", args.dask)):
        if given:
            raise UsageError(f"{flag}: expected a 1-DOF scenario, got an arm scenario (a [robot] table): its "
                             "certificate is the contact axis' over the posture region")
    from proofs.certificates.issuers.arm import certify_arm

    try:
        cert = certify_arm(args.scenario, sectors=args.sectors)
    except ImportError as err:  # as `impswitch arm`: the robot extra is missing (exit 2)
        raise UsageError(str(err)) from err
    if args.json != "-":
        print(cert.summary)
    with outs:
        if args.json:
            write_json(cert.document, outs.target("--json"))
    return cert.exit_code


def _executor_args(args: argparse.Namespace) -> None:
    """Validate ``--workers`` / ``--dask`` as ``sweep`` does (exit 2 naming the option)."""
    from .sweep import check_executor

    try:
        check_executor(args.workers, args.dask)
    except ValueError as err:
        raise UsageError(str(err)) from err


def _certify_box_aware(args: argparse.Namespace, scenario: Any, box: Any) -> Any:
    """``certify`` with the cells of a sampled box run by ``--workers N`` / ``--dask ADDRESS``."""
    from proofs.certificates.checkers.scope import SAMPLED_PIECEWISE_QUADRATIC_BOX, certificate_scope
    from proofs.certificates.issuers.certify import certify

    if certificate_scope(scenario, box).kind != SAMPLED_PIECEWISE_QUADRATIC_BOX:
        if args.workers is not None or args.dask is not None:
            raise UsageError("--workers/--dask: expected a sampled loop over an environment box (its cells run in "
                             "parallel), got a scenario whose certificate has no cells")
        if args.objective == "force" and certificate_scope(scenario, box).kind != "piecewise-quadratic":
            raise UsageError("--objective force: expected a scenario with a piecewise-quadratic certificate (law (39) "
                             "alone or no switching, ideal loop): the other kinds' force bound has no function to "
                             "choose")
        if not 0 < args.rate_fraction <= 1:
            raise UsageError(f"--rate-fraction: expected a number in (0, 1], got {args.rate_fraction!r}")
        return certify(scenario, box, sectors=args.sectors, objective=args.objective, rate_fraction=args.rate_fraction,
                       **_initial_args(args, scenario))
    from .sweep import parallel_map

    try:
        with parallel_map(args.workers, args.dask) as cells_map:
            return certify(scenario, box, sectors=args.sectors, map=cells_map)
    except (OSError, TimeoutError) as err:
        if args.dask is None:
            raise
        raise UsageError(f"--dask: expected a reachable dask scheduler, got '{args.dask}' ({err})") from err


def _initial_args(args: argparse.Namespace, scenario: Any) -> dict[str, Any]:
    """``--impact-velocity V`` or ``--initial-states X_LO:X_HI,V_LO:V_HI``: the initial set of the force bound."""
    from proofs.certificates.checkers.force_bound import InitialSet

    if args.impact_velocity is not None and args.initial_states is not None:
        raise UsageError("--impact-velocity, --initial-states: expected at most one of the two, got both")
    if args.impact_velocity is not None:
        v = args.impact_velocity
        if not (math.isfinite(v) and 0 <= v <= 1e6):
            raise UsageError(f"--impact-velocity: expected a number from 0 to 1e6 [m/s], got {v!r}")
        return {"impact_velocity": v}
    if args.initial_states is None:
        return {}
    text = args.initial_states
    try:
        (x0, x1), (v0, v1) = ((float(a), float(b)) for a, b in (part.split(":") for part in text.split(",")))
    except ValueError:
        raise UsageError(f"--initial-states: expected X_LO:X_HI,V_LO:V_HI (numbers, m and m/s), got {text!r}") from None
    try:
        return {"initial_set": InitialSet((x0, x1), (v0, v1)).for_surface(scenario.environment.surface)}
    except ValueError as err:
        raise UsageError(f"--initial-states: {str(err).removeprefix('initial_set: ')} (from {text!r})") from None


def _plot_certificate(args: argparse.Namespace, cert: Any, path: Any) -> None:
    """``certify --plot``: the map of a box certificate of the sampled loop (:func:`analysis.figures.box_map`)."""
    from proofs.certificates.checkers.scope import SAMPLED_PIECEWISE_QUADRATIC_BOX

    if cert.document.get("kind") != SAMPLED_PIECEWISE_QUADRATIC_BOX:
        raise UsageError(f"--plot: expected a sampled loop over an environment box (a map of its cells), got a "
                         f"{cert.document.get('kind')} certificate")
    from .figures import box_map

    box_map(cert.document, path)


def _find_sample_rate(args: argparse.Namespace, outs: Any, scenario: Any, box: Any) -> int:
    """``certify --find-sample-rate``: a low certified sample rate (not the lowest: certification is
    not monotone in the rate), the rates tried with their outcomes, then the certificate there."""

    from hybrid.model import Sampling
    from proofs.certificates.checkers.scope import (
        SAMPLED_PIECEWISE_QUADRATIC,
        SAMPLED_PIECEWISE_QUADRATIC_BOX,
        certificate_scope,
    )
    from proofs.certificates.issuers.certify import certify
    from proofs.certificates.issuers.sampled import find_min_sample_rate

    if scenario.sampling is None:
        raise UsageError("--find-sample-rate: expected a scenario of the sampled loop (simulation.sample_rate and "
                         "simulation.robot_mass), got none")
    scope = certificate_scope(scenario, box)
    if scope.kind == SAMPLED_PIECEWISE_QUADRATIC_BOX:
        return _find_box_sample_rate(args, outs, scenario, box)
    if scope.kind != SAMPLED_PIECEWISE_QUADRATIC:
        cert = certify(scenario, box, sectors=args.sectors)
        doc = {**cert.document, "certified_sample_rate": None, "sample_rate_search": None}
        if args.json != "-":
            print(cert.summary)
        with outs:
            if args.json:
                write_json(doc, outs.target("--json"))
        return cert.exit_code
    search = find_min_sample_rate(scenario, sectors=args.sectors)
    found = search.certified_rate
    cert = certify(dataclasses.replace(scenario, sampling=Sampling(1.0e7 if found is None else found,
                                                                   scenario.sampling.robot_mass)),
                   box, sectors=args.sectors)
    if found is None:
        text = f"{search.statement()}; the certificate at 1e7 Hz: {cert.summary}"
        status_code = 1 if cert.exit_code != 0 else 3
    else:
        there = "the certificate there" if cert.certified else (
            f"but the certificate there with --sectors {args.sectors} is not issued")
        text = f"{search.statement()}; {there}: {cert.summary}"
        status_code = cert.exit_code
    doc = {**cert.document, "certified_sample_rate": found, "sample_rate_search": search.to_dict()}
    if args.json != "-":
        print(text)
    with outs:
        if args.json:
            write_json(doc, outs.target("--json"))
    return status_code


def _find_box_sample_rate(args: argparse.Namespace, outs: Any, scenario: Any, box: Any) -> int:
    """``certify --find-sample-rate`` over an environment box: ``min_sample_rate``, the lowest rate tried
    at which the whole box is certified (the rates tried and the bracket; rates below it and between
    the rates tried are not claimed), then the box certificate there (cells run by ``--workers`` /
    ``--dask``)."""

    from hybrid.model import Sampling
    from proofs.certificates.issuers.certify import certify
    from proofs.certificates.issuers.sampled_box import BoxOptions, find_min_box_sample_rate

    from .sweep import parallel_map

    with parallel_map(args.workers, args.dask) as cells_map:
        search = find_min_box_sample_rate(scenario, box, BoxOptions(sectors=args.sectors), cells_map)
        found = search.certified_rate
        at = dataclasses.replace(scenario, sampling=Sampling(1.0e7 if found is None else found,
                                                             scenario.sampling.robot_mass))
        cert = certify(at, box, sectors=args.sectors, map=cells_map)
    if found is None:
        text = f"{search.statement()}; the box certificate at 1e7 Hz: {cert.summary}"
        status_code = 1 if cert.exit_code != 0 else 3
    else:
        text = (f"min_sample_rate = {found:.6g} Hz (the lowest rate tried at which the whole box is certified; "
                f"rates below it and between the rates tried are not claimed): {search.statement()}; the box "
                f"certificate there: {cert.summary}")
        status_code = cert.exit_code
    doc = {**cert.document, "min_sample_rate": found if cert.certified else None,
           "sample_rate_search": search.to_dict()}
    if args.json != "-":
        print(text)
    with outs:
        if args.json:
            write_json(doc, outs.target("--json"))
    return status_code


def _cmd_verify(args: argparse.Namespace) -> int:
    from proofs.certificates.checkers.checking import CertificateFormatError, parse_document
    from proofs.certificates.checkers.verify import CHECKERS, verify_certificate

    outs = file_outputs("verify", args, ("--json", args.json), inputs=[args.certificate, args.scenario])
    path = Path(args.certificate)
    if path.is_dir():
        raise UsageError(f"CERT: expected a certificate file, got the directory '{args.certificate}'")
    with path.open("rb") as stream:
        raw = stream.read(MAX_CERTIFICATE_BYTES + 1)
    if len(raw) > MAX_CERTIFICATE_BYTES:
        raise UsageError(f"CERT: expected a certificate document of at most {MAX_CERTIFICATE_BYTES >> 20} MiB, got "
                         f"more in '{args.certificate}'")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise UsageError(f"CERT: expected a UTF-8 JSON certificate document, got undecodable bytes in "
                         f"'{args.certificate}'") from err
    try:
        doc = parse_document(text)
    except CertificateFormatError as err:
        raise UsageError(f"CERT: {err} in '{args.certificate}'") from err
    if args.scenario and _is_arm_file(args.scenario):
        raise UsageError(f"SCENARIO: expected a 1-DOF scenario, got the arm scenario '{args.scenario}' (a [robot] "
                         "table): an arm's certificate covers its own arm task only; verify it alone, with --robot")
    scenario, box = _scenario_box(args.scenario) if args.scenario else (None, None)
    if args.robot and (not isinstance(doc, dict) or doc.get("kind") != "arm-contact-axis"):
        raise UsageError(f"--robot: expected an arm-contact-axis certificate (impswitch certify ARM.toml), got a "
                         f"{doc.get('kind') if isinstance(doc, dict) else type(doc).__name__!s} document")
    try:
        check = verify_certificate(doc, scenario, box)
    except CertificateFormatError as err:
        raise UsageError(f"CERT: {err}") from err
    robot_failures: list[str] = []
    if args.robot and check.ok:
        robot_failures = _robot_recheck(doc)
        if robot_failures:
            check = dataclasses.replace(check, ok=False, valid=False,
                                        failures=tuple(f"--robot: {f}" for f in robot_failures))
    if args.json != "-":
        if check.ok and doc.get("kind") == "arm-contact-axis":
            print(f"verified: {check.checked} conditions hold exactly, rebuilt from the model (arm-contact-axis: "
                  f"{doc['axis']['kind']} axis)")
            print(f"covers: {doc['covers']['arm']}")
            for item in doc["covers"]["not_covered"]:
                print(f"not covered: {item}")
            if check.rate is not None:
                print(f"certified rate: >= {float(check.rate):.9g} 1/s (rational bound rounded toward zero)")
            if args.robot:
                print("--robot: the intervals recomputed with Pinocchio over the region (its grid and random "
                      "postures in it) lie inside the document's")
            else:
                print("the intervals are the document's (Pinocchio's, over its region): impswitch verify --robot "
                      "recomputes them")
        elif check.ok:
            print(f"verified: {check.checked} conditions hold exactly, rebuilt from the model ({doc['kind']})")
            print("covers: " + "; ".join(check.covers.get("laws", [])) + f"; {check.covers.get('loop')}; "
                  f"{check.covers.get('phase')}")
            if check.rate is not None:
                print(f"certified rate of its own scenario and box: >= {float(check.rate):.9g} 1/s (rational bound "
                      "rounded toward zero)" + (" over its certified cells" if "cells" in doc else ""))
            if "cells" in doc:  # a box of the sampled loop: what part of it is certified
                open_cells = sum(c.get("status") != "certified" for c in doc["cells"])
                print(f"certified part of the box: >= {doc['covered_fraction']:.9g} of its area in log K_e x B_e "
                      f"({len(doc['cells']) - open_cells} of {len(doc['cells'])} cells)"
                      + ("" if not open_cells else f"; status partial: the box is NOT certified ({open_cells} cells "
                         "are not)"))
            if args.scenario:
                rate = "" if check.scenario_rate is None else f" at a rate >= {float(check.scenario_rate):.9g} 1/s"
                print(f"covers SCENARIO {args.scenario} (K_e in [{box.stiffness[0]:g}, {box.stiffness[1]:g}] N/m, "
                      f"B_e in [{box.damping[0]:g}, {box.damping[1]:g}] N s/m){rate}")
            print("covers contact loss and re-impact: " + ("yes" if doc["covers_contact_loss"] else "no"))
            print(_force_line(doc))
            for item in check.covers.get("not_covered", []):
                print(f"not covered: {item}")
            print("not re-checked (records of the solver, the search or the simulation; they prove nothing): "
                  + ", ".join(CHECKERS[doc["kind"]].informational))
        elif check.valid:  # the document is a valid certificate; the scenario given is not one it covers
            print(f"cannot decide: the certificate is valid; it does not cover {args.scenario} "
                  f"({len(check.failures)} difference(s)), so it says nothing about it:")
            for failure in check.failures:
                print(f"  {failure}")
        else:
            print(f"NOT verified: {len(check.failures)} failure(s)")
            for failure in check.failures:
                print(f"  {failure}")
    with outs:
        if args.json:
            write_json({"certificate": args.certificate, "scenario": args.scenario, **check.to_dict(),
                        "robot_recheck": ({"ran": True, "failures": robot_failures} if args.robot
                                          else {"ran": False, "failures": []})}, outs.target("--json"))
    if check.ok:
        return EXIT_OK
    # a valid certificate of another scenario proves nothing, either way, about SCENARIO: not decided
    return EXIT_UNDECIDED if check.valid else EXIT_CHECK_FAILED


def _force_line(doc: dict[str, Any]) -> str:
    """``verify``'s line on the force bound: rebuilt and equal to the document's, or why there is none."""
    proof = doc.get("force_bound_proof")
    if doc.get("force_bound") is None:
        return "certified force bound: none" + (f" ({proof['statement']})" if proof else " (this kind states none)")
    from proofs.certificates.checkers.force_bound import SAMPLED_FORCE_KINDS, InitialSet
    from proofs.certificates.checkers.sampled_force import coverage

    surface = doc["scenario"]["environment"]["surface"]
    where = f" ({coverage(doc['kind'])})" if doc.get("kind") in SAMPLED_FORCE_KINDS else ""
    return (f"certified force bound of its own box: f <= {doc['force_bound']:.9g} N (rebuilt: the rational bound "
            f"rounded up) from {InitialSet.from_dict(proof['initial_set'], surface).describe(surface)}{where}; "
            + proof["statement"].rsplit("; ", 1)[-1])


def _robot_recheck(doc: dict[str, Any]) -> list[str]:
    """``verify --robot``: the arm certificate's intervals recomputed with Pinocchio over its region
    (:func:`hybrid.arm.recheck_intervals`) and its ``lambda_hat(q0)``; the failures (empty: they hold).
    Without Pinocchio: bad set-up, exit 2 (as ``impswitch arm``)."""
    try:
        from hybrid.arm import AxisIntervals, arm_task_from_dict, recheck_intervals
        from hybrid.arm.robots import optional_import

        optional_import("pinocchio")
    except ImportError as err:  # as `impswitch arm`: the robot extra is missing, bad set-up (exit 2)
        raise UsageError(f"--robot: {err}") from None
    task = arm_task_from_dict(doc["arm_scenario"])
    try:
        stated = AxisIntervals.from_dict(doc["intervals"])
    except (ValueError, TypeError) as err:
        return [f"intervals: {err}"]
    failures = recheck_intervals(stated, task)
    if doc.get("urdf_sha256") is not None:
        import hashlib

        urdf = Path(task.spec.urdf)
        if hashlib.sha256(urdf.read_bytes()).hexdigest() != doc["urdf_sha256"]:
            failures.append(f"robot.urdf: '{urdf}' is not the certificate's robot (its sha256 differs from "
                            "urdf_sha256): run verify --robot where robot.urdf resolves to the certified file")
    if task.scenario.sampling is not None:
        mass = task.scenario.sampling.robot_mass
        given = doc["axis"]["scenario"]["simulation"]["robot_mass"]
        if abs(given - mass) > 1e-12 * mass:
            failures.append(f"axis.scenario.simulation.robot_mass: lambda_hat(q0) is {mass!r} kg (Pinocchio), the "
                            f"document says {given!r}")
    return failures


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import shutil

    from .outputs import OutputDir, reproduce_files

    out = OutputDir("--out", args.out, "reproduce", overwrite=args.overwrite)
    noise, arm = _noise_study(), _arm_study()
    pdf = not args.no_pdf and not args.quick and shutil.which("pdflatex") is not None
    if not args.no_pdf and not args.quick and not pdf and not args.quiet:
        print("impswitch: note: pdflatex is not installed: derivations.pdf is skipped (derivations.tex is written; "
              "install it with e.g. apt-get install texlive-latex-base, or pass --no-pdf)", file=sys.stderr)
    out.check(reproduce_files(quick=args.quick, pdf=pdf, noise=noise is not None, arm=arm is not None))  # fail fast
    from .report import reproduce

    with out as stage:  # written in DIR/.impswitch-staging-*, moved into DIR when every target may be replaced
        progress = None if args.quiet else out.stream(sys.stderr)
        rep = reproduce(stage, quick=args.quick, pdf=not args.no_pdf, noise=noise, arm=arm, progress=progress)
    counts: dict[str, int] = {}
    for claim in rep.claims:
        counts[claim.verdict] = counts.get(claim.verdict, 0) + 1
    print("claims: " + ", ".join(f"{n} {word.replace('_', ' ')}" for word, n in sorted(counts.items()))
          + f"; {len(rep.figures)} figures")
    print(f"wrote {out.path / 'report.html'} and {out.path / 'report.md'}")
    return EXIT_OK


def _cmd_warmup(args: argparse.Namespace) -> int:
    from hybrid.runtime import set_compile_notice
    from hybrid.warmup import cache_dirs, compile_message, needs_compile, warm_up

    set_compile_notice(None)  # one note, for every kernel
    compiling = needs_compile("all")
    if compiling and not args.quiet:
        print(compile_message("all"), file=sys.stderr, flush=True)
    seconds = warm_up()
    print(f"{'compiled' if compiling else 'loaded from the cache'}: every kernel of the engine in {seconds:.1f} s")
    print("numba cache: " + ", ".join(cache_dirs())
          + (" (NUMBA_CACHE_DIR)" if os.environ.get("NUMBA_CACHE_DIR") else
             " (next to the sources; set NUMBA_CACHE_DIR to put it elsewhere, e.g. a CI cache)"))
    return EXIT_OK


def _noise_study():
    try:
        from .noise_study import noise_study
    except ImportError:  # the sampled-data engine is not part of this installation
        return None
    return noise_study


def _arm_study():
    """The arm's payload study, or ``None`` without the ``robot`` extra (Pinocchio)."""
    import importlib.util

    if importlib.util.find_spec("pinocchio") is None or importlib.util.find_spec("example_robot_data") is None:
        return None
    from .arm_study import payload_study

    return payload_study


def _cmd_examples(args: argparse.Namespace) -> int:
    from hybrid.example_files import example_description, example_names, example_path

    from .text import first_sentence

    if args.show:
        print(example_path(args.show).read_text(encoding="utf-8"), end="")
        return EXIT_OK
    names = example_names()
    width = max(len(n) for n in names) + len("example:")
    for name in names:
        print(f"{'example:' + name:<{width}}  {first_sentence(example_description(name), preview=False)}")
    return EXIT_OK


def _version() -> str:
    """The installed distribution's version (``impedance-switching``)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("impedance-switching")
    except PackageNotFoundError:  # a source checkout that was never installed
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    """The ``impswitch`` argument parser: one subcommand per command, its handler as ``func``.

    A usage error raises :class:`UsageError` with a one-line message instead of exiting.
    """
    parser = _Parser(prog="impswitch", description="Impedance control with switched parameters.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("simulate", help="exact event-driven simulation of a scenario")
    p.add_argument("scenario", help="scenario TOML file, or example:NAME")
    p.add_argument("--json", metavar="OUT", help="write the JSON result to OUT ('-' for stdout)")
    p.add_argument("--plot", metavar="OUT.png", help="write a figure (.png, .svg or .pdf, by the extension)")
    _add_quiet(p)
    _add_overwrite(p)
    p.set_defaults(func=_cmd_simulate)
    p = sub.add_parser("sliding", help="sliding-regime check: exit 1 when a sliding regime occurs")
    p.add_argument("scenario", help="scenario TOML file, or example:NAME")
    p.add_argument("--json", metavar="OUT", help="write the JSON result to OUT ('-' for stdout)")
    _add_quiet(p)
    _add_overwrite(p)
    p.set_defaults(func=_cmd_sliding)
    from .arm_cmd import add_arm_parser
    from .derive_cmd import add_derive_parser
    from .design_cmd import add_design_parser
    from .sweep_cmd import add_sweep_parser
    from .tune_cmd import add_tune_parser

    add_derive_parser(sub)
    add_design_parser(sub)
    add_tune_parser(sub)
    add_arm_parser(sub)
    add_sweep_parser(sub)
    p = sub.add_parser("certify", help="stability certificate by LMI search, exactly re-verified: "
                       "exit 0 certified, 1 not certified")
    p.add_argument("scenario", help="scenario TOML file (environment stiffness/damping may be intervals "
                   "[lo, hi]), or example:NAME")
    p.add_argument("--sectors", type=int, default=None, metavar="N",
                   help="number of sectors of a piecewise-quadratic function (multiple of 4; default "
                        "40: 90 %% of the exact rate up to m_max/m_min = 50)")
    p.add_argument("--json", metavar="OUT", help="write the certificate to OUT ('-' for stdout)")
    p.add_argument("--impact-velocity", type=float, metavar="V",
                   help="the certified force bound's initial set: every impact at the surface with a velocity in "
                        "[0, V] m/s (default: the scenario's own initial state, when it is in contact)")
    p.add_argument("--initial-states", metavar="X_LO:X_HI,V_LO:V_HI",
                   help="the certified force bound's initial set: a box of contact states (x >= x_e) [m, m/s]")
    p.add_argument("--objective", choices=("rate", "force"), default="rate",
                   help="rate: the function of the largest certified rate (default); force: then, at --rate-fraction "
                        "of that rate, the function of the smallest certified force bound (both are reported)")
    p.add_argument("--rate-fraction", type=float, default=0.5, metavar="F",
                   help="--objective force: the rate kept, as a fraction of the largest (default 0.5)")
    p.add_argument("--find-sample-rate", action="store_true",
                   help="sampled loop: search [1, 1e7] Hz for a low certified sample rate (grid 1, 2, 4, ... Hz "
                   "upward, then bisection to 5%%); not the lowest: certification is not monotone in the rate, so "
                   "the output lists the rates tried and claims nothing below (JSON key certified_sample_rate [Hz]; "
                   "over an environment box: min_sample_rate [Hz], the lowest rate tried at which the whole box is "
                   "certified)")
    p.add_argument("--plot", metavar="OUT.png", help="sampled loop over an environment box: write the map of its "
                   "cells (log K_e x B_e, coloured by the certified rate, the uncertified cells hatched)")
    executor = p.add_mutually_exclusive_group()
    executor.add_argument("--workers", type=int, metavar="N", help="sampled loop over a box: certify its cells in N "
                          "local processes")
    executor.add_argument("--dask", metavar="ADDRESS", help="sampled loop over a box: certify its cells on the "
                          "dask.distributed scheduler at ADDRESS (e.g. tcp://127.0.0.1:8786)")
    _add_overwrite(p)
    p.set_defaults(func=_cmd_certify)
    p = sub.add_parser("verify", help="re-check a stored certificate exactly, from the model, without a solver: "
                       "exit 0 verified (and covers SCENARIO), 1 not verified, 3 valid but SCENARIO not covered "
                       "(cannot decide)")
    p.add_argument("certificate", metavar="CERT.json", help="a certificate written by impswitch certify --json")
    p.add_argument("scenario", metavar="SCENARIO", nargs="?",
                   help="a scenario (TOML file or example:NAME) that the certificate must cover")
    p.add_argument("--robot", action="store_true", help="an arm certificate: recompute its intervals with Pinocchio "
                   "over its posture region (fails if a posture leaves them)")
    p.add_argument("--json", metavar="OUT", help="write the checked conditions, failures and margins to OUT "
                   "('-' for stdout)")
    _add_overwrite(p)
    p.set_defaults(func=_cmd_verify)
    p = sub.add_parser("reproduce", help="run every study of the paper and write the report")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory (created if missing)")
    p.add_argument("--quick", action="store_true", help="a fast subset (no PDF, 8 sectors, fewer runs)")
    p.add_argument("--no-pdf", action="store_true", help="do not compile the derivations PDF")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    _add_overwrite(p)
    p.set_defaults(func=_cmd_reproduce)
    p = sub.add_parser("examples", help="list the embedded example scenarios with their descriptions")
    p.add_argument("--show", metavar="NAME", help="print the TOML of the example NAME (or example:NAME)")
    p.set_defaults(func=_cmd_examples)
    p = sub.add_parser("warmup", help="compile every kernel of the engine now (once per install), report the time "
                       "and where numba's cache lives")
    _add_quiet(p)
    p.set_defaults(func=_cmd_warmup)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``impswitch`` with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    from hybrid.runtime import set_compile_notice, tier_variable

    try:
        args = build_parser().parse_args(list(sys.argv[1:] if argv is None else argv))
        try:
            tier_variable()
        except ValueError as err:
            raise UsageError(str(err)) from None
        set_compile_notice(None if getattr(args, "quiet", False) else _say_compiling)
        return int(args.func(args))
    except (UsageError, OutputError, ScenarioError) as err:
        print(one_line(f"impswitch: error: {err}"), file=sys.stderr)
        return EXIT_BAD_INPUT
    except (EventLimitError, HybridModelError) as err:
        print(one_line(f"impswitch: cannot decide: the run failed: {err}"), file=sys.stderr)
        return EXIT_UNDECIDED
    except BrokenPipeError:  # the reader of stdout went away (`| head`): the result was not delivered
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        print("impswitch: cannot decide: standard output was closed before the result was written", file=sys.stderr)
        return EXIT_UNDECIDED
    except OSError as err:
        print(one_line(f"impswitch: error: {err.filename or ''}: {err.strerror}"), file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        set_compile_notice(None)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
