"""Batched exact simulation: many scenarios of one structure, event by event, over numpy arrays.

:func:`simulate_batch` runs the algorithm of :func:`hybrid.simulate` on N scenarios at once, the
state of every run held in numpy arrays (one element per run, the finished runs dropped):

* the same closed-form solution per mode (the C/S form of :mod:`hybrid.flows`, with the state
  carried as the deviation from the mode's equilibrium, handed over exactly when it is shared);
* the same root isolation: the closed-form zeros of the homogeneous guards ``xdot`` and
  ``xddot``; for ``x = x_e`` and ``f = 0`` the same energy exclusion and the same brackets
  between the closed-form critical points, refined by a vectorised safeguarded Newton iteration
  to machine precision (instead of ``brentq``);
* the same choice of the next mode: the candidates, signs and laws of
  :meth:`HybridAutomaton.select`, vectorised, with the same event records, verdicts ((63), (68),
  (46), (47)-(48) and Filippov) and a-posteriori time error bounds;
* the same Filippov sliding on ``xdot = 0`` (a rest point with the equivalent feedforward), whose
  onset after a single crossing is vectorised too;
* the same exact cycle fast-forward of :mod:`hybrid.cycles` (the mass law), the repetitions of a
  cycle generated in blocks;
* the rare instants -- events on several surfaces at once, a start caught on ``xdot = 0``, a
  degenerate crossing -- handed, one run at a time, to the scalar code of :mod:`hybrid.simulate`.

Supported structures: the mass law (39) and/or the feedforward law (56) with the sliding policy
``"allow"``, or no switching; linear or unilateral contact; the ideal impedance (no sampled-data
loop). All scenarios of a batch must share the structure (``ValueError`` otherwise); parameters,
initial states and durations may differ.

Numbers agree with :func:`hybrid.simulate` to rounding: numpy's transcendental functions may differ
from :mod:`math` in the last bit, and the refined roots from ``brentq``'s by a few ulps. Where the
closed form itself is ill-conditioned (a free-motion drift ``ff / B_d`` much larger than the motion,
an equilibrium ``ff / K_d`` far from the surface, a grazing crossing) both engines are accurate only
to that conditioning, and so is their agreement. An event limit is reported with the surface where
most of the last 100 events happened.
"""

from __future__ import annotations

import collections
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.linalg import expm

from .automaton import Mode, Surface, build_automaton
from .errors import EventLimitError, HybridModelError, ScenarioError
from .flows import FAR_EQUILIBRIUM
from .model import FeedforwardSwitching, MassSwitching
from .records import DEFAULT_MAX_EVENTS, Event, EventKind, Peak, SlidingMode, State
from .scenario import Scenario
from .simulate import MAX_MAGNITUDE, check_magnitudes, handle_event, start_sliding

__all__ = ["BatchResult", "simulate_batch", "SURFACES", "KINDS", "EQUATIONS", "SLIDING_CODE"]

_EPS = float(np.finfo(float).eps)
_TOL = 64.0 * _EPS  # as Guard.is_zero_at and the automaton's signs
_PI = math.pi
_HALF_PI = 0.5 * math.pi

SURFACES = (Surface.VELOCITY, Surface.ACCELERATION, Surface.CONTACT, Surface.FORCE)
"""Surfaces by their code in :attr:`BatchResult.surface`."""
KINDS = tuple(EventKind)
"""Event kinds by their code in :attr:`BatchResult.kind`."""
EQUATIONS = ("(63)", "(68)", "(46)", "(47)-(48)")
"""The equations of the analytic predictions by their code in :attr:`BatchResult.equation`."""
SLIDING_CODE = -1
"""The mode code of a Filippov sliding regime (``mode_after`` of a sliding start)."""

_V, _A, _C, _F = 1, 2, 4, 8  # surface bits, in the order of SURFACES
_BIT = {s: 1 << i for i, s in enumerate(SURFACES)}
_KIND = {k: i for i, k in enumerate(KINDS)}
_EQ = {e: i for i, e in enumerate(EQUATIONS)}
_NCODE = 8  # mode code = 4 contact + 2 (mass is max) + (feedforward is max)

# rows of the flow table, and the classes of flows
_K, _BETA, _U, _SIGMA, _MU2, _ORIGIN, _REL, _OM, _CLS, _MASS, _FF, _CONTACT = range(12)
_OSC, _HYP, _CRIT, _DRIFT, _BALLISTIC, _FAR = range(6)


# -- the flows of every mode of every scenario ----------------------------------------------------
@dataclass(frozen=True)
class _Tables:
    """The parameters of the 8 mode codes of every scenario: ``P[row, 8 i + code]``."""

    P: np.ndarray
    Ke: np.ndarray
    Be: np.ndarray
    xe: np.ndarray
    Kd: np.ndarray
    T: np.ndarray
    has_mass: bool
    has_ff: bool
    unilateral: bool
    x0: np.ndarray
    v0: np.ndarray
    sane: np.ndarray

    @property
    def reads_v(self) -> bool:
        return self.has_mass or self.has_ff

    def flow(self, gi: np.ndarray, code: np.ndarray) -> _Flow:
        return _Flow(self.P[:, gi * _NCODE + code])


class _Flow:
    """The flow parameters of one mode per element (views of the gathered table rows)."""

    __slots__ = ("g", "k", "beta", "u", "sigma", "mu2", "origin", "rel", "om", "cls", "mass", "ff", "contact",
                 "uniform")

    def __init__(self, g: np.ndarray) -> None:
        self.g = g
        self.k, self.beta, self.u, self.sigma, self.mu2 = g[_K], g[_BETA], g[_U], g[_SIGMA], g[_MU2]
        self.origin, self.om, self.cls, self.mass, self.ff = g[_ORIGIN], g[_OM], g[_CLS], g[_MASS], g[_FF]
        self.rel = g[_REL] != 0.0
        self.contact = g[_CONTACT] != 0.0
        cls = self.cls
        first = cls[0] if cls.size else _OSC
        self.uniform = int(first) if cls.size == 0 or bool((cls == first).all()) else None

    def take(self, idx: np.ndarray) -> _Flow:
        return _Flow(self.g[:, idx])


def _structure(i: int, sc: Any) -> tuple[bool, bool, str]:
    if not isinstance(sc, Scenario):
        raise TypeError(f"scenarios[{i}]: expected a Scenario, got {type(sc).__name__}")
    kinds = tuple(type(law) for law in sc.switching)
    if sc.sampling is None and kinds in _FAST_KINDS:
        law = next((law for law in sc.switching if type(law) is FeedforwardSwitching), None)
        if law is None or law.sliding == "allow":
            return MassSwitching in kinds, FeedforwardSwitching in kinds, sc.environment.contact
    if sc.stiffness_law is not None:
        raise ValueError(f"scenarios[{i}].switching: expected the mass law (39) and/or the feedforward law (56), "
                         "got the stiffness law (52) (not batched: use hybrid.simulate)")
    if sc.sampling is not None:
        raise ValueError(f"scenarios[{i}].simulation.sample_rate: expected the ideal impedance model (no "
                         "sampling), got a sampled-data scenario (use hybrid.simulate_sampled)")
    law = sc.feedforward_law
    if law is not None and law.sliding != "allow":
        raise ValueError(f'scenarios[{i}].switching.feedforward.sliding: expected "allow" (the only policy '
                         f'batched), got "{law.sliding}" (use hybrid.simulate)')
    return sc.mass_law is not None, law is not None, sc.environment.contact


_FAST_KINDS = ((), (MassSwitching,), (FeedforwardSwitching,), (MassSwitching, FeedforwardSwitching),
               (FeedforwardSwitching, MassSwitching))


def _describe(structure: tuple[bool, bool, str]) -> str:
    laws = [name for name, on in zip(("mass", "feedforward"), structure[:2], strict=True) if on]
    return f"laws {'+'.join(laws) or 'none'}, {structure[2]} contact"


def _tables(scenarios: tuple[Scenario, ...]) -> _Tables:
    first = _structure(0, scenarios[0])
    rows = []
    for i, sc in enumerate(scenarios):
        s = _structure(i, sc)
        if s != first:
            raise ValueError(f"scenarios[{i}]: expected the structure of scenarios[0] ({_describe(first)}), "
                             f"got {_describe(s)}")
        imp, env, ml, fl = sc.impedance, sc.environment, None, None
        for law in sc.switching:
            if isinstance(law, MassSwitching):
                ml = law
            else:
                fl = law
        rows.append((imp.mass, imp.damping, imp.stiffness, imp.feedforward, env.stiffness, env.damping, env.surface,
                     ml.m_min if ml else imp.mass, ml.m_max if ml else imp.mass,
                     fl.ff_min if fl else imp.feedforward, fl.ff_max if fl else imp.feedforward, sc.duration,
                     sc.initial_position, sc.initial_velocity))
    has_mass, has_ff, contact_model = first
    a = np.array(rows, dtype=float).T
    M_nom, Bd, Kd, ff_nom, Ke, Be, xe, m_lo, m_hi, ff_lo, ff_hi, T, x0, v0 = a
    n = len(scenarios)
    P = np.empty((12, n, _NCODE))
    with np.errstate(all="ignore"):
        for c in range(_NCODE):
            contact, mass_max, ff_max = bool(c & 4), bool(c & 2), bool(c & 1)
            M = (m_hi if mass_max else m_lo) if has_mass else M_nom
            FF = (ff_hi if ff_max else ff_lo) if has_ff else ff_nom
            if contact:  # as HybridAutomaton.flow: eq. (16), x_inf as an offset from the surface
                K, B, cc = Kd + Ke, Bd + Be, FF + Ke * xe
                xp = xe + (FF - Kd * xe) / K
            else:  # eq. (22)
                K, B, cc = Kd, Bd, FF
                xp = cc / K
            k, beta, u = K / M, B / M, cc / M
            xp = np.where(k > 0.0, xp, np.inf)
            rel = np.isfinite(xp) & (np.abs(xp) <= FAR_EQUILIBRIUM)
            mu2 = 0.25 * beta * beta - k
            cls = np.where(rel, np.where(mu2 < 0.0, _OSC, np.where(mu2 > 0.0, _HYP, _CRIT)),
                           np.where(k > 0.0, _FAR, np.where(beta > 0.0, _DRIFT, _BALLISTIC)))
            P[_K, :, c], P[_BETA, :, c], P[_U, :, c] = k, beta, u
            P[_SIGMA, :, c], P[_MU2, :, c] = -0.5 * beta, mu2
            P[_ORIGIN, :, c], P[_REL, :, c] = np.where(rel, xp, 0.0), rel
            P[_OM, :, c], P[_CLS, :, c] = np.sqrt(np.abs(mu2)), cls
            P[_MASS, :, c], P[_FF, :, c], P[_CONTACT, :, c] = M, FF, contact
        # simulate.check_magnitudes: every term of the dynamics at the start far from overflow
        terms = [Ke * np.abs(x0 - xe), Kd * np.abs(x0), (Bd + Be) * np.abs(v0), np.abs(ff_nom), np.abs(x0),
                 np.abs(v0), Ke * np.abs(xe)]
        force = sum(terms)
        accel = force / (np.minimum(M_nom, m_lo) if has_mass else M_nom)
        sane = np.isfinite(accel) & (force <= MAX_MAGNITUDE) & (accel <= MAX_MAGNITUDE)
        for term in terms:
            sane &= term <= MAX_MAGNITUDE
    return _Tables(P.reshape(12, n * _NCODE), Ke, Be, xe, Kd, T, has_mass, has_ff, contact_model == "unilateral",
                   x0, v0, sane)


