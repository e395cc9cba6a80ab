"""The sampled-data certificate over an environment box (kind ``sampled-piecewise-quadratic-box``).

The one-sample maps of the sampled loop (:mod:`proofs.certificates.issuers.sampled`) depend on ``K_e`` and
``B_e`` through matrix exponentials: not affinely, so the corners of a box do not bound its inside.
The box is covered by cells of rational bounds (the floats of a split, read exactly):

1. the box is cut into :attr:`BoxOptions.initial` cells, evenly in ``log K_e`` (and in ``B_e``);
2. each cell is certified by :func:`certify_cell`, a pure function of ``(scenario, cell, options)``
   (picklable: the cells can run in parallel, ``map`` of :func:`issue_sampled_box`): its own
   discrete-time piecewise-quadratic function (valid since the environment is constant along a run),
   searched by LMI on the maps of the cell's center and corners (the same function and multipliers,
   a decrease margin for the enclosure's radius,
   :func:`proofs.certificates.issuers.sampled.search_sampled`) and
   accepted only when the exact checker
   (:func:`proofs.certificates.checkers.exact_sampled_box.check_cell`) passes it for EVERY map of the
   cell (transitions on the interval box of the maps, conditions on their first-order enclosure at the
   cell's vertices, :func:`proofs.certificates.checkers.exact_sampled.first_order_maps`);
3. a cell that fails is split in two (branch and bound) along its wider side, measured by
   :func:`cell_width` (``ln(K_hi/K_lo)`` against ``(B_hi - B_lo)/(m_min w_K)``), down to
   :attr:`BoxOptions.min_width`; with :attr:`BoxOptions.target_rate`, so is a certified cell slower
   than the target, and the cells under it replace it only when all are certified at a higher least
   rate (:func:`_best` over the tree of splits); a cell that fails at the minimum width is simulated
   (:func:`hybrid.simulate_sampled`) at its corners and center: "diverges in simulation at K_e = ...,
   B_e = ..." when a run there grows, else "not certified at the minimum width".

The document states the cells (bounds, functions, rates), the box's rate (the least over the
certified cells), the certified fraction of the box's area in ``log K_e`` x ``B_e`` (a rigorous
rational lower bound, :mod:`proofs.certificates.checkers.exact_sampled_box`) and the uncertified
cells with their reasons;
``status`` is ``certified`` when every cell is, ``partial`` otherwise (exit 1). A cell with a diverging
environment is never certified: its maps are in the enclosure, and no function decreases along a
run that grows.
"""

from __future__ import annotations

import builtins
import dataclasses
import math
import time
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from hybrid.sampled import simulate_sampled
from hybrid.scenario import EnvironmentBox, Scenario

__all__ = ["BoxOptions", "certify_cell", "issue_sampled_box", "cell_width", "initial_cells", "split_cell",
           "diverges", "box_certifiable", "find_min_box_sample_rate"]

Cell = tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]


@dataclass(frozen=True)
class BoxOptions:
    """How the box is covered.

    Attributes
    ----------
    sectors
        Sectors of each cell's function (a multiple of 4).
    initial
        Cells of the first cover: along ``log K_e``, along ``B_e``.
    min_width
        A failing cell is split while :func:`cell_width` exceeds this (the stated minimum width).
    margin
        The decrease margin (normalised) of the LMI on the cell's points, room for the enclosure.
    steps
        Bisection steps of the LMI's rate (:func:`proofs.certificates.issuers.sampled.search_sampled`).
    backoff
        Exact checks of the solver's function at lower rates when it fails at its own (at most 3, the
        predicted ones, for a cell wider than ``min_width`` when ``target_rate`` is set: it is split
        anyway when its rate falls far below the target).
    target_rate
        [1/s] or ``None``. A certified cell whose rate is below it is split again while it is wider
        than ``min_width`` (the box's rate is the least over its cells, and one function per cell
        costs rate as the cell widens); the halves replace it only when both are certified at a
        higher rate than it, so a split never loses a certified cell nor lowers the box's rate.
    """

    sectors: int = 16
    initial: tuple[int, int] = (4, 1)
    min_width: float = 1.0 / 64
    margin: float = 1e-4
    steps: int = 6
    backoff: int = 8
    target_rate: float | None = None

    def __post_init__(self) -> None:
        if self.sectors < 4 or self.sectors % 4:
            raise ValueError(f"sectors: expected a multiple of 4 (>= 4), got {self.sectors}")
        if not (len(self.initial) == 2 and all(isinstance(n, int) and n >= 1 for n in self.initial)):
            raise ValueError(f"initial: expected two counts >= 1, got {self.initial!r}")
        if not (self.min_width > 0 and math.isfinite(self.min_width)):
            raise ValueError(f"min_width: expected a number > 0, got {self.min_width!r}")
        if self.target_rate is not None and not (self.target_rate > 0 and math.isfinite(self.target_rate)):
            raise ValueError(f"target_rate: expected a rate > 0 [1/s] or None, got {self.target_rate!r}")

    def to_dict(self) -> dict[str, Any]:
        """The options as JSON (the document's record ``min_width``)."""
        return {"min_width": self.min_width, "width": "max(ln(K_hi/K_lo), (B_hi - B_lo)/(m_min w_K))",
                "initial": list(self.initial), "sectors": self.sectors, "target_rate": self.target_rate}


