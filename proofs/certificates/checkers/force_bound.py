"""A certified bound on the contact force, from the level set of a certificate's function.

Along a certified run the certificate's function never increases: ``V(y(t)) <= V(y(0))`` (the
piecewise-quadratic function of law (39), mass jumps included) or ``E(t) <= E(0)`` (the energy of
the band kinds). The contact force of eq. (15), ``f = K_e (x - x_e) + B_e xdot``, is therefore at
most its maximum over the level set through the initial state. Both maxima are closed forms:

* **piecewise-quadratic** (``y = (xdot, xddot / w_K)``, eq. (16) in contact): with
  ``e = x - x* = -(M xddot + B xdot) / K`` the force is affine in ``y`` in each sector,
  ``f = f* + c1 y1 + c2 y2`` with ``c1 = (B_e K_d - K_e B_d) / K``, ``c2 = -K_e M / sqrt(K m_min)``
  (``M`` the sector's mode) and ``f* = K_e (ff - K_d x_e) / K`` the rest force. The maximum of
  ``c^T y`` over ``{y^T P y <= L}`` restricted to a sector (a cone of opening below pi) is
  ``sqrt(L c^T P^-1 c)`` when ``P^-1 c`` points into the sector, and otherwise its largest value on
  the two rays, ``sqrt(L) max(0, c^T r) / sqrt(r^T P r)`` (:func:`sector_support_squared`);
* **energy** ``E = M xdot^2/2 + K (x - x_mid)^2/2`` (band kinds): the maximum of
  ``K_e (x - x_mid) + B_e xdot`` over ``{m_min xdot^2/2 + K (x - x_mid)^2/2 <= E_0}`` is
  ``sqrt(2 E_0 (K_e^2/K + B_e^2/m_min))``.

The level (``L = max V(y_0)``, ``E_0``) is the largest value over a stated **initial set** of
contact states (:class:`InitialSet`; an impact at the surface with a velocity in ``[0, v0]`` is
one), and every quantity is maximised over the environment box: the bound of a sub-box is an
enclosure in rational interval arithmetic (square roots rounded outward by
:func:`proofs.certificates.checkers.checking.sqrt_bounds`), and a deterministic branch and bound
(:func:`branch_and_bound`) refines the sub-boxes of ``(K_e, B_e, x_0, xdot_0)`` until the largest
enclosure is within :data:`TOLERANCE` of the largest point value. The issuer and the checker
run the same function, so the checker rebuilds the bound from the model and the (already
verified) function alone, and the document's ``force_bound`` must be its float rounded up.

The sampled kinds (:data:`SAMPLED_FORCE_KINDS`: the discrete-time function of the previous sample's
state, the flow between the samples, the cells of a box, the band's ultimate bound) have their own
mathematics in :mod:`proofs.certificates.checkers.sampled_force`, through the same fields and functions
(:func:`force_bound_fields`, :func:`rebuild`, :func:`force_statement`, :func:`check_force_bound`).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from hybrid.scenario import EnvironmentBox, Scenario

from .checking import Collector, float_up, frac, sqrt_bounds
from .force_common import (
    TOLERANCE,
    ForceBound,
    InitialSet,
    Interval,
    interval_add,
    interval_inverse,
    interval_mul,
    interval_scale,
    interval_sqrt,
    rational_text,
    rest_force,
    round_up,
    stiffness_share,
)

__all__ = ["InitialSet", "ForceBound", "Sector", "sector_support_squared", "branch_and_bound", "pwq_force_bound",
           "energy_force_bound", "force_bound_fields", "check_force_bound", "TOLERANCE", "BUDGET", "FORCE_KINDS",
           "SAMPLED_FORCE_KINDS", "rebuild", "force_statement", "sectors_of", "clip_to_sector", "NO_INITIAL_SET",
           "split_point"]

BUDGET = 512
"""The largest number of sub-boxes the branch and bound evaluates."""


@dataclass(frozen=True)
class Sector:
    """One piece of a piecewise-quadratic function: rays ``a -> b`` counter-clockwise, its matrix ``P`` and
    the mass of its mode."""

    a: tuple[Fraction, Fraction]
    b: tuple[Fraction, Fraction]
    P: tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]
    mass: Fraction


def _cross(a: Sequence[Fraction], b: Sequence[Fraction]) -> Fraction:
    return a[0] * b[1] - a[1] * b[0]


def _quad(P: Any, y: Sequence[Fraction]) -> Fraction:
    return P[0][0] * y[0] * y[0] + 2 * P[0][1] * y[0] * y[1] + P[1][1] * y[1] * y[1]


def sector_support_squared(s: Sector, c: tuple[Fraction, Fraction]) -> Fraction:
    """``max(0, max{c^T y : y in the sector, y^T P y <= 1})^2``, exactly (a rational).

    The maximiser over the whole ellipse is along ``P^-1 c``; when that direction lies in the sector
    the value is ``c^T P^-1 c``. Otherwise the maximum of the linear function over the convex piece
    (ellipse and cone) lies on its two boundary segments, ``max(0, c^T r)^2 / (r^T P r)`` on the ray
    ``r`` (``P`` positive definite: the checker proved it)."""
    (p, q), (_, t) = s.P
    d = (t * c[0] - q * c[1], -q * c[0] + p * c[1])  # adj(P) c: the direction of P^-1 c (det P > 0)
    if _cross(s.a, d) >= 0 and _cross(d, s.b) >= 0:
        return (c[0] * d[0] + c[1] * d[1]) / (p * t - q * q)
    best = Fraction(0)
    for r in (s.a, s.b):
        dot = c[0] * r[0] + c[1] * r[1]
        if dot > 0:
            best = max(best, dot * dot / _quad(s.P, r))
    return best


def _angle_span(s: Sector) -> tuple[float, float]:
    """The sector's start angle in [0, 2 pi) and its opening (floats)."""
    a = math.atan2(float(s.a[1]), float(s.a[0])) % (2 * math.pi)
    b = math.atan2(float(s.b[1]), float(s.b[0])) % (2 * math.pi)
    return a, (b - a) % (2 * math.pi)


