"""The exact checker of the sampled-data certificate over an environment box (kind
``sampled-piecewise-quadratic-box``).

The one-sample maps of the sampled loop are not affine in ``K_e`` and ``B_e`` (matrix
exponentials), so the corners of a box do not bound its inside. The document covers the box with
cells of rational bounds ``[K_lo, K_hi] x [B_lo, B_hi]``; each certified cell carries its own
discrete-time piecewise-quadratic function (valid since the environment is constant along a run),
checked exactly as the point certificate
(:func:`proofs.certificates.checkers.exact_sampled.check_sector_function`) for the maps of EVERY
environment of the cell:

* the transitions on the interval box of the maps
  (:func:`proofs.certificates.checkers.exact_sampled.enclosed_maps` with the cell: the intervals enter
  the midpoint-radius matrix exponential; conservative, more transitions are listed);
* the positivity and decrease conditions on the first-order (mean-value) enclosure
  (:func:`proofs.certificates.checkers.exact_sampled.first_order_maps`): every map is
  ``A_c + e_K G_K + e_B G_B + z`` at its own normalised offset ``e`` from the cell's centre, with the
  Jacobians enclosed over the whole cell (Van Loan) and only the ``O(r^2)`` rest ``z`` in an interval;
  each condition, built in that form, is tested at the cell's vertices
  (:func:`proofs.certificates.checkers.exact_sampled.vertex_positive_definite`: for each ``z`` the least eigenvalue
  is concave in ``e``). The box of the maps treats every entry as independent and loses most of the
  per-sample margin; this keeps the dependence on ``(K_e, B_e)`` to first order.

What this checker rebuilds (never trusting the document):

* every certified cell's enclosure, transitions and conditions, in rational arithmetic;
* the cover, exactly: every cell lies in the box, no two cells share interior points (two cells
  meet at most on an edge, where both claims hold) and the cells' areas add up to the box's area
  (linear measure ``(K_hi - K_lo)(B_hi - B_lo)``, rational): closed rectangles without overlap whose
  areas add up to the box's cover it, gaps included;
* the box's rate: the least rate over the certified cells (``rate_lower_bound``, rational);
* the certified part: ``covered_fraction_lower_bound`` = (sum over the certified cells of a rational
  lower bound of ``ln(K_hi/K_lo) (B_hi - B_lo)``) / (a rational upper bound of ``ln(K1/K0) (B1 - B0)``
  of the box), the bounds of the logarithms from :func:`log_bounds` (the series of ``atanh``, with its
  remainder, on the grid ``2^-LOG_BITS``, outward): a rigorous lower bound of the fraction of the box's
  area in ``log K_e`` x ``B_e``, rebuilt and compared exactly. A degenerate interval of the box (a point
  ``K_e`` or ``B_e``) drops its factor. When every cell is certified the fraction is exactly 1 (the
  cover proves it) and is stated ``"1/1"``.

The uncertified cells' reasons (a simulation that diverges, or the minimum width reached) are records
of the issuer: their form is checked, their content (a simulation) is not re-checked. Standard
library and numpy only.
"""

from __future__ import annotations

import builtins
import functools
import math
import re
from collections.abc import Callable, Iterable, Mapping
from fractions import Fraction
from typing import Any

from hybrid.scenario import EnvironmentBox, Scenario

from .checking import (
    Collector,
    Rejected,
    check_common_fields,
    check_stated_rate,
    differences,
    float_toward_zero,
    frac,
    json_equal,
)
from .exact_sampled import Cell, cell_scale, check_sector_function, enclosed_maps, first_order_maps, masses_of

__all__ = ["BOX_KEYS", "BOX_INFORMATIONAL", "CERTIFIED_CELL_KEYS", "OPEN_CELL_KEYS", "check_sampled_box",
           "covers_sampled_box", "log_bounds", "cell_bounds", "check_cell", "check_cover", "covered_fraction",
           "FRACTION_MEASURE", "REASON_FORMS", "LOG_BITS", "box_cell", "cell_maps"]