def _masses(scenario: Scenario) -> tuple[float, float]:
    law = scenario.mass_law
    return (law.m_max, law.m_min) if law is not None else (scenario.impedance.mass,) * 2


def cell_width(scenario: Scenario, cell: Cell) -> tuple[float, float]:
    """The cell's widths ``(ln(K_hi/K_lo), (B_hi - B_lo)/(m_min w_K))``, ``w_K`` of the cell's ``K_lo``:
    how much the normalised maps change across the cell along each axis."""
    (k0, k1), (b0, b1) = cell
    w = math.sqrt((scenario.impedance.stiffness + float(k0)) / _masses(scenario)[1])
    dk = math.log(float(k1) / float(k0)) if k0 > 0 and k1 > k0 else 0.0
    return dk, float(b1 - b0) / (_masses(scenario)[1] * w)


def _grid(lo: float, hi: float, n: int, log: bool) -> list[Fraction]:
    if lo == hi:
        return [Fraction(lo), Fraction(hi)]
    pts = np.geomspace(lo, hi, n + 1) if log else np.linspace(lo, hi, n + 1)
    pts[0], pts[-1] = lo, hi
    return [Fraction(float(x)) for x in pts]


def initial_cells(box: EnvironmentBox, options: BoxOptions) -> list[Cell]:
    """The first cover: ``options.initial`` cells, even in ``log K_e`` and in ``B_e`` (float bounds,
    read exactly; a degenerate interval is one cell wide)."""
    ks = _grid(*box.stiffness, options.initial[0] if box.stiffness[0] < box.stiffness[1] else 1, True)
    bs = _grid(*box.damping, options.initial[1] if box.damping[0] < box.damping[1] else 1, False)
    return [((ks[i], ks[i + 1]), (bs[j], bs[j + 1])) for i in range(len(ks) - 1) for j in range(len(bs) - 1)]


def split_cell(scenario: Scenario, cell: Cell) -> tuple[Cell, Cell]:
    """The cell cut in two along its wider side (:func:`cell_width`): at the geometric mean of ``K_e``
    or the midpoint of ``B_e``, rounded to a float strictly inside."""
    (k0, k1), (b0, b1) = cell
    dk, db = cell_width(scenario, cell)
    if dk >= db:
        mid = Fraction(math.sqrt(float(k0)) * math.sqrt(float(k1)))
        if not k0 < mid < k1:
            mid = (k0 + k1) / 2
        return ((k0, mid), (b0, b1)), ((mid, k1), (b0, b1))
    mid = Fraction(0.5 * float(b0) + 0.5 * float(b1))
    if not b0 < mid < b1:
        mid = (b0 + b1) / 2
    return ((k0, k1), (b0, mid)), ((k0, k1), (mid, b1))


def _at(scenario: Scenario, ke: float, be: float) -> Scenario:
    return dataclasses.replace(scenario, environment=dataclasses.replace(scenario.environment, stiffness=ke,
                                                                        damping=be), noise=None)


def _points(cell: Cell) -> list[tuple[float, float]]:
    """The cell's corners (floats), duplicates removed."""
    (k0, k1), (b0, b1) = ((float(a), float(b)) for a, b in cell)
    return list(dict.fromkeys((k, b) for k in (k0, k1) for b in (b0, b1)))


def _fr(q: Fraction) -> str:
    return f"{q.numerator}/{q.denominator}"