def _may_meet(span: tuple[float, float], y1: Interval, y2: Interval, margin: float = 1e-9) -> bool:
    """Whether the sector of angular ``span`` may meet the box ``y1 x y2`` (conservative: ``False`` only
    when, in floats, the box's angular range misses the sector's by more than ``margin`` rad; float angles
    err by about 1e-16 rad, so the exact clipping that follows sees every sector that meets the box)."""
    if y1[0] <= 0 <= y1[1] and y2[0] <= 0 <= y2[1]:
        return True  # the box contains the origin: every sector meets it
    corners = [math.atan2(float(b), float(a)) for a in y1 for b in y2]
    ref = corners[0]
    rel = [((c - ref + math.pi) % (2 * math.pi)) - math.pi for c in corners]  # unwrapped around the first corner
    lo, hi = ref + min(rel) - margin, ref + max(rel) + margin
    start, opening = span
    for shift in (-2 * math.pi, 0.0, 2 * math.pi):
        a = start + shift
        if a <= hi and lo <= a + opening:
            return True
    return False


def clip_to_sector(polygon: list[tuple[Fraction, Fraction]], s: Sector) -> list[tuple[Fraction, Fraction]]:
    """The vertices of ``polygon`` (convex, possibly degenerate) intersected with the sector's cone
    ``{cross(a, y) >= 0, cross(y, b) >= 0}`` (Sutherland-Hodgman, exactly)."""
    for side in (lambda y: _cross(s.a, y), lambda y: _cross(y, s.b)):
        clipped: list[tuple[Fraction, Fraction]] = []
        for i, p in enumerate(polygon):
            q = polygon[(i + 1) % len(polygon)]
            sp, sq = side(p), side(q)
            if sp >= 0:
                clipped.append(p)
            if (sp > 0 > sq) or (sp < 0 < sq):
                t = sp / (sp - sq)
                clipped.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        polygon = clipped
        if not polygon:
            break
    return polygon