# -- the closed-form solution and the signs of the automaton, vectorised --------------------------
def _accel(f: _Flow, w: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``AffineFlow.accel_rel``."""
    a = -f.k * w - f.beta * v
    if f.uniform is None or f.uniform >= _DRIFT:
        a = np.where(f.rel, a, f.u - f.k * w - f.beta * v)
    return a


def _accel_scale(f: _Flow, w: np.ndarray, v: np.ndarray) -> np.ndarray:
    s = np.abs(f.k * w) + np.abs(f.beta * v)
    if f.uniform is None or f.uniform >= _DRIFT:
        s = np.where(f.rel, s, np.abs(f.u) + np.abs(f.k * w) + np.abs(f.beta * v))
    return s


def _first_nonzero_derivative(f: _Flow, cx: Any, cv: Any, w: np.ndarray,
                              v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``automaton._first_nonzero_derivative``: ``(order, sign)`` per element."""
    a = _accel(f, w, v)
    a_s = _accel_scale(f, w, v)
    d1 = cx * v + cv * a
    c1 = np.abs(d1) > _TOL * (np.abs(cx * v) + np.abs(cv) * a_s)
    j = -f.k * v - f.beta * a
    j_s = np.abs(f.k * v) + f.beta * a_s
    d2 = cx * a + cv * j
    c2 = np.abs(d2) > _TOL * (np.abs(cx) * a_s + np.abs(cv) * j_s)
    s_s = f.k * a_s + f.beta * j_s
    d3 = cx * j + cv * (-f.k * a - f.beta * j)
    c3 = np.abs(d3) > _TOL * (np.abs(cx) * j_s + np.abs(cv) * s_s)
    order = np.where(c1, 1, np.where(c2, 2, np.where(c3, 3, 0)))
    sign = np.where(c1, np.sign(d1), np.where(c2, np.sign(d2), np.where(c3, np.sign(d3), 0.0)))
    return order, sign


def _sign_after(f: _Flow, cx: Any, cv: Any, h0: np.ndarray, w: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``automaton.sign_after``."""
    s = np.sign(h0)
    zero = h0 == 0.0
    if zero.any():
        s = np.where(zero, _first_nonzero_derivative(f, cx, cv, w, v)[1], s)
    return s


def _sign_before(f: _Flow, cx: Any, cv: Any, w: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``automaton.sign_before`` on the surface (``h0 = 0``)."""
    order, sign = _first_nonzero_derivative(f, cx, cv, w, v)
    return np.where(order % 2 == 1, -sign, sign)


def _advance_class(cls: int, f: _Flow, w0: np.ndarray, v0: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if cls <= _CRIT:  # exp(A t) = exp(sigma t) [C I + S (A - sigma I)], as AffineFlow._ecs
        if cls == _OSC:
            e = np.exp(f.sigma * t)
            c, s = e * np.cos(f.om * t), e * np.sin(f.om * t) / f.om
        elif cls == _HYP:  # cosh alone overflows for m t > 710 while the product is small
            mt = f.om * t
            small = mt <= 1.0
            ts = np.where(small, t, 0.0)
            e = np.exp(f.sigma * ts)
            e1, e2 = np.exp((f.sigma + f.om) * t), np.exp((f.sigma - f.om) * t)
            c = np.where(small, e * np.cosh(f.om * ts), 0.5 * (e1 + e2))
            s = np.where(small, e * np.sinh(f.om * ts) / f.om, 0.5 * (e1 - e2) / f.om)
        else:
            e = np.exp(f.sigma * t)
            c, s = e, t * e
        h = 0.5 * f.beta
        return c * w0 + s * (h * w0 + v0), c * v0 + s * (-f.k * w0 - h * v0)
    if cls == _DRIFT:
        vinf = f.u / f.beta
        decay = -np.expm1(-f.beta * t)
        return w0 + vinf * t + (v0 - vinf) * decay / f.beta, v0 + (vinf - v0) * decay
    if cls == _BALLISTIC:
        return w0 + v0 * t + 0.5 * f.u * t * t, v0 + f.u * t
    w, v = np.empty_like(t), np.empty_like(t)
    for i in range(t.size):  # far equilibrium: the augmented exponential, as AffineFlow._advance_far
        ti = float(t[i])
        m = np.array([[0.0, ti, 0.0], [-f.k[i] * ti, -f.beta[i] * ti, f.u[i] * ti], [0.0, 0.0, 0.0]])
        w[i], v[i], _ = expm(m) @ np.array([w0[i], v0[i], 1.0])
    return w, v


def _advance(f: _Flow, w0: np.ndarray, v0: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``AffineFlow.advance_rel`` per element."""
    if f.uniform is not None:
        return _advance_class(f.uniform, f, w0, v0, t)
    w, v = np.empty_like(t), np.empty_like(t)
    for cls in np.unique(f.cls):
        idx = np.flatnonzero(f.cls == cls)
        w[idx], v[idx] = _advance_class(int(cls), f.take(idx), w0[idx], v0[idx], t[idx])
    return w, v


def _guard_value(f: _Flow, cx: Any, cv: Any, d: Any, w0: np.ndarray, v0: np.ndarray, t: np.ndarray) -> np.ndarray:
    w, v = _advance(f, w0, v0, t)
    return cx * w + cv * v + d


def _sub(a: Any, idx: np.ndarray) -> Any:
    return a[idx] if isinstance(a, np.ndarray) else a


# -- root isolation --------------------------------------------------------------------------------
def _homogeneous_root(f: _Flow, cx: Any, cv: Any, d_rel: Any, w0: np.ndarray, v0: np.ndarray, hi: np.ndarray,
                      on_s: np.ndarray) -> np.ndarray:
    """``AffineFlow.first_root_rel(..., homogeneous=True)``: NaN where there is no root."""
    r = np.full(w0.shape, np.nan)
    d1 = cx * v0 + cv * _accel(f, w0, v0)
    osc = f.mu2 < 0.0
    om = f.om
    m = on_s & osc & (d1 != 0.0)  # the next zero of an oscillation is half a period later
    if m.any():
        omm, lo = om[m], _HALF_PI / om[m]
        base = np.arctan2(d1[m] / omm, 0.0) + _HALF_PI
        k = np.ceil((omm * lo - base) / _PI)
        t = (base + k * _PI) / omm
        t = np.where(t <= lo, (base + (k + 1.0) * _PI) / omm, t)
        r[m] = np.where(t < hi[m], t, np.nan)
    off = ~on_s
    if not off.any():
        return r
    q0 = cx * w0 + cv * v0 + np.where(f.rel, 0.0, d_rel)
    q1 = d1 - f.sigma * q0
    live = off & ~((q0 == 0.0) & (q1 == 0.0))
    m = live & osc
    if m.any():
        base = np.arctan2(q1[m] / om[m], q0[m]) + _HALF_PI
        k = np.ceil((om[m] * 0.0 - base) / _PI)
        t = (base + k * _PI) / om[m]
        t = np.where(t <= 0.0, (base + (k + 1.0) * _PI) / om[m], t)
        r[m] = np.where(t <= hi[m], t, np.nan)
    m = live & (f.mu2 > 0.0) & (q1 != 0.0)
    if m.any():
        rr = -q0[m] * om[m] / q1[m]
        t = np.arctanh(rr) / om[m]
        ok = (-1.0 < rr) & (rr < 1.0) & (0.0 < t) & (t < np.inf) & (t <= hi[m])
        r[m] = np.where(ok, t, np.nan)
    m = live & (f.mu2 == 0.0) & (q1 != 0.0)
    if m.any():
        t = -q0[m] / q1[m]
        r[m] = np.where((0.0 < t) & (t < np.inf) & (t <= hi[m]), t, np.nan)
    return r


def _bracketed_root(f: _Flow, cx: Any, cv: Any, d: Any, w0: np.ndarray, v0: np.ndarray, hi: np.ndarray,
                    on_s: np.ndarray) -> np.ndarray:
    """``AffineFlow.first_root_rel`` for a non-homogeneous guard: NaN where there is no root."""
    r = np.full(w0.shape, np.nan)
    cand = np.ones(w0.shape, dtype=bool)
    energy = f.rel & (f.beta >= 0.0)
    if energy.any():  # E = v^2 + k w^2 never increases: a constant beyond reach has no root
        e2 = v0 * v0 + f.k * w0 * w0
        reach = np.abs(cx) * np.sqrt(e2 / f.k) + np.abs(cv) * np.sqrt(e2)
        cand = ~(energy & (np.abs(d) > reach * (1.0 + 1e-12)) & ~on_s)
    idx = np.flatnonzero(cand)
    if idx.size:
        r[idx] = _scan(f.take(idx), _sub(cx, idx), _sub(cv, idx), _sub(d, idx), w0[idx], v0[idx], hi[idx],
                       on_s[idx])
    return r


def _scan(f: _Flow, cx: Any, cv: Any, d: Any, w0: np.ndarray, v0: np.ndarray, hi: np.ndarray,
          on_s: np.ndarray) -> np.ndarray:
    """``AffineFlow._bracketed_root``: walk the closed-form critical points, then refine."""
    n = w0.size
    res = np.full(n, np.nan)
    a = _accel(f, w0, v0)
    d1 = cx * v0 + cv * a
    d2 = cx * a + cv * (-f.k * v0 - f.beta * a)
    q0, q1 = d1, d2 - f.sigma * d1
    none = (q0 == 0.0) & (q1 == 0.0)
    osc = (f.mu2 < 0.0) & ~none
    om = f.om
    base = np.where(osc, np.arctan2(q1 / om, q0) + _HALF_PI, 0.0)
    k = np.where(osc, np.ceil((om * 0.0 - base) / _PI), 0.0)
    single = np.full(n, np.nan)  # the one critical point of a non-oscillating flow
    m = ~none & (f.mu2 > 0.0) & (q1 != 0.0)
    if m.any():
        rr = -q0[m] * om[m] / q1[m]
        t = np.arctanh(rr) / om[m]
        single[m] = np.where((-1.0 < rr) & (rr < 1.0) & (0.0 < t) & (t < hi[m]), t, np.nan)
    m = ~none & (f.mu2 == 0.0) & (q1 != 0.0)
    if m.any():
        t = -q0[m] / q1[m]
        single[m] = np.where((0.0 < t) & (t < hi[m]), t, np.nan)
    has_single = np.isfinite(single)
    left = np.zeros(n)
    h_left = np.where(on_s, 0.0, _guard_value(f, cx, cv, d, w0, v0, np.zeros(n)))
    skip = on_s.copy()
    lo_b, hi_b, h_lo, h_hi = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    bracket = np.zeros(n, dtype=bool)
    active = np.ones(n, dtype=bool)
    while True:
        ia = np.flatnonzero(active)
        if ia.size == 0:
            break
        t_c = np.full(ia.size, np.nan)
        o = osc[ia]
        if o.any():
            io = ia[o]
            t = (base[io] + k[io] * _PI) / om[io]
            while True:
                low = t <= 0.0
                if not low.any():
                    break
                k[io[low]] += 1.0
                t = np.where(low, (base[io] + k[io] * _PI) / om[io], t)
            t_c[o] = t
        has = np.where(o, t_c < hi[ia], has_single[ia])
        t_c = np.where(o, t_c, single[ia])
        right = np.where(has, t_c, hi[ia])
        fa = f.take(ia)
        h_r = _guard_value(fa, _sub(cx, ia), _sub(cv, ia), _sub(d, ia), w0[ia], v0[ia], right)
        hl, sk = h_left[ia], skip[ia]
        zero = ~sk & (h_r == 0.0) & (right > 0.0)
        change = ~sk & ~zero & (((hl < 0.0) & (0.0 < h_r)) | ((h_r < 0.0) & (0.0 < hl)))
        res[ia[zero]] = right[zero]
        ib = ia[change]
        lo_b[ib], hi_b[ib], h_lo[ib], h_hi[ib] = left[ia][change], right[change], hl[change], h_r[change]
        bracket[ib] = True
        skip[ia] = False
        left[ia], h_left[ia] = right, h_r
        active[ia[zero | change | ~has]] = False
        k[ia[has & o]] += 1.0
        has_single[ia[has & ~o]] = False
    ib = np.flatnonzero(bracket)
    if ib.size:
        res[ib] = _refine(f.take(ib), _sub(cx, ib), _sub(cv, ib), _sub(d, ib), w0[ib], v0[ib], lo_b[ib], hi_b[ib],
                          h_lo[ib], h_hi[ib])
    return res


def _refine(f: _Flow, cx: Any, cv: Any, d: Any, w0: np.ndarray, v0: np.ndarray, lo: np.ndarray, hi: np.ndarray,
            h_lo: np.ndarray, h_hi: np.ndarray, max_iter: int = 100) -> np.ndarray:
    """The root of the monotone guard in ``(lo, hi)`` (opposite signs at the ends), to machine
    precision: Newton's method on the closed form (``h' = cx v + cv a``) from the false-position
    point, kept inside the shrinking bracket (bisection when a step leaves it)."""
    lo, hi = lo.copy(), hi.copy()
    sign_hi = np.sign(h_hi)
    t = (lo * h_hi - hi * h_lo) / (h_hi - h_lo)
    t = np.where((lo < t) & (t < hi), t, 0.5 * (lo + hi))
    active = np.ones(t.size, dtype=bool)
    for _ in range(max_iter):
        ia = np.flatnonzero(active)
        if ia.size == 0:
            break
        fa = f.take(ia)
        ti = t[ia]
        w, v = _advance(fa, w0[ia], v0[ia], ti)
        cxa, cva = _sub(cx, ia), _sub(cv, ia)
        h = cxa * w + cva * v + _sub(d, ia)
        slope = cxa * v + cva * _accel(fa, w, v)
        exact = h == 0.0
        up = ~exact & (np.sign(h) == sign_hi[ia])
        hi[ia[up]] = ti[up]
        down = ~exact & ~up
        lo[ia[down]] = ti[down]
        L, H = lo[ia], hi[ia]
        nxt = ti - h / slope
        nxt = np.where((L < nxt) & (nxt < H), nxt, 0.5 * (L + H))
        tiny = 2.0 * _EPS * np.abs(nxt)
        done = exact | (np.abs(nxt - ti) <= tiny) | ((H - L) <= tiny)
        t[ia] = np.where(exact, ti, nxt)
        active[ia[done]] = False
    return t


# -- the laws: the consistent mode of HybridAutomaton.select, vectorised ---------------------------
class _Signs:
    __slots__ = ("v", "a", "xe", "f")

    def __init__(self, v: np.ndarray, a: np.ndarray, xe: np.ndarray, f: np.ndarray) -> None:
        self.v, self.a, self.xe, self.f = v, a, xe, f

    def where(self, mask: np.ndarray, other: _Signs) -> _Signs:
        return _Signs(*(np.where(mask, getattr(self, s), getattr(other, s)) for s in self.__slots__))


def _signs(tb: _Tables, gi: np.ndarray, cand: np.ndarray, prev: np.ndarray, prev_ff: np.ndarray, x: np.ndarray,
           v: np.ndarray, on: np.ndarray, base: tuple[np.ndarray, np.ndarray] | None,
           f_env: np.ndarray, forced_v: np.ndarray | None = None) -> _Signs:
    """``HybridAutomaton._signs`` along the flow of the candidate modes ``cand`` (``forced_v``:
    the sign of ``xdot`` imposed, as ``forced={"v": ...}``)."""
    f = tb.flow(gi, cand)
    if base is None:
        w = x - f.origin
    else:
        w = np.where(base[0] == f.origin, base[1], (base[0] - f.origin) + base[1])
    zero = np.zeros(x.shape)
    sv = sa = sf = zero
    if tb.reads_v:
        sv = _sign_after(f, 0.0, 1.0, np.where(on & _V, 0.0, v), w, v)
    if tb.has_mass:
        # xddot = g / M_d: the surface a = 0 is shared by the modes that differ only in their mass
        same_a = ((on & _A) != 0) & (prev >= 0) & (((prev & 4) != 0) == f.contact) & (prev_ff == f.ff)
        a0 = _accel(f, w, v)
        a0 = np.where(np.abs(a0) <= _TOL * _accel_scale(f, w, v), 0.0, a0)
        sa = _sign_after(f, -f.k, -f.beta, np.where(same_a, 0.0, a0), w, v)
    xe = tb.xe[gi]
    gap = x - xe
    gap = np.where(np.abs(gap) <= _TOL * (np.abs(x) + np.abs(xe)), 0.0, gap)
    sxe = _sign_after(f, 1.0, 0.0, np.where(on & _C, 0.0, gap), w, v)
    if tb.unilateral:
        sf = _sign_after(f, tb.Ke[gi], tb.Be[gi], np.where(on & _F, 0.0, f_env), w, v)
    if forced_v is not None:
        sv = forced_v
    return _Signs(sv, sa, sxe, sf)


def _law(tb: _Tables, prev: np.ndarray, s: _Signs, cand: np.ndarray) -> np.ndarray:
    """``HybridAutomaton._law`` (policy "allow"): the code of the mode the laws select."""
    keep = np.where(prev >= 0, prev, cand)
    keep_contact = (keep & 4) != 0
    if tb.unilateral:
        contact = np.where((s.xe == 0) & (s.f == 0), keep_contact, (s.xe > 0) & (s.f > 0))
    else:
        contact = np.where(s.xe == 0, keep_contact, s.xe > 0)
    code = np.where(contact, 4, 0)
    if tb.has_mass:
        prod = s.v * s.a
        code = code + np.where(prod > 0, 2, np.where(prod < 0, 0, keep & 2))
    if tb.has_ff:
        code = code + np.where(s.v < 0, 1, np.where(s.v > 0, 0, keep & 1))
    return code


def _select(tb: _Tables, gi: np.ndarray, prev: np.ndarray, x: np.ndarray, v: np.ndarray, on: np.ndarray,
            base: tuple[np.ndarray, np.ndarray] | None, forced_v: np.ndarray | None = None) -> np.ndarray:
    """``HybridAutomaton.select(...).mode`` as a code per element; -1 where no mode is consistent.
    ``forced_v`` imposes the sign of ``xdot`` (``forced={"v": ...}``; ``nominal`` makes no
    difference with the policy "allow")."""
    n = x.size
    Ke, Be, xe = tb.Ke[gi], tb.Be[gi], tb.xe[gi]
    f_env = Ke * (x - xe) + Be * v
    decided = ((on & _C) == 0) & (x != xe)  # contact is then decided by the state alone
    if tb.unilateral:
        decided &= ((on & _F) == 0) & (f_env != 0.0)
        contact_now = (x > xe) & (f_env > 0.0)
    else:
        contact_now = x > xe
    force_on = (on & _F) != 0
    any_force_on = bool(force_on.any())
    prev_ff = np.where(prev >= 0, tb.P[_FF, gi * _NCODE + np.maximum(prev, 0)], np.nan)
    result = np.full(n, -1)
    prev_ok = np.zeros(n, dtype=bool)
    masses = (0, 2) if tb.has_mass else (0,)
    ffs = (0, 1) if tb.has_ff else (0,)
    for option in (0, 1) if not decided.all() else (0,):
        if option == 0:
            contact, valid = np.where(decided, contact_now, False), None
        else:
            contact, valid = np.ones(n, dtype=bool), ~decided
        memo: dict[int, _Signs] = {}
        for mass in masses:
            for ff in ffs:
                cand = np.where(contact, 4, 0) + (mass + ff)
                signs = memo.get(ff)
                if signs is None or any_force_on:
                    # the signs do not depend on the mass, except through the force surface
                    fresh = _signs(tb, gi, cand, prev, prev_ff, x, v, on, base, f_env, forced_v)
                    signs = fresh if signs is None else fresh.where(force_on, signs)
                    memo.setdefault(ff, signs)
                consistent = _law(tb, prev, signs, cand) == cand
                if valid is not None:
                    consistent &= valid
                first = consistent & (result < 0)
                result[first] = cand[first]
                prev_ok |= consistent & (cand == prev)
    return np.where(prev_ok, prev, result)


# -- the result ------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class BatchResult:
    """The outcome of :func:`simulate_batch`: per-run events, first force peak, sliding, final state.

    Event arrays have shape ``(N, E)`` (``E`` the largest count), padded with NaN (floats) or -1
    (codes); ``counts[i]`` events of run ``i`` are valid. Codes: ``kind`` into :data:`KINDS`,
    ``surface`` into :data:`SURFACES`, modes ``4 contact + 2 (mass is m_max) + (ff is ff_max)``
    (:data:`SLIDING_CODE` for a sliding regime), ``equation`` into :data:`EQUATIONS`; the verdicts
    ``predicted`` and ``filippov`` are 1 / 0, -1 for none.

    Attributes
    ----------
    scenarios
        The scenarios, in order.
    counts
        Number of events per run.
    t, position, velocity, force
        Time [s], position [m], velocity [m/s] and contact force [N] at each event.
    kind, surface, direction, mode_before, mode_after, predicted, equation, filippov
        The other fields of :class:`hybrid.records.Event`, as codes.
    t_error_bound
        ``Event.t_error_bound`` [s]: the a-posteriori bound on the event time of ``simulate``
        (rounding of the guards over their slopes; infinite at a grazing crossing; NaN for none).
    start_mode
        The code of the mode the run starts in (-1 when it starts sliding).
    first_peak_t, first_peak_force
        The first local maximum of the contact force (NaN if none), as ``Trajectory.peaks[0]``.
    sliding_t, sliding_position, sliding_force
        The onset of a sliding regime (NaN if none), as ``Trajectory.sliding``.
    sliding_minus, sliding_plus, sliding_equivalent_feedforward, sliding_contact
        The :class:`~hybrid.SlidingMode` of that regime: the codes of the modes either side of
        ``xdot = 0`` (-1 if none), the equivalent feedforward and the contact flag.
    final_position, final_velocity, final_force
        The state at the end of the run, as ``Trajectory.final``.
    status
        ``"ok"``, or the message of the error that stopped the run (with ``errors="record"``;
        its results are then NaN).
    segment_counts, segment_t0, segment_t1, segment_x0, segment_w0, segment_v0, segment_mode
        The segments of every run, as ``Trajectory.segments``: start and end time, start
        position, start deviation from the equilibrium of the mode (``Segment.w0``), start
        velocity and mode code (:data:`SLIDING_CODE` for a sliding segment).
    extrema_counts, extrema_t, extrema_force, extrema_kind
        With ``extrema=True``: every local extremum of the contact force in time order, ``kind``
        +1 for a maximum and -1 for a minimum (closed-form critical points of each contact
        segment, and its ends where the slope changes sign); ``None`` otherwise.
    """

    scenarios: tuple[Scenario, ...]
    counts: np.ndarray
    t: np.ndarray
    kind: np.ndarray
    surface: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    direction: np.ndarray
    mode_before: np.ndarray
    mode_after: np.ndarray
    predicted: np.ndarray
    equation: np.ndarray
    filippov: np.ndarray
    t_error_bound: np.ndarray
    start_mode: np.ndarray
    first_peak_t: np.ndarray
    first_peak_force: np.ndarray
    sliding_t: np.ndarray
    sliding_position: np.ndarray
    sliding_force: np.ndarray
    final_position: np.ndarray
    final_velocity: np.ndarray
    final_force: np.ndarray
    status: tuple[str, ...]
    segment_counts: np.ndarray
    segment_t0: np.ndarray
    segment_t1: np.ndarray
    segment_x0: np.ndarray
    segment_w0: np.ndarray
    segment_v0: np.ndarray
    segment_mode: np.ndarray
    sliding_minus: np.ndarray
    sliding_plus: np.ndarray
    sliding_equivalent_feedforward: np.ndarray
    sliding_contact: np.ndarray
    extrema_counts: np.ndarray | None = None
    extrema_t: np.ndarray | None = None
    extrema_force: np.ndarray | None = None
    extrema_kind: np.ndarray | None = None
    _exact: dict = field(default_factory=dict, repr=False, compare=False)
    _tables: Any = field(default=None, repr=False, compare=False)

    def __len__(self) -> int:
        return len(self.scenarios)

    @property
    def ok(self) -> np.ndarray:
        """``True`` for the runs that completed."""
        return np.array([s == "ok" for s in self.status], dtype=bool)

    def mode(self, i: int, code: int) -> Mode:
        """The :class:`~hybrid.Mode` of run ``i`` with the mode code ``code``."""
        sc = self.scenarios[i]
        ml, fl, imp = sc.mass_law, sc.feedforward_law, sc.impedance
        mass, mass_state = (imp.mass, None) if ml is None else \
            ((ml.m_max, "max") if code & 2 else (ml.m_min, "min"))
        ff, ff_state = (imp.feedforward, None) if fl is None else \
            ((fl.ff_max, "max") if code & 1 else (fl.ff_min, "min"))
        return Mode(bool(code & 4), mass, ff, imp.stiffness, mass_state, ff_state, None)

    def events(self, i: int) -> tuple[Event, ...]:
        """The events of run ``i`` as the :class:`hybrid.records.Event` records of :func:`~hybrid.simulate`."""
        out = []
        for j in range(int(self.counts[i])):
            exact = self._exact.get((i, j))
            if exact is not None:
                out.append(exact)
                continue
            pred, eq, fil = int(self.predicted[i, j]), int(self.equation[i, j]), int(self.filippov[i, j])
            after_code = int(self.mode_after[i, j])
            after = self.sliding_mode(i) if after_code == SLIDING_CODE else self.mode(i, after_code)
            out.append(Event(float(self.t[i, j]), KINDS[self.kind[i, j]], SURFACES[self.surface[i, j]],
                             self.mode(i, int(self.mode_before[i, j])), after,
                             float(self.position[i, j]), float(self.velocity[i, j]), float(self.force[i, j]),
                             int(self.direction[i, j]), None if pred < 0 else bool(pred),
                             None if eq < 0 else EQUATIONS[eq], None if fil < 0 else bool(fil), None,
                             None if math.isnan(bound := float(self.t_error_bound[i, j])) else bound))
        return tuple(out)

    def sliding_mode(self, i: int) -> SlidingMode | None:
        """The :class:`~hybrid.SlidingMode` run ``i`` ends in, or ``None``."""
        minus, plus = int(self.sliding_minus[i]), int(self.sliding_plus[i])
        if minus < 0 or plus < 0:
            return None
        return SlidingMode(Surface.VELOCITY, self.mode(i, minus), self.mode(i, plus),
                           float(self.sliding_equivalent_feedforward[i]), bool(self.sliding_contact[i]))

    def settling_times(self, band: float = 0.05) -> np.ndarray:
        """The exact settling time of every run: the last time ``|f - f(T)| > band |f(T)|`` (the
        contact force ``f``, 0 out of contact), 0 if never, NaN if ``f(T) = 0`` or the run failed.

        Computed from the peaks and troughs (needs ``extrema=True``): the last extremum or contact
        change outside the band, then the crossing of the band's edge on the monotone stretch
        after it, a root of the closed form refined to machine precision.
        """
        if self.extrema_counts is None:
            raise ValueError("settling_times: expected a BatchResult recorded with extrema=True, got one without")
        if not (isinstance(band, int | float) and 0.0 < band < 1.0):
            raise ValueError(f"band: expected a number in (0, 1), got {band!r}")
        with np.errstate(all="ignore"):
            return _settling_times(self, float(band))

    def first_peak(self, i: int) -> Peak | None:
        """The first force peak of run ``i`` (``Trajectory.peaks[0]``), or ``None``."""
        t = float(self.first_peak_t[i])
        return None if math.isnan(t) else Peak(t, float(self.first_peak_force[i]))

    def sliding(self, i: int) -> State | None:
        """The sliding onset of run ``i`` (``Trajectory.sliding``), or ``None``."""
        t = float(self.sliding_t[i])
        return None if math.isnan(t) else State(t, float(self.sliding_position[i]), 0.0, float(self.sliding_force[i]))

    def final_t_array(self) -> np.ndarray:
        """The end time of every run [s]."""
        return np.array([sc.duration for sc in self.scenarios], dtype=float)

    def final(self, i: int) -> State:
        """The final state of run ``i`` (``Trajectory.final``)."""
        return State(self.scenarios[i].duration, float(self.final_position[i]), float(self.final_velocity[i]),
                     float(self.final_force[i]))


def _last(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row: whether ``mask`` has a True, and the column of the last one."""
    width = mask.shape[1]
    return mask.any(axis=1), width - 1 - np.argmax(mask[:, ::-1], axis=1) if width else np.zeros(mask.shape[0], int)


def _settling_times(res: BatchResult, band: float) -> np.ndarray:
    tb = res._tables
    n = len(res)
    rows = np.arange(n)
    f_end = res.final_force
    width = band * np.abs(f_end)
    out = np.full(n, np.nan)
    valid = res.ok & np.isfinite(f_end) & (f_end != 0.0)
    best_t, best_kind, best_f = np.full(n, -np.inf), np.full(n, -1), np.zeros(n)

    def offer(mask: np.ndarray, t: np.ndarray, kind: int, f: np.ndarray) -> None:
        better = mask & valid & ((t > best_t) | ((t == best_t) & (kind > best_kind)))
        best_t[better], best_kind[better], best_f[better] = np.broadcast_to(t, n)[better], kind, f[better]

    def outside(f: np.ndarray, r: Any = slice(None)) -> np.ndarray:
        return np.abs(f - f_end[r]) > width[r]

    # the last extremum outside the band starts a monotone stretch (kind 1)
    E = res.extrema_t.shape[1]
    in_ext = np.arange(E)[None, :] < res.extrema_counts[:, None]
    has, col = _last(in_ext & (np.abs(res.extrema_force - f_end[:, None]) > width[:, None]))
    if E:
        offer(has, res.extrema_t[rows, col], 1, res.extrema_force[rows, col])
    # the start of the run
    s0 = res.segment_mode[:, 0].astype(np.int64)
    Ke, Be, xe = tb.Ke, tb.Be, tb.xe
    in_contact = (s0 >= 0) & ((s0 & 4) != 0)
    f0 = np.where(s0 == SLIDING_CODE, res.sliding_force,
                  np.where(in_contact, Ke * (res.segment_x0[:, 0] - xe) + Be * res.segment_v0[:, 0], 0.0))
    offer(outside(f0), np.zeros(n), 1, f0)
    # the force jumps where the contact changes: outside before (kind 0, a point), after (a stretch)
    if res.t.shape[1]:
        before, after = res.mode_before.astype(np.int64), res.mode_after.astype(np.int64)
        change = (np.arange(res.t.shape[1])[None, :] < res.counts[:, None]) & (before >= 0) & (after >= 0) & \
            (((before ^ after) & 4) != 0)
        f_before = np.where((before & 4) != 0, Ke[:, None] * (res.position - xe[:, None]) + Be[:, None] * res.velocity,
                            0.0)
        for kind, force in ((0, f_before), (1, res.force)):
            has, col = _last(change & (np.abs(force - f_end[:, None]) > width[:, None]))
            offer(has, res.t[rows, col], kind, force[rows, col])
    out[valid & (best_kind < 0)] = 0.0
    point = valid & (best_kind == 0)
    out[point] = best_t[point]
    r = np.flatnonzero(valid & (best_kind == 1))
    if r.size:
        level = f_end[r] + np.where(best_f[r] > f_end[r], width[r], -width[r])
        out[r] = _band_entry(res, r, best_t[r], level, outside)
    return out


def _band_entry(res: BatchResult, r: np.ndarray, t_start: np.ndarray, level: np.ndarray, outside: Any) -> np.ndarray:
    """The first time after ``t_start`` at which the force of run ``r`` reaches ``level``, walking
    its segments (the stretch from ``t_start`` is monotone until it enters the band)."""
    tb = res._tables
    result = res.final_t_array()[r]
    S = res.segment_t0.shape[1]
    in_seg = np.arange(S)[None, :] < res.segment_counts[r][:, None]
    s = np.maximum(np.sum(in_seg & (res.segment_t0[r] <= t_start[:, None]), axis=1) - 1, 0)
    first = s.copy()
    active = np.ones(r.size, dtype=bool)
    while True:
        active &= s < res.segment_counts[r]
        a = np.flatnonzero(active)
        if a.size == 0:
            break
        g, k = r[a], s[a]
        t0, t1 = res.segment_t0[g, k], res.segment_t1[g, k]
        code = res.segment_mode[g, k].astype(np.int64)
        x0, w0, v0 = res.segment_x0[g, k], res.segment_w0[g, k], res.segment_v0[g, k]
        Ke, Be, xe = tb.Ke[g], tb.Be[g], tb.xe[g]
        contact = (code >= 0) & ((code & 4) != 0)
        force0 = np.where(code == SLIDING_CODE, np.nan_to_num(res.sliding_force[g]),
                          np.where(contact, Ke * (x0 - xe) + Be * v0, 0.0))
        start = np.maximum(t_start[a], t0)
        # a constant force (sliding, free motion), or a jump into the band at a contact change
        entered = ~outside(force0, g) & (~contact | (k > first[a]))
        result[a[entered]] = np.where(contact[entered], t0[entered], start[entered])
        active[a[entered]] = False
        walk = contact & ~entered
        c = np.flatnonzero(walk)
        if c.size:
            gc = g[c]
            f = tb.flow(gc, code[c])
            d = Ke[c] * (f.origin - xe[c]) - level[a[c]]  # force - level = Ke w + Be v + d
            lo, hi = start[c] - t0[c], t1[c] - t0[c]
            h_lo = _guard_value(f, Ke[c], Be[c], d, w0[c], v0[c], lo)
            h_hi = _guard_value(f, Ke[c], Be[c], d, w0[c], v0[c], hi)
            at_lo = h_lo == 0.0
            cross = ~at_lo & ((h_hi == 0.0) | ((h_lo < 0.0) != (h_hi < 0.0)))
            result[a[c[at_lo]]] = start[c[at_lo]]
            j = np.flatnonzero(cross & (h_hi != 0.0))
            if j.size:
                root = _refine(f.take(j), Ke[c[j]], Be[c[j]], d[j], w0[c[j]], v0[c[j]], lo[j], hi[j], h_lo[j], h_hi[j])
                result[a[c[j]]] = t0[c[j]] + root
            j = np.flatnonzero(cross & (h_hi == 0.0))
            result[a[c[j]]] = t1[c[j]]
            active[a[c[at_lo | cross]]] = False
        s[a] += 1
    return result


# -- the event loop --------------------------------------------------------------------------------
_EVENT_FIELDS = (("t", float, np.nan), ("kind", np.int8, -1), ("surface", np.int8, -1),
                 ("mode_before", np.int8, -1), ("mode_after", np.int8, -1), ("position", float, np.nan),
                 ("velocity", float, np.nan), ("force", float, np.nan), ("direction", np.int8, 0),
                 ("predicted", np.int8, -1), ("equation", np.int8, -1), ("filippov", np.int8, -1),
                 ("t_error_bound", float, np.nan))
_EXTREMA_FIELDS = (("t", float, np.nan), ("force", float, np.nan), ("kind", np.int8, 0))
_SEGMENT_FIELDS = (("t0", float, np.nan), ("t1", float, np.nan), ("x0", float, np.nan), ("w0", float, np.nan),
                   ("v0", float, np.nan), ("mode", np.int8, -1))
_NKEY = 16  # simulate's cycle keys (mode in contact, surface): 4 (code - 4) + surface


class _Store:
    """Padded per-run arrays that grow as runs append records."""

    def __init__(self, n: int, fields: tuple, cap: int = 16) -> None:
        self.fields = fields
        self.counts = np.zeros(n, dtype=np.int64)
        self.data = {name: np.full((n, cap), fill, dtype=dtype) for name, dtype, fill in fields}

    def add(self, gi: np.ndarray, **values: Any) -> None:
        if gi.size == 0:
            return
        pos = self.counts[gi]
        self._reserve(int(pos.max()) + 1)
        for name, value in values.items():
            self.data[name][gi, pos] = value
        self.counts[gi] += 1

    def extend(self, gi: np.ndarray, lengths: np.ndarray, **values: Any) -> None:
        """Append ``values[name][r, :lengths[r]]`` (2-D blocks, one row per run) to the runs ``gi``."""
        keep = lengths > 0
        if not keep.any():
            return
        gi, lengths = gi[keep], lengths[keep]
        width = max(v.shape[1] for v in values.values() if np.ndim(v) == 2)
        rows = np.repeat(gi, lengths)
        first = np.cumsum(lengths) - lengths
        cols = np.repeat(self.counts[gi], lengths) + (np.arange(int(lengths.sum())) - np.repeat(first, lengths))
        self._reserve(int(cols.max()) + 1)
        mask = np.arange(width)[None, :] < lengths[:, None]
        for name, value in values.items():
            block = np.broadcast_to(value, (keep.size, width))[keep]
            self.data[name][rows, cols] = block[mask]
        self.counts[gi] += lengths

    def _reserve(self, need: int) -> None:
        cap = next(iter(self.data.values())).shape[1]
        if need <= cap:
            return
        new = max(need, 2 * cap)
        for name, dtype, fill in self.fields:
            old = self.data[name]
            grown = np.full((old.shape[0], new), fill, dtype=dtype)
            grown[:, :cap] = old
            self.data[name] = grown

    def trimmed(self) -> dict[str, np.ndarray]:
        width = int(self.counts.max()) if self.counts.size else 0
        return {name: a[:, :width] for name, a in self.data.items()}


def _mode_code(mode: Mode) -> int:
    return 4 * mode.contact + 2 * (mode.mass_state == "max") + (mode.feedforward_state == "max")


class _Run:
    """The state of the batch: the arrays of the running elements and the outputs."""

    def __init__(self, scenarios: tuple[Scenario, ...], tb: _Tables, max_events: int, errors: str,
                 extrema: bool, fast_forward: bool) -> None:
        n = len(scenarios)
        self.scenarios, self.tb, self.max_events, self.errors = scenarios, tb, max_events, errors
        self.events = _Store(n, _EVENT_FIELDS)
        self.segments = _Store(n, _SEGMENT_FIELDS)
        self.extrema = _Store(n, _EXTREMA_FIELDS) if extrema else None
        # hybrid.cycles applies to the mass law alone (it returns at once with a feedforward law)
        self.fast_forward = fast_forward and tb.has_mass and not tb.has_ff
        if self.fast_forward:  # simulate's `cycles`: (event index, segment index, w, v) per (mode, surface)
            self.cycle_event = np.full((n, _NKEY), -1, dtype=np.int64)
            self.cycle_segment = np.zeros((n, _NKEY), dtype=np.int64)
            self.cycle_w = np.zeros((n, _NKEY))
            self.cycle_v = np.zeros((n, _NKEY))
        self.exact: dict = {}
        self.autos: dict = {}
        nan = np.full(n, np.nan)
        self.out = {name: nan.copy() for name in ("first_peak_t", "first_peak_force", "sliding_t",
                                                  "sliding_position", "sliding_force", "final_position",
                                                  "final_velocity", "final_force")}
        self.status = ["ok"] * n
        self.start_mode = np.full(n, -1, dtype=np.int8)
        self.slide_minus = np.full(n, -1, dtype=np.int8)
        self.slide_plus = np.full(n, -1, dtype=np.int8)
        self.slide_ff = np.full(n, np.nan)
        self.slide_contact = np.zeros(n, dtype=bool)

    # -- outputs ----------------------------------------------------------------------------------
    def _final(self, gi: np.ndarray, x: np.ndarray, v: np.ndarray, contact: np.ndarray) -> None:
        tb = self.tb
        self.out["final_position"][gi] = x
        self.out["final_velocity"][gi] = v
        self.out["final_force"][gi] = np.where(contact, tb.Ke[gi] * (x - tb.xe[gi]) + tb.Be[gi] * v, 0.0)

    def _final_from_segment(self, gi: np.ndarray, t0: np.ndarray, t1: np.ndarray, w0: np.ndarray, v0: np.ndarray,
                            code: np.ndarray) -> None:
        """The final state as ``Segment.end_state`` of the last segment."""
        f = self.tb.flow(gi, code)
        w, v = _advance(f, w0, v0, t1 - t0)
        self._final(gi, f.origin + w, v, f.contact)

    def _fail(self, g: int, err: Exception) -> None:
        if self.errors == "raise":
            raise err
        self.status[g] = str(err)
        for name in self.out:
            self.out[name][g] = np.nan

    def _auto(self, g: int) -> Any:
        auto = self.autos.get(g)
        if auto is None:
            auto = self.autos[g] = build_automaton(self.scenarios[g])
        return auto

    def _mode(self, g: int, code: int) -> Mode:
        P, i = self.tb.P, g * _NCODE + code
        sc = self.scenarios[g]
        ms = None if sc.mass_law is None else ("max" if code & 2 else "min")
        fs = None if sc.feedforward_law is None else ("max" if code & 1 else "min")
        return self._auto(g).mode(bool(code & 4), float(P[_MASS, i]), float(P[_FF, i]), float(self.tb.Kd[g]), ms, fs,
                                  None)

    def _append_exact(self, g: int, events: list[Event], segments: list, bound: float | None = None) -> None:
        """Records made by the scalar code of :mod:`hybrid.simulate` (kept as they are, with the
        time error bound of the step as ``simulate`` sets it)."""
        for e in events:
            if bound is not None:
                e = e._replace(t_error_bound=bound)
            j = int(self.events.counts[g])
            self.exact[(g, j)] = e
            if isinstance(e.mode_after, SlidingMode):
                sm = e.mode_after
                self.slide_minus[g], self.slide_plus[g] = _mode_code(sm.minus), _mode_code(sm.plus)
                self.slide_ff[g], self.slide_contact[g] = sm.equivalent_feedforward, sm.contact
            before = SLIDING_CODE if isinstance(e.mode_before, SlidingMode) else _mode_code(e.mode_before)
            after = SLIDING_CODE if isinstance(e.mode_after, SlidingMode) else _mode_code(e.mode_after)
            self.events.add(np.array([g]), t=e.t, kind=_KIND[e.kind], surface=SURFACES.index(e.surface),
                            mode_before=before, mode_after=after, position=e.position, velocity=e.velocity,
                            force=e.force, direction=e.direction,
                            predicted=-1 if e.predicted_sliding is None else int(e.predicted_sliding),
                            equation=-1 if e.predicted_by is None else _EQ[e.predicted_by],
                            filippov=-1 if e.filippov_sliding is None else int(e.filippov_sliding),
                            t_error_bound=np.nan if e.t_error_bound is None else e.t_error_bound)
        for seg in segments:  # the sliding segment
            self.segments.add(np.array([g]), t0=seg.t0, t1=seg.t1, x0=seg.x0, w0=seg.w0, v0=seg.v0,
                              mode=SLIDING_CODE if seg.flow is None else _mode_code(seg.mode))

    def _slide(self, g: int, state: State, start: Event) -> None:
        self.out["sliding_t"][g], self.out["sliding_position"][g] = state.t, state.position
        self.out["sliding_force"][g] = state.force
        env = self.scenarios[g].environment
        self.out["final_position"][g], self.out["final_velocity"][g] = state.position, 0.0
        self.out["final_force"][g] = env.force(state.position, 0.0) if start.mode_after.contact else 0.0

    # -- the run ----------------------------------------------------------------------------------
    def run(self) -> None:
        tb = self.tb
        n = len(self.scenarios)
        started = np.ones(n, dtype=bool)
        for g in np.flatnonzero(~tb.sane):  # as simulate: magnitudes beyond double precision are bad input
            try:
                check_magnitudes(self.scenarios[g])
            except ScenarioError as err:
                self._fail(int(g), err)
                started[g] = False
        gi = np.flatnonzero(started)
        n = gi.size
        x, v = tb.x0[gi], tb.v0[gi]
        code = _select(tb, gi, np.full(n, -1), x, v, np.zeros(n, dtype=np.int64), None)
        self.start_mode[gi] = code
        for j in np.flatnonzero(code < 0):  # caught on xdot = 0 from the start
            g = int(gi[j])
            events: list[Event] = []
            segments: list = []
            try:
                state = start_sliding(self._auto(g), None, float(x[j]), float(v[j]), 0.0, segments, events,
                                       float(tb.T[g]))
            except HybridModelError as err:
                self._fail(g, err)
                continue
            self._append_exact(g, events, segments)
            self._slide(g, state, events[-1])
        keep = code >= 0
        gi, code, x, v = gi[keep], code[keep], x[keep], v[keep]
        origin = tb.P[_ORIGIN, gi * _NCODE + code]
        st = {"gi": gi, "code": code, "t": np.zeros(gi.size), "x": x, "v": v, "w": x - origin, "origin": origin,
              "on": np.zeros(gi.size, dtype=np.int64), "peak": np.zeros(gi.size, dtype=bool),
              "slope": np.full(gi.size, np.nan), "x_scale": np.abs(x)}
        while st["gi"].size:
            st = self._step(st)

    def _guards(self, f: _Flow, gi: np.ndarray) -> list[tuple[int, bool, Any, Any, Any, Any]]:
        """``(bit, homogeneous, cx, cv, d, d_rel)`` per guard of the current modes (``root_specs``)."""
        tb = self.tb
        out: list[tuple[int, bool, Any, Any, Any, Any]] = []
        if tb.reads_v:
            out.append((_V, True, 0.0, 1.0, 0.0, 0.0))
        if tb.has_mass:
            cx = -f.k
            out.append((_A, True, cx, -f.beta, f.u, np.where(f.rel, 0.0, f.u + cx * f.origin)))
        xe = tb.xe[gi]
        out.append((_C, False, 1.0, 0.0, -xe, -xe + 1.0 * f.origin))
        if tb.unilateral:
            Ke, Be = tb.Ke[gi], tb.Be[gi]
            d = -Ke * xe
            out.append((_F, False, Ke, Be, d, d + Ke * f.origin))
        return out

    def _step(self, st: dict) -> dict:
        """One pass of the loop of ``simulate`` for every running element."""
        tb = self.tb
        gi, code, t, x, v, w, origin, on = (st[k] for k in ("gi", "code", "t", "x", "v", "w", "origin", "on"))
        peak, slope = st["peak"], st["slope"]
        f = tb.flow(gi, code)
        T = tb.T[gi]
        best = T - t
        hits = np.zeros(gi.size, dtype=np.int64)
        for bit, homogeneous, cx, cv, d, d_rel in self._guards(f, gi):
            h = cx * x + cv * v + d
            on_s = ((on & bit) != 0) | (np.abs(h) <= _TOL * (np.abs(cx * x) + np.abs(cv * v) + np.abs(d)))
            root = _homogeneous_root if homogeneous else _bracketed_root
            r = root(f, cx, cv, d_rel, w, v, best, on_s)
            tol = 4.0 * _EPS * (t + best)
            earlier = r < best - tol
            tie = ~earlier & (r <= best + tol)
            best = np.where(earlier, r, best)
            hits = np.where(earlier, bit, np.where(tie, hits | bit, hits))
        has = hits != 0
        t_end = np.where(has, t + best, T)
        self.segments.add(gi, t0=t, t1=t_end, x0=x, w0=w, v0=v, mode=code)
        slope = self._segment(gi, f, t, x, v, w, t_end - t, peak, slope)
        w1, v1 = _advance(f, w, v, best)
        x1 = origin + w1
        alive = has.copy()
        for j in np.flatnonzero(~(np.isfinite(x1) & np.isfinite(v1))):
            mode = self._mode(int(gi[j]), int(code[j]))
            self._fail(int(gi[j]), HybridModelError(
                f"the state is no longer a finite number at t = {t_end[j]:.9g} s in mode [{mode.label}]: the "
                f"magnitudes exceed double precision"))
            alive[j] = has[j] = False
            hits[j] = 0
        if not has.all():
            done = ~has & np.isfinite(x1) & np.isfinite(v1)
            self._final(gi[done], x1[done], v1[done], f.contact[done])
        # simulate's a-posteriori bound on the event time: rounding of each guard over its slope
        x_scale = np.maximum.reduce([st["x_scale"], np.abs(x1), np.abs(x), np.abs(origin)])
        bound = 4.0 * _EPS * t_end
        a1 = _accel(f, w1, v1)
        for bit, homogeneous, cx, cv, d, d_rel in self._guards(f, gi):
            val = cx * x1 + cv * v1 + d
            near = ((hits & bit) != 0) | (np.abs(val) <= _TOL * (np.abs(cx * x1) + np.abs(cv * v1) + np.abs(d)))
            rate = np.abs(cx * v1 + cv * a1)
            terms = np.maximum(np.abs(cx * w1) + np.abs(cv * v1), np.abs(cx * w) + np.abs(cv * v)) + np.abs(d_rel)
            if not homogeneous:
                terms = terms + np.abs(cx) * x_scale
            bound = bound + np.where(near, np.where(rate > 0.0, 16.0 * _EPS * terms / rate, np.inf), 0.0)
        # the events: snap onto the surfaces, choose the mode, record
        v1 = np.where(hits & _V, 0.0, v1)
        xe = tb.xe[gi]
        snap = (hits & _C) != 0
        x1 = np.where(snap, xe, x1)
        w1 = np.where(snap, xe - origin, w1)
        counted = self.events.counts[gi].copy()
        new = code.copy()
        single = has & ((hits & (hits - 1)) == 0)
        scalar = np.flatnonzero(has & ~single)
        if single.any():
            i = np.flatnonzero(single)
            sel = _select(tb, gi[i], code[i], x1[i], v1[i], hits[i], (origin[i], w1[i]))
            ok = sel >= 0
            io = i[ok]
            self._record(f.take(io), gi[io], code[io], sel[ok], t_end[io], x1[io], v1[io], w1[io], origin[io],
                         hits[io], bound[io])
            new[io] = sel[ok]
            stuck = i[~ok]
            if stuck.size:  # no consistent mode: a sliding regime on xdot = 0
                slid = self._slide_onset(f, stuck, gi, code, t_end, x1, v1, w1, origin, hits, T, bound)
                alive[stuck[slid]] = False
                stuck = stuck[~slid]
            scalar = np.concatenate([stuck, scalar])
        for j in scalar:  # no consistent mode (sliding), or several surfaces at once: the scalar code
            j = int(j)
            g = int(gi[j])
            on_set = frozenset(s for s in SURFACES if hits[j] & _BIT[s])
            events: list[Event] = []
            segments: list = []
            try:
                mode, state = handle_event(self._auto(g), self._mode(g, int(code[j])), float(x1[j]), float(v1[j]),
                                     (float(origin[j]), float(w1[j])), float(t_end[j]), on_set, events, segments,
                                     float(T[j]))
            except HybridModelError as err:
                self._append_exact(g, events, segments, float(bound[j]))
                self._fail(g, err)
                alive[j] = False
                continue
            self._append_exact(g, events, segments, float(bound[j]))
            if state is not None:
                self._slide(g, state, events[-1])
                alive[j] = False
            else:
                new[j] = _mode_code(mode)
        new_origin = tb.P[_ORIGIN, gi * _NCODE + new]
        w1 = np.where(new_origin != origin, (origin - new_origin) + w1, w1)  # the deviation in the new mode
        if self.fast_forward:
            cand = np.flatnonzero(alive & single & (self.events.counts[gi] > counted) & ((new & 4) != 0))
            if cand.size:
                done = self._cycle(gi[cand], new[cand], hits[cand], w1[cand], v1[cand], T[cand], peak[cand],
                                   slope[cand])
                alive[cand[done]] = False
        over = alive & (self.events.counts[gi] > self.max_events)  # simulate checks it before the end of the run
        for j in np.flatnonzero(over):
            self._fail(int(gi[j]), self._limit_error(int(gi[j]), float(t_end[j])))
            alive[j] = False
        end = alive & (t_end >= T)
        if end.any():  # an event at the end of the run: the final state is the end of its segment
            ie = np.flatnonzero(end)
            self._final_from_segment(gi[ie], t[ie], t_end[ie], w[ie], v[ie], code[ie])
        k = np.flatnonzero(alive & ~end)
        return {"gi": gi[k], "code": new[k], "t": t_end[k], "x": x1[k], "v": v1[k], "w": w1[k],
                "origin": new_origin[k], "on": hits[k], "peak": peak[k], "slope": slope[k], "x_scale": x_scale[k]}

    def _limit_error(self, g: int, t: float) -> EventLimitError:
        n = int(self.events.counts[g])
        surfaces = self.events.data["surface"][g, max(0, n - 100):n]
        counts = collections.Counter(SURFACES[s].value for s in surfaces)
        window = t - float(self.events.data["t"][g, n - min(100, n)])
        return EventLimitError(self.max_events, counts.most_common(1)[0][0], t, window)

    def _record(self, f: _Flow, gi: np.ndarray, before: np.ndarray, after: np.ndarray, t: np.ndarray, x: np.ndarray,
                v: np.ndarray, w: np.ndarray, origin: np.ndarray, on: np.ndarray, bound: np.ndarray) -> None:
        """The records of ``simulate.handle_event`` for single-surface events with a consistent mode."""
        tb = self.tb
        if gi.size == 0:
            return
        Ke, Be, xe = tb.Ke[gi], tb.Be[gi], tb.xe[gi]
        fa = tb.flow(gi, after)
        w_after = np.where(origin == fa.origin, w, (origin - fa.origin) + w)
        contact_b = (before & 4) != 0
        contact_a = (after & 4) != 0
        surface = np.log2(on).astype(np.int8)
        cc = contact_a != contact_b
        if cc.any():  # contact and separation
            i = np.flatnonzero(cc)
            fi = fa.take(i)
            s = on[i]
            cx = np.where(s == _C, 1.0, np.where(s == _F, Ke[i], np.where(s == _V, 0.0, -fi.k)))
            cv = np.where(s == _C, 0.0, np.where(s == _F, Be[i], np.where(s == _V, 1.0, -fi.beta)))
            direction = _first_nonzero_derivative(fi, cx, cv, w_after[i], v[i])[1]
            force = np.where(contact_a[i], Ke[i] * (x[i] - xe[i]) + Be[i] * v[i], 0.0)
            kind = np.where(contact_a[i], _KIND[EventKind.CONTACT], _KIND[EventKind.SEPARATION])
            self.events.add(gi[i], t=t[i], kind=kind, surface=surface[i], mode_before=before[i], mode_after=after[i],
                            position=x[i], velocity=v[i], force=force, direction=direction, t_error_bound=bound[i])
        sw = ~cc & ((on & (_V | _A)) != 0) & (after != before)
        if not sw.any():  # the laws switch on xdot = 0 or xddot = 0
            return
        i = np.flatnonzero(sw)
        fb = f.take(i)
        is_v = on[i] == _V
        cx = np.where(is_v, 0.0, -fb.k)
        cv = np.where(is_v, 1.0, -fb.beta)
        side = _sign_before(fb, cx, cv, w[i], v[i])
        keep = np.flatnonzero(side != 0)
        i, fb, is_v, cx, cv, side = i[keep], fb.take(keep), is_v[keep], cx[keep], cv[keep], side[keep]
        fi = fa.take(i)
        filippov = _first_nonzero_derivative(fi, cx, cv, w_after[i], v[i])[1] == side
        ca = contact_a[i]
        Kd = tb.Kd[gi[i]]
        total = Kd + np.where(ca, Ke[i], 0.0)
        # (63), (68), (46): the sign of M_d xddot(t_sw+) = ff - K_d x - f on xdot = 0
        margin = fi.ff - Kd * x[i] - np.where(ca, Ke[i] * (x[i] - xe[i]), 0.0)
        margin = np.where(fi.k > 0.0, -total * w_after[i], margin)
        pred_v = np.sign(margin) == side
        eq_v = np.where(fi.ff != fb.ff, np.where(side > 0, _EQ["(63)"], _EQ["(68)"]), _EQ["(46)"])
        s_before = np.sign(-total * v[i] / fb.mass)  # (47)-(48)
        s_after = np.sign(-total * v[i] / fi.mass)
        pred_a = (s_before != 0) & (s_after == -s_before)
        force = np.where((before[i] & 4) != 0, Ke[i] * (x[i] - xe[i]) + Be[i] * v[i], 0.0)
        self.events.add(gi[i], t=t[i], kind=_KIND[EventKind.SWITCH], surface=surface[i], mode_before=before[i],
                        mode_after=after[i], position=x[i], velocity=v[i], force=force, direction=-side,
                        predicted=np.where(is_v, pred_v, pred_a), equation=np.where(is_v, eq_v, _EQ["(47)-(48)"]),
                        filippov=filippov, t_error_bound=bound[i])

    def _slide_onset(self, f: _Flow, i: np.ndarray, gi: np.ndarray, code: np.ndarray, t: np.ndarray, x: np.ndarray,
                     v: np.ndarray, w: np.ndarray, origin: np.ndarray, on: np.ndarray, T: np.ndarray,
                     bound: np.ndarray) -> np.ndarray:
        """``simulate.handle_event`` then ``start_sliding`` where no mode is consistent after a single
        event on ``xdot = 0``: the law's switch (with both verdicts) and the sliding start. Returns
        where it was done; the rest (a degenerate side, a missing mode) goes to the scalar code."""
        tb = self.tb
        done = np.zeros(i.size, dtype=bool)
        k = np.flatnonzero(on[i] == _V)
        if k.size == 0:
            return done
        j = i[k]
        g, b, xj, vj, wj, oj = gi[j], code[j], x[j], v[j], w[j], origin[j]
        fb = f.take(j)
        side = _sign_before(fb, 0.0, 1.0, wj, vj)
        onj = on[j]
        nominal = _select(tb, g, b, xj, vj, onj, (oj, wj), forced_v=-side)
        zero = np.zeros(j.size)
        minus = _select(tb, g, b, xj, zero, onj, None, forced_v=np.full(j.size, -1.0))
        plus = _select(tb, g, b, xj, zero, onj, None, forced_v=np.full(j.size, 1.0))
        good = (side != 0) & (minus >= 0) & (plus >= 0)
        k, j = k[good], j[good]
        if j.size == 0:
            return done
        g, b, xj, vj, wj, oj, side = g[good], b[good], xj[good], vj[good], wj[good], oj[good], side[good]
        nominal, minus, plus = nominal[good], minus[good], plus[good]
        fb = fb.take(np.flatnonzero(good))
        Ke, Be, xe, Kd = tb.Ke[g], tb.Be[g], tb.xe[g], tb.Kd[g]
        # the verdict of sliding.switch_verdict with the mode the law selects across the surface
        has = nominal >= 0
        fa = tb.flow(g, np.maximum(nominal, 0))
        dev = np.where(oj == fa.origin, wj, (oj - fa.origin) + wj)
        filippov = has & (_first_nonzero_derivative(fa, 0.0, 1.0, dev, vj)[1] == side)
        ca = (nominal & 4) != 0
        total = Kd + np.where(ca, Ke, 0.0)
        margin = fa.ff - Kd * xj - np.where(ca, Ke * (xj - xe), 0.0)
        margin = np.where(fa.k > 0.0, -total * dev, margin)
        predicted = np.where(has, (np.sign(margin) == side).astype(np.int8), -1)
        equation = np.where(has, np.where(fa.ff != fb.ff, np.where(side > 0, _EQ["(63)"], _EQ["(68)"]), _EQ["(46)"]),
                            -1)
        force = np.where((b & 4) != 0, Ke * (xj - xe) + Be * vj, 0.0)
        self.events.add(g, t=t[j], kind=_KIND[EventKind.SWITCH], surface=0, mode_before=b,
                        mode_after=np.where(has, nominal, b), position=xj, velocity=vj, force=force, direction=-side,
                        predicted=predicted, equation=equation, filippov=filippov, t_error_bound=bound[j])
        # the Filippov sliding regime: a rest point with the equivalent feedforward ff_eq = K_d x + f
        contact = (plus & 4) != 0
        f_slide = np.where(contact, Ke * (xj - xe), 0.0)
        self.events.add(g, t=t[j], kind=_KIND[EventKind.SLIDING_START], surface=0, mode_before=b,
                        mode_after=SLIDING_CODE, position=xj, velocity=0.0, force=f_slide, direction=0,
                        t_error_bound=bound[j])
        self.segments.add(g, t0=t[j], t1=T[j], x0=xj, w0=0.0, v0=0.0, mode=SLIDING_CODE)
        self.slide_minus[g], self.slide_plus[g] = minus, plus
        self.slide_ff[g], self.slide_contact[g] = Kd * xj + f_slide, contact
        self.out["sliding_t"][g], self.out["sliding_position"][g], self.out["sliding_force"][g] = t[j], xj, f_slide
        self.out["final_position"][g], self.out["final_velocity"][g] = xj, 0.0
        self.out["final_force"][g] = np.where(contact, Ke * (xj - xe) + Be * 0.0, 0.0)
        done[k] = True
        return done

    # -- the cycle fast-forward of hybrid.cycles -----------------------------------------------------
    def _cycle(self, gi: np.ndarray, code: np.ndarray, on: np.ndarray, w: np.ndarray, v: np.ndarray, T: np.ndarray,
               peak: np.ndarray, slope: np.ndarray) -> np.ndarray:
        """simulate's ``cycles`` bookkeeping and ``cycles.fast_forward``; ``True`` where the run was
        completed by repeating a cycle."""
        key = (code - 4) * 4 + np.log2(on).astype(np.int64)
        earlier = self.cycle_event[gi, key]
        done = np.zeros(gi.size, dtype=bool)
        j = np.flatnonzero(earlier >= 0)
        if j.size:
            done[j] = self._repeat(gi[j], earlier[j], self.cycle_segment[gi[j], key[j]], self.cycle_w[gi[j], key[j]],
                                   self.cycle_v[gi[j], key[j]], w[j], v[j], T[j], peak[j], slope[j])
        k = np.flatnonzero(~done)
        g = gi[k]
        self.cycle_event[g, key[k]] = self.events.counts[g] - 1
        self.cycle_segment[g, key[k]] = self.segments.counts[g]
        self.cycle_w[g, key[k]], self.cycle_v[g, key[k]] = w[k], v[k]
        return done

    def _repeat(self, gi: np.ndarray, es: np.ndarray, ss: np.ndarray, ws: np.ndarray, vs: np.ndarray, w: np.ndarray,
                v: np.ndarray, T: np.ndarray, peak: np.ndarray, slope: np.ndarray) -> np.ndarray:
        """``cycles.fast_forward`` per element: the conditions, then the scaled repetitions to the end."""
        tb = self.tb
        seg, ev = self.segments.data, self.events.data
        ns = self.segments.counts[gi]
        m = ns - ss
        ok = (m > 0) & (self.events.counts[gi] - (es + 1) == m)
        s0 = np.minimum(ss, ns - 1)
        code0 = seg["mode"][gi, s0].astype(np.int64)
        f0 = tb.flow(gi, np.maximum(code0, 0))
        ok &= code0 >= 0
        origin0 = f0.origin
        # z_e = lambda z_s in the energy metric (w scaled by sqrt(k))
        sk = np.sqrt(f0.k)
        a1, a2, b1, b2 = sk * ws, vs, sk * w, v
        norm2 = a1 * a1 + a2 * a2
        lam = (a1 * b1 + a2 * b2) / norm2
        ok &= (norm2 != 0.0) & ~(np.abs(a1 * b2 - a2 * b1) > 1e-13 * norm2) & (np.abs(lam) <= 1.0) & (lam != 0.0)
        for jj in range(int(m[ok].max()) if ok.any() else 0):
            i = np.flatnonzero(ok & (jj < m))
            g, si, ei = gi[i], ss[i] + jj, es[i] + 1 + jj
            c = seg["mode"][g, si].astype(np.int64)
            fl = tb.flow(g, np.maximum(c, 0))
            good = (c >= 0) & (fl.origin == origin0[i]) & (ev["surface"][g, ei] <= 1)
            good &= ev["t"][g, ei] == seg["t1"][g, si]
            # every guard through no equilibrium (x = x_e, f = 0) out of reach: E never increases
            good &= fl.rel & (fl.beta >= 0.0)
            w0, v0 = seg["w0"][g, si], seg["v0"][g, si]
            e2 = v0 * v0 + fl.k * w0 * w0
            xe = tb.xe[g]
            reach = np.abs(1.0) * np.sqrt(e2 / fl.k) + np.abs(0.0) * np.sqrt(e2)
            good &= reach < np.abs(-xe + 1.0 * fl.origin) * (1.0 - 1e-9)
            if tb.unilateral:
                Ke, Be = tb.Ke[g], tb.Be[g]
                reach = np.abs(Ke) * np.sqrt(e2 / fl.k) + np.abs(Be) * np.sqrt(e2)
                good &= reach < np.abs(-Ke * xe + Ke * fl.origin) * (1.0 - 1e-9)
            ok[i] &= good
        last = np.maximum(ns - 1, 0)
        period = seg["t1"][gi, last] - seg["t0"][gi, s0]
        ok &= period > 0.0
        i = np.flatnonzero(ok)
        if i.size:
            self._replay(gi[i], es[i], ss[i], m[i], lam[i], period[i], origin0[i], T[i], peak[i], slope[i])
        return ok

    def _replay(self, gi: np.ndarray, es: np.ndarray, ss: np.ndarray, m: np.ndarray, lam: np.ndarray,
                period: np.ndarray, origin: np.ndarray, T: np.ndarray, peak: np.ndarray, slope: np.ndarray) -> None:
        """Append the cycle scaled by ``lam**n`` and shifted by ``n period`` (``n = 1, 2, ...``) until
        the end of every run, in blocks of repetitions computed at once."""
        tb, seg, ev = self.tb, self.segments.data, self.events.data
        width = int(m.max())
        col = np.minimum(np.arange(width)[None, :], m[:, None] - 1)
        rows = gi[:, None]
        cyc = {name: seg[name][rows, ss[:, None] + col] for name in ("t0", "t1", "w0", "v0")}
        cyc["mode"] = seg["mode"][rows, ss[:, None] + col]
        eidx = es[:, None] + 1 + col
        fields = ("kind", "surface", "mode_before", "mode_after", "predicted", "equation", "filippov", "direction",
                  "t_error_bound")
        cev = {name: ev[name][rows, eidx] for name in fields}
        last_seg = self.segments.counts[gi] - 1
        last = {name: seg[name][gi, last_seg] for name in ("t0", "t1", "w0", "v0")}
        last["mode"] = seg["mode"][gi, last_seg].astype(np.int64)
        Ke, Be, xe = tb.Ke[gi], tb.Be[gi], tb.xe[gi]
        need_peaks = self.extrema is not None or not peak.all()
        r0 = np.zeros(gi.size, dtype=np.int64)
        active = np.ones(gi.size, dtype=bool)
        # repetitions needed to reach the end (a block of that width, at most 256, at a time)
        need = np.ceil((T - (cyc["t0"][:, 0] + period)) / period) * m + m + 1
        while True:
            a = np.flatnonzero(active)
            if a.size == 0:
                break
            rest = need[a] - r0[a]
            block = int(min(256, max(8, np.nanmax(rest) if np.isfinite(rest).any() else 8)))
            mm = m[a][:, None]
            r = r0[a][:, None] + np.arange(block)[None, :]
            n, j = 1 + r // mm, r % mm
            # lam ** n (as cycles.fast_forward: one pow per power) for the few n of the block
            n_lo = n[:, :1]
            powers = lam[a][:, None] ** (n_lo + np.arange(block // int(m[a].min()) + 3)[None, :])
            scale = np.take_along_axis(powers, n - n_lo, 1)
            shift = n * period[a][:, None]
            pick = np.take_along_axis
            t0 = pick(cyc["t0"][a], j, 1) + shift
            t_end = pick(cyc["t1"][a], j, 1) + shift
            Ta = T[a][:, None]
            over = (self.events.counts[gi[a]][:, None] + (r - r0[a][:, None]) + 1) > self.max_events
            stop = (t0 >= Ta) | (t_end >= Ta) | over  # t_end > T implies t_end >= T
            any_stop = stop.any(axis=1)
            at = np.where(any_stop, stop.argmax(axis=1), block)
            row = np.arange(a.size)
            at_c = np.minimum(at, block - 1)
            before_start = any_stop & (t0[row, at_c] >= Ta[:, 0])
            past_end = any_stop & ~before_start & (t_end[row, at_c] > Ta[:, 0])
            n_seg = np.where(before_start, at, np.minimum(at + 1, block))
            n_ev = np.where(before_start | past_end, at, np.minimum(at + 1, block))
            failed = any_stop & ~before_start & ~past_end & over[row, at_c]
            # the segments
            w0 = scale * pick(cyc["w0"][a], j, 1)
            v0 = scale * pick(cyc["v0"][a], j, 1)
            code = pick(cyc["mode"][a], j, 1)
            x0 = origin[a][:, None] + w0
            t1 = np.minimum(t_end, Ta)
            g = gi[a]
            self.segments.extend(g, n_seg, t0=t0, t1=t1, x0=x0, w0=w0, v0=v0, mode=code)
            has = n_seg > 0
            ih, lc = np.flatnonzero(has), n_seg[has] - 1
            for name, value in (("t0", t0), ("t1", t1), ("w0", w0), ("v0", v0), ("mode", code)):
                last[name][a[ih]] = value[ih, lc]
            if need_peaks:
                for c in range(int(n_seg.max()) if n_seg.size else 0):
                    k = np.flatnonzero(n_seg > c)
                    if self.extrema is None:
                        k = k[~peak[a[k]]]
                    if k.size == 0:
                        continue
                    ak, pk = a[k], peak[a[k]]
                    slope[ak] = self._segment(g[k], tb.flow(g[k], code[k, c].astype(np.int64)), t0[k, c], x0[k, c],
                                              v0[k, c], w0[k, c], t1[k, c] - t0[k, c], pk, slope[ak])
                    peak[ak] = pk
            # the events: the state just after event j is the start of the next segment of the cycle
            wraps = j + 1 >= mm
            nxt = np.where(wraps, 0, j + 1)
            s_next = np.where(wraps, np.take_along_axis(powers, n + 1 - n_lo, 1), scale)
            we = s_next * pick(cyc["w0"][a], nxt, 1)
            ve = s_next * pick(cyc["v0"][a], nxt, 1)
            x = origin[a][:, None] + we
            ej = {name: pick(cev[name][a], j, 1) for name in fields}
            contact = (ej["mode_before"] & 4) != 0
            force = np.where(contact, Ke[a][:, None] * (x - xe[a][:, None]) + Be[a][:, None] * ve, 0.0)
            direction = np.where(scale > 0, ej["direction"], -ej["direction"])
            del ej["direction"]
            self.events.extend(g, n_ev, t=t_end, position=x, velocity=ve, force=force, direction=direction, **ej)
            for k in np.flatnonzero(failed):
                c = int(at[k])
                err = EventLimitError(self.max_events, SURFACES[int(ej["surface"][k, c])].value, float(t_end[k, c]),
                                      float(period[a[k]]))
                self._fail(int(g[k]), err)
            finished = any_stop & ~failed
            active[a[any_stop]] = False
            r0[a] += block
            i = a[finished]
            if i.size:
                self._final_from_segment(gi[i], last["t0"][i], last["t1"][i], last["w0"][i], last["v0"][i],
                                         last["mode"][i])

    # -- force peaks --------------------------------------------------------------------------------
    def _segment(self, gi: np.ndarray, f: _Flow, t0: np.ndarray, x0: np.ndarray, v0: np.ndarray, w0: np.ndarray,
                 length: np.ndarray, peak: np.ndarray, slope: np.ndarray) -> np.ndarray:
        """Force peaks (and extrema) of one segment per element, as ``simulate._peaks``; returns the
        slope of the force at the segment ends (NaN out of contact), and sets ``peak`` where the
        first peak was found."""
        tb = self.tb
        slope = np.where(f.contact, slope, np.nan)
        want = f.contact if self.extrema is not None else f.contact & ~peak
        i = np.flatnonzero(want)
        if i.size == 0:
            return slope
        g = gi[i]
        fi = f.take(i)
        Ke, Be, xe = tb.Ke[g], tb.Be[g], tb.xe[g]
        t0, x0, v0, w0, L = t0[i], x0[i], v0[i], w0[i], length[i]
        a = _accel(fi, w0, v0)
        d1 = Ke * v0 + Be * a
        d2 = Ke * a + Be * (-fi.k * v0 - fi.beta * a)
        prev = slope[i]
        f0 = Ke * (x0 - xe) + Be * v0
        self._extremum(g, i, peak, (prev > 0.0) & (0.0 > d1), t0, f0, 1)
        self._extremum(g, i, peak, (prev < 0.0) & (0.0 < d1), t0, f0, -1)
        # the critical points: zeros of f' = exp(sigma t)(C q0 + S q1) in (0, L)
        q0, q1 = d1, d2 - fi.sigma * d1
        live = ~((q0 == 0.0) & (q1 == 0.0))
        osc = live & (fi.mu2 < 0.0)
        om = fi.om
        base = np.where(osc, np.arctan2(q1 / om, q0) + _HALF_PI, 0.0)
        k = np.where(osc, np.ceil((om * 0.0 - base) / _PI), 0.0)
        single = np.full(i.size, np.nan)
        m = live & (fi.mu2 > 0.0) & (q1 != 0.0)
        if m.any():
            rr = -q0[m] * om[m] / q1[m]
            tt = np.arctanh(rr) / om[m]
            single[m] = np.where((-1.0 < rr) & (rr < 1.0) & (0.0 < tt), tt, np.nan)
        m = live & (fi.mu2 == 0.0) & (q1 != 0.0)
        if m.any():
            tt = -q0[m] / q1[m]
            single[m] = np.where(0.0 < tt, tt, np.nan)
        active = osc | np.isfinite(single)
        while True:
            if self.extrema is None:
                active &= ~peak[i]
            ia = np.flatnonzero(active)
            if ia.size == 0:
                break
            tc = np.where(osc[ia], (base[ia] + k[ia] * _PI) / om[ia], single[ia])
            low = osc[ia] & (tc <= 0.0)
            k[ia[low]] += 1.0
            ok = ~low & (tc < L[ia])
            active[ia[~low & ~ok]] = False
            ia, tc = ia[ok], tc[ok]
            if ia.size == 0:
                continue
            fa = fi.take(ia)
            wc, vc = _advance(fa, w0[ia], v0[ia], tc)
            ac = _accel(fa, wc, vc)
            curv = Ke[ia] * ac + Be[ia] * (-fa.k * vc - fa.beta * ac)
            fc = Ke[ia] * ((fa.origin + wc) - xe[ia]) + Be[ia] * vc
            self._extremum(g[ia], i[ia], peak, curv < 0.0, t0[ia] + tc, fc, 1)
            self._extremum(g[ia], i[ia], peak, curv > 0.0, t0[ia] + tc, fc, -1)
            k[ia] += 1.0
            active[ia[~osc[ia]]] = False
        we, ve = _advance(fi, w0, v0, L)
        slope[i] = Ke * ve + Be * _accel(fi, we, ve)
        return slope

    def _extremum(self, gi: np.ndarray, local: np.ndarray, peak: np.ndarray, mask: np.ndarray, t: np.ndarray,
                  force: np.ndarray, kind: int) -> None:
        if not mask.any():
            return
        if kind > 0:
            first = mask & ~peak[local]
            if first.any():
                self.out["first_peak_t"][gi[first]] = t[first]
                self.out["first_peak_force"][gi[first]] = force[first]
                peak[local[first]] = True
        if self.extrema is not None:
            self.extrema.add(gi[mask], t=t[mask], force=force[mask], kind=kind)


def simulate_batch(scenarios: Sequence[Scenario], *, max_events: int = DEFAULT_MAX_EVENTS, fast_forward: bool = True,
                   errors: str = "raise", extrema: bool = False) -> BatchResult:
    """Simulate N scenarios of one structure exactly, event by event, over numpy arrays.

    Parameters
    ----------
    scenarios
        The scenarios. They must share the structure: the same switching laws (mass (39) and/or
        feedforward (56) with the sliding policy ``"allow"``, or none) and the same contact model;
        the parameters, initial states and durations may all differ.
    max_events
        Bound on the number of events of each run (as :func:`hybrid.simulate`).
    fast_forward
        Complete a run by exact scaling once it repeats a cycle (:mod:`hybrid.cycles`), as
        :func:`hybrid.simulate` does; ``False`` computes every event from its predecessor.
    errors
        ``"raise"``: the first run that fails (:class:`~hybrid.EventLimitError`,
        :class:`~hybrid.HybridModelError`) raises; ``"record"``: its message goes to
        :attr:`BatchResult.status` and its results are NaN, the other runs go on.
    extrema
        Also record every local extremum of the contact force (for settling times).

    Returns
    -------
    BatchResult

    Raises
    ------
    ValueError
        If the scenarios do not share one supported structure, or a setting is invalid.
    TypeError
        If an element is not a :class:`~hybrid.Scenario`.

    Notes
    -----
    Equal to :func:`hybrid.simulate` event by event (same count, kinds, surfaces and modes; times,
    states and forces to rounding), in the first force peak, the sliding onset and the final state.
    """
    if isinstance(max_events, bool) or not isinstance(max_events, int) or max_events < 1:
        raise ValueError(f"max_events: expected an integer >= 1, got {max_events!r}")
    if errors not in ("raise", "record"):
        raise ValueError(f'errors: expected "raise" or "record", got {errors!r}')
    for name, value in (("fast_forward", fast_forward), ("extrema", extrema)):
        if not isinstance(value, bool):
            raise ValueError(f"{name}: expected True or False, got {value!r}")
    scs = tuple(scenarios)
    if not scs:
        raise ValueError("scenarios: expected at least one Scenario, got an empty sequence")
    tb = _tables(scs)
    run = _Run(scs, tb, max_events, errors, extrema, fast_forward)
    with np.errstate(all="ignore"):
        run.run()
    ev = run.events.trimmed()
    sg = run.segments.trimmed()
    ext = run.extrema.trimmed() if run.extrema is not None else None
    out = run.out
    extrema_fields = {} if ext is None else {"extrema_counts": run.extrema.counts.copy(), "extrema_t": ext["t"],
                                             "extrema_force": ext["force"], "extrema_kind": ext["kind"]}
    return BatchResult(
        scenarios=scs, counts=run.events.counts.copy(), **{name: ev[name] for name, _, _ in _EVENT_FIELDS},
        start_mode=run.start_mode, **{name: out[name] for name in out}, status=tuple(run.status),
        segment_counts=run.segments.counts.copy(), **{f"segment_{name}": sg[name] for name, _, _ in _SEGMENT_FIELDS},
        sliding_minus=run.slide_minus, sliding_plus=run.slide_plus, sliding_equivalent_feedforward=run.slide_ff,
        sliding_contact=run.slide_contact, **extrema_fields, _exact=run.exact, _tables=tb)