def certify_cell(scenario: Scenario, cell: Cell, options: BoxOptions, start: float | None = None) -> dict[str, Any]:
    """Certify one cell of the box: a pure function of its arguments (picklable), for any executor.
    ``start`` [1/s]: the rate the LMI's search tries first (the certified rate of the cell's parent: a
    half's is near it), or ``None``.

    Returns
    -------
    dict
        The cell's document (:data:`proofs.certificates.checkers.exact_sampled_box.CERTIFIED_CELL_KEYS`) with ``status``
        ``"certified"`` (exactly re-checked on the enclosure of the cell's maps), or
        ``{"stiffness", "damping", "status": "failed", "note": why, "seconds": ...}`` (the issuer
        splits it or gives its reason).
    """
    from ..checkers.checking import Collector, Rejected, float_toward_zero
    from ..checkers.exact_sampled import TransitionBudget, cell_scale
    from ..checkers.exact_sampled_box import check_cell
    from .sampled import build_layout, build_sampled_problem, piece_cones, search_sampled, sector_body

    start = time.perf_counter()
    bounds = {"stiffness": [_fr(cell[0][0]), _fr(cell[0][1])], "damping": [_fr(cell[1][0]), _fr(cell[1][1])]}
    w = cell_scale(scenario, cell[0][0])
    (k0, k1), (b0, b1) = ((float(a), float(b)) for a, b in cell)
    center = _at(scenario, math.sqrt(k0 * k1), 0.5 * (b0 + b1))

    def failed(note: str) -> dict[str, Any]:
        return {**bounds, "status": "failed", "note": note, "seconds": time.perf_counter() - start}

    try:
        with np.errstate(all="ignore"):
            problem = build_sampled_problem(center, w)
            layout = build_layout(center, options.sectors, cell)
            points = tuple((build_sampled_problem(_at(scenario, k, b), w), piece_cones(_at(scenario, k, b), w, problem,
                                                                               layout))
                           for k, b in _points(cell))
    except (TransitionBudget, Rejected, np.linalg.LinAlgError, ArithmeticError, ValueError) as err:
        return failed(f"the cell's maps are not enclosed or laid out ({type(err).__name__}: {err})")

    def document(sigma_n: float, sol: Any) -> dict[str, Any]:
        body = sector_body(problem, layout, sigma_n, sol)
        body.pop("P_float")
        sigma = Fraction(body["rate_lower_bound"])
        return {**bounds, "status": "certified", "w_K": w, **body, "rate": float_toward_zero(sigma)}

    def check(sigma_n: float, sol: Any) -> tuple[bool, dict[str, Any] | None, list[dict[str, Any]]]:
        """The exact check of the candidate at the normalised rate ``sigma_n``: passed, the document, the
        checked conditions with their margins (empty when the document was rejected outright)."""
        out = Collector()
        doc = document(sigma_n, sol)
        try:
            check_cell(scenario, doc, cell, out, "", memo)
        except Exception:  # noqa: BLE001 - a rejected candidate is simply not a certificate
            return False, None, []
        return not out.failures, doc, out.conditions

    result = search_sampled(problem, layout, points=points, margin=options.margin, steps=options.steps,
                            start=start)
    if result.status != "certified":
        return failed(result.reason)
    # the solver's function at its best rate; when the exact check on the whole enclosure fails, the rate
    # is lowered (the same function and multipliers hold at any lower rate, with more room): to the
    # rate the failed check's margins guarantee to the first order (:func:`backed_off`), then up to the
    # secant's root between the two checks (:func:`secant_rate`); when that path fails, down the
    # fractions of BACKOFF, bisected between the last failing and the first passing one: exact checks
    # only (no solve), ``options.backoff`` in all
    sol = (result.P, result.t_pos, result.t_dec)
    sigma = result.sigma
    memo: dict = {}  # the products of the checks of this one candidate, kept from one rate to the next
    # a cell that would be split anyway for its rate (a target, and wider than the minimum) gets the two
    # predicted checks only: a rate found further down the ladder would be below the target
    wide = options.target_rate is not None and max(cell_width(scenario, cell)) > options.min_width
    lo, hi, best, left = 0.0, 1.0, None, (min(options.backoff, 3) if wide else options.backoff)
    ok, doc, conditions = check(sigma, sol)
    if ok:
        best = 1.0
    elif doc is not None:
        first = backed_off(doc, conditions, sigma * w) / w
        if 0 < first < sigma:
            left -= 1
            ok1, _, conditions1 = check(first, sol)
            if ok1:
                lo, best = first / sigma, first / sigma
                second = secant_rate((sigma * w, conditions), (first * w, conditions1)) / w
                if first < second < sigma and left > 0:
                    left -= 1
                    if check(second, sol)[0]:
                        lo, best = second / sigma, second / sigma
                    else:
                        hi = second / sigma
            else:
                hi = first / sigma
    if best is None and not wide:
        for kept in BACKOFF:
            if left == 0:
                break
            if kept >= hi:
                continue
            left -= 1
            if check(kept * sigma, sol)[0]:
                lo, best = kept, kept
                break
            hi = kept
        while best is not None and left > 0 and hi - lo >= 0.02:
            left -= 1
            mid = 0.5 * (lo + hi)
            if check(mid * sigma, sol)[0]:
                lo, best = mid, mid
            else:
                hi = mid
    if best is None:
        return failed("the solver's function fails the exact check on the enclosure of the cell's maps, even at "
                      f"{hi:.3g} of its rate")
    doc = document(best * sigma, sol)
    return {**doc, "seconds": time.perf_counter() - start, "solves": result.solves}