LOG_BITS = 96
CERTIFIED_CELL_KEYS = {"stiffness", "damping", "status", "w_K", "sectors", "rays", "pieces", "transitions",
                       "rate_lower_bound", "rate"}
OPEN_CELL_KEYS = {"stiffness", "damping", "status", "reason"}
BOX_INFORMATIONAL = ("generator", "solver", "solves", "seconds", "mode_stability", "min_width", "cell_seconds",
                     "sample_rate_search")
"""Records of the issuer, not re-checked: how it ran (solves, times, its minimum width) and the modes'
spectral radii (information); the reasons of the uncertified cells are records too (their form only)."""
BOX_KEYS = {"generator", "covers_contact_loss", "scenario", "environment_box", "solver", "covers", "scope", "kind",
            "status", "reason", "coordinates", "sample_rate", "robot_mass", "m_max", "m_min", "cells", "rate",
            "rate_lower_bound", "covered_fraction", "covered_fraction_lower_bound", "fraction_measure",
            "exact_check", "informational", "solves", "seconds", "mode_stability", "min_width", "cell_seconds"}
FRACTION_MEASURE = ("the area in log K_e x B_e: a cell [K_lo, K_hi] x [B_lo, B_hi] measures ln(K_hi/K_lo) (B_hi - "
                    "B_lo) (a degenerate interval of the box drops its factor); covered_fraction_lower_bound is the "
                    "sum of rational lower bounds of the certified cells' measures over a rational upper bound of "
                    "the box's (logarithms enclosed by the atanh series with its remainder): a rigorous lower bound "
                    "of the certified fraction, rebuilt exactly by the checker")
REASON_FORMS = (re.compile(r"diverges in simulation at K_e = \S+ N/m, B_e = \S+ N s/m.*"),
                re.compile(r"not certified at the minimum width.*"))
"""The forms of an uncertified cell's reason (a record: not re-checked)."""
BOX_COORDINATES = ("per cell: w = x_(k-1) = (w_K (y_(k-1) - y*), v_(k-1)), w_K = sqrt((K_d + K_lo)/m_min) of the "
                   "cell's lowest stiffness K_lo; pieces (previous mode p, double-cone sector of the measured plane "
                   "u = (v_k, a_k / w_K) = H_p w), index p * N/2 + sector, as the point certificate")

_ONE = 1 << LOG_BITS


def _atanh_bounds(z: Fraction, terms: int = 40) -> tuple[Fraction, Fraction]:
    """Rationals ``lo <= atanh(z) <= hi`` for ``0 <= z <= 1/5`` (the series with its remainder)."""
    total, p = Fraction(0), z
    for j in range(terms):
        total += p / (2 * j + 1)
        p *= z * z
    rem = p / (2 * terms + 1) / (1 - z * z)  # the tail: z^(2N+1) / (2N+1) / (1 - z^2) bounds it
    lo = Fraction(math.floor(total * _ONE), _ONE)
    hi = Fraction(math.ceil((total + rem) * _ONE), _ONE)
    return lo, hi


def log_bounds(q: Fraction) -> tuple[Fraction, Fraction]:
    """Rationals ``lo <= ln(q) <= hi`` for a rational ``q >= 1`` (width about ``2^-LOG_BITS`` per
    factor of two): ``ln q = k ln 2 + ln r``, ``r = q / 2^k`` in ``[1, 2)`` reduced once more by
    ``sqrt``-free halving (``r >= 4/3``: ``ln r = ln 2 - ln(2/r)``), each ``ln`` as ``2 atanh((r - 1)/(r + 1))``."""
    if q < 1:
        raise ValueError(f"expected q >= 1, got {q}")
    k = q.numerator.bit_length() - q.denominator.bit_length()
    r = q / Fraction(2) ** k
    while r >= 2:
        r, k = r / 2, k + 1
    while r < 1:
        r, k = r * 2, k - 1
    l2 = _atanh_bounds(Fraction(1, 3))
    if r <= Fraction(4, 3):
        a = _atanh_bounds((r - 1) / (r + 1))
        lo, hi = k * 2 * l2[0] + 2 * a[0], k * 2 * l2[1] + 2 * a[1]
    else:  # ln r = ln 2 - ln(2 / r), 2/r in (1, 3/2): z <= 1/5
        s = 2 / r
        a = _atanh_bounds((s - 1) / (s + 1))
        lo, hi = (k + 1) * 2 * l2[0] - 2 * a[1], (k + 1) * 2 * l2[1] - 2 * a[0]
    return lo, hi


