"""Many runs at once: :func:`simulate_batch` over scenarios and :func:`simulate_grid` over columns.

Both run the one engine (:func:`hybrid.kernel.run_rows`, compiled, a ``prange`` over rows) that
:func:`hybrid.simulate` runs for one scenario, so a row of a batch is the same run, event by event,
bit for bit. Every feature is on every path: the mass (39), feedforward (56) and stiffness (52)
laws, every sliding policy, linear and unilateral contact; scenarios of different structures may
share a batch. The sampled-data loop is :func:`hybrid.simulate_sampled`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import kernel as K
from .automaton import Mode, mode_of
from .columns import validate_columns
from .engine import (
    KINDS,
    SURFACES,
    RunArrays,
    build_events,
    run_table,
    settling_of,
    sliding_mode_of,
    status_error,
)
from .errors import EventLimitError, HybridModelError, ScenarioError
from .records import DEFAULT_MAX_EVENTS, Event, Peak, SlidingMode, State, check_band, check_count
from .rows import scenario_row
from .scenario import Scenario, edit_document, scenario_from_dict
from .sliding import EQUATIONS

__all__ = ["BatchResult", "simulate_batch", "simulate_grid", "SURFACES", "KINDS", "EQUATIONS", "SLIDING_CODE"]

SLIDING_CODE = K.SLIDING
"""The mode code of a Filippov sliding regime (``mode_after`` of a sliding start)."""
SETTLING_BAND = 0.05


def _int(a: np.ndarray, fill: int = -1) -> np.ndarray:
    out = np.where(np.isnan(a), fill, a)
    return out.astype(np.int64)


@dataclass(frozen=True, eq=False)
class BatchResult:
    """The outcome of :func:`simulate_batch` or :func:`simulate_grid`: one row per run.

    Per-run columns (length ``N``) are properties: ``first_peak_t``, ``first_peak_force``,
    ``sliding_t``, ``sliding_position``, ``sliding_force``, ``final_position``, ``final_velocity``,
    ``final_force``, ``settling_time`` (with a settling band), ``start_mode``. With the events
    recorded (``record=True``), ``(N, E)`` arrays padded with NaN (floats) or -1 (codes) beyond
    ``counts[i]``: ``t``, ``kind`` (into :data:`KINDS`), ``surface`` (into :data:`SURFACES`),
    ``position``, ``velocity``, ``force``, ``direction``, ``mode_before``, ``mode_after`` (the
    kernel's mode codes, :mod:`hybrid.kernel`; :data:`SLIDING_CODE` for a sliding regime),
    ``predicted``, ``equation`` (into :data:`EQUATIONS`), ``filippov`` (1 / 0, -1 for none),
    ``t_error_bound``; and the segments ``segment_t0``, ``segment_t1``, ``segment_x0``,
    ``segment_w0``, ``segment_v0``, ``segment_mode``.

    ``result[i]`` is the :class:`~hybrid.Trajectory` of run ``i`` (run again with its records
    when they were not kept): every row satisfies the :class:`~hybrid.TrajectoryLike` protocol.

    Attributes
    ----------
    status
        ``"ok"``, or the message of the error that stopped the run (with ``errors="record"``;
        its results are then NaN), or ``"invalid: ..."`` for a grid row that is not a valid scenario.

    See Also
    --------
    hybrid.simulate_grid : What returns it, for columns of one scenario.
    hybrid.simulate_batch : What returns it, for a list of scenarios.
    hybrid.Trajectory : The result of one run.

    Examples
    --------
    >>> import numpy as np
    >>> from hybrid import load_scenario, simulate_grid
    >>> result = simulate_grid(load_scenario("example:paper_mass"), {"switching.mass.max": np.array([20.0, 50.0])})
    >>> len(result), result.ok.tolist()
    (2, [True, True])
    >>> row = result[0]  # one run, with the interface of a Trajectory
    >>> round(row.peaks[0].force, 1)
    1688.4
    """

    P: np.ndarray
    F: np.ndarray
    OUT: np.ndarray
    status: tuple[str, ...]
    scenario_of: Callable[[int], Scenario] = field(repr=False)
    EV: np.ndarray | None = field(default=None, repr=False)
    SG: np.ndarray | None = field(default=None, repr=False)
    settling_band: float | None = None
    max_events: int = DEFAULT_MAX_EVENTS
    fast_forward: bool = True
    _scenarios: tuple[Scenario, ...] | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return int(self.OUT.shape[0])

    @property
    def scenarios(self) -> tuple[Scenario, ...]:
        """The scenarios, in order (built on demand for a grid; ``None`` for its invalid rows)."""
        if self._scenarios is not None:
            return self._scenarios
        return tuple(self.scenario_of(i) if self.status[i] != "invalid" and not self.status[i].startswith("invalid")
                     else None for i in range(len(self)))

    def scenario(self, i: int) -> Scenario:
        """The scenario of run ``i``."""
        return self._scenarios[i] if self._scenarios is not None else self.scenario_of(i)

    @property
    def ok(self) -> np.ndarray:
        """``True`` for the runs that completed."""
        return self.OUT[:, K.O_STATUS] == K.E_OK

    def _col(self, c: int) -> np.ndarray:
        return self.OUT[:, c].copy()

    first_peak_t = property(lambda self: self._col(K.O_PKT), doc="The first force peak's time [s] (NaN if none).")
    first_peak_force = property(lambda self: self._col(K.O_PKF), doc="The first force peak [N] (NaN if none).")
    sliding_t = property(lambda self: self._col(K.O_SLT), doc="The onset of a sliding regime [s] (NaN if none).")
    sliding_position = property(lambda self: self._col(K.O_SLX), doc="The position of the sliding onset [m].")
    sliding_force = property(lambda self: self._col(K.O_SLF), doc="The contact force at the sliding onset [N].")
    final_position = property(lambda self: self._col(K.O_XT), doc="The position at the end [m].")
    final_velocity = property(lambda self: self._col(K.O_VT), doc="The velocity at the end [m/s].")
    final_force = property(lambda self: self._col(K.O_FT), doc="The contact force at the end [N].")
    sliding_equivalent_feedforward = property(lambda self: self._col(K.O_SLFFEQ),
                                              doc="The equivalent feedforward of the sliding regime [N].")
    sliding_minus = property(lambda self: _int(self.OUT[:, K.O_SLMC]), doc="The mode code below xdot = 0.")
    sliding_plus = property(lambda self: _int(self.OUT[:, K.O_SLPC]), doc="The mode code above xdot = 0.")
    sliding_contact = property(lambda self: self.OUT[:, K.O_SLCON] == 1.0, doc="Sliding in contact.")
    force_reference = property(lambda self: self.P[:, K.P_FF].copy(),
                               doc="The force reference [N] (impedance.feedforward).")
    start_mode = property(lambda self: _int(self.OUT[:, K.O_SCODE]), doc="The start mode code (-1: sliding).")

    @property
    def settling_time(self) -> np.ndarray:
        """The exact settling time of every run for :attr:`settling_band` (see :meth:`settling_times`)."""
        return self.settling_times(SETTLING_BAND if self.settling_band is None else self.settling_band)

    # -- recorded events and segments --------------------------------------------------------------
    def _need(self, what: str) -> tuple[np.ndarray, np.ndarray]:
        if self.EV is None or self.SG is None:
            raise ValueError(f"{what}: expected a BatchResult with its events recorded (record=True), got one "
                             "without; result[i] runs one row again with them")
        return self.EV, self.SG

    @property
    def counts(self) -> np.ndarray:
        """Number of events per run."""
        return np.nan_to_num(self.OUT[:, K.O_NEV]).astype(np.int64)

    @property
    def segment_counts(self) -> np.ndarray:
        """Number of segments per run."""
        return np.nan_to_num(self.OUT[:, K.O_NSG]).astype(np.int64)

    def _ev(self, c: int) -> np.ndarray:
        return self._need("events")[0][:, :, c].copy()

    t = property(lambda self: self._ev(K.EV_T), doc="Event times [s].")
    position = property(lambda self: self._ev(K.EV_X), doc="Positions at the events [m].")
    velocity = property(lambda self: self._ev(K.EV_V), doc="Velocities at the events [m/s].")
    force = property(lambda self: self._ev(K.EV_F), doc="Contact forces at the events [N].")
    t_error_bound = property(lambda self: self._ev(K.EV_BOUND), doc="A-posteriori bounds on the event times [s].")
    kind = property(lambda self: _int(self._ev(K.EV_KIND)), doc="Event kinds, into KINDS.")
    direction = property(lambda self: _int(self._ev(K.EV_DIR), 0), doc="Signs of the guards after the events.")
    mode_before = property(lambda self: _int(self._ev(K.EV_BCODE)), doc="Mode codes before the events.")
    mode_after = property(lambda self: _int(self._ev(K.EV_ACODE)), doc="Mode codes after the events.")
    predicted = property(lambda self: _int(self._ev(K.EV_PRED)), doc="Analytic predictions (1/0, -1 none).")
    equation = property(lambda self: _int(self._ev(K.EV_EQ)), doc="Equations of the predictions, into EQUATIONS.")
    filippov = property(lambda self: _int(self._ev(K.EV_FIL)), doc="Filippov verdicts (1/0, -1 none).")

    @property
    def surface(self) -> np.ndarray:
        """Event surfaces, into :data:`SURFACES`."""
        bits = _int(self._ev(K.EV_SURF), 0)
        out = np.full(bits.shape, -1, dtype=np.int64)
        for i in range(len(SURFACES)):
            out[bits == (1 << i)] = i
        return out

    def _sg(self, c: int) -> np.ndarray:
        return self._need("segments")[1][:, :, c].copy()

    segment_t0 = property(lambda self: self._sg(K.SG_T0), doc="Segment start times [s].")
    segment_t1 = property(lambda self: self._sg(K.SG_T1), doc="Segment end times [s].")
    segment_x0 = property(lambda self: self._sg(K.SG_X0), doc="Segment start positions [m].")
    segment_w0 = property(lambda self: self._sg(K.SG_W0), doc="Segment start deviations from the equilibrium [m].")
    segment_v0 = property(lambda self: self._sg(K.SG_V0), doc="Segment start velocities [m/s].")
    segment_mode = property(lambda self: _int(self._sg(K.SG_CODE)), doc="Segment mode codes.")

    # -- records of one run ----------------------------------------------------------------------
    def _arrays(self, i: int) -> RunArrays:
        if self.EV is not None and self.SG is not None and not self.status[i].startswith("invalid: "):
            ne, ns = int(self.OUT[i, K.O_NEV]), int(self.OUT[i, K.O_NSG])
            return RunArrays(self.P[i], self.F[i], self.EV[i, :ne], self.SG[i, :ns], self.OUT[i])
        from .engine import run_scenario

        return run_scenario(self.scenario(i), max_events=self.max_events, fast_forward=self.fast_forward)

    def __getitem__(self, i: int) -> Any:
        """The :class:`~hybrid.Trajectory` of run ``i``."""
        from .simulate import Trajectory, automaton_for

        if self.status[i] != "ok":
            raise ValueError(f"result[{i}]: expected a run that completed, got status '{self.status[i]}'")
        sc = self.scenario(i)
        return Trajectory(sc, self._arrays(i), automaton_for(sc))

    def mode(self, i: int, code: int, ff: float | None = None) -> Mode:
        """The :class:`~hybrid.Mode` of run ``i`` with the mode code ``code`` (``ff``: its feedforward,
        needed for a readjusted one)."""
        sc = self.scenario(i)
        if ff is None:
            fl = sc.feedforward_law
            ff = sc.impedance.feedforward if fl is None else (fl.ff_max if (code >> 3) == 1 else fl.ff_min)
        return mode_of(sc, int(code), float(ff))

    def events(self, i: int) -> tuple[Event, ...]:
        """The events of run ``i`` as the :class:`hybrid.records.Event` records of :func:`~hybrid.simulate`."""
        run = self._arrays(i)
        sc = self.scenario(i)
        return build_events(sc, run.ev, sliding_mode_of(sc, run.out), Mode)

    def sliding_mode(self, i: int) -> SlidingMode | None:
        """The :class:`~hybrid.SlidingMode` run ``i`` ends in, or ``None``."""
        return sliding_mode_of(self.scenario(i), self.OUT[i])

    def settling_times(self, band: float = SETTLING_BAND) -> np.ndarray:
        """The exact settling time of every run (:func:`hybrid.kernel.settling_time`, the one
        definition): the last time ``|f - f(T)| > band |f(T)|``, 0 if never, NaN if ``f(T) = 0`` or
        the run failed."""
        band = check_band("band", band)
        if self.settling_band is not None and band == self.settling_band:
            return self.OUT[:, K.O_SETTLE].copy()
        out = np.full(len(self), np.nan)
        for i in np.flatnonzero(self.ok):
            out[i] = settling_of(self._arrays(int(i)), band)
        return out

    def first_peak(self, i: int) -> Peak | None:
        """The first force peak of run ``i`` (``Trajectory.peaks[0]``), or ``None``."""
        t = float(self.OUT[i, K.O_PKT])
        return None if math.isnan(t) else Peak(t, float(self.OUT[i, K.O_PKF]))

    def sliding(self, i: int) -> State | None:
        """The sliding onset of run ``i`` (``Trajectory.sliding``), or ``None``."""
        t = float(self.OUT[i, K.O_SLT])
        return None if math.isnan(t) else State(t, float(self.OUT[i, K.O_SLX]), 0.0, float(self.OUT[i, K.O_SLF]))

    def final_t_array(self) -> np.ndarray:
        """The end time of every run [s]."""
        return self.P[:, K.P_T].copy()

    def final(self, i: int) -> State:
        """The final state of run ``i`` (``Trajectory.final``)."""
        return State(float(self.P[i, K.P_T]), float(self.OUT[i, K.O_XT]), float(self.OUT[i, K.O_VT]),
                     float(self.OUT[i, K.O_FT]))


def _check_settings(max_events: Any, errors: Any, flags: Mapping[str, Any]) -> int:
    """The settings of a batch checked; returns ``max_events`` as an ``int``."""
    max_events = check_count("max_events", max_events)
    if errors not in ("raise", "record"):
        raise ValueError(f'errors: expected "raise" or "record", got {errors!r}')
    for name, value in flags.items():
        if not isinstance(value, bool):
            raise ValueError(f"{name}: expected True or False, got {value!r}")
    return max_events


def _statuses(OUT: np.ndarray, EV: np.ndarray | None, max_events: int, errors: str,
              scenario_of: Callable[[int], Scenario], invalid: Sequence[str] | None = None) -> tuple[str, ...]:
    """``"ok"`` per completed run, else the message of its error (raised with ``errors="raise"``);
    the rows with a message in ``invalid`` keep it. Only the rows that are not ok cost Python work."""
    status = ["ok"] * OUT.shape[0]
    bad = np.flatnonzero(OUT[:, K.O_STATUS] != K.E_OK)
    for i in bad.tolist():
        if invalid is not None and invalid[i]:
            status[i] = invalid[i]
            continue
        code = int(OUT[i, K.O_STATUS])
        if EV is None and code == K.E_LIMIT:  # the surface of the limit needs the events: run it again
            from .engine import run_scenario

            try:
                run_scenario(scenario_of(i), max_events=max_events, fast_forward=True)
            except (EventLimitError, HybridModelError, ScenarioError) as err:
                if errors == "raise":
                    raise
                status[i] = str(err)
            continue
        ev = EV[i, :int(OUT[i, K.O_NEV])] if EV is not None else np.empty((0, K.NEV))
        err = status_error(code, OUT[i], ev, max_events, scenario_of(i))
        if errors == "raise":
            raise err
        status[i] = str(err)
    return tuple(status)


def simulate_batch(scenarios: Sequence[Scenario], *, max_events: int = DEFAULT_MAX_EVENTS, fast_forward: bool = True,
                   errors: str = "raise", record: bool = True, settling_band: float | None = None,
                   extrema: bool = False) -> BatchResult:
    """Simulate N scenarios exactly, event by event, in parallel (the engine of :func:`hybrid.simulate`).

    Parameters
    ----------
    scenarios
        The scenarios; any structure (laws, policies, contact models) and any mix of them, without
        a sample rate.
    max_events
        Bound on the number of events of each run (as :func:`hybrid.simulate`).
    fast_forward
        Complete a run by exact scaling once it repeats a cycle (:mod:`hybrid.cycles`).
    errors
        ``"raise"``: the first run that fails raises; ``"record"``: its message goes to
        :attr:`BatchResult.status` and its results are NaN, the other runs go on.
    record
        Keep every run's events and segments (``False``: the summaries only, for large batches).
    settling_band
        Also compute the exact settling time in the run for this band (e.g. 0.05).
    extrema
        Kept for compatibility: the settling time of any band is computed from the recorded segments.

    Raises
    ------
    ValueError
        On invalid settings or a scenario with a sample rate.
    TypeError
        If an element is not a :class:`~hybrid.Scenario`.

    See Also
    --------
    hybrid.simulate_grid : Many points of one scenario, without building the scenarios.
    hybrid.simulate : One run.
    hybrid.BatchResult : The result.

    Examples
    --------
    >>> import dataclasses
    >>> from hybrid import load_scenario, simulate_batch
    >>> base = load_scenario("example:paper_mass")
    >>> batch = simulate_batch([dataclasses.replace(base, duration=d) for d in (0.02, 0.05)])
    >>> batch.status
    ('ok', 'ok')
    >>> [round(batch[i].final.t, 3) for i in range(len(batch))]
    [0.02, 0.05]
    """
    max_events = _check_settings(max_events, errors, {"fast_forward": fast_forward, "record": record,
                                                      "extrema": extrema})
    scs = tuple(scenarios)
    if not scs:
        raise ValueError("scenarios: expected at least one Scenario, got an empty sequence")
    for i, sc in enumerate(scs):
        if not isinstance(sc, Scenario):
            raise TypeError(f"scenarios[{i}]: expected a Scenario, got {type(sc).__name__}")
        if sc.sampling is not None:
            raise ValueError(f"scenarios[{i}]: expected a scenario without simulation.sample_rate (the exact engine; "
                             "the sampled-data loop is hybrid.simulate_sampled), got one at "
                             f"{sc.sampling.rate:g} Hz")
    band = _band(settling_band)
    rows = [scenario_row(sc) for sc in scs]
    P = np.array([r[0] for r in rows])
    F = np.array([r[1] for r in rows])
    OUT, EV, SG = run_table(P, F, max_events=max_events, fast_forward=fast_forward, band=band or 0.0, record=record)
    status = _statuses(OUT, EV, max_events, errors, scs.__getitem__)
    return BatchResult(P, F, OUT, status, scs.__getitem__, EV, SG, band, max_events, fast_forward, scs)


def _band(settling_band: Any) -> float | None:
    return None if settling_band is None else check_band("settling_band", settling_band)


def simulate_grid(base: Scenario, values: Mapping[str, np.ndarray], *, max_events: int = DEFAULT_MAX_EVENTS,
                  fast_forward: bool = True, errors: str = "record", settling_band: float | None = SETTLING_BAND,
                  record: bool = False) -> BatchResult:
    """Simulate ``base`` at N points given as columns, without building a scenario per point.

    Parameters
    ----------
    base
        The base scenario (its structure: laws, policy, contact model).
    values
        Dotted scenario keys, as ``impswitch sweep --vary`` takes them (``impedance.mass``,
        ``environment.stiffness``, ``switching.mass.max``, ...), each with an array of N values.
    max_events, fast_forward, errors, record
        As :func:`simulate_batch` (``errors`` defaults to ``"record"``; with ``"raise"`` an invalid
        row raises its :class:`~hybrid.ScenarioError` before anything runs).
    settling_band
        The band of the exact settling time computed in the run (``None``: none).

    Returns
    -------
    BatchResult
        One row per point; an invalid point has the status ``"invalid: <the message of the field
        at fault>"`` (validated in a vectorised pass, with the messages of the scenario's own checks).

    See Also
    --------
    hybrid.simulate : One run, with its full record.
    hybrid.simulate_batch : A list of scenarios.
    hybrid.validate_columns : The validation of the columns, on its own.
    analysis.sweep.sweep : Grids of dotted keys, with metrics, on many processes.

    Examples
    --------
    >>> import numpy as np
    >>> from hybrid import load_scenario, simulate, simulate_grid
    >>> base = load_scenario("example:paper_mass")
    >>> result = simulate_grid(base, {"environment.stiffness": np.array([1.0e4, 1.0e5, 1.0e6])})
    >>> result.status
    ('ok', 'ok', 'ok')
    >>> result.first_peak_force.round(1)  # [N]: a stiffer environment, a higher first peak
    array([1649.6, 1688.4, 1701.1])
    >>> result[1].final == simulate(base).final  # a row is the run of that point
    True
    """
    max_events = _check_settings(max_events, errors, {"fast_forward": fast_forward, "record": record})
    if not isinstance(base, Scenario):
        raise TypeError(f"base: expected a Scenario, got {type(base).__name__}")
    if base.sampling is not None:
        raise ValueError("base: expected a scenario without simulation.sample_rate (the exact engine), got one at "
                         f"{base.sampling.rate:g} Hz")
    band = _band(settling_band)
    _refuse_replaced(base, values)
    cols = validate_columns(base, values)
    if len(cols.valid) == 0:
        raise ValueError("values: expected columns of at least one value, got columns of length 0")
    doc = base.to_dict()
    arrays = {key: np.array(col) for key, col in values.items()}  # a copy: the caller may reuse its arrays

    def scenario_of(i: int) -> Scenario:
        """The scenario of row ``i``, built on demand (its document edited at the varied keys)."""
        return scenario_from_dict(edit_document(doc, {key: col[i].item() for key, col in arrays.items()}))

    if errors == "raise" and cols.invalid.size:
        scenario_of(int(cols.invalid[0]))  # raises the ScenarioError of the first invalid row
    P, F = _grid_rows(base, cols.columns, len(cols.valid))
    valid = np.asarray(cols.valid, dtype=bool)
    EV = SG = None
    if valid.all():  # the common case: no copies of the tables
        OUT, EV, SG = run_table(P, F, max_events=max_events, fast_forward=fast_forward, band=band or 0.0,
                                record=record)
    else:
        OUT = np.full((len(valid), K.NOUT), np.nan)
        OUT[~valid, K.O_STATUS] = -1.0  # not run
        idx = np.flatnonzero(valid)
        E = S = 1  # the widths of the recorded tables with no valid row (as run_table's for no event)
        if idx.size:
            sub_out, sub_ev, sub_sg = run_table(np.ascontiguousarray(P[idx]), np.ascontiguousarray(F[idx]),
                                                max_events=max_events, fast_forward=fast_forward, band=band or 0.0,
                                                record=record)
            OUT[idx] = sub_out
            if record:
                assert sub_ev is not None and sub_sg is not None
                E, S = sub_ev.shape[1], sub_sg.shape[1]
        if record:
            EV, SG = np.full((len(valid), E, K.NEV), np.nan), np.full((len(valid), S, K.NSG), np.nan)
            if idx.size:
                EV[idx], SG[idx] = sub_ev, sub_sg
    invalid = [""] * len(valid)  # the messages of the invalid rows (the others are "")
    for i, msg in zip(cols.invalid.tolist(), cols.messages, strict=True):
        invalid[i] = f"invalid: {msg}"
    status = _statuses(OUT, EV, max_events, errors, scenario_of, invalid)
    return BatchResult(P, F, OUT, status, scenario_of, EV, SG, band, max_events, fast_forward)


_REPLACED_BY = {"impedance.mass": ("mass_law", "law (39)", "switching.mass.min or switching.mass.max"),
                "impedance.stiffness": ("stiffness_law", "law (52)",
                                        "switching.stiffness.min or switching.stiffness.max")}


def _refuse_replaced(base: Scenario, values: Mapping[str, Any]) -> None:
    """A column of a parameter the run does not use (a law of the base replaces it) would give rows
    that differ only in name: refused, with the keys to vary instead."""
    if not isinstance(values, Mapping):
        return  # validate_columns names the type
    for key, (law, name, instead) in _REPLACED_BY.items():
        if key in values and getattr(base, law) is not None:
            raise ScenarioError(key, "a parameter the run uses", f"one that {name} of the base scenario replaces",
                                f"vary {instead}")


_COLUMN_OF = {"impedance.mass": K.P_M, "impedance.damping": K.P_B, "impedance.stiffness": K.P_K,
              "impedance.feedforward": K.P_FF, "switching.mass.min": K.P_MMIN, "switching.mass.max": K.P_MMAX,
              "switching.feedforward.min": K.P_FFMIN, "switching.feedforward.max": K.P_FFMAX,
              "switching.stiffness.min": K.P_KMIN, "switching.stiffness.max": K.P_KMAX,
              "environment.stiffness": K.P_KE, "environment.damping": K.P_BE, "environment.surface": K.P_XE,
              "simulation.initial_position": K.P_X0, "simulation.initial_velocity": K.P_V0,
              "simulation.duration": K.P_T}


def _grid_rows(base: Scenario, columns: Mapping[str, np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    """The parameter table of the full columns (a law's columns default to the impedance's values
    when the law is absent, as :func:`hybrid.rows.scenario_row`)."""
    p0, f0 = scenario_row(base)
    P = np.repeat(p0[None, :], n, axis=0)
    for key, col in _COLUMN_OF.items():
        if key in columns:
            P[:, col] = columns[key]
    if base.mass_law is None:
        P[:, K.P_MMIN] = P[:, K.P_MMAX] = P[:, K.P_M]
    if base.feedforward_law is None:
        P[:, K.P_FFMIN] = P[:, K.P_FFMAX] = P[:, K.P_FF]
    if base.stiffness_law is None:
        P[:, K.P_KMIN] = P[:, K.P_KMAX] = P[:, K.P_K]
    P[~np.isfinite(P)] = 0.0  # invalid rows are not run
    return P, np.ascontiguousarray(np.broadcast_to(f0, (n, f0.size)))

