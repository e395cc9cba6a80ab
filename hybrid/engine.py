"""The Python side of the engine: scenarios as parameter rows, runs of :mod:`hybrid.kernel` with
enough room for their events, and the kernel's status codes as the package's exceptions.

One call of the kernel serves one run (:func:`run_scenario`, for :func:`hybrid.simulate`) and a
table of runs (:func:`run_table`, for :func:`hybrid.simulate_batch` and :func:`hybrid.simulate_grid`).
"""

from __future__ import annotations

import collections
import math
import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import kernel as K
from .errors import EventLimitError, HybridModelError, ScenarioError
from .flows import AffineFlow
from .jit import PARALLEL_LOCK
from .records import Event, EventKind, Peak, Segment, SlidingMode, check_band
from .rows import scenario_row
from .scenario import Scenario
from .sliding import EQUATIONS

__all__ = ["RunArrays", "scenario_row", "run_scenario", "run_table", "status_error", "SURFACES", "KINDS",
           "EQUATIONS", "ACTIONS", "surface_names", "first_capacity", "mode_of", "mode_code",
           "sliding_mode_of", "build_events", "build_segments", "peaks_of", "settling_of"]

from .automaton import Mode, Surface, mode_code, mode_of  # noqa: E402  (after the kernel: it calls it)

SURFACES = (Surface.VELOCITY, Surface.ACCELERATION, Surface.CONTACT, Surface.FORCE, Surface.STIFFNESS)
"""Surfaces by their index (the kernel's bit ``1 << index``)."""
KINDS = tuple(EventKind)
"""Event kinds by their kernel code."""
ACTIONS = ("skipped", "readjusted")
"""The actions of the feedforward sliding policies by their kernel code."""
_BIT_INDEX = {1 << i: i for i in range(len(SURFACES))}


def surface_names(bits: int) -> list[str]:
    """The JSON names of the surfaces in the bit set ``bits``, sorted."""
    return sorted(SURFACES[i].value for i in range(len(SURFACES)) if bits & (1 << i))


@dataclass(frozen=True)
class RunArrays:
    """The arrays of one run: events ``ev`` (columns ``EV_*``), segments ``sg`` (``SG_*``) and the
    summary ``out`` (``O_*``) of :mod:`hybrid.kernel`, trimmed to their counts."""

    p: np.ndarray
    flags: np.ndarray
    ev: np.ndarray
    sg: np.ndarray
    out: np.ndarray


def first_capacity(max_events: int) -> int:
    """The event capacity of a first attempt (doubled while a run does not fit)."""
    return min(max_events + 2, 256)


def run_scenario(sc: Scenario, *, max_events: int, fast_forward: bool,
                 row: tuple[np.ndarray, np.ndarray] | None = None) -> RunArrays:
    """Run ``sc`` through :func:`hybrid.kernel.run_into` (:func:`~hybrid.kernel.run_one` with its
    scratch tables allocated here: one compiled entry point less on a cold start), growing the
    arrays until the run fits (``row``: its parameter and flag rows, when already built).

    Raises
    ------
    ScenarioError, EventLimitError, HybridModelError
        As the kernel's status says (:func:`status_error`).
    """
    p, flags = scenario_row(sc) if row is None else row
    cap = first_capacity(max_events)
    out = np.empty(K.NOUT)
    cyc_key, cyc_val = np.empty((64, 3)), np.empty((64, 5))  # the cycle table (run_one's scratch)
    while True:
        ev = np.empty((cap, K.NEV))
        sg = np.empty((cap + 2, K.NSG))
        status = K.run_into(p, flags, max_events, fast_forward, ev, sg, out, cyc_key, cyc_val)
        if status != K.E_CAPACITY:
            break
        cap = min(2 * cap, max_events + 2) if cap < max_events + 2 else 2 * cap
    ne, ns = int(out[K.O_NEV]), int(out[K.O_NSG])
    ev, sg = ev[:min(ne, cap)], sg[:min(ns, cap + 2)]
    if status != K.E_OK:
        raise status_error(status, out, ev, max_events, sc)
    return RunArrays(p, flags, ev, sg, out.copy())


