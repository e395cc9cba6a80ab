"""Sphinx helpers of the impedance-switching documentation: everything the pages show that the
package itself can produce is produced by it at build time, never copied by hand.

* the API pages (``api/generated/<package>.rst``) list every name of ``hybrid.__all__``,
  ``proofs.__all__`` and ``analysis.__all__`` (the lazily exported ``_EXPORTS``), so a new public
  name appears without editing the docs;
* ``generated/errata.json`` is written by :func:`proofs.render_errata` (what ``impswitch derive``
  writes) and rendered as the tables of the findings page (``generated/findings_tables.md``);
* the directive ``impswitch-run`` runs the ``impswitch`` command line in-process and shows its
  real output and exit code (``--help`` texts, the examples list, sliding tables, JSON documents),
  wrapped to :data:`CODE_WIDTH` characters a line;
* Sphinx adds no equation number of its own: the pages carry the paper's, as ``\\tag``;
* the scenario page must name every table and key that the scenario reader accepts
  (:data:`hybrid.scenario._SCHEMA`, the ``[robot]`` keys of :mod:`hybrid.arm.task`): a key that is
  missing from it is a build warning (an error under ``-W``).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import inspect
import io
import json
import os
import re
import shlex
import sys
import tempfile
import textwrap
from pathlib import Path
from typing import Any

from docutils import nodes
from docutils.parsers.rst import directives
from sphinx.application import Sphinx
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)

PACKAGES = ("hybrid", "proofs", "analysis")
"""The packages of the API reference, each with its lazily exported ``__all__``."""

MODULES = {
    "hybrid": ("hybrid.arm",),
    "proofs": ("proofs.certificates.checkers.scope",),
    "analysis": ("analysis.sweep", "analysis.cli"),
}
"""Public modules documented beside the package names (their own ``__all__``): the arm, the scope of
the certificates, the sweeps and the exit codes of the command line."""

FILENAME_MAP = {"proofs.rebound": "proofs.rebound-function", "proofs.printed": "proofs.printed-function"}
"""Stub names that differ only in case from another one (``Rebound``/``rebound``): distinct files on a
case-insensitive file system too."""

ROOT = Path(__file__).resolve().parents[2]

TASKS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("Scenarios and examples",
     "Read, build and validate a parameter set (the TOML schema of the scenario guide), or take an embedded example.",
     ("hybrid.load_scenario", "hybrid.scenario_from_dict", "hybrid.load_scenario_box", "hybrid.scenario_box_from_dict",
      "hybrid.load_example", "hybrid.example_names", "hybrid.example_path", "hybrid.Scenario", "hybrid.EnvironmentBox",
      "hybrid.Impedance", "hybrid.Environment", "hybrid.MassSwitching", "hybrid.FeedforwardSwitching",
      "hybrid.StiffnessSwitching", "hybrid.Sampling", "hybrid.CONTACT_MODELS", "hybrid.SLIDING_POLICIES",
      "hybrid.ScenarioError", "analysis.load_example", "analysis.example_names", "analysis.example_path")),
    ("Simulate",
     "Run the exact event-driven simulation of one scenario, or of many as columns, and read its result.",
     ("hybrid.simulate", "hybrid.Trajectory", "hybrid.simulate_grid", "hybrid.simulate_batch", "hybrid.BatchResult",
      "hybrid.TrajectoryLike", "hybrid.validate_columns", "hybrid.Columns", "analysis.plot_trajectory",
      "hybrid.Event", "hybrid.EventKind", "hybrid.Segment", "hybrid.Peak", "hybrid.State", "hybrid.SlidingMode",
      "hybrid.build_automaton", "hybrid.HybridAutomaton", "hybrid.Mode", "hybrid.Guard", "hybrid.Transition",
      "hybrid.Surface", "hybrid.Selection", "hybrid.AffineFlow", "hybrid.homogeneous_zeros",
      "hybrid.EventLimitError", "hybrid.HybridModelError")),
    ("Check sliding",
     "Predict a sliding regime at a switching instant with the paper's conditions (63)/(68) and compare it with "
     "the Filippov verdict (what ``impswitch sliding`` prints).",
     ("hybrid.switch_verdict", "hybrid.Verdict", "analysis.sliding_table", "hybrid.feedforward_sliding_margin",
      "hybrid.predicts_velocity_surface_sliding", "hybrid.predicts_acceleration_surface_sliding")),
    ("Sampled data and sensor noise",
     "The loop as a controller runs it: sampled at a finite rate, with a noisy accelerometer.",
     ("hybrid.simulate_sampled", "hybrid.SampledTrajectory", "hybrid.sampled_stability", "hybrid.Stability",
      "hybrid.ModeStability", "hybrid.noise_monte_carlo", "hybrid.MonteCarlo", "hybrid.noise_rms",
      "hybrid.AccelerometerNoise", "hybrid.ADXL330_DENSITY", "hybrid.STANDARD_GRAVITY", "hybrid.SampledDataWarning")),
    ("Certify and verify",
     "Issue a stability certificate (LMI search) and re-check one exactly, without a solver (what "
     "``impswitch certify`` and ``impswitch verify`` run).",
     ("proofs.certify", "proofs.certify_arm", "proofs.Certificate", "proofs.verify_certificate", "proofs.ExactCheck",
      "proofs.lyapunov_value", "proofs.check_along_trajectory", "proofs.certify_feedforward_band",
      "proofs.certify_mass_feedforward_band", "proofs.BandCertificate", "proofs.find_min_sample_rate",
      "proofs.SampleRateSearch", "proofs.exact_rate", "proofs.rate_enclosure", "proofs.RateEnclosure",
      "hybrid.half_cycle_map", "hybrid.HalfCycle", "proofs.build_problem", "proofs.MassSwitchingProblem",
      "proofs.search_pwq", "proofs.PwqResult", "proofs.search_cqlf", "proofs.CqlfResult", "proofs.shorten_narendra",
      *(f"proofs.certificates.checkers.scope.{name}" for name in (
          "certificate_scope", "Scope", "point_box", "band_description", "rest_point_outside_contact",
          "contact_loss_conditions", "mass_loss_conditions", "KINDS", "PIECEWISE_QUADRATIC",
          "SAMPLED_PIECEWISE_QUADRATIC", "SAMPLED_PIECEWISE_QUADRATIC_BOX", "FEEDFORWARD_BAND", "MASS_FEEDFORWARD_BAND",
          "SAMPLED_FEEDFORWARD_BOUND", "BAND_ENERGY", "BAND_DEDT", "BAND_REASON")))),
    ("Derive",
     "Re-derive the paper's equations from the model, compare them with the printed ones, and write the LaTeX "
     "document and ``errata.json`` (what ``impswitch derive`` runs).",
     ("proofs.check_all", "proofs.check_equation", "proofs.check_equations", "proofs.check_claims", "proofs.derive",
      "proofs.derive_all", "proofs.write_outputs", "proofs.output_steps", "proofs.render_tex", "proofs.render_errata",
      "proofs.compile_pdf", "proofs.to_latex", "proofs.compare", "proofs.printed", "proofs.sign_table",
      "proofs.rebound", "proofs.mass_rebound", "proofs.feedforward_rebound", "proofs.impact_velocity", "proofs.phase1",
      "proofs.feedforward_sliding_margin_symbolic", "proofs.Report", "proofs.EquationVerdict", "proofs.Verdict",
      "proofs.Outcome", "proofs.Counterexample", "proofs.Derivation", "proofs.Claim", "proofs.ClaimVerdict",
      "proofs.Printed", "proofs.PrintedTable", "proofs.Rebound", "proofs.Outputs", "proofs.EQUATIONS",
      "proofs.QUOTES", "proofs.TABLES", "proofs.LatexError")),
    ("Sweep",
     "Vary a scenario over a grid of parameters and compute metrics per point, locally or on a Dask cluster "
     "(what ``impswitch sweep`` runs).",
     ("analysis.sweep.sweep", "analysis.sweep.parse_vary", "analysis.sweep.SweepResult", "analysis.sweep.Axis",
      "analysis.sweep.METRICS", "analysis.sweep.DEFAULT_METRICS", "analysis.sweep.KEY_UNITS",
      "analysis.sweep.certified_rates", "analysis.sweep.certificate_column", "analysis.sweep.certificate_map",
      "analysis.sweep.CertificateSolver", "analysis.sweep.parallel_map", "analysis.sweep.check_executor",
      "analysis.sweep.run_chunk", "analysis.sweep.Chunk", "analysis.sweep.compute_metrics",
      "analysis.sweep.settling_times", "analysis.sweep.SCALES", "analysis.sweep.CERTIFIED_CHUNK_SIZE",
      "analysis.sweep.CERTIFIED_RATE_SECONDS")),
    ("Tune",
     "Choose the parameters for a spec over an environment box: screened by simulation, optimised, certified "
     "(what ``impswitch tune`` runs).",
     ("analysis.tune", "analysis.load_spec", "analysis.TuneResult", "analysis.TuneSpec", "analysis.plot_pareto")),
    ("Arms",
     "The controller of eq. (14) on rigid-body robot models, against the 1-DOF model and in MuJoCo (the ``robot`` "
     "extra; what ``impswitch arm`` runs).",
     ("hybrid.arm.load_arm_task", "hybrid.arm.arm_task_from_dict", "hybrid.arm.simulate_arm", "hybrid.arm.run_checks",
      "hybrid.arm.check_decoupling", "hybrid.arm.simulate_arm_sampled", "hybrid.arm.check_sampled_decoupling",
      "hybrid.arm.ArmSampledTrajectory", "hybrid.arm.SampledDecouplingReport", "hybrid.arm.ModelError",
      "hybrid.arm.ModelErrorReport", "hybrid.arm.axis_ratios", "hybrid.arm.model_error_along_run",
      "hybrid.arm.PostureRegion", "hybrid.arm.AxisIntervals", "hybrid.arm.axis_intervals",
      "hybrid.arm.recheck_intervals", "hybrid.arm.WeightEffect", "hybrid.arm.weight_effect",
      "hybrid.arm.simulate_mujoco",
      "hybrid.arm.compare_mujoco",
      "hybrid.arm.load_robot", "hybrid.arm.urdf_robot", "hybrid.arm.place_plane", "hybrid.arm.ArmTask",
      "hybrid.arm.ArmTrajectory", "hybrid.arm.DecouplingReport", "hybrid.arm.MujocoSettings", "hybrid.arm.MujocoRun",
      "hybrid.arm.MujocoComparison", "hybrid.arm.Plane", "hybrid.arm.Posture", "hybrid.arm.TaskImpedance",
      "hybrid.arm.Robot", "hybrid.arm.RobotSpec", "hybrid.arm.ROBOTS", "hybrid.arm.SingularConfigurationError")),
)
"""The names of the API index page, grouped by task (title, one sentence, names): every name of the packages'
``__all__`` and of the public modules' (:data:`MODULES`, the command line excepted) in exactly one group
(``tests/test_api_reference.py`` checks it)."""

EXAMPLED: tuple[str, ...] = (
    "hybrid.load_scenario", "hybrid.scenario_from_dict", "hybrid.load_scenario_box", "hybrid.scenario_box_from_dict",
    "hybrid.load_example", "hybrid.example_names", "hybrid.example_path", "hybrid.Scenario",
    "hybrid.simulate", "hybrid.Trajectory", "hybrid.simulate_grid", "hybrid.simulate_batch", "hybrid.BatchResult",
    "hybrid.validate_columns", "hybrid.build_automaton", "analysis.plot_trajectory",
    "hybrid.switch_verdict", "analysis.sliding_table", "hybrid.feedforward_sliding_margin",
    "hybrid.predicts_velocity_surface_sliding", "hybrid.predicts_acceleration_surface_sliding",
    "hybrid.simulate_sampled", "hybrid.sampled_stability", "hybrid.noise_monte_carlo", "hybrid.noise_rms",
    "proofs.certify", "proofs.Certificate", "proofs.verify_certificate", "proofs.lyapunov_value",
    "proofs.check_along_trajectory", "proofs.certify_feedforward_band", "proofs.find_min_sample_rate",
    "proofs.exact_rate", "hybrid.half_cycle_map",
    "proofs.check_all", "proofs.check_equation", "proofs.derive", "proofs.write_outputs", "proofs.rebound",
    "analysis.sweep.sweep", "analysis.sweep.parse_vary", "analysis.sweep.SweepResult",
    "hybrid.arm.load_arm_task", "hybrid.arm.simulate_arm", "hybrid.arm.run_checks", "hybrid.arm.check_decoupling",
    "hybrid.arm.simulate_mujoco", "hybrid.arm.compare_mujoco", "hybrid.arm.load_robot", "hybrid.arm.arm_task_from_dict",
    "hybrid.arm.simulate_arm_sampled", "hybrid.arm.check_sampled_decoupling", "hybrid.arm.axis_intervals",
    "hybrid.arm.weight_effect", "proofs.certify_arm",
    "analysis.load_example", "analysis.example_names", "analysis.example_path",
    "analysis.tune", "analysis.load_spec", "analysis.plot_pareto",
    "hybrid.Impedance", "hybrid.Environment", "hybrid.MassSwitching", "hybrid.FeedforwardSwitching",
    "hybrid.StiffnessSwitching", "hybrid.EnvironmentBox", "hybrid.Sampling", "hybrid.AccelerometerNoise",
    "hybrid.homogeneous_zeros",
    "proofs.build_problem", "proofs.search_pwq", "proofs.search_cqlf", "proofs.shorten_narendra",
    "proofs.rate_enclosure", "proofs.derive_all", "proofs.check_claims", "proofs.check_equations", "proofs.compare",
    "proofs.printed", "proofs.sign_table", "proofs.to_latex", "proofs.render_errata", "proofs.render_tex",
    "proofs.mass_rebound", "proofs.feedforward_rebound", "proofs.impact_velocity", "proofs.phase1",
    "proofs.feedforward_sliding_margin_symbolic", "proofs.output_steps",
)
"""The names a user calls: each docstring has an Examples section (run as doctests by
``tests/test_api_reference.py``) and a See Also section. Every public function of the three packages is
here, but those of :data:`NOT_EXAMPLED`."""

NOT_EXAMPLED: dict[str, str] = {
    "proofs.compile_pdf": "a helper of proofs.write_outputs, which calls it; it needs pdflatex",
    "proofs.certify_mass_feedforward_band": "a helper of proofs.certify, which calls it with the scope it decided",
}
"""The public functions of the three packages without Examples, each with the reason."""

TASKS_INCLUDE = "generated/tasks.rst.inc"
"""The task tables of the API index page (``api/index.md`` includes this file; not a page of its own)."""


# -- the API pages ---------------------------------------------------------------------------------------
def _kind(obj: Any) -> str:
    if inspect.isclass(obj):
        return "Exceptions and warnings" if issubclass(obj, BaseException) else "Classes"
    if callable(obj):
        return "Functions"
    return "Constants"


def api_page(package: str) -> str:
    """The reST page of ``package``: its docstring and an autosummary table per kind of name."""
    pkg = importlib.import_module(package)
    groups: dict[str, list[str]] = {}
    for name in pkg.__all__:
        groups.setdefault(_kind(getattr(pkg, name)), []).append(name)
    title = f"``{package}``"
    out = [title, "=" * len(title), "", f".. automodule:: {package}", "", f".. currentmodule:: {package}", ""]
    for kind in ("Functions", "Classes", "Exceptions and warnings", "Constants"):
        names = sorted(groups.get(kind, ()), key=str.lower)
        if not names:
            continue
        out += [kind, "-" * len(kind), "", ".. autosummary::", "   :toctree: .", "   :nosignatures:", ""]
        out += [f"   {name}" for name in names] + [""]
    return "\n".join(out)


def modules_page() -> str:
    """The reST page of the public modules that the packages do not re-export (:data:`MODULES`)."""
    title = "Public modules"
    out = [title, "=" * len(title), "",
           "Modules with a public ``__all__`` of their own, whose names the packages do not re-export: the arm "
           "(``robot`` extra), the scope of the certificates, the sweeps and the command line's exit codes.", "",
           ".. autosummary::", "   :toctree: .", ""]
    out += [f"   {module}" for package in PACKAGES for module in MODULES.get(package, ())]
    imported = imported_constants()
    if imported:  # automodule documents only data with a doc comment in the module itself
        title = "Constants of these modules defined in their submodules"
        out += ["", title, "-" * len(title), "", ".. autosummary::", "   :toctree: .", ""]
        out += [f"   {name}" for name in imported]
    return "\n".join(out + [""])


def imported_constants() -> list[str]:
    """The constants of the public modules' ``__all__`` (:data:`MODULES`) that a module imports from one of its
    submodules (``hybrid.arm.ROBOTS``): ``automodule`` would not document them, so they get stubs of their own."""
    out = []
    for package in PACKAGES:
        for module in MODULES.get(package, ()):
            mod = importlib.import_module(module)
            for name in getattr(mod, "__all__", ()):
                obj = getattr(mod, name)
                if inspect.isclass(obj) or callable(obj) or inspect.ismodule(obj):
                    continue
                source = _export_module(f"{module}.{name}")
                if source is not None and source != module:
                    out.append(f"{module}.{name}")
    return out


def tasks_page() -> str:
    """The reST of the task tables of the API index page (:data:`TASKS`), one autosummary table per task whose
    entries link to the pages of the package pages' stubs."""
    out = []
    for title, sentence, names in TASKS:
        out += [title, "-" * len(title), "", sentence, "", ".. autosummary::", "   :nosignatures:", ""]
        out += [f"   {name}" for name in names] + [""]
    return "\n".join(out)