def branch_and_bound(box: Sequence[Interval], upper: Callable[[Sequence[Interval]], Fraction],
                     tolerance: Fraction = TOLERANCE, budget: int = BUDGET,
                     geometric: Sequence[Fraction | bool | None] | None = None) -> ForceBound:
    """The largest ``upper(sub-box)`` over a refinement of ``box`` (a valid bound of the maximum when
    ``upper`` encloses the function on each sub-box), refined where it is largest until it is within
    ``tolerance`` of the largest value at a sub-box's centre, or ``budget`` sub-boxes were evaluated.

    Deterministic (rational arithmetic, ties broken by creation order), so the checker rebuilds the
    issuer's number exactly. ``geometric[i]`` splits dimension ``i`` at a rational near the geometric
    mean (a stiffness spanning decades; an offset ``c``: of ``c + x``, :func:`_mid`)."""
    geometric = geometric or [None] * len(box)
    width0 = [hi - lo for lo, hi in box]
    count = 0
    heap: list[tuple[Fraction, int, tuple[Interval, ...]]] = []

    def push(piece: tuple[Interval, ...]) -> Fraction:
        nonlocal count
        value = upper(piece)
        centre = tuple((split_point(lo, hi, g),) * 2 for (lo, hi), g in zip(piece, geometric, strict=True))
        point = upper(centre)
        heapq.heappush(heap, (-value, count, piece))
        count += 1
        return point

    best = push(tuple(box))
    while count < budget:
        top = -heap[0][0]
        if top - best <= tolerance * abs(best):
            break
        _, _, piece = heapq.heappop(heap)
        widths = [(hi - lo) / w if w else Fraction(0) for (lo, hi), w in zip(piece, width0, strict=True)]
        k = max(range(len(piece)), key=lambda i: widths[i])
        if widths[k] == 0:  # a point: nothing left to refine
            heapq.heappush(heap, (-top, count, piece))
            count += 1
            break
        lo, hi = piece[k]
        m = split_point(lo, hi, geometric[k])
        for part in ((lo, m), (m, hi)):
            best = max(best, push(piece[:k] + (part,) + piece[k + 1:]))
    return ForceBound(-heap[0][0], best, count)


def split_point(lo: Fraction, hi: Fraction, geometric: Fraction | bool | None) -> Fraction:
    """The split point of ``[lo, hi]``: the middle, or (``geometric`` an offset ``c``, ``True`` for 0) a
    rational near ``sqrt((c + lo)(c + hi)) - c``: the geometric middle of the stiffness ``K = K_d + K_e``
    when ``geometric = K_d``, which spans decades even from ``K_e = 0``."""
    if lo == hi:
        return lo
    if geometric is not None and geometric is not False:
        c = Fraction(0) if geometric is True else Fraction(geometric)
        if c + lo > 0:
            g = math.sqrt(float(c + lo)) * math.sqrt(float(c + hi)) - float(c)
            if math.isfinite(g):
                m = Fraction(g).limit_denominator(1 << 20)
                if lo < m < hi:
                    return m
    return (lo + hi) / 2


def _environment(scenario: Scenario, box: EnvironmentBox) -> tuple[Interval, Interval]:
    return ((Fraction(box.stiffness[0]), Fraction(box.stiffness[1])),
            (Fraction(box.damping[0]), Fraction(box.damping[1])))


def pwq_force_bound(sectors: Sequence[Sector], scenario: Scenario, box: EnvironmentBox, initial: InitialSet,
                    m_min: Fraction) -> ForceBound:
    """The certified bound on the contact force of a piecewise-quadratic certificate of law (39) (or
    the constant mass), over the environment box and the initial set (see the module)."""
    imp, env = scenario.impedance, scenario.environment
    Kd, Bd, ff, xe = (Fraction(imp.stiffness), Fraction(imp.damping), Fraction(imp.feedforward),
                      Fraction(env.surface))
    p = ff - Kd * xe

    supports: dict[tuple[Interval, Interval], Fraction] = {}

    def support(Ke: Interval, Be: Interval) -> Fraction:
        """``max_t max{ c_hat^T S_t c_hat }``, ``c_hat = c / sqrt(K m_min)``, over the sub-box (cached)."""
        key = (Ke, Be)
        if key not in supports:
            # c1 / sigma = (B_e K_d - K_e B_d) / (K sigma), c2 / sigma = -M K_e / (K m_min), sigma = sqrt(K m_min)
            share = stiffness_share(Ke, Kd)  # K_e / K, and K_d / K = 1 - K_e / K, without dependency loss
            c1 = interval_mul(interval_add(interval_mul(Be, (1 - share[1], 1 - share[0])), interval_scale(share, -Bd)),
                      interval_inverse(interval_sqrt((Kd * m_min + Ke[0] * m_min, Kd * m_min + Ke[1] * m_min))))
            ratio = share
            best = Fraction(0)
            for s in sectors:
                c2 = interval_scale(ratio, -s.mass / m_min)
                best = max(best, *(sector_support_squared(s, (a, b)) for a in set(c1) for b in set(c2)))
            supports[key] = best
        return supports[key]

    spans = [_angle_span(s) for s in sectors]

    def upper(piece: Sequence[Interval]) -> Fraction:
        """The bound over a sub-box, in the scaled coordinates ``y_hat = sigma y0``, ``c_hat = c / sigma``:
        ``V(y0) max(c^T y)^2 = V(y_hat) max(c_hat^T y)^2`` exactly, and the dominant terms no longer
        depend on the stiffness (an enclosure of each factor alone would lose the product's cancellation)."""
        Ke, Be, X, V = piece
        K = (Kd + Ke[0], Kd + Ke[1])
        B = (Bd + Be[0], Bd + Be[1])
        sigma = interval_sqrt((K[0] * m_min, K[1] * m_min))
        # the initial states: p0 = ff - K_d x_e - K (x - x_e) - B xdot, y_hat = (sigma xdot, p0 m_min / M)
        spring = interval_scale(interval_mul(K, (X[0] - xe, X[1] - xe)), Fraction(-1))
        p0 = interval_add(interval_add((p, p), spring), interval_scale(interval_mul(B, V), Fraction(-1)))
        y1 = interval_mul(sigma, V)
        level = Fraction(0)
        for s, span in zip(sectors, spans, strict=True):
            y2 = interval_scale(p0, m_min / s.mass)
            if not _may_meet(span, y1, y2):
                continue  # the sector's cone misses the box by more than 1e-9 rad (floats, a safe margin)
            piece_of_sector = clip_to_sector([(y1[0], y2[0]), (y1[1], y2[0]), (y1[1], y2[1]), (y1[0], y2[1])], s)
            if piece_of_sector:  # V is the convex y^T P y there: its maximum is at a vertex
                level = max(level, max(_quad(s.P, y) for y in piece_of_sector))
        rest = rest_force(Ke, Kd, p)
        return round_up(rest[1] + sqrt_bounds(round_up(level * support(Ke, Be)))[1])

    Ke, Be = _environment(scenario, box)
    return branch_and_bound((Ke, Be, initial.position, initial.velocity), upper, geometric=(Kd, None, None, None))