def status_error(status: int, out: np.ndarray, ev: np.ndarray, max_events: int, sc: Scenario) -> Exception:
    """The exception of a kernel status (``out``: the run's summary with the error's numbers)."""
    i0, i1, i2, i3 = (float(out[K.O_I0]), float(out[K.O_I1]), float(out[K.O_I2]), float(out[K.O_I3]))
    if status == K.E_LIMIT:
        last = ev[-100:]
        counts = collections.Counter(_surface(int(s)) for s in last[:, K.EV_SURF])
        window = i0 - float(ev[-min(100, len(ev)), K.EV_T])
        return EventLimitError(max_events, counts.most_common(1)[0][0], i0, window)
    if status == K.E_FF_LIMIT:
        return EventLimitError(max_events, _surface(int(i0)), i1, i2)
    if status == K.E_RESOLUTION:
        return HybridModelError(f"an oscillation of half period {i0:.3g} s at t = {i1:.6g} s is below the resolution "
                                "of double precision; the exact engine cannot resolve it (reduce the "
                                "stiffness-to-mass ratio)")
    if status == K.E_NONFINITE:
        return HybridModelError(f"the state is no longer a finite number at t = {i0:.9g} s in mode "
                                f"[{mode_of(sc, int(i1), i2).label}]: the magnitudes exceed double precision")
    if status == K.E_NO_MODE:
        return HybridModelError(f"no consistent mode after the event at t = {i0:.12g} s on "
                                f"{surface_names(int(i1))} from mode [{mode_of(sc, int(i2), i3).label}], and the state "
                                "is not on xdot = 0 (no sliding regime)")
    if status == K.E_SLIDING:
        return HybridModelError(f"sliding on xdot = 0 at t = {i0:.12g} s without two modes either side")
    if status == K.E_BRENT:
        return HybridModelError(f"the root isolation of a guard did not converge at t = {i1:.12g} s")
    if status == K.E_MAGNITUDE:
        names = ("K_e (x - x_e)", "K_d x", "B xdot", "ff", "x", "xdot", "K_e x_e")
        return ScenarioError("simulation", f"magnitudes whose forces and accelerations stay below "
                             f"{K.MAX_MAGNITUDE:g} (double precision)",
                             f"{names[int(i0)]} = {i1:.3g}, acceleration {i2:.3g}")
    if status == K.E_FREQUENCY:
        # the larger of K_d (law (52)'s max, or the impedance's) and K_e, as the kernel found it
        k_d = "impedance.stiffness" if sc.stiffness_law is None else "switching.stiffness.max"
        dominant = k_d if i2 else "environment.stiffness"
        return ScenarioError(dominant, f"a contact frequency sqrt((K_d + K_e) / M_d) whose half period "
                             f"exceeds {i1:.3g} s (64 doubles' spacing at t = {i1 / (64.0 * K.EPS):g} s)",
                             f"{i0:.3g} rad/s (half period {math.pi / i0:.3g} s)")
    return HybridModelError(f"the engine stopped with status {status}")


def _surface(code: int) -> str:
    return SURFACES[_BIT_INDEX[code]].value