def write_api_pages(srcdir: Path) -> None:
    target = srcdir / "api" / "generated"
    target.mkdir(parents=True, exist_ok=True)
    ours = {f"{package}.rst" for package in PACKAGES} | {"modules.rst"}
    for stale in target.glob("*.rst"):  # autosummary's stubs of a previous build: a moved module's would
        if stale.name not in ours:      # fail the build (it regenerates the ones the pages still name)
            stale.unlink()
    for package in PACKAGES:
        _write_if_changed(target / f"{package}.rst", api_page(package))
    _write_if_changed(target / "modules.rst", modules_page())
    _write_if_changed(srcdir / "api" / TASKS_INCLUDE, tasks_page())


def _write_if_changed(path: Path, text: str) -> None:
    """Write ``text`` unless the file already holds it (keeps Sphinx's incremental rebuilds quiet)."""
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


def _export_module(name: str) -> str | None:
    """``hybrid.simulate`` -> ``hybrid.simulate`` (the module that defines the lazily exported name);
    ``hybrid.arm.ROBOTS`` -> ``hybrid.arm.robots`` (a public module of :data:`MODULES` that imports the name
    from one of its submodules, as the task tables of the index page name it)."""
    package, _, attr = name.rpartition(".")
    if any(package in modules for modules in MODULES.values()):
        obj = importlib.import_module(package).__dict__.get(attr)
        for module_name, module in sorted(sys.modules.items()):
            if module_name.startswith(package + ".") and module is not None and module.__dict__.get(attr) is obj:
                return module_name
        return None
    if package not in PACKAGES:
        return None
    module = importlib.import_module(package).__dict__.get("_EXPORTS", {}).get(attr)
    return None if module is None else f"{package}.{module}"


