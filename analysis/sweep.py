"""Parameter sweeps over a base scenario, run in chunks through the exact engine as columns.

A sweep varies a base scenario (:meth:`hybrid.Scenario.to_dict`) at dotted keys
(``switching.feedforward.max``) over linear or log-spaced grids and runs each chunk of points as columns through
:func:`hybrid.simulate_grid`: the scenario's own rules validate the columns in one vectorised pass
(:func:`hybrid.validate_columns`; an invalid combination, e.g. ``min > max``, becomes a row of NaN
with the reason), the compiled kernel runs the valid rows, and per run it computes:

================== ====== ==========================================================================
metric             unit   definition
================== ====== ==========================================================================
first_peak         N      the first local maximum of the contact force (``Trajectory.peaks[0]``)
sliding_time       s      onset of a sliding regime on ``xdot = 0``; NaN if none
settling_time      s      the last time the contact force is outside the band ``|f - f(T)| <=
                          0.05 |f(T)|`` (0 if never, about the duration if never settled); NaN if
                          ``f(T) = 0``. Computed **exactly** in the run
                          (:func:`hybrid.kernel.settling_time`): the segments walked backwards,
                          the monotone stretches between the closed-form critical points, and the
                          crossing of the band's edge a root of the closed form to machine
                          precision -- no dense sampling
final_force_error  1      ``|f(T) - ff| / |ff|``, ``ff`` = ``impedance.feedforward`` (the force
                          reference of section 2.4, reached when ``K_d = 0``, eq. 21)
certified_rate     1/s    the decay rate certified by a piecewise-quadratic Lyapunov function of
                          the contact dynamics, for law (39) or no switching, ideal loop
                          (:mod:`proofs.certificates.issuers.search`, exactly re-checked): ``alpha sqrt((K_d +
                          K_e) / m_min)`` rounded toward zero; NaN where ``impswitch certify``
                          would not give that certificate (the same decision,
                          :func:`proofs.certificates.checkers.scope.certificate_scope`) or none is found; the column
                          ``certified_rate_note`` says which
================== ====== ==========================================================================

The CSV (:meth:`SweepResult.csv_text`) has one row per parameter set; its column names follow
:mod:`analysis.columns` (snake_case, the unit as suffix): the ``--vary`` keys with ``.`` as ``_``
and their unit (``switching.feedforward.max`` -> ``switching_feedforward_max_N``), the metrics with
theirs (``first_peak_N``, ``sliding_time_s``, ``settling_time_s``, ``final_force_error``,
``certified_rate_per_s``), then ``status`` and ``certified_rate_note``. In a heatmap a grey cell is
NaN, and the legend under it says why (an invalid parameter set, a failed run, or the metric's own
reason: no peak, no sliding regime, ``f(T) = 0``, ``ff = 0``, no certificate).

The chunks are the same whatever runs them (serially, in local processes, on a dask cluster) and
every run of a batch is computed independently of the others, so the results do not depend on the
executor. The certificates of a process reuse one compiled cvxpy problem whose data (the vertex
matrices of law (39) and the jump where ``xdot`` changes sign) are Parameters
(:class:`CertificateSolver`).
"""

from __future__ import annotations

import csv
import difflib
import io
import itertools
import math
import textwrap
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hybrid.errors import ScenarioError
from hybrid.rules import FIELDS
from hybrid.scenario import Scenario, scenario_from_dict

from .progress import progress_bar

if TYPE_CHECKING:
    from hybrid.grid import BatchResult

__all__ = ["parallel_map", "check_executor", "METRICS", "CERTIFIED_CHUNK_SIZE",
           "CERTIFIED_RATE_SECONDS", "DEFAULT_METRICS", "KEY_UNITS", "SCALES", "Axis", "SweepResult",
           "parse_vary", "sweep",
           "run_chunk", "Chunk", "compute_metrics", "settling_times", "CertificateSolver", "certificate_map",
           "certified_rates", "certificate_column"]