def energy_force_bound(scenario: Scenario, box: EnvironmentBox, initial: InitialSet, m_min: Fraction,
                       m_max: Fraction) -> ForceBound:
    """The certified bound on the contact force of the band kinds, from their energy
    ``E = M xdot^2/2 + K (x - x_mid)^2/2`` (``x_mid = (ff_mid + K_e x_e)/K``): ``E(t) <= E_0`` with
    ``E_0 <= m_max xdot_0^2/2 + K (x_0 - x_mid)^2/2`` and ``E >= m_min xdot^2/2 + K (x - x_mid)^2/2``, so
    ``f <= f_mid + sqrt(2 E_0 (K_e^2/K + B_e^2/m_min))``, ``f_mid = K_e (x_mid - x_e)``."""
    imp, env, law = scenario.impedance, scenario.environment, scenario.feedforward_law
    assert law is not None
    Kd, xe = Fraction(imp.stiffness), Fraction(env.surface)
    ff_mid = (Fraction(law.ff_min) + Fraction(law.ff_max)) / 2
    p = ff_mid - Kd * xe

    def upper(piece: Sequence[Interval]) -> Fraction:
        """``f_mid + sqrt(2 E_0 g)``, ``g = K_e^2/K + B_e^2/m_min``, as ``sqrt(2 (K E_0)(g / K))``: the
        dominant terms of the two factors then do not depend on the stiffness."""
        Ke, Be, X, V = piece
        K = (Kd + Ke[0], Kd + Ke[1])
        # K (x - x_mid) = K (x - x_e) - p: the spring's force about the middle of the band
        spring = interval_add(interval_mul(K, (X[0] - xe, X[1] - xe)), (-p, -p))
        v2 = max(V[0] ** 2, V[1] ** 2)
        s2 = max(spring[0] ** 2, spring[1] ** 2)
        energy = round_up(K[1] * m_max * v2 / 2 + s2 / 2)  # K E_0
        share = stiffness_share(Ke, Kd)
        gain = round_up(share[1] ** 2 + Be[1] ** 2 / (m_min * K[0]))  # g / K
        rest = rest_force(Ke, Kd, p)
        return round_up(rest[1] + sqrt_bounds(round_up(2 * energy * gain))[1])

    Ke, Be = _environment(scenario, box)
    return branch_and_bound((Ke, Be, initial.position, initial.velocity), upper, geometric=(Kd, None, None, None))


# -- the document's fields ------------------------------------------------------------------------
PWQ_STATEMENT = ("f = K_e (x - x_e) + B_e xdot <= force_bound for every run of the certified contact dynamics from "
                 "the initial set, for every constant environment of the box: V(y(t)) <= V(y(0)) (V the certified "
                 "piecewise-quadratic function, mass jumps included), and force_bound is the maximum of f over "
                 "{V <= max of V over the initial set} in each sector, enclosed over the box")
