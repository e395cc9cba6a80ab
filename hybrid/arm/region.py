"""The intervals of the arm's contact axis over a region of postures (P15 section 3): what the 1-DOF
certificate of the contact axis assumes about the arm, computed with Pinocchio.

Along the normal n the arm of eq. (14) is the 1-DOF loop of the paper with the plant's inertia
``lambda(q) = 1 / (n^T J D^-1 J^T n)``, the controller's ``lambda_hat(q)`` (its nominal model), the
ratio ``gamma = lambda_hat / lambda``, the normal gain ``(Lambda^-1 Lambda_hat)_nn`` and the off-axis
coupling of :mod:`hybrid.arm.model_error`. A certificate holds for every value in an interval;
:func:`axis_intervals` gives those intervals over the region of a
:class:`~hybrid.arm.task.PostureRegion` (``[robot.region]``): the box ``q0 +- radius``
(``around = "q0"``) or the tube of the postures within ``radius`` (infinity norm) of the postures of
the task's own run (``around = "run"``), and the smallest singular value of the task Jacobian ``E J``
over it (the rank condition of eq. 13).

How (:attr:`AxisIntervals.method` states it in each result): every quantity ``f`` is evaluated at a
finite set of postures of the region, and its interval is ``[min - margin, max + margin]`` over them
with ``margin = 2 d max ||grad f||_1`` (max over the evaluated postures), ``d`` the largest
infinity-norm distance of a posture of the region from its nearest evaluated one, the gradient by
central differences (step 1e-6 rad); then widened outward by a relative 1e-12 for rounding. For the
box the postures are the grid of ``points`` values per joint over ``[q0 - r, q0 + r]`` (q0 and, for 3
points or more, the box's corners among them) and ``d`` is half the spacing (0 for one point,
allowed with radius 0 only). For the tube they are the run's postures ``q(t)`` at :data:`RUN_TIMES`
equally spaced times (:func:`~hybrid.arm.simulate_arm`'s dense output: the sampled loop when the
scenario has a sample rate, the plant with its model error; deterministic) and
``d = radius + delta / 2``, ``delta`` the largest joint change between consecutive ones; the tube is
defined by this run (another run is covered only while its postures stay within ``radius`` of this
one's). The factor 2 allows the gradient between the evaluated postures to reach twice its largest
value at them: a stated margin, **not a proof** between them. Without a model error the controller's
model is the plant: ``plant_mass == model_mass`` and ``gain == gamma == 1``, coupling 0, exactly
(not sampled). For the box, :attr:`AxisIntervals.run_inside` states whether the scenario's own run
stays inside it.

:func:`recheck_intervals` is what ``impswitch verify --robot`` runs: it re-simulates the run,
recomputes the intervals from the model and tries random postures of the region.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import validate as check
from ..errors import ScenarioError
from .model_error import axis_quantities
from .robots import Robot, load_robot, vector
from .task import ArmTask, PostureRegion

__all__ = ["AxisIntervals", "axis_intervals", "recheck_intervals", "STEP", "SAFETY", "ROUNDING", "RUN_TIMES"]

STEP = 1.0e-6
"""The central-difference step of the gradients [rad]."""

SAFETY = 2.0
"""The margin's factor on the largest gradient norm over the evaluated postures."""

ROUNDING = 1.0e-12
"""The relative outward widening of every interval, for rounding."""

RUN_TIMES = 2001
"""The times at which the run's dense output gives the postures of the tube (and of the box's
run-inside check): 10 per sample period over the examples' 0.2 s at 1 kHz, where the largest joint
change between consecutive ones (``delta``) is 1.5e-5 to 3.5e-5 rad, under 2 % of a radius of 1e-3 rad
in the margin's ``radius + delta / 2``."""

_CHUNK = 2048  # grid postures per batch (each with its 2 nv neighbours): bounds the memory
_INTERVALS = ("plant_mass", "model_mass", "gain", "gamma")
_SAMPLED_WITH_ERROR = ("plant_mass", "model_mass", "gain", "gamma", "coupling", "singular")
_SAMPLED_EXACT = ("model_mass", "singular")  # no model error: the rest is known exactly
_KEYS = ("region", "q0", "normal", *_INTERVALS, "coupling", "singular", "samples", "margins", "method",
         "run_inside", "run_excursion")