METRICS: dict[str, str] = {
    "first_peak": "N",
    "sliding_time": "s",
    "settling_time": "s",
    "final_force_error": "1",
    "certified_rate": "1/s",
}
"""The metrics and their units (see the module docstring)."""
DEFAULT_METRICS = ("first_peak", "sliding_time", "settling_time", "final_force_error")
"""The metrics of a sweep when none is named (``impswitch sweep`` without ``--metric``)."""
KEY_UNITS: dict[str, str] = {
    "impedance.mass": "kg", "impedance.damping": "N s/m", "impedance.stiffness": "N/m",
    "impedance.feedforward": "N", "environment.stiffness": "N/m", "environment.damping": "N s/m",
    "environment.surface": "m", "switching.mass.min": "kg", "switching.mass.max": "kg",
    "switching.feedforward.min": "N", "switching.feedforward.max": "N", "switching.stiffness.min": "N/m",
    "switching.stiffness.max": "N/m", "simulation.duration": "s", "simulation.initial_position": "m",
    "simulation.initial_velocity": "m/s", "simulation.sample_rate": "Hz", "simulation.robot_mass": "kg",
    "noise.bandwidth": "Hz", "noise.density": "ug/sqrt(Hz)",
}
"""Units of the numeric keys of the scenario schema (for axis labels)."""
SETTLING_BAND = 0.05
CHUNK_SIZE = 1024
CERTIFIED_CHUNK_SIZE = 16
"""Grid points per chunk with ``certified_rate`` by default: an LMI search a point, so that local processes
and a cluster share the work and report progress in small steps."""
CERTIFIED_RATE_SECONDS = 0.2
"""About what one point of ``certified_rate`` costs at 16 sectors (one LMI search, bisected), on one core:
an estimate shown with the progress bar, not a measurement (the bar measures it)."""
MAX_POINTS = 10_000_000
DASK_TIMEOUT = 20  # s to connect to a scheduler


# -- the grid --------------------------------------------------------------------------------------
SCALES = ("linear", "log")
"""The spacings of an axis: ``KEY=START:STOP:NUM`` (linear) and ``KEY=START:STOP:NUM:log``."""


@dataclass(frozen=True)
class Axis:
    """A grid of one dotted key of the scenario: linear, ``numpy.linspace(start, stop, num)``, or
    log-spaced, ``numpy.geomspace(start, stop, num)`` (``scale="log"``; both ends positive)."""

    key: str
    start: float
    stop: float
    num: int
    scale: str = "linear"

    @property
    def values(self) -> np.ndarray:
        """The grid values, both ends included: ``numpy.linspace(start, stop, num)``, or for a log axis
        ``numpy.geomspace(start, stop, num)`` (a constant ratio ``(stop/start)^(1/(num-1))``)."""
        if self.scale == "log":
            return np.geomspace(self.start, self.stop, self.num)
        return np.linspace(self.start, self.stop, self.num)

    @property
    def unit(self) -> str:
        """The unit of ``key`` (:data:`KEY_UNITS`), ``""`` when it has none."""
        return KEY_UNITS.get(self.key, "")

    @property
    def label(self) -> str:
        """The axis label ``key [unit]``, or ``key`` alone without a unit."""
        return f"{self.key} [{self.unit}]" if self.unit else self.key


def _numeric_leaves(doc: Mapping[str, Any], prefix: str = "") -> dict[str, float]:
    out: dict[str, float] = {}
    for name, value in doc.items():
        key = f"{prefix}{name}"
        if isinstance(value, Mapping):
            out.update(_numeric_leaves(value, key + "."))
        elif isinstance(value, int | float) and not isinstance(value, bool):
            out[key] = value
    return out


def _number(text: str, what: str, spec: str) -> float:
    try:
        value = math.nan if "_" in text else float(text)  # no Python digit grouping: '1_0' is a typo
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ValueError(f"--vary: expected a finite number for {what} in '{spec}', got '{text}'")
    return value


def parse_vary(text: str, base: Mapping[str, Any]) -> Axis:
    """Parse ``KEY=START:STOP:NUM`` or ``KEY=START:STOP:NUM:log`` against the base scenario's dict.

    Parameters
    ----------
    text
        The argument of ``--vary``: a dotted key of the scenario's TOML document that holds a
        number in ``base`` (``switching.feedforward.max``), and a grid, both ends included: linear,
        or with ``:log`` log-spaced (``START`` and ``STOP`` > 0; e.g. ``environment.stiffness=1e3:1e7:5:log``,
        the powers of ten).
    base
        ``Scenario.to_dict()`` of the base scenario.

    Raises
    ------
    ValueError
        One line naming ``--vary``, what was expected and what was given.

    See Also
    --------
    analysis.sweep.sweep : Runs the axes.
    analysis.sweep.Axis : The result.

    Examples
    --------
    >>> from analysis.sweep import parse_vary
    >>> from hybrid import load_scenario
    >>> keys = load_scenario("example:fig09b_ffmax1200").to_dict()
    >>> parse_vary("switching.feedforward.max=1000:2000:3", keys)
    Axis(key='switching.feedforward.max', start=1000.0, stop=2000.0, num=3, scale='linear')
    >>> parse_vary("environment.stiffness=1e4:1e6:3:log", keys).values.tolist()
    [10000.0, 100000.0, 1000000.0]
    >>> try:
    ...     parse_vary("switching.feedforward.maxx=1000:2000:3", keys)
    ... except ValueError as error:
    ...     print(error)
    --vary: expected a numeric key of the base scenario, got 'switching.feedforward.maxx'
    (did you mean 'switching.feedforward.max'?)
    """
    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ValueError(f"--vary: expected KEY=START:STOP:NUM or KEY=START:STOP:NUM:log, got '{text}'")
    leaves = _numeric_leaves(base)
    if key not in leaves and key in FIELDS:
        raise ValueError(f"--vary: expected a numeric key of the base scenario, got '{key}', a field the base "
                         f"scenario does not have (add its table to the scenario file)")
    if key not in leaves:
        close = difflib.get_close_matches(key, list(leaves), n=1, cutoff=0.6)
        hint = f" (did you mean '{close[0]}'?)" if close else f" (one of {', '.join(sorted(leaves))})"
        raise ValueError(f"--vary: expected a numeric key of the base scenario, got '{key}'{hint}")
    parts = spec.split(":")
    if len(parts) not in (3, 4):
        raise ValueError(f"--vary: expected START:STOP:NUM or START:STOP:NUM:log after '{key}=', got '{spec}'")
    scale = "linear"
    if len(parts) == 4:
        if parts[3] != "log":
            raise ValueError(f"--vary: expected SCALE 'log' (or nothing, a linear grid) in '{text}', got '{parts[3]}'")
        scale = "log"
    start, stop = _number(parts[0], "START", text), _number(parts[1], "STOP", text)
    if scale == "log":
        for name, value in (("START", start), ("STOP", stop)):
            if value <= 0:
                raise ValueError(f"--vary: expected {name} > 0 for a log grid in '{text}', got {value:g}")
    try:
        num = int(parts[2])
    except ValueError:
        raise ValueError(f"--vary: expected an integer NUM >= 1 in '{text}', got '{parts[2]}'") from None
    if num < 1:
        raise ValueError(f"--vary: expected an integer NUM >= 1 in '{text}', got {num}")
    if num == 1 and start != stop:
        raise ValueError(f"--vary: expected START == STOP with NUM = 1 in '{text}', got {start:g} and {stop:g}")
    return Axis(key, start, stop, num, scale)