def backed_off(doc: dict[str, Any], conditions: list[dict[str, Any]], sigma: float) -> float:
    """A rate [1/s] below ``sigma`` at which the failed decrease conditions of ``doc`` (its exact check's
    ``conditions``, margins in the checker's units: the least eigenvalue of the tested matrix over ``T_s``)
    pass, or ``0`` when a positivity condition failed (the rate does not help it).

    Lowering the rate to ``sigma'`` adds ``2 (sigma - sigma') T_s P_a`` to the matrix of every decrease
    condition ``a -> b`` (``rho^2 = 1 - 2 sigma T_s``), so its least eigenvalue rises by at least
    ``2 (sigma - sigma') T_s lambda_min(P_a)`` (Weyl): ``sigma' = sigma - 1.05 max(-margin / (2 lambda_min(P_a)))``
    over the failed ones (5 % for the rounding of the enclosure). Conservative (the least eigenvectors
    of the condition and of ``P_a`` differ): :func:`secant_rate` then tightens it. A prediction only:
    the exact check decides."""
    need = 0.0
    for c in conditions:
        if c["ok"]:
            continue
        name = c["condition"]
        if not name.startswith("decrease "):
            return 0.0
        a = int(name.split()[1].split("->")[0])
        P = np.array([[float(Fraction(x)) for x in row] for row in doc["pieces"][a]["P"]])
        low = float(np.linalg.eigvalsh(P)[0])
        if not (low > 0 and math.isfinite(c["margin"])):
            return 0.0
        need = max(need, -c["margin"] / (2 * low))
    return max(sigma - 1.05 * need, 0.0)


def secant_rate(failing: tuple[float, list[dict[str, Any]]], passing: tuple[float, list[dict[str, Any]]]) -> float:
    """The rate [1/s] between a failing check ``(sigma_f, conditions)`` and a passing one of the same
    function at ``sigma_p < sigma_f``, at which every condition failing at ``sigma_f`` passes.

    Each margin (the least eigenvalue of a matrix affine in the rate, least over the cell's vertices) is
    CONCAVE in the rate, so it lies above its secant between the two checks: the secant's root is a rate
    at which the condition holds. The least of the roots over the failed conditions, moved 1 % toward
    ``sigma_p`` (the margins are floats); ``sigma_p`` when a failed condition is missing from the passing
    check. A prediction only: the exact check decides."""
    (sf, cf), (sp, cp_) = failing, passing
    margins = {c["condition"]: c["margin"] for c in cp_}
    out = sf
    for c in cf:
        if c["ok"]:
            continue
        mp = margins.get(c["condition"])
        if mp is None or not (mp > 0 and math.isfinite(mp) and math.isfinite(c["margin"])):
            return sp
        root = sf - (sf - sp) * (-c["margin"]) / (mp - c["margin"])
        out = min(out, root)
    return sp + 0.99 * (out - sp)


BACKOFF = (0.97, 0.9, 0.75, 0.5, 0.25, 1 / 16, 1 / 256)
"""The fractions of the solver's rate :func:`certify_cell` checks, from the top, when the exact check fails
at the solver's own rate (then it bisects between the last failing and the first passing one)."""