def box_cell(box: EnvironmentBox) -> Cell:
    """The box as a cell of exact rationals (the floats read exactly)."""
    return ((Fraction(box.stiffness[0]), Fraction(box.stiffness[1])),
            (Fraction(box.damping[0]), Fraction(box.damping[1])))


def cell_bounds(cell: Any, where: str) -> Cell:
    """The cell's bounds ``stiffness`` and ``damping`` (``["p/q", "p/q"]`` each, ``lo <= hi``)."""
    out = []
    for name in ("stiffness", "damping"):
        pair = cell.get(name) if isinstance(cell, Mapping) else None
        if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(x, str) for x in pair)):
            raise Rejected(f"{where}{name}: expected the bounds ['p/q', 'p/q']")
        lo, hi = frac(pair[0]), frac(pair[1])
        if not 0 <= lo <= hi:
            raise Rejected(f"{where}{name}: expected 0 <= lo <= hi, got [{lo}, {hi}]")
        out.append((lo, hi))
    return out[0], out[1]


def _factors(c: Cell, box: Cell) -> list[tuple[Fraction, Fraction]]:
    """The cell's intervals along the box's non-degenerate axes."""
    return [c[i] for i in (0, 1) if box[i][0] < box[i][1]]


def check_cover(cells: list[Cell], box: Cell, out: Collector) -> None:
    """The cells cover the box exactly (module docstring): inside it, no interior overlap, areas adding
    up to the box's (exact rationals). Along a degenerate axis of the box every cell is that point."""
    axes = [i for i in (0, 1) if box[i][0] < box[i][1]]
    if not axes:
        raise Rejected("environment_box: a point; the box certificate needs an interval of K_e or B_e")
    for k, c in enumerate(cells):
        for i, name in ((0, "stiffness"), (1, "damping")):
            if i not in axes and c[i] != box[i]:
                out.fail(f"cells[{k}].{name}: expected the box's point [{box[i][0]}, {box[i][0]}]")
            elif not (box[i][0] <= c[i][0] < c[i][1] <= box[i][1]) and i in axes:
                out.fail(f"cells[{k}].{name}: expected an interval of positive width inside the box's "
                         f"[{float(box[i][0]):g}, {float(box[i][1]):g}]")
    if out.failures:
        return
    # no two cells share interior points: sweep along the first axis (sorted), compare the open ones
    a0 = axes[0]
    order = sorted(range(len(cells)), key=lambda k: cells[k][a0][0])
    active: list[int] = []
    for k in order:
        lo = cells[k][a0][0]
        active = [j for j in active if cells[j][a0][1] > lo]
        for j in active:
            if all(cells[j][i][0] < cells[k][i][1] and cells[k][i][0] < cells[j][i][1] for i in axes):
                out.fail(f"cells[{j}] and cells[{k}] overlap (they share interior points)")
                return
        active.append(k)
    area = sum((math.prod((c[i][1] - c[i][0] for i in axes), start=Fraction(1)) for c in cells), Fraction(0))
    whole = math.prod((box[i][1] - box[i][0] for i in axes), start=Fraction(1))
    if area != whole:
        out.fail(f"cells: they cover {float(area / whole):.12g} of the box's area, not all of it (a gap)")