@dataclass(frozen=True)
class AxisIntervals:
    """The intervals of the contact axis over a :class:`~hybrid.arm.task.PostureRegion`, the box or
    the tube around the run (:func:`axis_intervals`).

    Attributes
    ----------
    region
        The box ``q0 +- radius`` and its grid, or the tube of radius ``radius`` around the run.
    q0, normal
        The task's initial posture [rad] and the plane's unit normal.
    plant_mass
        ``[lambda_lo, lambda_hi]`` [kg], the plant's inertia along the normal,
        ``1 / (n^T J D^-1 J^T n)`` (``D`` of the plant: the model with the model error).
    model_mass
        ``[lambda_hat_lo, lambda_hat_hi]`` [kg], the same of the nominal model the controller uses.
    gain
        The normal gain ``(Lambda^-1 Lambda_hat)_nn``.
    gamma
        ``[gamma_lo, gamma_hi]``, ``gamma = lambda_hat / lambda``.
    coupling
        An upper bound of the off-axis coupling of ``Lambda^-1 Lambda_hat``.
    singular
        A lower bound of the smallest singular value of the task Jacobian ``E J`` [m/rad].
    samples
        The number of postures evaluated (the grid's, or the run's).
    margins
        The margin added to each sampled quantity (module docstring); the quantities known exactly
        have none.
    method
        One sentence: how the intervals were obtained.
    run_inside, run_excursion
        Whether the postures of the scenario's own run (:func:`~hybrid.arm.simulate_arm`, at
        :data:`RUN_TIMES` times) stay inside the region, and how far beyond it they go [rad]
        (``max_t ||q(t) - q0||_inf - radius``, at least 0, for the box; ``True`` and 0 for the tube
        around the run, by construction); ``None`` when not computed.
    """

    region: PostureRegion
    q0: tuple[float, ...]
    normal: tuple[float, float, float]
    plant_mass: tuple[float, float]
    model_mass: tuple[float, float]
    gain: tuple[float, float]
    gamma: tuple[float, float]
    coupling: float
    singular: float
    samples: int
    margins: dict[str, float] = field(default_factory=dict)
    method: str = ""
    run_inside: bool | None = None
    run_excursion: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The intervals as JSON (lists for the intervals; :meth:`from_dict` reads it back)."""
        return {"region": self.region.to_dict(), "q0": list(self.q0), "normal": list(self.normal),
                **{k: list(getattr(self, k)) for k in _INTERVALS}, "coupling": self.coupling,
                "singular": self.singular, "samples": self.samples, "margins": dict(self.margins),
                "method": self.method, "run_inside": self.run_inside, "run_excursion": self.run_excursion}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, where: str = "intervals") -> AxisIntervals:
        """Read :meth:`to_dict`'s output back, checked.

        Parameters
        ----------
        d
            The dict.
        where
            Its dotted name, for the messages (``"intervals"``; a certificate's key).

        Raises
        ------
        ScenarioError
            Naming ``where.key``: a missing or unknown key, an interval that is not two finite
            numbers in order, a bad region, a non-integer ``samples``.
        """
        if not isinstance(d, Mapping):
            raise ScenarioError(where, "a table of the contact axis's intervals", type(d).__name__)
        check.reject_unknown(where, d, _KEYS)
        for key in _KEYS:
            if key not in d:
                raise ScenarioError(f"{where}.{key}", "a value", "nothing (the key is missing)")
        reg = d["region"]
        if not isinstance(reg, Mapping):
            raise ScenarioError(f"{where}.region", "a table (radius, points, around)", type(reg).__name__)
        check.reject_unknown(f"{where}.region", reg, ("radius", "points", "around"))
        if "around" not in reg:
            raise ScenarioError(f"{where}.region.around", '"q0" or "run" (the document states it)',
                                "nothing (the key is missing)")
        try:
            region = PostureRegion(**reg)
        except (ScenarioError, TypeError) as err:
            raise ScenarioError(f"{where}.region", 'radius (a number >= 0), around ("q0" or "run") and, for "q0", '
                                "points (an odd integer from 1 to 9)", dict(reg)) from err
        intervals = {}
        for key in _INTERVALS:
            lo, hi = vector(f"{where}.{key}", d[key], 2)
            if not lo <= hi:
                raise ScenarioError(f"{where}.{key}", "an interval [lo, hi] with lo <= hi", [lo, hi])
            intervals[key] = (lo, hi)
        samples = d["samples"]
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ScenarioError(f"{where}.samples", "a positive integer", samples)
        margins = d["margins"]
        if not isinstance(margins, Mapping):
            raise ScenarioError(f"{where}.margins", "a table of the margins", type(margins).__name__)
        checked = {}
        for key, value in margins.items():
            if key not in _SAMPLED_WITH_ERROR:
                raise ScenarioError(f"{where}.margins", f"keys among {', '.join(_SAMPLED_WITH_ERROR)}", repr(key))
            checked[key] = check.number(f"{where}.margins.{key}", value, nonnegative=True)
        if not isinstance(d["method"], str) or not d["method"].strip():
            raise ScenarioError(f"{where}.method", "a sentence (a string)", repr(d["method"])[:80])
        inside, excursion = d["run_inside"], d["run_excursion"]
        if inside is not None and not isinstance(inside, bool):
            raise ScenarioError(f"{where}.run_inside", "true, false or null", repr(inside))
        if excursion is not None:
            excursion = check.number(f"{where}.run_excursion", excursion, nonnegative=True)
        if (inside is None) != (excursion is None) or (inside is not None and inside != (excursion == 0.0)):
            raise ScenarioError(f"{where}.run_inside", "true exactly when run_excursion is 0 (both null, or neither)",
                                f"{inside!r} with run_excursion {excursion!r}")
        normal = vector(f"{where}.normal", d["normal"], 3)
        return cls(region, vector(f"{where}.q0", d["q0"]), (normal[0], normal[1], normal[2]), **intervals,
                   coupling=check.number(f"{where}.coupling", d["coupling"], nonnegative=True),
                   singular=check.number(f"{where}.singular", d["singular"]), samples=samples, margins=checked,
                   method=d["method"], run_inside=inside, run_excursion=excursion)


def _models(task: ArmTask) -> tuple[Robot, Robot | None]:
    """The controller's model and the plant's (``None`` without a model error: the same)."""
    nominal = load_robot(task.robot)
    return nominal, (None if task.model_error is None else nominal.with_model_error(task.model_error))


def _evaluate(nominal: Robot, plant: Robot | None, E: np.ndarray, Q: np.ndarray) -> dict[str, np.ndarray]:
    """The sampled quantities at the postures ``Q`` (rows): one Jacobian and one CRBA per model and
    posture, the rest batched (:func:`~hybrid.arm.model_error.axis_quantities`)."""
    J = np.stack([E @ nominal.jacobian(q) for q in Q])
    D_hat = np.stack([nominal.mass_matrix(q) for q in Q])
    singular = np.linalg.svd(J, compute_uv=False)[:, -1]
    if plant is None:  # the plant is the model: only its inertia along n varies
        return {"model_mass": axis_quantities(J, D_hat, D_hat)["model_mass"], "singular": singular}
    return {**axis_quantities(J, D_hat, np.stack([plant.mass_matrix(q) for q in Q])), "singular": singular}


def _grid(q0: np.ndarray, region: PostureRegion) -> np.ndarray:
    """The ``points ** nv`` postures of the grid (rows), q0 among them."""
    axes = [q + region.radius * np.linspace(-1.0, 1.0, region.points) for q in q0]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, q0.size)


def _spacing(region: PostureRegion) -> float:
    """``d``: the largest distance, per joint, of a box posture from its nearest grid point [rad]."""
    return 0.0 if region.points == 1 else region.radius / (region.points - 1)  # points 1: radius 0


@dataclass(frozen=True, eq=False)
class _Run:
    """The task's own run at :data:`RUN_TIMES` times: its postures (rows) and the largest
    infinity-norm joint change ``delta`` between consecutive ones [rad]."""

    trajectory: Any
    times: np.ndarray
    q: np.ndarray
    delta: float


def _task_run(task: ArmTask) -> _Run:
    """:func:`~hybrid.arm.simulate_arm` of ``task`` (the plant with its model error; the sampled
    loop when the scenario has a sample rate) and its dense output ``q(t)`` at :data:`RUN_TIMES`
    equally spaced times over the duration."""
    from .run import simulate_arm  # run imports the task module: not at import time

    trajectory = simulate_arm(task)
    times = np.linspace(0.0, task.scenario.duration, RUN_TIMES)
    q = trajectory.sample(times)["q"]
    return _Run(trajectory, times, q, float(np.abs(np.diff(q, axis=0)).max()))


def _extremes(task: ArmTask, postures: np.ndarray, d: float) -> tuple[dict[str, tuple[float, float]],
                                                                       dict[str, float]]:
    """``[min - margin, max + margin]`` of each sampled quantity over ``postures`` (rows; not yet
    widened) and the margins ``SAFETY d max ||grad f||_1`` (``d``: the largest infinity-norm distance of
    a posture of the region from its nearest evaluated one; no gradient when 0)."""
    nominal, plant = _models(task)
    E = task.frame().E
    nv = postures.shape[1]
    names = _SAMPLED_EXACT if plant is None else _SAMPLED_WITH_ERROR
    steps = np.vstack([np.zeros(nv), STEP * np.eye(nv), -STEP * np.eye(nv)])  # q, q + h e_i, q - h e_i
    lo = dict.fromkeys(names, math.inf)
    hi = dict.fromkeys(names, -math.inf)
    slope = dict.fromkeys(names, 0.0)
    for start in range(0, postures.shape[0], _CHUNK):
        block = postures[start:start + _CHUNK]
        Q = (block[:, None, :] + steps[None, :, :]).reshape(-1, nv) if d > 0.0 else block
        values = _evaluate(nominal, plant, E, Q)
        for name in names:
            v = values[name].reshape(block.shape[0], -1)
            lo[name] = min(lo[name], float(v[:, 0].min()))
            hi[name] = max(hi[name], float(v[:, 0].max()))
            if d > 0.0:
                grad = (v[:, 1:1 + nv] - v[:, 1 + nv:]) / (2.0 * STEP)
                slope[name] = max(slope[name], float(np.abs(grad).sum(axis=1).max()))
    margins = {name: SAFETY * d * slope[name] for name in names}
    return {name: (lo[name] - margins[name], hi[name] + margins[name]) for name in names}, margins


def _raw(task: ArmTask, region: PostureRegion, run: _Run) -> tuple[dict[str, tuple[float, float]],
                                                                     dict[str, float], int]:
    """``[min - margin, max + margin]`` of each sampled quantity over the region (not yet widened),
    the margins, and the number of postures evaluated: the grid of the box (``d`` half its
    spacing), or the run's postures (``d = radius + delta / 2``)."""
    if region.around == "run":
        raw, margins = _extremes(task, run.q, region.radius + run.delta / 2.0)
        return raw, margins, run.q.shape[0]
    grid = _grid(np.array(task.q0), region)
    raw, margins = _extremes(task, grid, _spacing(region))
    return raw, margins, grid.shape[0]


def _excursion(task: ArmTask, region: PostureRegion, run: _Run) -> float:
    """How far the run's postures go beyond the region [rad]: ``max_t ||q(t) - q0||_inf - radius``
    for the box, at least 0; 0 for the tube (it contains the run by construction)."""
    if region.around == "run":
        return 0.0
    return max(0.0, float(np.abs(run.q - np.array(task.q0)).max()) - region.radius)


def _widen(lo: float, hi: float) -> tuple[float, float]:
    """``[lo, hi]`` widened outward by a relative :data:`ROUNDING`."""
    return lo - ROUNDING * abs(lo), hi + ROUNDING * abs(hi)


def _method(region: PostureRegion, nv: int, samples: int, exact: bool, run: _Run, excursion: float) -> str:
    """The sentence of :attr:`AxisIntervals.method`."""
    known = ("; without a model error the controller's model is the plant, so plant_mass = model_mass, "
             "gain = gamma = 1 and coupling = 0 exactly (not sampled)") if exact else ""
    tail = (f"grad by central differences (step {STEP:g} rad), then widened by a relative {ROUNDING:g} for "
            f"rounding{known}")
    duration = float(run.times[-1])
    if region.around == "run":
        return (f"Sampled with Pinocchio around the run of the scenario (simulate_arm, {duration:g} s, the plant "
                f"with its model error): the tube of the postures within {region.radius:g} rad (infinity norm) of "
                f"the run's, evaluated at its {samples} postures q(t) at equally spaced times (largest joint change "
                f"between consecutive ones delta = {run.delta:.3g} rad), each interval [min - margin, max + margin] "
                f"over them with margin = {SAFETY:g} (radius + delta/2) max ||grad f||_1, {tail}; between the "
                "evaluated postures this is a stated margin, not a proof. The region is defined by this run: "
                f"another run is covered only while its postures stay within {region.radius:g} rad of this one's.")
    d = _spacing(region)
    inside = ("yes" if excursion == 0.0 else "no") + f" (largest excursion beyond the box {excursion:.3g} rad)"
    return (f"Sampled with Pinocchio on the grid of {region.points} values per joint over q0 +- {region.radius:g} rad "
            f"({region.points}^{nv} = {samples} postures, q0 and the box's corners among them), each interval "
            f"[min - margin, max + margin] over the grid with margin = {SAFETY:g} d max_grid ||grad f||_1, "
            f"d = {d:g} rad (half the grid spacing), {tail}; between the grid points this is a stated margin, not "
            f"a proof. The scenario's own run ({duration:g} s, {run.q.shape[0]} postures) stays inside the box: "
            f"{inside}.")


def axis_intervals(task: ArmTask, region: PostureRegion | None = None) -> AxisIntervals:
    """The intervals of the contact axis of ``task`` over ``region``: the box around q0 or the tube
    around the task's run (module docstring).

    Parameters
    ----------
    task
        The arm task: its robot, q0, plane and model error (the plant is
        ``robot.plant(task.model_error)``, the controller keeps the nominal model).
    region
        The box or the tube; default ``task.region`` (``[robot.region]``). The task's run is simulated
        in both cases (the tube's postures; the box's :attr:`~AxisIntervals.run_inside`).

    Returns
    -------
    AxisIntervals
        With :attr:`~AxisIntervals.method` stating how they were obtained.

    Raises
    ------
    ScenarioError
        ``robot.region`` when neither ``region`` nor ``task.region`` is given.

    See Also
    --------
    hybrid.arm.recheck_intervals : Re-check stated intervals against the model.
    hybrid.arm.axis_ratios : The same ratios at one posture.

    Examples
    --------
    >>> from hybrid.arm import PostureRegion, axis_intervals, load_arm_task
    >>> box = axis_intervals(load_arm_task("example:arm_planar2"), PostureRegion(0.01))
    >>> box.samples, box.gamma  # 3 points per joint, 2 joints; no model error: gamma is 1 exactly
    (9, (1.0, 1.0))
    """
    region = task.region if region is None else region
    if region is None:
        raise ScenarioError("robot.region", "a table with radius [rad] (and points) to compute the intervals "
                            "over, or a PostureRegion", "nothing (the task has no [robot.region])")
    if not isinstance(region, PostureRegion):
        raise ScenarioError("robot.region", "a PostureRegion (radius, points)", type(region).__name__)
    run = _task_run(task)
    raw, margins, samples = _raw(task, region, run)
    excursion = _excursion(task, region, run)
    exact = task.model_error is None
    box = {k: _widen(*v) for k, v in raw.items()}
    if exact:  # known exactly: not sampled, not widened
        box = {**box, "plant_mass": box["model_mass"], "gain": (1.0, 1.0), "gamma": (1.0, 1.0), "coupling": (0.0, 0.0)}
    return AxisIntervals(region, tuple(task.q0), task.plane.normal, *(box[k] for k in _INTERVALS),
                         coupling=0.0 if exact else box["coupling"][1], singular=box["singular"][0],
                         samples=samples, margins=margins, run_inside=excursion == 0.0, run_excursion=excursion,
                         method=_method(region, len(task.q0), samples, exact, run, excursion))


def _bounds(stated: AxisIntervals) -> dict[str, tuple[float, float]]:
    """Each quantity's stated interval (coupling ``[0, c]``, singular ``[s, inf]``)."""
    return {**{k: getattr(stated, k) for k in _INTERVALS}, "coupling": (-math.inf, stated.coupling),
            "singular": (stated.singular, math.inf)}


def _shown(lo: float, hi: float) -> str:
    return f"[{lo:.12g}, {hi:.12g}]"


def recheck_intervals(stated: AxisIntervals, task: ArmTask, *, extra: int = 64, seed: int = 0) -> list[str]:
    """Re-check ``stated`` against the model of ``task`` (what ``impswitch verify --robot`` runs).

    The task's run is re-simulated, the intervals are recomputed with :func:`axis_intervals`' code
    over ``stated.region`` (before the rounding widening, which is the slack of this comparison) and
    the quantities evaluated at q0 and at ``extra`` random postures of the region
    (``numpy.random.default_rng(seed)``; for the tube around the run, a random time of the run plus a
    random offset in ``[-radius, radius]^nv``): every recomputed interval must lie inside the stated
    one and every value in it; a stated ``run_inside`` / ``run_excursion`` must be the re-simulated
    run's.

    Parameters
    ----------
    stated
        The intervals to check (e.g. read from a certificate, :meth:`AxisIntervals.from_dict`).
    task
        The arm task they claim to be of.
    extra, seed
        The number of random postures and the seed of their generator.

    Returns
    -------
    list of str
        One line per failure (the quantity, the recomputed interval or the posture and its value,
        and the stated interval); empty when everything holds.

    See Also
    --------
    hybrid.arm.axis_intervals : The intervals it recomputes.
    """
    failures = []
    if tuple(stated.q0) != tuple(task.q0):
        failures.append(f"q0: the intervals are of q0 = {list(stated.q0)}, the task's is {list(task.q0)}")
    if tuple(stated.normal) != tuple(task.plane.normal):
        failures.append(f"normal: the intervals are of n = {list(stated.normal)}, the task's is "
                        f"{list(task.plane.normal)}")
    if task.region is not None and task.region != stated.region:
        failures.append(f"region: the intervals cover {stated.region.to_dict()}, the task's [robot.region] is "
                        f"{task.region.to_dict()}")
    if failures:
        return failures
    run = _task_run(task)
    raw, _, _ = _raw(task, stated.region, run)
    excursion = _excursion(task, stated.region, run)
    if stated.run_inside is not None and (stated.run_inside != (excursion == 0.0)
                                          or not abs(stated.run_excursion - excursion) <= 1e-12):
        failures.append(f"run_inside: the run re-simulated goes {excursion:.12g} rad beyond the region "
                        f"(inside: {excursion == 0.0}), the intervals state {stated.run_excursion!r} "
                        f"(inside: {stated.run_inside})")
    exact = task.model_error is None
    if exact:
        raw = {**raw, "plant_mass": raw["model_mass"], "gain": (1.0, 1.0), "gamma": (1.0, 1.0), "coupling": (0.0, 0.0)}
    bounds = _bounds(stated)
    for name, (lo, hi) in bounds.items():
        rlo, rhi = raw[name]
        if name == "coupling":
            rlo = lo
        if name == "singular":
            rhi = hi
        if not (lo <= rlo and rhi <= hi):
            shown = (f"{rhi:.12g} > stated {hi:.12g}" if name == "coupling" else
                     f"{rlo:.12g} < stated {lo:.12g}" if name == "singular" else
                     f"{_shown(rlo, rhi)} is not inside the stated {_shown(lo, hi)}")
            grid = "around the run" if stated.region.around == "run" else f"{stated.region.points} points"
            failures.append(f"{name}: recomputed over the region (radius {stated.region.radius:g} rad, "
                            f"{grid}): {shown}")
    q0 = np.array(task.q0)
    r = stated.region.radius
    rng = np.random.default_rng(seed)
    if stated.region.around == "run":  # a random time of the run plus a random offset in [-r, r]^nv
        centres = run.trajectory.sample(rng.uniform(0.0, task.scenario.duration, size=extra))["q"]
        Q = np.vstack([q0, centres + rng.uniform(-r, r, size=centres.shape)])
    else:
        Q = np.vstack([q0, rng.uniform(q0 - r, q0 + r, size=(extra, q0.size))])
    nominal, plant = _models(task)
    values = _evaluate(nominal, plant, task.frame().E, Q)
    if exact:
        values["plant_mass"] = values["model_mass"]
    kind = "tube" if stated.region.around == "run" else "box"
    for name, arr in values.items():
        lo, hi = bounds[name]
        for i in np.flatnonzero(~((arr >= lo) & (arr <= hi))):
            where = "q0" if i == 0 else f"random posture {i} of the {kind}"
            failures.append(f"{name}: {arr[i]:.12g} at {where}, q = {np.round(Q[i], 9).tolist()}, leaves the stated "
                            f"{_shown(lo, hi)}")
    return failures