def diverges(scenario: Scenario, periods: float = 60.0) -> bool:
    """Whether the simulated sampled loop of ``scenario`` (:func:`hybrid.simulate_sampled`, its own
    initial state) grows: the energy-like norm ``M v^2 + K (y - y*)^2`` at the end of ``periods``
    contact periods exceeds 100 times its largest value over the first two, or the run fails."""
    law = scenario.mass_law
    m_max = law.m_max if law is not None else scenario.impedance.mass
    K = scenario.impedance.stiffness + scenario.environment.stiffness
    period = 2 * math.pi * math.sqrt(m_max / K)
    duration = min(periods * period, 200_000 / scenario.sampling.rate)
    sc = dataclasses.replace(scenario, duration=duration, noise=None)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            traj = simulate_sampled(sc)
    except Exception:  # noqa: BLE001 - a run that fails (overflow, event limit) is not bounded
        return True
    ystar = (scenario.impedance.feedforward - scenario.impedance.stiffness * scenario.environment.surface) / K
    y = traj.positions - scenario.environment.surface - ystar
    E = traj.masses * traj.velocities ** 2 + K * y ** 2
    if not np.all(np.isfinite(E)):
        return True
    early = E[traj.sample_times <= 2 * period]
    return bool(E[-1] > 100 * max(float(np.max(early)), 1e-300))


def _reason(scenario: Scenario, cell: Cell) -> str:
    (k0, k1), (b0, b1) = ((float(a), float(b)) for a, b in cell)
    for k, b in [(math.sqrt(k0 * k1), 0.5 * (b0 + b1)), *_points(cell)]:
        if diverges(_at(scenario, k, b)):
            return (f"diverges in simulation at K_e = {k:.6g} N/m, B_e = {b:.6g} N s/m (simulate_sampled from the "
                    "scenario's initial state: the norm M v^2 + K (y - y*)^2 grows more than 100-fold over 60 contact "
                    "periods)")
    return ("not certified at the minimum width (no function of this form was found on the enclosure of the "
            "cell's maps; the simulated loop does not grow at its corners and center)")


@dataclass
class _Node:
    """A cell of the branch and bound: its result, and its two halves once split."""

    cell: Cell
    result: dict[str, Any] | None = None
    halves: tuple[_Node, _Node] | None = None
    covered: bool = False  # a certified ancestor (or itself) covers it: its failure does not open the box
    start: float | None = None  # the parent's certified rate: where the search of its LMI starts


def _best(node: _Node) -> tuple[bool, float, list[dict[str, Any]]]:
    """The best cover of ``node``'s cell from its tree: ``(all certified, least rate, cells)``. A cover
    with every cell certified beats one without; among those, the higher least rate wins; the node's own
    certificate wins a tie (fewer cells). A failed leaf is a "not certified" cell, its ``reason`` its bounds
    until :func:`_cover` simulates the chosen ones (:func:`_reason`)."""
    res = node.result
    own = None
    if res is not None and res["status"] == "certified":
        own = (True, res["rate"], [res])
    if node.halves is None:
        if own is not None:
            return own
        assert res is not None
        return False, -math.inf, [{"stiffness": res["stiffness"], "damping": res["damping"],
                                   "status": "not certified", "reason": node.cell, "seconds": res["seconds"]}]
    a, b = (_best(h) for h in node.halves)
    split = (a[0] and b[0], min(a[1], b[1]), a[2] + b[2])
    if own is not None and not (split[0] and split[1] > own[1]):
        return own
    return split