def _measure(c: Cell, box: Cell, upper: bool) -> Fraction:
    """A rational bound (lower, or upper) of the cell's measure in log K_e x B_e."""
    m = Fraction(1)
    if box[0][0] < box[0][1]:
        if c[0][0] == 0:
            raise Rejected("environment_box: K_e = 0 in a cell of a box: its measure in log K_e is infinite")
        lo, hi = log_bounds(c[0][1] / c[0][0])
        m *= hi if upper else lo
    if box[1][0] < box[1][1]:
        m *= c[1][1] - c[1][0]
    return m


def covered_fraction(cells: list[Cell], certified: list[bool], box: Cell) -> Fraction:
    """The rigorous lower bound of the certified fraction of the box (module docstring); exactly 1
    when every cell is certified (the cover is checked separately)."""
    if all(certified):
        return Fraction(1)
    part = sum((_measure(c, box, False) for c, ok in zip(cells, certified, strict=True) if ok), Fraction(0))
    return min(part / _measure(box, box, True), Fraction(1))


@functools.lru_cache(maxsize=512)
def cell_maps(scenario: Scenario, bounds: Cell) -> tuple[list, Fraction, list, tuple[list, list]]:
    """The cell's box enclosure (``A``, ``T_s``, ``c``: :func:`enclosed_maps`, for the transitions) and its
    first-order forms (:func:`first_order_maps`, for the conditions): a pure function of the scenario
    and the bounds, cached (the issuer checks one cell's candidates at several rates, then the whole document
    on the same processes; nothing mutates the results)."""
    As, _, h, Cs = enclosed_maps(scenario, bounds)
    return As, h, Cs, first_order_maps(scenario, bounds)


def check_cell(scenario: Scenario, cell: Mapping[str, Any], bounds: Cell, out: Collector,
               where: str, memo: dict | None = None) -> tuple[Fraction, int]:
    """Re-check one certified cell: its scale, its rate, and its sector function on the enclosure of
    every map of the cell (rebuilt from the scenario and the cell's bounds). Returns ``(sigma, count)``.
    ``memo``: the issuer's, for its checks of one cell's candidates at several rates
    (:func:`proofs.certificates.checkers.exact_sampled.sector_conditions`)."""
    w = cell_scale(scenario, bounds[0][0])
    if not json_equal(cell.get("w_K"), w):
        out.fail(f"{where}w_K: expected {w!r} (sqrt((K_d + K_lo)/m_min), rebuilt), got {cell.get('w_K')!r}")
    sigma = frac(cell.get("rate_lower_bound"))
    if not sigma > 0:
        raise Rejected(f"{where}rate_lower_bound: expected a rate > 0, got {sigma}")
    check_stated_rate(f"{where}rate", cell.get("rate"), sigma, out)
    try:
        As, h, Cs, first_order = cell_maps(scenario, bounds)
    except ArithmeticError as err:
        raise Rejected(f"{where}the maps of the cell cannot be enclosed ({err})") from None
    count, _ = check_sector_function(cell, sigma, As, Cs, h, out, where, first_order, memo)
    return sigma, count


def _reference(scenario: Scenario) -> dict[str, Any]:
    m_max, m_min = masses_of(scenario)
    smp = scenario.sampling
    return {"sample_rate": smp.rate, "robot_mass": smp.robot_mass, "m_max": m_max, "m_min": m_min,
            "coordinates": BOX_COORDINATES, "informational": list(BOX_INFORMATIONAL),
            "fraction_measure": FRACTION_MEASURE}


def checked_cell(scenario: Scenario, cell: Mapping[str, Any], bounds: Cell, where: str
                 ) -> tuple[Fraction | None, int, Collector, str | None]:
    """:func:`check_cell` as a job of its own (picklable, for any executor's ``map``): ``(sigma, count,
    its collector, None)``, or ``(None, 0, collector, why)`` when the cell is rejected outright."""
    part = Collector()
    try:
        sigma, n = check_cell(scenario, cell, bounds, part, where)
    except Rejected as err:
        return None, 0, part, str(err)
    return sigma, n, part, None