# -- one chunk ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Chunk:
    """A slice of the grid: what one worker runs (picklable)."""

    base: Mapping[str, Any]
    keys: tuple[str, ...]
    points: tuple[tuple[float, ...], ...]
    metrics: tuple[str, ...]
    sectors: int = 16


def run_chunk(chunk: Chunk, on_points: Callable[[int], Any] | None = None) -> list[tuple[tuple[float, ...], str]]:
    """Run the points of ``chunk`` as columns through :func:`hybrid.simulate_grid` (validated in
    one vectorised pass, no scenario built per point); one ``(metric values, status, note)`` per point.

    ``on_points(n)`` is told of every ``n`` points done (after each certificate, with
    ``certified_rate``; the progress bar of a serial sweep): ``len(chunk.points)`` in all.

    ``note`` says what the ``certified_rate`` is about, or why it is NaN (``""`` without that metric).

    ``status`` is ``"ok"``, ``"invalid: <reason>"`` (the edited document is not a valid scenario)
    or ``"failed: <reason>"`` (the run could not finish, e.g. an event limit).
    """
    from hybrid.grid import simulate_grid  # here: building the CLI parser must not import the engine

    base = scenario_from_dict(chunk.base)
    values = {key: np.array([point[k] for point in chunk.points], dtype=float) for k, key in enumerate(chunk.keys)}
    res = simulate_grid(base, values, settling_band=SETTLING_BAND if "settling_time" in chunk.metrics else None)
    n = len(chunk.points)
    certified, notes = None, [""] * n
    if "certified_rate" in chunk.metrics:
        certified = np.full(n, np.nan)
        ok = [i for i in range(n) if res.status[i] == "ok"]
        rates, ok_notes = certificate_column([res.scenario(i) for i in ok], sectors=chunk.sectors,
                                             on_point=(lambda: on_points(1)) if on_points else None)
        certified[ok] = rates
        for i, note in zip(ok, ok_notes, strict=True):
            notes[i] = note
    values_out = compute_metrics(res, chunk.metrics, sectors=chunk.sectors, certified=certified)
    rows = []
    for i in range(n):
        status = res.status[i]
        if status != "ok" and not status.startswith("invalid: "):
            status = f"failed: {status}"
        rows.append((tuple(float(values_out[m][i]) for m in chunk.metrics), status, notes[i]))
    if on_points is not None:
        on_points(n - (len(ok) if certified is not None else 0))
    return rows