ENERGY_STATEMENT = ("f = K_e (x - x_e) + B_e xdot <= force_bound for every run from the initial set, for every "
                    "constant environment of the box: in contact E = M xdot^2/2 + K (x - x_mid)^2/2 does not increase "
                    "(the certificate's energy argument), and force_bound is the maximum of f over "
                    "{m_min xdot^2/2 + K (x - x_mid)^2/2 <= max of E over the initial set}, enclosed over the box")
ALL_TIME = ("; it holds for all time (contact loss is covered: later impacts lie in the initial set, their "
            "velocities decrease)")
ALL_TIME_ENERGY = ("; it holds for all time (contact loss is covered: the energy of the contact_loss argument, "
                   "M xdot^2/2 + U(x), equal to E plus a constant in contact, does not increase over flights and "
                   "re-impacts either, and f = 0 in flight)")
FIRST_PHASE = "; it holds until the first contact loss (what follows is not claimed)"
NO_INITIAL_SET = ("no force bound: the scenario starts in free motion (x_0 < x_e); state an initial set in contact "
                  "(impswitch certify --impact-velocity V)")


def force_statement(kind: str, initial: InitialSet | None, covers_contact_loss: bool, contact: str,
                    refusal: str | None = None) -> str:
    """The statement of the ``force_bound_proof``, rebuilt from the kind and the initial set (``refusal``:
    why a document of a force kind states no bound,
    :func:`proofs.certificates.checkers.sampled_force.sampled_refusal`)."""
    from . import sampled_force
    from .scope import FEEDFORWARD_BAND, MASS_FEEDFORWARD_BAND

    if refusal is not None:
        return refusal
    if initial is None:
        return NO_INITIAL_SET
    if kind in SAMPLED_FORCE_KINDS:
        return sampled_force.statement(kind)
    if kind in (FEEDFORWARD_BAND, MASS_FEEDFORWARD_BAND):
        return ENERGY_STATEMENT + (ALL_TIME_ENERGY if covers_contact_loss else FIRST_PHASE)
    return PWQ_STATEMENT + (ALL_TIME if covers_contact_loss and contact == "linear" and initial.impact else FIRST_PHASE)


def sectors_of(lyapunov: Mapping[str, Any], m_min: Fraction, m_max: Fraction) -> list[Sector]:
    """The sectors of a ``lyapunov`` document (rays, ``P``, the mode's mass)."""
    out = []
    for s in lyapunov["sectors"]:
        a, b = (tuple(frac(c) for c in r) for r in s["rays"])
        P = tuple(tuple(frac(c) for c in row) for row in s["P"])
        out.append(Sector(a, b, P, m_max if s["mode"] == "m_max" else m_min))
    return out


def rebuild(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, initial: InitialSet | None
            ) -> ForceBound | None:
    """The bound of a verified document's kind over ``initial`` (``None``: the kind has none)."""
    from .exact import masses
    from .scope import FEEDFORWARD_BAND, MASS_FEEDFORWARD_BAND, PIECEWISE_QUADRATIC

    if initial is None:
        return None
    if doc["kind"] in SAMPLED_FORCE_KINDS:
        from .sampled_force import sampled_refusal

        return None if sampled_refusal(doc, scenario) else _rebuild_sampled(doc, scenario, initial)
    m_min, m_max = (Fraction(m) for m in masses(scenario))
    if doc["kind"] == PIECEWISE_QUADRATIC:
        return pwq_force_bound(sectors_of(doc["lyapunov"], m_min, m_max), scenario, box, initial, m_min)
    if doc["kind"] in (FEEDFORWARD_BAND, MASS_FEEDFORWARD_BAND):
        return energy_force_bound(scenario, box, initial, m_min, m_max)
    return None


SAMPLED_FORCE_KINDS = ("sampled-piecewise-quadratic", "sampled-piecewise-quadratic-box", "sampled-feedforward-bound")
"""The sampled kinds with a force bound (:mod:`proofs.certificates.checkers.sampled_force`)."""
FORCE_KINDS = ("piecewise-quadratic", "feedforward-band", "mass-feedforward-band") + SAMPLED_FORCE_KINDS
"""The kinds that carry a force bound (the others state ``force_bound: null``, ``force_bound_proof: null``)."""