def check_sampled_box(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, scope: Any,
                      out: Collector, map: Callable[..., Iterable[Any]] | None = None) -> tuple[Fraction | None, int]:
    """Re-check a ``sampled-piecewise-quadratic-box`` document against its own scenario and box (module
    docstring). Returns the box's rate over its certified part (``None`` when no cell is certified)
    and the number of exact conditions. ``map``: how the cells' checks run (the builtin by default;
    the issuer passes its process pool's, :func:`checked_cell` being one job per cell)."""
    status = doc.get("status")
    search_keys = {"min_sample_rate", "sample_rate_search"} & set(doc)  # written by --find-sample-rate
    check_common_fields({**doc, "status": "certified"} if status == "partial" else doc, BOX_KEYS | search_keys,
                        scope, out)
    if search_keys and (search_keys != {"min_sample_rate", "sample_rate_search"}
                        or doc["min_sample_rate"] != scenario.sampling.rate or status != "certified"):
        out.fail("min_sample_rate: expected the document's own sample rate, at which the whole box is certified "
                 f"(the rate --find-sample-rate reports), with sample_rate_search; got {doc.get('min_sample_rate')!r}")
    for key, value in _reference(scenario).items():
        if not json_equal(doc.get(key), value):
            out.fail(f"{key}: expected {value!r} (rebuilt from the scenario), got {doc.get(key)!r}")
    raw = doc.get("cells")
    if not isinstance(raw, list) or not raw:
        raise Rejected("cells: expected a non-empty list of cells")
    whole = box_cell(box)
    cells, certified, sigmas, count = [], [], [], 0
    for k, cell in enumerate(raw):
        where = f"cells[{k}]."
        bounds = cell_bounds(cell, where)
        cells.append(bounds)
        kind = cell.get("status")
        if kind == "certified":
            if set(cell) != CERTIFIED_CELL_KEYS:
                raise Rejected(f"{where[:-1]}: expected the fields {', '.join(sorted(CERTIFIED_CELL_KEYS))}")
            certified.append(True)
        elif kind == "not certified":
            if set(cell) != OPEN_CELL_KEYS:
                raise Rejected(f"{where[:-1]}: expected the fields {', '.join(sorted(OPEN_CELL_KEYS))}")
            if not (isinstance(cell["reason"], str) and any(f.fullmatch(cell["reason"]) for f in REASON_FORMS)):
                out.fail(f"{where}reason: expected 'diverges in simulation at K_e = ..., B_e = ...' or 'not "
                         f"certified at the minimum width ...', got {str(cell['reason'])[:60]!r}")
            certified.append(False)
        else:
            raise Rejected(f"{where}status: expected 'certified' or 'not certified', got {kind!r}")
    check_cover(cells, whole, out)
    if out.failures:
        return None, count
    jobs = [(cell, bounds, f"cells[{k}].") for k, (cell, bounds, ok) in enumerate(zip(raw, cells, certified,
                                                                                      strict=True)) if ok]
    mapper = map if map is not None else builtins.map
    results = mapper(checked_cell, [scenario] * len(jobs), *zip(*jobs, strict=True)) if jobs else ()
    for sigma, n, part, rejected in results:
        if rejected is not None:
            raise Rejected(rejected)
        out.failures.extend(part.failures)
        out.conditions.extend(part.conditions)
        for kind, margin in part.margins.items():
            out.margins[kind] = min(out.margins.get(kind, math.inf), margin)
        sigmas.append(sigma)
        count += n
    want = "certified" if all(certified) else "partial"
    if status != want:
        out.fail(f"status: expected {want!r} ({sum(certified)} of {len(cells)} cells certified), got {status!r}")
    least = min(sigmas) if sigmas else None
    stated = None if least is None else f"{least.numerator}/{least.denominator}"
    if not json_equal(doc.get("rate_lower_bound"), stated):
        out.fail(f"rate_lower_bound: expected {stated!r} (the least over the certified cells, rebuilt), got "
                 f"{doc.get('rate_lower_bound')!r}")
    # the top-level `rate` (the least rounded toward zero) is the common one, checked by verify_certificate
    fraction = covered_fraction(cells, certified, whole)
    if not json_equal(doc.get("covered_fraction_lower_bound"), f"{fraction.numerator}/{fraction.denominator}"):
        out.fail(f"covered_fraction_lower_bound: expected {fraction.numerator}/{fraction.denominator} (rebuilt from "
                 f"the certified cells), got {doc.get('covered_fraction_lower_bound')!r}")
    if doc.get("covered_fraction") != float_toward_zero(fraction):
        out.fail(f"covered_fraction: expected {float_toward_zero(fraction)!r} (its rational bound rounded toward "
                 f"zero), got {doc.get('covered_fraction')!r}")
    stated_check = doc.get("exact_check")
    if stated_check is not None and stated_check != {"ok": not out.failures, "conditions": len(out.conditions),
                                                     "failures": list(out.failures)}:
        out.fail(f"exact_check: expected {{'ok': true, 'conditions': {len(out.conditions)}, 'failures': []}} "
                 "(as this check finds it)")
    return least, count