def _cover(scenario: Scenario, box: EnvironmentBox, options: BoxOptions,
           map: Callable[..., Iterable[Any]] | None, stop: bool = False) -> tuple[list[dict[str, Any]], int]:
    """Branch and bound: certify the cells, split the failing ones down to the minimum width (and, with
    ``options.target_rate``, the certified ones below it), then take the best cover of each initial cell
    from its tree (:func:`_best`: the halves of a certified cell replace it only when every cell under it
    is certified at a higher least rate, so a split never lowers the box's rate nor loses a certified
    cell; a failing half of a certified cell is split on, as any failing cell). The finished cells in
    the order of the box, and the number of cells tried. ``stop``: return at the first cell that fails
    at the minimum width with no certified cell above it (without its reason; the box is not certified)."""
    mapper = map if map is not None else builtins.map
    roots = [_Node(c) for c in initial_cells(box, options)]
    pending = list(roots)
    tried = 0
    target = options.target_rate
    while pending:
        results = list(mapper(certify_cell, [scenario] * len(pending), [n.cell for n in pending],
                              [options] * len(pending), [n.start for n in pending]))
        tried += len(pending)
        nxt: list[_Node] = []
        for node, res in zip(pending, results, strict=True):
            node.result = res
            ok = res["status"] == "certified"
            wide = max(cell_width(scenario, node.cell)) > options.min_width
            if wide and (not ok or (target is not None and res["rate"] < target)):
                start = res["rate"] if ok else None
                node.halves = tuple(_Node(c, covered=node.covered or ok, start=start)
                                    for c in split_cell(scenario, node.cell))
                nxt.extend(node.halves)
            elif not ok and stop and not node.covered:
                return [{**res, "status": "not certified"}], tried
        pending = nxt
    done = [c for root in roots for c in _best(root)[2]]
    for c in done:
        if c["status"] == "not certified":
            c["reason"] = _reason(scenario, c["reason"])
    done.sort(key=lambda c: (Fraction(c["stiffness"][0]), Fraction(c["damping"][0])))
    return done, tried


def issue_sampled_box(scenario: Scenario, box: EnvironmentBox, scope: Any, base: dict[str, Any], *, sectors: int,
                      map: Callable[..., Iterable[Any]] | None = None, options: BoxOptions | None = None,
                      initial: Any = None) -> Any:
    """The sampled-data loop over an environment box, law (39) alone or no law (module docstring).

    Parameters
    ----------
    scenario, box, scope, base
        As every issuer of :data:`proofs.certificates.issuers.certify.ISSUERS`.
    sectors
        Sectors of each cell's function (``options.sectors`` wins when ``options`` is given).
    map
        ``map(f, scenarios, cells, options) -> results`` in order (the builtin by default): a process
        pool's ``map`` or a Dask client's, to run the cells in parallel (``impswitch certify --workers N``
        or ``--dask ADDRESS``).
    options
        :class:`BoxOptions` (default: ``sectors`` and the defaults).
    initial
        The runs of the certified force bound (:mod:`proofs.certificates.checkers.sampled_force`; a partial
        box states none); default the scenario's own initial state when it is in contact.
    """
    from ..checkers.checking import Collector, float_toward_zero
    from ..checkers.exact_sampled_box import (
        BOX_COORDINATES,
        BOX_INFORMATIONAL,
        FRACTION_MEASURE,
        box_cell,
        cell_bounds,
        check_sampled_box,
        covered_fraction,
    )
    from ..checkers.scope import SAMPLED_PIECEWISE_QUADRATIC_BOX
    from .outcome import Certificate, box_text, force_clause
    from .sampled import mode_stability_text

    options = options or BoxOptions(sectors=sectors)
    start = time.perf_counter()
    cells, tried = _cover(scenario, box, options, map)
    seconds = time.perf_counter() - start
    cell_seconds = [c.pop("seconds") for c in cells]
    solves = sum(c.pop("solves", 0) for c in cells)
    certified = [c["status"] == "certified" for c in cells]
    sigmas = [Fraction(c["rate_lower_bound"]) for c in cells if c["status"] == "certified"]
    least = min(sigmas) if sigmas else None
    fraction = covered_fraction([cell_bounds(c, "") for c in cells], certified, box_cell(box))
    m_max, m_min = _masses(scenario)
    smp = scenario.sampling
    status = "certified" if all(certified) else "partial"
    open_cells = [c for c in cells if c["status"] != "certified"]
    reason = "certified" if status == "certified" else (
        f"{len(open_cells)} of {len(cells)} cells not certified: " + "; ".join(
            f"K_e in [{float(Fraction(c['stiffness'][0])):.6g}, {float(Fraction(c['stiffness'][1])):.6g}], B_e in "
            f"[{float(Fraction(c['damping'][0])):.6g}, {float(Fraction(c['damping'][1])):.6g}]: {c['reason']}"
            for c in open_cells[:5]) + ("; ..." if len(open_cells) > 5 else ""))
    doc = {**base, "kind": SAMPLED_PIECEWISE_QUADRATIC_BOX, "status": status, "reason": reason,
           "coordinates": BOX_COORDINATES, "sample_rate": smp.rate, "robot_mass": smp.robot_mass, "m_max": m_max,
           "m_min": m_min, "cells": cells, "rate": None if least is None else float_toward_zero(least),
           "rate_lower_bound": None if least is None else _fr(least),
           "covered_fraction": float_toward_zero(fraction), "covered_fraction_lower_bound": _fr(fraction),
           "fraction_measure": FRACTION_MEASURE, "exact_check": None, "informational": list(BOX_INFORMATIONAL),
           "solves": solves, "seconds": seconds, "mode_stability": mode_stability_text(scenario),
           "min_width": {**options.to_dict(), "cells_tried": tried}, "cell_seconds": cell_seconds}
    out = Collector()
    check_sampled_box(doc, scenario, box, scope, out, map)  # the cells' checks on the same executor
    doc["exact_check"] = {"ok": not out.failures, "conditions": len(out.conditions), "failures": out.failures}
    if out.failures:
        doc["status"] = status = "inconclusive"
        doc["reason"] = "inconclusive: the document failed the exact re-check: " + "; ".join(out.failures[:5])
    else:  # the bound over the level sets of the cells' functions just checked (verify rebuilds it)
        from ..checkers.force_bound import InitialSet, force_bound_fields

        doc.update(force_bound_fields(doc, scenario, box, initial or InitialSet.of_scenario(scenario)))
    laws = (f"law (39) with m_min = {m_min:g}, m_max = {m_max:g} kg" if scenario.mass_law
            else f"constant mass {m_min:g} kg")
    loop = f"sampled-data loop at {smp.rate:g} Hz, robot mass {smp.robot_mass:g} kg"
    rate_text = ("no cell certified" if least is None else
                 f"V_k <= V_1 exp(-2 sigma (t_k - t_1)) with sigma = {float_toward_zero(least):.6g} 1/s (the least "
                 "over the certified cells)")
    summary = (f"{status}: {laws}, {loop}, {box_text(box)}: {len(cells)} cells ({sum(certified)} certified, each "
               f"exactly verified on an enclosure of its one-sample maps, {len(out.conditions)} conditions in all), "
               f"{rate_text}; certified part >= {float_toward_zero(fraction):.6g} of the box's area in log K_e x B_e"
               + ("" if status == "certified" else f"; {reason}") + force_clause(doc)
               + "; not covered: " + "; ".join(scope.not_covered))
    return Certificate(status, SAMPLED_PIECEWISE_QUADRATIC_BOX, summary, doc)