def run_table(P: np.ndarray, F: np.ndarray, *, max_events: int, fast_forward: bool, band: float = 0.0,
              record: bool = False) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Run every row of the parameter table ``P`` (flags ``F``) in parallel.

    Returns
    -------
    tuple
        ``(OUT, EV, SG)``: the summaries (``N x NOUT``, with the first peak and, for ``band > 0``,
        the settling time), and with ``record`` the events and segments (``N x E x NEV``,
        ``N x S x NSG``, padded with NaN beyond each run's counts; ``None`` otherwise). A run whose
        status is not ``E_OK`` keeps its status and error numbers in ``OUT``.
    """
    n = P.shape[0]
    cap = first_capacity(max_events)
    OUT = np.empty((n, K.NOUT))
    dummy_ev, dummy_sg = np.empty((1, 1, K.NEV)), np.empty((1, 1, K.NSG))
    with PARALLEL_LOCK:
        K.run_rows(P, F, max_events, fast_forward, cap, cap + 2, band, False, dummy_ev, dummy_sg, OUT)
    big = np.flatnonzero(OUT[:, K.O_STATUS] == K.E_CAPACITY)
    while big.size:  # the runs that did not fit, again with room
        cap = 4 * cap
        sub = np.empty((big.size, K.NOUT))
        with PARALLEL_LOCK:
            K.run_rows(P[big], F[big], max_events, fast_forward, cap, cap + 2, band, False, dummy_ev, dummy_sg, sub)
        OUT[big] = sub
        big = big[sub[:, K.O_STATUS] == K.E_CAPACITY]
    if not record:
        return OUT, None, None
    E = max(1, int(np.nanmax(OUT[:, K.O_NEV], initial=0)))
    S = max(1, int(np.nanmax(OUT[:, K.O_NSG], initial=0)))
    _check_record_memory(n, E, S)
    EV = np.full((n, E, K.NEV), np.nan)
    SG = np.full((n, S, K.NSG), np.nan)
    OUT2 = np.empty_like(OUT)
    with PARALLEL_LOCK:
        K.run_rows(P, F, max_events, fast_forward, E, S, band, True, EV, SG, OUT2)
    return OUT2, EV, SG


def _check_record_memory(n: int, events: int, segments: int) -> None:
    """Refuse, with what to do instead, padded tables (every run as wide as the longest) larger than
    the memory available."""
    need = 8 * n * (events * K.NEV + segments * K.NSG)
    free = available_memory()
    if free is not None and need > free:
        raise MemoryError(f"record=True: the event and segment tables of {n} runs, each as long as the longest "
                          f"({events} events), need {need / 2**30:.3g} GiB, more than the {free / 2**30:.3g} GiB "
                          "available; pass record=False (the summaries) and rebuild the runs you need with result[i]")


def available_memory() -> int | None:
    """The bytes the system can give without swapping: ``MemAvailable`` of ``/proc/meminfo`` (free
    memory plus the reclaimable caches), else the free pages; ``None`` where neither can be read."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):  # no such query on this system: let numpy try
        return None


# -- records from the arrays -----------------------------------------------------------------------
def sliding_mode_of(sc: Scenario, out: np.ndarray, intern: Callable[..., Mode] = Mode) -> SlidingMode | None:
    """The :class:`~hybrid.SlidingMode` of a run's summary ``out`` (``None`` without sliding)."""
    if math.isnan(out[K.O_SLMC]):
        return None
    return SlidingMode(Surface.VELOCITY, mode_of(sc, int(out[K.O_SLMC]), out[K.O_SLMFF], intern),
                       mode_of(sc, int(out[K.O_SLPC]), out[K.O_SLPFF], intern), float(out[K.O_SLFFEQ]),
                       bool(out[K.O_SLCON]))


def build_events(sc: Scenario, ev: np.ndarray, sliding: SlidingMode | None,
                 intern: Callable[..., Mode] = Mode) -> tuple[Event, ...]:
    """The :class:`~hybrid.records.Event` records of the event rows ``ev``."""
    out = []
    for row in ev.tolist():
        before = mode_of(sc, int(row[K.EV_BCODE]), row[K.EV_BFF], intern)
        acode = int(row[K.EV_ACODE])
        after = sliding if acode == K.SLIDING else mode_of(sc, acode, row[K.EV_AFF], intern)
        pred, eq, fil, act, bound = (int(row[K.EV_PRED]), int(row[K.EV_EQ]), int(row[K.EV_FIL]), int(row[K.EV_ACT]),
                                     row[K.EV_BOUND])
        out.append(Event(row[K.EV_T], KINDS[int(row[K.EV_KIND])], SURFACES[_BIT_INDEX[int(row[K.EV_SURF])]], before,
                         after, row[K.EV_X], row[K.EV_V], row[K.EV_F], int(row[K.EV_DIR]),
                         None if pred < 0 else bool(pred), None if eq < 0 else EQUATIONS[eq],
                         None if fil < 0 else bool(fil), None if act < 0 else ACTIONS[act],
                         None if math.isnan(bound) else bound))
    return tuple(out)


def build_segments(sc: Scenario, sg: np.ndarray, sliding: SlidingMode | None, intern: Callable[..., Mode],
                   flow_of: Callable[[Mode], AffineFlow]) -> tuple[Segment, ...]:
    """The :class:`~hybrid.records.Segment` records of the segment rows ``sg``."""
    out = []
    for row in sg.tolist():
        code = int(row[K.SG_CODE])
        if code == K.SLIDING:
            out.append(Segment(row[K.SG_T0], row[K.SG_T1], row[K.SG_X0], 0.0, sliding, None, 0.0))
            continue
        mode = mode_of(sc, code, row[K.SG_FF], intern)
        out.append(Segment(row[K.SG_T0], row[K.SG_T1], row[K.SG_X0], row[K.SG_V0], mode, flow_of(mode), row[K.SG_W0]))
    return tuple(out)


def peaks_of(run: RunArrays) -> tuple[Peak, ...]:
    """The force peaks of a run (:func:`hybrid.kernel.run_peaks`, the one peak finder)."""
    n = len(run.sg)
    cap = max(8, n)
    while True:
        pk_t, pk_f = np.empty(cap), np.empty(cap)
        count = K.run_peaks(run.p, run.flags, run.sg, n, pk_t, pk_f)
        if count <= cap:
            return tuple(Peak(t, f) for t, f in zip(pk_t[:count].tolist(), pk_f[:count].tolist(), strict=True))
        cap = count


def settling_of(run: RunArrays, band: float) -> float:
    """The exact settling time of a run (:func:`hybrid.kernel.settling_time`, the one definition)."""
    band = check_band("band", band)
    return float(K.settling_time(run.p, run.flags, run.sg, len(run.sg), float(run.out[K.O_FT]), band))