def covers_sampled_box(doc: Mapping[str, Any], doc_scenario: Scenario, doc_box: EnvironmentBox, scenario: Scenario,
                       box: EnvironmentBox, out: Collector) -> Fraction | None:
    """The document covers SCENARIO when its sampled loop is the document's (the laws' masses, K_d, B_d,
    the sample rate and the robot mass, no noise) and its box (or point) lies in the union of the
    certified cells (decided exactly: every piece of SCENARIO's box between the cells' edges lies in a
    certified cell). Returns the least rate of the certified cells that meet SCENARIO's box."""
    a, b = doc_scenario, scenario
    (M_a, m_a), (M_b, m_b) = masses_of(a), masses_of(b)
    fields = [("m_max", M_a, M_b, "kg"), ("m_min", m_a, m_b, "kg"),
              ("K_d", a.impedance.stiffness, b.impedance.stiffness, "N/m"),
              ("B_d", a.impedance.damping, b.impedance.damping, "N s/m"),
              ("sample_rate", a.sampling.rate, b.sampling.rate if b.sampling else None, "Hz"),
              ("robot_mass", a.sampling.robot_mass, b.sampling.robot_mass if b.sampling else None, "kg"),
              ("noise (49) sigma", None, b.noise.rms if b.noise else None, "m/s^2")]
    if not differences(fields, out):
        return None
    target = box_cell(box)
    cert = [(cell_bounds(c, ""), frac(c["rate_lower_bound"])) for c in doc["cells"] if c["status"] == "certified"]
    edges = []
    for i in (0, 1):
        cuts = {target[i][0], target[i][1]}
        cuts |= {x for c, _ in cert for x in c[i] if target[i][0] < x < target[i][1]}
        pts = sorted(cuts)
        edges.append([(p, p) for p in pts] if len(pts) == 1 else list(zip(pts, pts[1:], strict=False)))
    least = None
    for ki in edges[0]:
        for bi in edges[1]:
            mid = ((ki[0] + ki[1]) / 2, (bi[0] + bi[1]) / 2)  # a piece lies in a cell iff its midpoint does
            hit = [s for c, s in cert if c[0][0] <= mid[0] <= c[0][1] and c[1][0] <= mid[1] <= c[1][1]
                   and c[0][0] <= ki[0] and ki[1] <= c[0][1] and c[1][0] <= bi[0] and bi[1] <= c[1][1]]
            if not hit:
                out.fail(f"SCENARIO: K_e in [{float(ki[0]):g}, {float(ki[1]):g}], B_e in [{float(bi[0]):g}, "
                         f"{float(bi[1]):g}] is not in a certified cell of the certificate")
                return None
            least = max(hit) if least is None else min(least, max(hit))
    return least