def box_certifiable(scenario: Scenario, box: EnvironmentBox, options: BoxOptions,
                    map: Callable[..., Iterable[Any]] | None = None) -> bool:
    """Whether the whole box is certified at the scenario's sample rate (the test of
    ``--find-sample-rate`` with a box): first the point certificate at each corner
    (:func:`proofs.certificates.issuers.sampled.is_certifiable`, one solve each: a corner without one
    ends the test), then the branch and bound of :func:`issue_sampled_box`, stopped at the first
    cell that fails at the minimum width."""
    from .sampled import is_certifiable

    scenario = dataclasses.replace(scenario, noise=None)
    for k, b in box.vertices:
        if not is_certifiable(_at(scenario, k, b), options.sectors):
            return False
    cells, _ = _cover(scenario, box, options, map, stop=True)
    return all(c["status"] == "certified" for c in cells)


def find_min_box_sample_rate(scenario: Scenario, box: EnvironmentBox, options: BoxOptions,
                             map: Callable[..., Iterable[Any]] | None = None) -> Any:
    """``--find-sample-rate`` over a box: the search of
    :data:`proofs.certificates.checkers.rate_search.ASSUMPTION`
    (:func:`proofs.certificates.issuers.sampled.scan_rates`), each rate tried decided by
    :func:`box_certifiable`. Its ``certified_rate`` is the document's ``min_sample_rate``: the lowest
    rate TRIED at which the whole box is certified; rates below it and between the rates tried are not
    claimed (certification is not monotone in the rate), as its ``statement`` says."""
    from hybrid.model import Sampling

    from .sampled import scan_rates

    robot = scenario.sampling.robot_mass
    return scan_rates(lambda rate: box_certifiable(dataclasses.replace(scenario, sampling=Sampling(rate, robot)),
                                                   box, options, map))