def _rebuild_sampled(doc: Mapping[str, Any], scenario: Scenario, initial: InitialSet) -> ForceBound:
    from . import sampled_force

    if doc["kind"] == "sampled-feedforward-bound":
        return sampled_force.band_force_bound(doc, scenario, initial)
    if doc["kind"] == "sampled-piecewise-quadratic-box":
        return sampled_force.sampled_box_force_bound(doc, scenario, initial)
    return sampled_force.sampled_force_bound(doc, scenario, initial)


def force_bound_fields(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox,
                       initial: InitialSet | None) -> dict[str, Any]:
    """``force_bound`` [N] (the rational bound's float rounded up, or null) and ``force_bound_proof`` (the
    initial set, the rational bound, the statement) of a certified document of kind ``doc["kind"]``."""
    from .sampled_force import sampled_refusal

    sampled = doc.get("kind") in SAMPLED_FORCE_KINDS
    shown = {"certified", "partial"} if sampled else {"certified"}  # a partial box states why it has none
    if doc.get("kind") not in FORCE_KINDS or doc.get("status") not in shown:
        return {"force_bound": None, "force_bound_proof": None}
    bound = rebuild(doc, scenario, box, initial)
    statement = force_statement(doc["kind"], initial, bool(doc.get("covers_contact_loss")),
                                scenario.environment.contact, sampled_refusal(doc, scenario) if sampled else None)
    if bound is not None and not sampled and not bound.converged:  # the sampled bounds: no branch and bound
        gap = float((bound.upper - bound.point) / abs(bound.point)) if bound.point else math.inf
        statement += (f"; the enclosure reached its budget of {BUDGET} sub-boxes before {float(TOLERANCE):.1%}: the "
                      f"bound is {gap:.3g} times the largest value found above it (an upper bound in any case)")
    return {"force_bound": None if bound is None else float_up(bound.upper),
            "force_bound_proof": {"initial_set": None if initial is None else initial.to_dict(),
                                  "upper_bound": None if bound is None else rational_text(bound.upper),
                                  "statement": statement}}


def check_force_bound(doc: Mapping[str, Any], scenario: Scenario, box: EnvironmentBox, out: Collector) -> int:
    """Rebuild the force bound of a document whose function is verified, from its model and its stated
    initial set, and compare: ``force_bound`` must be the rebuilt bound's float rounded up and
    ``force_bound_proof`` the rebuilt fields (a lowered or raised bound fails). Returns 1 (one exact
    condition) when a bound is stated, else 0."""
    stated, proof = doc.get("force_bound", "missing"), doc.get("force_bound_proof", "missing")
    if doc.get("kind") not in FORCE_KINDS:
        if stated is not None or proof is not None:
            out.fail(f"force_bound: a {doc.get('kind')} certificate states none (null), got {str(stated)[:40]}")
        return 0
    if not isinstance(proof, Mapping) or set(proof) != {"initial_set", "upper_bound", "statement"}:
        out.fail("force_bound_proof: expected {initial_set, upper_bound, statement}")
        return 0
    initial = (None if proof["initial_set"] is None
               else InitialSet.from_dict(proof["initial_set"], scenario.environment.surface))
    if initial is None and InitialSet.of_scenario(scenario) is not None:
        out.fail("force_bound_proof.initial_set: null, but the scenario starts in contact (its initial state is the "
                 "set)")
    expected = force_bound_fields(doc, scenario, box, initial)
    bound = expected["force_bound"]
    if not (stated is None if bound is None else (isinstance(stated, float | int) and not isinstance(stated, bool)
                                                  and stated == bound)):
        out.fail(f"force_bound: expected {bound!r} N (the bound rebuilt from the model and the function over the "
                 f"initial set, rounded up), got {stated!r}")
    given = proof.get("upper_bound")
    rebuilt = expected["force_bound_proof"]["upper_bound"]
    if (given is None) != (rebuilt is None) or (given is not None and frac(given) != frac(rebuilt)):
        out.fail("force_bound_proof.upper_bound: not the rational bound rebuilt from the model")
    if proof.get("statement") != expected["force_bound_proof"]["statement"]:
        out.fail("force_bound_proof.statement: not the statement of this kind, initial set and contact coverage")
    if bound is None:
        return 0
    ok = stated == bound
    out.conditions.append({"condition": "force bound rebuilt from the level set of the verified function "
                                        f"({expected['force_bound_proof']['upper_bound']} N, rounded up)",
                           "ok": ok, "margin": 0.0})
    return 1