def compute_metrics(res: BatchResult, metrics: Sequence[str], *, sectors: int = 16,
                    certified: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The ``metrics`` of every run of ``res`` (``settling_time`` for ``res.settling_band``, or 0.05);
    ``certified``: the ``certified_rate`` column when it is already computed."""
    out: dict[str, np.ndarray] = {}
    for name in metrics:
        if name == "first_peak":
            out[name] = res.first_peak_force.copy()
        elif name == "sliding_time":
            out[name] = res.sliding_t.copy()
        elif name == "settling_time":
            out[name] = settling_times(res)
        elif name == "final_force_error":
            ff = res.force_reference
            with np.errstate(divide="ignore", invalid="ignore"):
                out[name] = np.where(ff != 0.0, np.abs(res.final_force - ff) / np.abs(ff), np.nan)
        elif name == "certified_rate":
            out[name] = (certified if certified is not None else certified_rates(res.scenarios, sectors=sectors)).copy()
        else:
            raise ValueError(f"metrics: expected names from {', '.join(METRICS)}, got '{name}'")
    ok = res.ok
    for value in out.values():
        value[~ok] = np.nan
    return out


# -- settling time ------------------------------------------------------------------------------------
def settling_times(res: BatchResult, band: float = SETTLING_BAND) -> np.ndarray:
    """The exact settling time of every run of ``res``: the last time ``|f - f(T)| > band |f(T)|``,
    0 if never, NaN if ``f(T) = 0`` or the run failed (:meth:`hybrid.BatchResult.settling_times`,
    the one definition, :func:`hybrid.kernel.settling_time`)."""
    return res.settling_times(band)


# -- certificates of law (39) with one compiled problem ------------------------------------------------
class CertificateSolver:
    """Certified rates over many problems of one sector count, on one compiled cvxpy problem.

    ``proofs.certificates.issuers.search.search_pwq`` runs on
    :func:`proofs.certificates.issuers.search.compiled_problem`, whose
    data (masses, damping ends, jump) are cvxpy Parameters: every problem of a grid reuses the
    same compiled problem (compiled once per process); results are memoised per problem.
    """

    def __init__(self, sectors: int = 16) -> None:
        if isinstance(sectors, bool) or not isinstance(sectors, int) or sectors < 4 or sectors % 4:
            raise ValueError(f"sectors: expected a multiple of 4 (>= 4), got {sectors!r}")
        self.sectors = sectors
        self.memo: dict[tuple, float | None] = {}

    def alpha(self, problem: Any) -> float | None:
        """The certified ``alpha`` of ``problem`` (normalised time), exactly re-checked; ``None`` if not."""
        from proofs.certificates.issuers.search import compiled_problem, search_pwq

        key = (problem.m_min, problem.m_max, problem.zeta, problem.stiffness)
        if key not in self.memo:
            compiled = compiled_problem(problem.sectors, len(dict.fromkeys(problem.zeta)))
            self.memo[key] = search_pwq(problem, compiled=compiled).alpha
        return self.memo[key]


_SOLVERS: dict[int, CertificateSolver] = {}


def _solver(sectors: int) -> CertificateSolver:
    solver = _SOLVERS.get(sectors)
    if solver is None:
        solver = _SOLVERS[sectors] = CertificateSolver(sectors)
    return solver


def certified_rates(scenarios: Sequence[Scenario], *, sectors: int = 16) -> np.ndarray:
    """``certified_rate`` [1/s] of each scenario (see :func:`certificate_column`)."""
    return certificate_column(scenarios, sectors=sectors)[0]


def certificate_column(scenarios: Sequence[Scenario], *, sectors: int = 16,
                       on_point: Callable[[], Any] | None = None) -> tuple[np.ndarray, list[str]]:
    """The ``certified_rate`` [1/s] and its note for each scenario (``on_point()`` after each one).

    The rate is the exactly verified ``alpha sqrt((K_d + K_e) / m_min)``, rounded toward zero, of the
    piecewise-quadratic function of the masses: the certificate's rate for law (39) or no law, its
    rate toward the band (``rate_to_band``) for law (56) alone or with law (39). It is NaN where no
    such certificate covers the scenario (decided by
    :func:`proofs.certificates.checkers.scope.certificate_scope`, as ``impswitch certify`` decides it), where none is
    found, or where the normalised problem is beyond the solver (that point only); the note
    says which: ``certified: ...`` (with the number of sectors: fewer than the 40 of ``impswitch
    certify`` by default, so a lower rate than ``certify`` gives for the same scenario), ``not certified:
    ...``, ``not covered: <reason>``, ``not stable: <reason>``, ``not a rate: ...`` or ``cannot decide:
    <error>``.
    """
    from proofs.certificates.checkers.exact import float_toward_zero, rate_lower_bound
    from proofs.certificates.checkers.scope import (
        FEEDFORWARD_BAND,
        MASS_FEEDFORWARD_BAND,
        PIECEWISE_QUADRATIC,
        certificate_scope,
    )
    from proofs.certificates.issuers.search import build_problem

    rates, notes = np.full(len(scenarios), np.nan), []
    for i, sc in enumerate(scenarios):
        if i and on_point is not None:
            on_point()
        scope = certificate_scope(sc)
        if scope.kind is None:
            notes.append(("not stable: " if scope.verdict == "not-stable" else "not covered: ") + scope.reason)
            continue
        if scope.kind not in (PIECEWISE_QUADRATIC, FEEDFORWARD_BAND, MASS_FEEDFORWARD_BAND):
            notes.append(f"not a rate: a {scope.kind} certificate covers this scenario (impswitch certify)")
            continue
        try:
            problem = build_problem(sc, sectors=sectors)
            alpha = _solver(sectors).alpha(problem)
        except (ArithmeticError, ValueError) as err:  # e.g. a normalised damping beyond double precision
            notes.append(f"cannot decide: {type(err).__name__}: {err}")
            continue
        if alpha is None:
            notes.append("not certified: no piecewise-quadratic function found")
            continue
        K_lo = Fraction(sc.impedance.stiffness) + Fraction(sc.environment.stiffness)
        rates[i] = float_toward_zero(rate_lower_bound(Fraction(alpha), K_lo, problem.m_min))
        notes.append(f"certified: ideal loop, contact dynamics, {sectors} sectors"
                     + ("" if scope.kind == PIECEWISE_QUADRATIC else ", the rate toward the band"))
    if scenarios and on_point is not None:
        on_point()
    return rates, notes


def certificate_map(base_scenario: Scenario, m_min_values: Sequence[float], m_max_values: Sequence[float], *,
                    sectors: int = 16) -> np.ndarray:
    """The certified ``alpha`` (normalised time, as ``search_pwq(...).alpha``) over a grid of the
    masses of law (39), on one compiled problem.

    Parameters
    ----------
    base_scenario
        Gives the impedance and the environment (its own switching laws are replaced).
    m_min_values, m_max_values
        The grid; ``out[i, j]`` is for ``(m_min_values[i], m_max_values[j])``.
    sectors
        Number of sectors of the piecewise-quadratic function.

    Returns
    -------
    numpy.ndarray
        Shape ``(len(m_min_values), len(m_max_values))``; NaN where ``m_min > m_max``, a mass is not
        positive, or nothing was certified.
    """
    from hybrid import MassSwitching
    from proofs.certificates.issuers.search import build_problem

    out = np.full((len(m_min_values), len(m_max_values)), np.nan)
    others = tuple(law for law in base_scenario.switching if not isinstance(law, MassSwitching))
    for i, m_min in enumerate(m_min_values):
        for j, m_max in enumerate(m_max_values):
            try:
                sc = Scenario(base_scenario.impedance, base_scenario.environment,
                              (MassSwitching(float(m_min), float(m_max)), *others), base_scenario.duration)
            except ScenarioError:
                continue
            problem = build_problem(sc, sectors=sectors)
            alpha = _solver(sectors).alpha(problem)
            if alpha is not None:
                out[i, j] = alpha
    return out


# -- the sweep -------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepResult:
    """The rows of a sweep in grid order (the first axis varies slowest).

    See Also
    --------
    analysis.sweep.sweep : What returns it.

    Examples
    --------
    >>> import dataclasses
    >>> from analysis.sweep import parse_vary, sweep
    >>> from hybrid import load_scenario
    >>> base = dataclasses.replace(load_scenario("example:fig09b_ffmax1200"), duration=0.1)
    >>> axis = parse_vary("switching.feedforward.max=1000:2000:3", base.to_dict())
    >>> result = sweep(base, [axis], metrics=["first_peak", "sliding_time"], progress=False)
    >>> print(result.csv_text().splitlines()[0])
    switching_feedforward_max_N,first_peak_N,sliding_time_s,status
    >>> result.grid("sliding_time").shape
    (3,)
    """

    axes: tuple[Axis, ...]
    metrics: tuple[str, ...]
    points: np.ndarray
    values: np.ndarray
    status: tuple[str, ...]
    seconds: float = field(default=0.0, compare=False)
    notes: tuple[str, ...] = ()
    name: str = field(default="(unnamed)", compare=False)
    """How the titles name the base scenario (``sweep(name=...)``; the CLI: its SCENARIO argument)."""

    def title(self, metric: str) -> str:
        """The title of ``metric``'s heatmap: the metric with its unit, the base scenario, and the value
        of every axis after the first two (the plotted slice)."""
        title = f"{metric} [{METRICS[metric]}], base scenario {self.name}"
        extra = self.axes[2:]
        if extra:
            title += " at " + ", ".join(f"{a.key} = {a.values[0]:g} {a.unit}".rstrip() for a in extra)
        return title

    def column(self, metric: str) -> np.ndarray:
        """The values of ``metric``, one per parameter set, in grid order.

        Raises
        ------
        ValueError
            When ``metric`` is not one of ``metrics``.
        """
        return self.values[:, self.metrics.index(metric)]

    def grid(self, metric: str) -> np.ndarray:
        """The metric as an array of shape ``(num_0, num_1, ...)``."""
        return self.column(metric).reshape(tuple(a.num for a in self.axes))

    def columns(self) -> list[str]:
        """The CSV header (:mod:`analysis.columns`): the axes and the metrics with their units, ``status``
        and, with ``certified_rate``, ``certified_rate_note``."""
        from .columns import check_columns, column

        noted = "certified_rate" in self.metrics
        return check_columns([column(a.key, a.unit) for a in self.axes]
                             + [column(m, METRICS[m]) for m in self.metrics] + ["status"]
                             + (["certified_rate_note"] if noted else []))

    def csv_text(self) -> str:
        """The CSV document: one row per parameter set (the varied values, the metrics, the status)."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        noted = "certified_rate" in self.metrics
        writer.writerow(self.columns())
        notes = self.notes or ("",) * len(self.status)
        for point, values, status, note in zip(self.points, self.values, self.status, notes, strict=True):
            writer.writerow([repr(float(x)) for x in point] + [repr(float(x)) for x in values] + [status]
                            + ([note] if noted else []))
        return buf.getvalue()

    def write_csv(self, path: str | Path) -> Path:
        """Write :meth:`csv_text` to ``path`` (UTF-8) and return the path."""
        path = Path(path)
        path.write_bytes(self.csv_text().encode("utf-8"))
        return path

    def nan_reasons(self, metric: str) -> list[str]:
        """Why the metric is NaN where it is (the grey cells of its heatmap): one phrase per reason
        present, in a fixed order; ``[]`` if it is never NaN. Over the whole grid (see :meth:`write_heatmaps`
        for the plotted slice)."""
        return _nan_reasons(metric, self.column(metric), self.status, self.notes)

    def write_heatmaps(self, directory: str | Path) -> list[Path]:
        """One PNG per metric: a heatmap over the first two axes (a line over one axis; further axes
        at their first value). Grey cells (gaps in a line) are NaN; a legend under the plot says why."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Patch

        directory = Path(directory)
        paths = []
        shape = tuple(a.num for a in self.axes)
        status = np.array(self.status, dtype=object).reshape(shape)
        notes = np.array(self.notes or ("",) * len(self.status), dtype=object).reshape(shape)
        for metric in self.metrics:
            unit = METRICS[metric]
            data = self.grid(metric)
            extra = self.axes[2:]
            shown_status, shown_notes = status, notes
            if extra:
                where = (slice(None), slice(None)) + (0,) * len(extra)
                data, shown_status, shown_notes = data[where], status[where], notes[where]
            reasons = _nan_reasons(metric, data.ravel(), tuple(shown_status.ravel()), tuple(shown_notes.ravel()))
            fig, ax = plt.subplots(figsize=(7.0, 5.0))
            fig.subplots_adjust(left=0.14, right=0.97, bottom=0.11 + 0.04 * (1 + len(reasons)) if reasons else 0.11,
                                top=0.92)
            if len(self.axes) == 1:
                ax.plot(self.axes[0].values, data, marker=".", lw=1.0)
                ax.set_xscale(self.axes[0].scale)
                ax.set_xlabel(self.axes[0].label)
                ax.set_ylabel(f"{metric} [{unit}]")
                what = "gaps (NaN)"
            else:
                a0, a1 = self.axes[0], self.axes[1]
                e0, e1 = _edges(a0.values, a0.scale), _edges(a1.values, a1.scale)  # cells of equal size on the scale
                cmap = matplotlib.colormaps["viridis"].with_extremes(bad=NAN_GREY)  # NaN: see the legend
                if a0.scale == a1.scale == "linear":
                    image = ax.imshow(np.ma.masked_invalid(data.T), origin="lower", aspect="auto",
                                      interpolation="nearest", extent=(e0[0], e0[-1], e1[0], e1[-1]), cmap=cmap)
                else:  # a log axis: cells between the geometric midpoints, on log-scaled axes
                    image = ax.pcolormesh(e0, e1, np.ma.masked_invalid(data.T), cmap=cmap)
                    ax.set_xscale(a0.scale)
                    ax.set_yscale(a1.scale)
                fig.colorbar(image, ax=ax, label=f"{metric} [{unit}]")
                ax.set_xlabel(a0.label)
                ax.set_ylabel(a1.label)
                what = "grey (NaN)"
            if reasons:
                text = "\n".join([f"{what}:", *(textwrap.fill(r, 95) for r in reasons)])
                ax.legend(handles=[Patch(facecolor=NAN_GREY, edgecolor="0.5", label=text)], loc="upper left",
                          bbox_to_anchor=(-0.12, -0.11), fontsize=8, frameon=False, handlelength=1.5)
            ax.set_title(self.title(metric), fontsize=10)
            path = directory / f"{metric}.png"
            fig.savefig(path, dpi=110)
            plt.close(fig)
            paths.append(path)
        return paths


NAN_GREY = "0.85"
"""The colour of a NaN cell in a heatmap."""
_NAN_MEANING = {
    "first_peak": "no force peak in the run",
    "sliding_time": "no sliding regime in the run",
    "settling_time": "final force f(T) = 0 N (no band to settle in)",
    "final_force_error": "ff = 0 N (no relative error)",
    "certified_rate": "no certificate (the reason is in the CSV column certified_rate_note)",
}


def _nan_reasons(metric: str, values: np.ndarray, status: Sequence[str], notes: Sequence[str]) -> list[str]:
    """The reasons of the NaN ``values`` of ``metric``: one phrase per kind present, with its count
    (for ``certified_rate``, the kinds of ``notes``: ``not covered``, ``not certified``, ...)."""
    counts: dict[str, int] = {}
    for value, st, note in zip(values, status, notes, strict=True):
        if not math.isnan(value):
            continue
        if st.startswith("invalid"):  # "invalid: FIELD: expected ...": grouped by the field at fault
            field = st.split(":")[1].strip() if st.count(":") >= 2 else "?"
            kind = f"invalid parameter set, {field} (CSV column status)"
        elif st.startswith("failed"):
            kind = "the run failed (CSV column status)"
        elif metric == "certified_rate" and note:
            kind = f"{note.split(':')[0]} (CSV column certified_rate_note)"
        else:
            kind = _NAN_MEANING.get(metric, "no value")
        counts[kind] = counts.get(kind, 0) + 1
    return [f"{kind}: {n} cell{'s' if n > 1 else ''}" for kind, n in counts.items()]


def _edges(values: np.ndarray, scale: str = "linear") -> np.ndarray:
    """Cell edges around grid values (a unit cell for a single value); on a log axis the edges of the
    logarithms (geometric midpoints; a factor 10 about a single value)."""
    if scale == "log":
        return 10.0 ** _edges(np.log10(values))
    if values.size == 1:
        return np.array([values[0] - 0.5, values[0] + 0.5])
    mid = 0.5 * (values[1:] + values[:-1])
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def sweep(base: Scenario, axes: Sequence[Axis], *, metrics: Sequence[str] = DEFAULT_METRICS,
          workers: int | None = None, dask: Any = None, chunk_size: int | None = None, sectors: int = 16,
          progress: bool = True, name: str = "(unnamed)") -> SweepResult:
    """Run the grid of ``axes`` over ``base`` in chunks and compute ``metrics``.

    Parameters
    ----------
    base
        The base scenario; its structure must be one :func:`hybrid.simulate_grid` supports.
    axes
        The varied keys (distinct), e.g. from :func:`parse_vary`.
    metrics
        Names from :data:`METRICS`.
    workers
        Run the chunks in this many local processes (``concurrent.futures.ProcessPoolExecutor``).
    dask
        A scheduler address (``tcp://host:port``) or a ``distributed.Client``: run the chunks on
        that dask cluster.
    chunk_size
        Grid points per chunk (the chunks, hence the results, do not depend on the executor); default
        :data:`CHUNK_SIZE`, or :data:`CERTIFIED_CHUNK_SIZE` with ``certified_rate``. The results do not
        depend on it either.
    sectors
        Sectors of the certificates (``certified_rate``).
    progress
        Show a progress bar on stderr for runs longer than half a second.
    name
        How the heatmaps' titles name the base scenario (``impswitch sweep``: ``example:NAME`` or the
        file's name).

    Raises
    ------
    ValueError
        On an unsupported base scenario or invalid settings (one line naming the argument).

    See Also
    --------
    analysis.sweep.parse_vary : An axis from ``KEY=START:STOP:NUM``.
    analysis.sweep.SweepResult : The result.
    hybrid.simulate_grid : The engine it runs the points on.

    Examples
    --------
    >>> import dataclasses
    >>> from analysis.sweep import parse_vary, sweep
    >>> from hybrid import load_scenario
    >>> base = dataclasses.replace(load_scenario("example:fig09b_ffmax1200"), duration=0.1)
    >>> axis = parse_vary("switching.feedforward.max=1000:2000:3", base.to_dict())
    >>> result = sweep(base, [axis], metrics=["first_peak", "sliding_time"], progress=False)
    >>> result.status
    ('ok', 'ok', 'ok')
    >>> result.grid("first_peak").round(1)  # [N]: law (56) acts after the first peak
    array([1969.1, 1969.1, 1969.1])
    >>> result.grid("sliding_time").round(4)  # [s]: no regime without a band; a wider band slides sooner
    array([   nan, 0.0628, 0.0314])
    """
    axes = tuple(axes)
    metrics = tuple(metrics)
    if not axes:
        raise ValueError("axes: expected at least one --vary KEY=START:STOP:NUM, got none")
    for a in axes:
        if a.scale not in SCALES or (a.scale == "log" and not (a.start > 0 and a.stop > 0)):
            raise ValueError(f"axes: expected a linear axis or a log axis of positive ends, got {a}")
    keys = tuple(a.key for a in axes)
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise ValueError(f"--vary: expected distinct keys, got '{dup}' twice")
    bad = [m for m in metrics if m not in METRICS]
    if bad or not metrics:
        raise ValueError(f"--metric: expected names from {', '.join(METRICS)}, got '{bad[0] if bad else ''}'")
    if len(set(metrics)) != len(metrics):
        raise ValueError("--metric: expected distinct names, got a repeated one")
    if chunk_size is None:
        chunk_size = CERTIFIED_CHUNK_SIZE if "certified_rate" in metrics else CHUNK_SIZE
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise ValueError(f"--chunk-size: expected an integer >= 1, got {chunk_size!r}")
    check_executor(workers, dask)
    total = math.prod(a.num for a in axes)
    if total > MAX_POINTS:
        raise ValueError(f"--vary: expected at most {MAX_POINTS} grid points in all, got {total}")
    if base.sampling is not None:
        raise ValueError("base: expected a scenario without simulation.sample_rate (sweeps run the exact engine), "
                         f"got one at {base.sampling.rate:g} Hz")
    doc = base.to_dict()
    grid = list(itertools.product(*(a.values.tolist() for a in axes)))
    chunks = [Chunk(doc, keys, tuple(grid[k:k + chunk_size]), metrics, sectors)
              for k in range(0, len(grid), chunk_size)]
    start = time.perf_counter()
    certifying = "certified_rate" in metrics
    desc = ("sweep (certified_rate: an LMI search a point, about "
            f"{CERTIFIED_RATE_SECONDS:g} s each at 16 sectors)" if certifying else "sweep")
    with progress_bar(total, desc, unit="points", enabled=progress and (len(chunks) > 1 or certifying),
                      every_step=certifying) as bar:
        results = _execute(chunks, workers, dask, bar)
    rows = [row for chunk_rows in results for row in chunk_rows]
    values = np.array([r[0] for r in rows], dtype=float).reshape(total, len(metrics))
    return SweepResult(axes, metrics, np.array(grid, dtype=float).reshape(total, len(axes)), values,
                       tuple(r[1] for r in rows), time.perf_counter() - start, tuple(r[2] for r in rows), name)


def check_executor(workers: Any, dask: Any) -> None:
    """Validate ``--workers`` / ``--dask`` (the messages of ``sweep`` and ``certify``).

    Raises
    ------
    ValueError
        On a count that is not an integer >= 1, both executors, or an empty scheduler address.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"--workers: expected an integer >= 1, got {workers!r}")
    if workers is not None and dask is not None:
        raise ValueError("--workers/--dask: expected one executor, got both")
    if isinstance(dask, str) and not dask.strip():
        raise ValueError("--dask: expected a scheduler address such as tcp://127.0.0.1:8786, got ''")


@contextmanager
def parallel_map(workers: int | None = None, dask: Any = None) -> Iterator[Callable[..., list]]:
    """A ``map(f, *iterables) -> list`` (results in order) that runs the calls in ``workers`` local
    processes (``concurrent.futures.ProcessPoolExecutor``), on the dask.distributed scheduler ``dask``
    (an address or a ``distributed.Client``), or serially when both are ``None``: the executors of
    ``sweep``, for any pure picklable function (the cells of ``certify`` over an environment box).

    Raises
    ------
    ValueError
        On invalid settings (:func:`check_executor`).
    """
    check_executor(workers, dask)
    if dask is not None:
        import distributed

        client = distributed.Client(dask, timeout=DASK_TIMEOUT) if isinstance(dask, str) else dask
        try:
            yield lambda f, *its: client.gather(client.map(f, *its, pure=False))
        finally:
            if client is not dask:
                client.close()
    elif workers is not None:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers) as pool:
            yield lambda f, *its: list(pool.map(f, *its))
    else:
        yield lambda f, *its: list(map(f, *its))


def _execute(chunks: list[Chunk], workers: int | None, dask: Any, bar: Any) -> list:
    results: list = [None] * len(chunks)
    if dask is not None:
        import distributed

        client = distributed.Client(dask, timeout=DASK_TIMEOUT) if isinstance(dask, str) else dask
        as_completed = distributed.as_completed
        try:
            futures = client.map(run_chunk, chunks, pure=False)
            index = {f.key: k for k, f in enumerate(futures)}
            for future in as_completed(futures):
                k = index[future.key]
                results[k] = future.result()
                bar.update(len(chunks[k].points))
        finally:
            if client is not dask:
                client.close()
        return results
    if workers is not None:
        from concurrent.futures import ProcessPoolExecutor
        from concurrent.futures import as_completed as completed

        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(run_chunk, chunk): k for k, chunk in enumerate(chunks)}
            for future in completed(futures):
                k = futures[future]
                results[k] = future.result()
                bar.update(len(chunks[k].points))
        return results
    for k, chunk in enumerate(chunks):
        results[k] = run_chunk(chunk, bar.update)  # point by point: a certificate takes a while
    return results