def _process_docstring(app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    """Constants re-exported by a package get the doc comment of their defining module (not the
    docstring of their type, ``tuple`` or ``float``), and a short value; named-tuple fields lose
    ``Alias for field number N``."""
    if what == "data":
        module = _export_module(name)
        if module is not None:
            from sphinx.pycode import ModuleAnalyzer

            attr = name.rpartition(".")[2]
            try:
                doc = ModuleAnalyzer.for_module(module).find_attr_docs().get(("", attr))
            except Exception:  # no source: no comment  # noqa: BLE001
                doc = None
            lines[:] = list(doc) if doc else []
            text = repr(obj)
            if len(text) <= 160:
                lines += ["", f"Value: ``{text}``"]
            lines += ["", f"Defined in :mod:`{module}`."]
    elif what in ("attribute", "property") and len(lines) == 1 and re.fullmatch(r"Alias for field number \d+",
                                                                               lines[0].strip()):
        lines[:] = []
    for i, line in enumerate(lines):
        lines[i] = _FIELD_NAMES.sub(_join_names, line)


_FIELD_NAMES = re.compile(r"^(\s*:(?:ivar|param|vartype|type) )([^:`]+?, [^:`]+?)(:)")


def _join_names(match: re.Match) -> str:
    """``:ivar t, position: ...`` (numpydoc's several names of one entry, from napoleon) would be read by
    Sphinx as ``:ivar TYPE NAME:``, the names before the last taken as a type and cross-referenced; join
    them with a zero-width space after each comma, which is not white space, so they stay one name."""
    return match.group(1) + match.group(2).replace(", ", ",\u200b") + match.group(3)


def _process_signature(app: Sphinx, what: str, name: str, obj: Any, options: Any, signature: str | None,
                       return_annotation: str | None) -> tuple[str | None, str | None] | None:
    """A dataclass field with a ``default_factory`` shows as ``<factory>``, which is not Python: the
    domain could not parse the signature and would print it raw (``~numpy.ndarray``). Show ``...``."""
    if signature and "<factory>" in signature:
        return signature.replace("<factory>", "..."), return_annotation
    return None


# -- the findings of the paper (errata.json) -----------------------------------------------------------
def _source_hash() -> str:
    """The hash of every source file the verdicts depend on (the model and the derivations)."""
    digest = hashlib.sha256()
    for package in ("hybrid", "proofs"):
        for path in sorted((ROOT / package).rglob("*.py")):
            digest.update(path.relative_to(ROOT).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def write_errata(srcdir: Path) -> dict[str, Any]:
    """``generated/errata.json`` as :func:`proofs.write_outputs` writes it (``impswitch derive``).

    The verdicts take some 20 s to compute; they are recomputed whenever a source file of
    ``hybrid`` or ``proofs`` changed since the last build (the hash is kept beside the file).
    """
    out = srcdir / "generated"
    out.mkdir(parents=True, exist_ok=True)
    path, stamp = out / "errata.json", out / "errata.sha256"
    key = _source_hash()
    if not (path.exists() and stamp.exists() and stamp.read_text().strip() == key):
        from proofs import check_all, render_errata

        logger.info("impswitch_docs: computing the verdicts of the paper (proofs.check_all) ...")
        path.write_text(render_errata(check_all()), encoding="utf-8")
        stamp.write_text(key + "\n")
    return json.loads(path.read_text(encoding="utf-8"))


_MD_SPECIAL = re.compile(r"([\\`*_{}\[\]<>()#+\-.!|~$&^=:\"'%@])")


def md(text: str | None) -> str:
    """Plain text as Markdown that renders literally (every ASCII punctuation escaped, one line)."""
    if not text:
        return ""
    return _MD_SPECIAL.sub(r"\\\1", " ".join(str(text).split()))


def math(latex: str | None) -> str:
    """A LaTeX fragment as the MyST math role (empty for none)."""
    if not latex:
        return ""
    latex = " ".join(latex.split())
    if "`" in latex:
        return md(latex)
    return "{math}`" + latex + "`"


def _list_table(headers: list[str], rows: list[list[str]], widths: str) -> list[str]:
    out = ["```{list-table}", ":header-rows: 1", f":widths: {widths}", ":class: findings", ""]
    for row in [headers, *rows]:
        for i, cell in enumerate(row):
            out.append(("* - " if i == 0 else "  - ") + (cell or " "))
    return out + ["```", ""]


_VERDICT_WORDS = {"verified": "verified", "differs": "differs", "not_checkable": "not checkable",
                  "confirmed": "confirmed", "contradicted": "contradicted", "refined": "refined",
                  "editorial": "editorial"}


def _verdict(value: str, category: str | None = None) -> str:
    word = _VERDICT_WORDS.get(value, value.replace("_", " "))
    strong = value in ("differs", "contradicted")
    text = f"**{md(word)}**" if strong else md(word)
    return text + (f" ({md(category)})" if category else "")


def findings_tables(doc: dict[str, Any]) -> str:
    """The Markdown tables of the findings page, from the ``errata.json`` document."""
    counts = doc["counts"]
    eq, cl = counts["equations"], counts["claims"]
    out = ["<!-- generated by docs/_ext/impswitch_docs.py from generated/errata.json: do not edit -->", ""]
    out += ["## Counts", ""]
    out += _list_table(["", *[md(k.replace("_", " ")) for k in eq]], [["equations", *[str(v) for v in eq.values()]]],
                       " ".join(["2"] + ["1"] * len(eq)))
    out += _list_table(["", *[md(k.replace("_", " ")) for k in cl]], [["claims", *[str(v) for v in cl.values()]]],
                       " ".join(["2"] + ["1"] * len(cl)))
    errata = [e for e in doc["equations"] if e["verdict"] == "differs"]
    out += ["## Errata: equations that differ from their derivation", "",
            "What the paper prints, what the derivation from the model gives, and why. A *notation* slip is "
            "an equation that a named symbol-level correction makes verified; anything else is a "
            "*mathematical* erratum.", ""]
    out += _list_table(["eq.", "the paper prints", "derived (correct)", "verdict", "evidence"],
                       [[f"({e['number']})", math(e["printed"]), math(e["derived"]),
                         _verdict(e["verdict"], e["category"]), md(e["note"])] for e in errata], "1 4 4 2 6")
    out += ["## Claims of the text", "",
            "Each sentence of the paper that states a checkable property, with the equations it is about, "
            "what the model says instead (or confirms), and the verdict. *Scope* says whether the verdict "
            "holds in general or only at the paper's parameter values.", ""]
    rows = []
    for c in doc["claims"]:
        eqs = ", ".join(f"({n})" for n in c["equations"])
        evidence = md(c["note"])
        if c.get("reason"):
            evidence += " " + md(f"({c['reason']})")
        rows.append([f"`{c['id']}`", md(eqs), md(c["statement"]), math(c["derived"]),
                     _verdict(c["verdict"]), md(c["scope"]), evidence])
    out += _list_table(["id", "eq.", "the paper says", "derived", "verdict", "scope", "evidence"], rows,
                       "2 1 4 4 2 1 5")
    out += ["## Every numbered equation", "",
            "The verdict on each of the paper's numbered equations: *verified* (the derivation from the model "
            "gives it), *differs* (above), or *not checkable* (a definition or a quotation with nothing "
            "attached).", ""]
    out += _list_table(["eq.", "the paper prints", "derived", "verdict", "note"],
                       [[f"({e['number']})", math(e["printed"]), math(e["derived"]),
                         _verdict(e["verdict"], e["category"]), md(e["note"])] for e in doc["equations"]],
                       "1 4 4 2 5")
    return "\n".join(out)


def write_findings(srcdir: Path) -> None:
    doc = write_errata(srcdir)
    _write_if_changed(srcdir / "generated" / "findings_tables.md", findings_tables(doc))


# -- impswitch-run: the command line's real output ---------------------------------------------------------
CODE_WIDTH = 88
"""The characters of a code line that fit the content column of the theme on a desktop screen (furo:
708 px inside a code block's padding, 7.8 px a monospace character): the output of ``impswitch-run`` is
wrapped to it (``--help`` by argparse, through ``COLUMNS``), and longer lines of other code blocks wrap
on the page (``_static/code.css``)."""


def wrap_output(text: str, width: int = CODE_WIDTH) -> str:
    """``text`` with every line longer than ``width`` broken at spaces (a word longer than a line is cut),
    as a terminal of that width shows it: the continuation lines are indented two spaces more than the
    line they continue; a shell command (``$ ...``) is continued with `` \\`` and stays one command; a
    table's rule (``----``) is cut."""
    out = []
    for line in text.split("\n"):
        if len(line) <= width:
            out.append(line)
            continue
        indent = " " * (len(line) - len(line.lstrip(" ")))
        if set(line.strip()) <= set("-="):  # a table's rule
            out.append(line[:width])
        elif line.startswith("$ "):
            parts = textwrap.wrap(line, width - 2, subsequent_indent="    ", break_long_words=False,
                                  break_on_hyphens=False)
            out.append(" \\\n".join(parts))
        else:
            out += textwrap.wrap(line, width, subsequent_indent=indent + "  ", break_on_hyphens=False)
    return "\n".join(out)


def _truncate(doc: Any, keep: int) -> Any:
    """Lists of more than 4 items (not an interval or a row of a matrix) are cut to ``keep`` items and a
    string saying how many were left out."""
    if isinstance(doc, dict):
        return {k: _truncate(v, keep) for k, v in doc.items()}
    if isinstance(doc, list):
        if len(doc) <= max(keep, 4):
            return [_truncate(v, keep) for v in doc]
        return [_truncate(v, keep) for v in doc[:keep]] + [f"... {len(doc) - keep} more"]
    return doc


class ImpswitchRun(SphinxDirective):
    """Run ``impswitch ARGS`` in this process and show the command, its output and its exit code.

    Options: ``:exit:`` the expected exit code (another one is a build error), ``:json:`` the output
    is a JSON document whose lists are cut to N items, ``:lines:`` keep the first N lines,
    ``:setup:`` another ``impswitch`` command line run first, silently (e.g. writing a certificate),
    ``:write: NAME`` the directive's content is written to ``{tmp}/NAME`` first and shown (``cat``).
    ``{tmp}`` in the arguments is a temporary directory of the build, the same for every directive.
    """

    required_arguments = 1
    final_argument_whitespace = True
    has_content = True
    option_spec = {"exit": directives.nonnegative_int, "json": directives.nonnegative_int,
                   "lines": directives.positive_int, "setup": directives.unchanged, "write": directives.unchanged}
    _tmp: tempfile.TemporaryDirectory | None = None
    _done: set[str] = set()  # the setups already run in this build (their outputs are in tmp)

    @classmethod
    def tmp(cls) -> str:
        if cls._tmp is None:
            cls._tmp = tempfile.TemporaryDirectory(prefix="impswitch-docs-")
        return cls._tmp.name

    def _run(self, argv: list[str]) -> tuple[int, str, str]:
        from analysis.cli import main

        out, err = io.StringIO(), io.StringIO()
        old = os.environ.get("COLUMNS")
        os.environ["COLUMNS"] = str(CODE_WIDTH)  # argparse wraps the --help texts at the terminal's width
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    code = main(argv)
                except SystemExit as done:  # --help, --version
                    code = int(done.code or 0)
        finally:
            if old is None:
                os.environ.pop("COLUMNS", None)
            else:
                os.environ["COLUMNS"] = old
        return code, out.getvalue(), err.getvalue()

    def run(self) -> list[nodes.Node]:
        self.env.note_reread()  # the output is the program's: re-run on every build, never cached
        tmp = self.tmp()
        shown = self.arguments[0]
        block = ""
        if "write" in self.options:
            name = self.options["write"]
            if "/" in name or name.startswith("."):
                raise self.error(f"impswitch-run :write: expected a plain file name, got {name!r}")
            content = "\n".join(self.content) + "\n"
            Path(tmp, name).write_text(content, encoding="utf-8")
            block = f"$ cat {name}\n{content}"
        if "setup" in self.options and self.options["setup"] not in self._done:
            setup = [a.replace("{tmp}", tmp) for a in shlex.split(self.options["setup"])]
            code, _, err = self._run(setup)
            if code not in (0, 1):
                raise self.error(f"impswitch-run setup {self.options['setup']!r} exited {code}: {err.strip()}")
            self._done.add(self.options["setup"])
        argv = [a.replace("{tmp}", tmp) for a in shlex.split(shown)]
        code, stdout, stderr = self._run(argv)
        expected = self.options.get("exit", 0)
        if code != expected:
            raise self.error(f"impswitch {shown} exited {code}, expected {expected}: {stderr.strip()[:500]}")
        text = stdout
        if "json" in self.options:
            text = json.dumps(_truncate(json.loads(stdout), self.options["json"]), indent=2) + "\n"
        if "lines" in self.options:
            lines = text.splitlines()
            keep = self.options["lines"]
            text = "\n".join(lines[:keep] + ([f"... ({len(lines) - keep} more lines)"] if len(lines) > keep else []))
        shown_cmd = shown.replace("{tmp}/", "")
        text, stderr = (t.replace(f"{tmp}/", "") for t in (text, stderr))  # the paths as the command shows them
        shown_out = f"$ impswitch {shown_cmd}\n" + (f"{text.rstrip()}\n" if text.strip() else "")
        if stderr.strip():
            shown_out += stderr.rstrip() + "\n"
        block += wrap_output(shown_out) + f"$ echo $?\n{code}\n"  # a file shown by :write: is shown as it is
        node = nodes.literal_block(block, block)
        node["language"] = "console"
        return [node]


STATUS_MEANINGS = {
    "certified": "a certificate was found and the finished document passed the exact, model-bound re-check",
    "infeasible": "no function of this form exists for these sectors (the LMIs are infeasible); proves no instability",
    "not-stable": "an undamped oscillator (law (56) with B = 0 and ff_min = ff_max): no certificate can exist",
    "partial": "the sampled loop over an environment box: some cells are not certified (their reasons are listed); "
               "the certified cells are exactly verified, the box is not",
    "inconclusive": "the solver failed, was missing or inaccurate, or the re-check rejected the document",
    "not-covered": "the scenario is outside what any certificate of the package covers (the reason is printed)",
}
"""What each status of :data:`proofs.certificates.issuers.outcome.EXIT_CODES` means (a status without one is a build
warning)."""


class CertifyStatuses(SphinxDirective):
    """The table status -> exit code of ``impswitch certify``, from
    :data:`proofs.certificates.issuers.outcome.EXIT_CODES`."""

    def run(self) -> list[nodes.Node]:
        self.env.note_reread()
        from proofs.certificates.issuers.outcome import EXIT_CODES

        rows = []
        for status, code in EXIT_CODES.items():
            meaning = STATUS_MEANINGS.get(status)
            if meaning is None:
                logger.warning("certify status %r has no description in docs/_ext/impswitch_docs.py", status,
                               location=self.get_location())
            rows.append([status, str(code), meaning or ""])
        return [_table(["status", "exit", "meaning"], rows, literal_columns=(0, 1))]


def _table(headers: list[str], rows: list[list[str]], *, literal_columns: tuple[int, ...] = ()) -> nodes.table:
    table = nodes.table()
    group = nodes.tgroup(cols=len(headers))
    table += group
    for _ in headers:
        group += nodes.colspec(colwidth=1)

    def row(cells: list[str], header: bool) -> nodes.row:
        out = nodes.row()
        for i, cell in enumerate(cells):
            text = nodes.literal(cell, cell) if i in literal_columns and not header else nodes.Text(cell)
            out += nodes.entry("", nodes.paragraph("", "", text))
        return out

    head = nodes.thead()
    head += row(headers, True)
    body = nodes.tbody()
    for cells in rows:
        body += row(cells, False)
    group += head
    group += body
    return table


class ReproduceFiles(SphinxDirective):
    """The files that ``impswitch reproduce`` writes (:func:`analysis.outputs.reproduce_files`), as a list,
    with the ones that ``--quick`` and ``--no-pdf`` leave out marked."""

    def run(self) -> list[nodes.Node]:
        self.env.note_reread()
        from analysis.outputs import reproduce_files

        names = reproduce_files(quick=False, pdf=True)
        quick, no_pdf = set(reproduce_files(quick=True, pdf=False)), set(reproduce_files(quick=False, pdf=False))
        figures = sorted({n.rsplit(".", 1)[0] for n in names if n.endswith((".png", ".csv"))})
        listing = nodes.bullet_list()
        for name in [n for n in names if not n.endswith((".png", ".csv"))]:
            item = nodes.paragraph("", "", nodes.literal(name, name))
            if name not in no_pdf:
                item += nodes.Text(" (needs pdflatex; not with --no-pdf or --quick)")
            elif name not in quick:
                item += nodes.Text(" (not with --quick)")
            listing += nodes.list_item("", item)
        item = nodes.paragraph("", f"{len(figures)} figures, each as PNG and the CSV of its data: ")
        for i, stem in enumerate(figures):
            item += nodes.literal(stem, f"{stem}.png/.csv")
            if i + 1 < len(figures):
                item += nodes.Text(", ")
        listing += nodes.list_item("", item)
        return [listing]


# -- the scenario page names every key ---------------------------------------------------------------------
SCENARIO_PAGE = "guide/scenarios"


def scenario_keys() -> list[str]:
    """Every dotted key the scenario readers accept: :func:`hybrid.scenario_from_dict` and the
    ``[robot]`` table of :func:`hybrid.arm.arm_task_from_dict`."""
    from hybrid import scenario
    from hybrid.arm import task as arm

    keys = [f"{table}.{key}" for table, names in scenario._SCHEMA.items() for key in names]
    for key in arm._ROBOT_KEYS:
        if key in arm._SUB_KEYS:
            keys += [f"robot.{key}.{sub}" for sub in arm._SUB_KEYS[key]]
        else:
            keys.append(f"robot.{key}")
    return keys


def _check_scenario_page(app: Sphinx, doctree: nodes.document) -> None:
    if app.env.docname != SCENARIO_PAGE:
        return
    literals = {node.astext() for node in doctree.findall(nodes.literal)}
    missing = [key for key in scenario_keys() if key not in literals]
    if missing:
        logger.warning("the scenario page does not document the keys %s (add them to docs/%s.md)",
                       ", ".join(missing), SCENARIO_PAGE, location=SCENARIO_PAGE)


# -- equation numbers: the paper's only --------------------------------------------------------------------
def _paper_numbers_only(app: Sphinx, doctree: nodes.document) -> None:
    """MyST gives every unstarred amsmath environment (``\\begin{equation}``) a label of its own, and Sphinx
    numbers it: a formula tagged with the paper's ``\\tag{11}`` showed ``(11)`` and a second number of
    Sphinx's, and an untagged one a Sphinx number that reads like one of the paper's. The equation numbers
    of these pages are the paper's, written with ``\\tag``: Sphinx's are removed (those labels are random
    and cannot be referenced)."""
    for node in doctree.findall(nodes.math_block):
        if "amsmath" in node.get("classes", []):
            node["number"] = None


# -- set-up ------------------------------------------------------------------------------------------------
def _generate(app: Sphinx, config: Any) -> None:
    srcdir = Path(app.srcdir)
    write_api_pages(srcdir)
    write_findings(srcdir)


def _warm_up(app: Sphinx) -> None:
    """Compile (or load) the engine before the first ``impswitch-run``: on an empty numba cache a
    command that compiles (a sweep, whose batch kernel is always compiled) would otherwise show the
    compile note (``impswitch: compiling the engine ...``) in its output."""
    from hybrid.warmup import warm_up

    warm_up()


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("config-inited", _generate)
    app.connect("builder-inited", _warm_up)
    app.connect("autodoc-process-docstring", _process_docstring)
    app.connect("autodoc-process-signature", _process_signature)
    app.connect("doctree-read", _check_scenario_page)
    app.connect("doctree-read", _paper_numbers_only)
    app.add_directive("impswitch-run", ImpswitchRun)
    app.add_directive("reproduce-files", ReproduceFiles)
    app.add_directive("certify-statuses", CertifyStatuses)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
