"""The engine: compiled kernels of the exact event-driven simulation, one trajectory or a batch.

Every piece of the simulation is written here once, as numba ``@njit`` functions over floats and
small arrays: the closed-form flows (:mod:`hybrid.flows` documents the formulas), the root
isolation of the guards (closed-form zeros of the homogeneous ones; for the others the energy
exclusion and Brent's method between the closed-form critical points), the signs the laws read,
the laws (39), (52), (56) with the sliding policies and the choice of the consistent mode, the
verdicts (63), (68), (46), (47)-(48) and Filippov's, the sliding start, the exact cycle
fast-forward (:mod:`hybrid.cycles` explains it), the a-posteriori event-time bounds, the force
peaks and the exact settling time.

:func:`hybrid.simulate` runs :func:`run_into` (:func:`run_one` with its scratch tables given) on
one parameter row and builds its records from the arrays; :func:`hybrid.simulate_batch` and
:func:`hybrid.simulate_grid` run :func:`run_rows`, a ``prange`` over rows. The object layer
(:class:`~hybrid.HybridAutomaton`, :class:`~hybrid.AffineFlow`, :func:`~hybrid.switch_verdict`)
calls the same functions.

Conventions
-----------
A scenario is a parameter row ``p`` (indices ``P_*``) and a flag row ``fl`` (``F_*``). A mode is
``(code, ff)``: ``code = contact + 2 (M_d is m_max) + 4 (K_d is k_max) + 8 ff_state`` with
``ff_state`` 0 (ff_min, or no feedforward law), 1 (ff_max), 2 (readjusted by a policy), and ``ff``
its feedforward (a readjusted value is known at run time only). A flow is the tuple
``(k, beta, u, sigma, mu2, origin, relative)``. Surfaces are bits (``S_*``), in the order of
:data:`hybrid.kernel.SURFACES`. Absent values are NaN; errors are status codes (``E_*``) with
their numbers in ``info``, turned into exceptions by the Python layer.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .jit import jit as _jit

__all__ = ["P_NAMES", "run_one", "run_rows", "NEV", "NSG", "NOUT"]

# -- layout ----------------------------------------------------------------------------------------
P_NAMES = ("mass", "damping", "stiffness", "feedforward", "m_min", "m_max", "ff_min", "ff_max", "k_min",
           "k_max", "env_stiffness", "env_damping", "surface", "x0", "v0", "duration")
"""The columns of a parameter row."""
(P_M, P_B, P_K, P_FF, P_MMIN, P_MMAX, P_FFMIN, P_FFMAX, P_KMIN, P_KMAX, P_KE, P_BE, P_XE, P_X0, P_V0,
 P_T) = range(16)
NP = 16
F_MASS, F_FF, F_STIFF, F_POLICY, F_UNI = range(5)
NF = 5
POLICY_ALLOW, POLICY_SKIP, POLICY_PAPER, POLICY_MIDPOINT = range(4)

S_V, S_A, S_C, S_F, S_S = 1, 2, 4, 8, 16
KIND_SWITCH, KIND_CONTACT, KIND_SEPARATION, KIND_SLIDING = 0, 1, 2, 3
EQ_63, EQ_68, EQ_46, EQ_4748 = 0, 1, 2, 3
ACT_SKIPPED, ACT_READJUSTED = 0, 1
SLIDING = -1  # the mode code of a sliding regime

# event columns
(EV_T, EV_KIND, EV_SURF, EV_BCODE, EV_BFF, EV_ACODE, EV_AFF, EV_X, EV_V, EV_F, EV_DIR, EV_PRED, EV_EQ, EV_FIL,
 EV_ACT, EV_BOUND) = range(16)
NEV = 16
# segment columns
SG_T0, SG_T1, SG_X0, SG_V0, SG_W0, SG_CODE, SG_FF, SG_CONTACT = range(8)
NSG = 8
# summary columns
(O_NEV, O_NSG, O_STATUS, O_I0, O_I1, O_I2, O_I3, O_I4, O_SCODE, O_SFF, O_XT, O_VT, O_FT, O_SLT, O_SLX, O_SLF,
 O_SLMC, O_SLMFF, O_SLPC, O_SLPFF, O_SLFFEQ, O_SLCON, O_PKT, O_PKF, O_SETTLE) = range(25)
NOUT = 25

# status codes
E_OK, E_LIMIT, E_FF_LIMIT, E_RESOLUTION, E_NONFINITE, E_NO_MODE, E_SLIDING, E_BRENT, E_CAPACITY, E_MAGNITUDE, \
    E_FREQUENCY = range(11)

EPS = 2.220446049250313e-16
ZTOL = 64.0 * EPS
RTOL = 4.0 * EPS
FAR_EQUILIBRIUM = 1.0e6
MAX_MAGNITUDE = 1e150
NAN = math.nan
INF = math.inf
PI = math.pi



@_jit
def sign(x: float) -> int:
    """-1, 0 or 1 as ``x`` is negative, zero (or NaN) or positive (``int`` of each comparison: the
    same in an interpreted run, where numpy refuses to subtract booleans)."""
    return int(x > 0.0) - int(x < 0.0)


# -- flows -----------------------------------------------------------------------------------------
@_jit
def make_flow(k: float, beta: float, u: float, xp: float, has_xp: bool) -> tuple:
    """The flow tuple of ``xddot = u - k x - beta xdot`` with equilibrium ``xp`` (``u / k`` if not given)."""
    if k > 0.0:
        xpe = xp if has_xp else u / k
    else:
        xpe = INF
    rel = math.isfinite(xpe) and abs(xpe) <= FAR_EQUILIBRIUM
    return (k, beta, u, -0.5 * beta, 0.25 * beta * beta - k, xpe if rel else 0.0, 1.0 if rel else 0.0)


@_jit
def mode_mass(p, fl, code: int) -> float:
    """M_d of the mode ``code`` (law (39)'s m_min or m_max, or the impedance's mass)."""
    if fl[F_MASS]:
        return p[P_MMAX] if code & 2 else p[P_MMIN]
    return p[P_M]


@_jit
def mode_stiffness(p, fl, code: int) -> float:
    """K_d of the mode ``code`` (law (52)'s k_min or k_max, or the impedance's stiffness)."""
    if fl[F_STIFF]:
        return p[P_KMAX] if code & 4 else p[P_KMIN]
    return p[P_K]


@_jit
def mode_flow(p, fl, code: int, ff: float) -> tuple:
    """The flow of a mode: eq. (16) in contact, eq. (22) in free motion (as ``HybridAutomaton.flow``)."""
    m = mode_mass(p, fl, code)
    kd = mode_stiffness(p, fl, code)
    if code & 1:
        ke, xe = p[P_KE], p[P_XE]
        kt = kd + ke
        bt = p[P_B] + p[P_BE]
        c = ff + ke * xe
        # x_inf = (ff + K_e x_e)/(K_d + K_e), as an offset from the surface (its side is exact)
        xp = xe + (ff - kd * xe) / kt if kt > 0.0 else 0.0
    else:
        kt, bt, c = kd, p[P_B], ff
        xp = c / kt if kt > 0.0 else 0.0
    return make_flow(kt / m, bt / m, c / m, xp, kt > 0.0)


@_jit
def accel(f, w: float, v: float) -> float:
    """``xddot`` at deviation ``w``: ``-k w - beta v`` (plus ``u`` without an origin)."""
    if f[6] != 0.0:
        return -f[0] * w - f[1] * v
    return f[2] - f[0] * w - f[1] * v


@_jit
def accel_scale(f, w: float, v: float) -> float:
    """The sum of the magnitudes of the terms of ``xddot`` (its rounding scale)."""
    if f[6] != 0.0:
        return abs(f[0] * w) + abs(f[1] * v)
    return abs(f[2]) + abs(f[0] * w) + abs(f[1] * v)


@_jit
def ecs(f, t: float) -> tuple:
    """``exp(sigma t) C(t)`` and ``exp(sigma t) S(t)`` (overdamped, for ``m t > 1``, as a sum of
    exponentials: ``cosh`` alone overflows while the product is small)."""
    mu2, sigma = f[4], f[3]
    if mu2 < 0.0:
        w = math.sqrt(-mu2)
        e = math.exp(sigma * t)
        return e * math.cos(w * t), e * math.sin(w * t) / w
    if mu2 > 0.0:
        m = math.sqrt(mu2)
        if m * t <= 1.0:
            e = math.exp(sigma * t)
            return e * math.cosh(m * t), e * math.sinh(m * t) / m
        e1 = math.exp((sigma + m) * t)
        e2 = math.exp((sigma - m) * t)
        return 0.5 * (e1 + e2), 0.5 * (e1 - e2) / m
    return math.exp(sigma * t), t * math.exp(sigma * t)


@_jit
def _expm3(a):
    """``exp(a)`` of a 3x3 matrix: scaling and squaring with a Taylor series of degree 18."""
    norm = 0.0
    for j in range(3):
        col = abs(a[0, j]) + abs(a[1, j]) + abs(a[2, j])
        norm = max(norm, col)
    s = 0
    if norm > 0.125:
        s = int(math.ceil(math.log2(norm / 0.125)))
    b = a / (2.0 ** s)
    out = np.eye(3)
    term = np.eye(3)
    for n in range(1, 19):
        term = term @ b / n
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


@_jit
def advance_far(f, x0: float, v0: float, t: float) -> tuple:
    """Absolute-coordinate solution when the equilibrium is far (tiny ``k``): the exponential of
    the augmented matrix ``[[A, b], [0, 0]] t``, which has no cancellation in ``k``."""
    m = np.zeros((3, 3))
    m[0, 1] = t
    m[1, 0] = -f[0] * t
    m[1, 1] = -f[1] * t
    m[1, 2] = f[2] * t
    e = _expm3(m)
    return e[0, 0] * x0 + e[0, 1] * v0 + e[0, 2], e[1, 0] * x0 + e[1, 1] * v0 + e[1, 2]


@_jit
def advance(f, w0: float, v0: float, t: float) -> tuple:
    """``(w(t), v(t))`` from ``(w0, v0)`` along the flow ``f``."""
    k, beta, u = f[0], f[1], f[2]
    if f[6] != 0.0:
        c, s = ecs(f, t)
        h = 0.5 * beta  # A - sigma I = [[h, 1], [-k, -h]]
        return c * w0 + s * (h * w0 + v0), c * v0 + s * (-k * w0 - h * v0)
    if k > 0.0:
        return advance_far(f, w0, v0, t)
    if beta > 0.0:
        vinf = u / beta
        decay = -math.expm1(-beta * t)
        return w0 + vinf * t + (v0 - vinf) * decay / beta, v0 + (vinf - v0) * decay
    return w0 + v0 * t + 0.5 * u * t * t, v0 + u * t


@_jit
def advance_many(f, w0: float, v0: float, t, w_out, v_out) -> None:
    """:func:`advance` at every time of the array ``t``."""
    for i in range(t.size):
        w_out[i], v_out[i] = advance(f, w0, v0, t[i])


@_jit
def derivatives(f, cx: float, cv: float, w: float, v: float) -> tuple:
    """First three time derivatives of ``cx x + cv v`` along the flow."""
    a = accel(f, w, v)
    j = -f[0] * v - f[1] * a
    s = -f[0] * a - f[1] * j
    return cx * v + cv * a, cx * a + cv * j, cx * j + cv * s


# -- zeros of homogeneous solutions, critical points ----------------------------------------------
@_jit
def first_homogeneous_zero(mu2: float, q0: float, q1: float, lo: float, hi: float) -> float:
    """The first zero in ``(lo, hi)`` of ``C(t) q0 + S(t) q1`` (NaN if none)."""
    if q0 == 0.0 and q1 == 0.0:
        return NAN
    if mu2 < 0.0:
        w = math.sqrt(-mu2)
        base = math.atan2(q1 / w, q0) + 0.5 * PI
        k = math.ceil((w * lo - base) / PI)
        t = (base + k * PI) / w
        if t <= lo:
            t = (base + (k + 1.0) * PI) / w
        return t if t < hi else NAN
    if q1 == 0.0:
        return NAN
    if mu2 > 0.0:
        m = math.sqrt(mu2)
        r = -q0 * m / q1  # tanh(m t) = r
        if -1.0 < r < 1.0:
            t = math.atanh(r) / m
            if lo < t < hi:
                return t
        return NAN
    t = -q0 / q1
    return t if lo < t < hi else NAN


@_jit
def crit_start(f, cx: float, cv: float, w0: float, v0: float, hi: float) -> tuple:
    """The state of the enumeration of the zeros in ``(0, hi)`` of the derivative of ``cx x + cv v``:
    ``(oscillating, w, base, k, single)`` (``h'(t) = exp(sigma t) (C r0 + S r1)``)."""
    d1, d2, _ = derivatives(f, cx, cv, w0, v0)
    q0, q1 = d1, d2 - f[3] * d1
    mu2 = f[4]
    if q0 == 0.0 and q1 == 0.0:
        return False, 0.0, 0.0, 0.0, NAN
    if mu2 < 0.0:
        w = math.sqrt(-mu2)
        base = math.atan2(q1 / w, q0) + 0.5 * PI
        return True, w, base, float(math.ceil((w * 0.0 - base) / PI)), NAN
    return False, 0.0, 0.0, 0.0, first_homogeneous_zero(mu2, q0, q1, 0.0, hi)


@_jit
def crit_next(state: tuple, hi: float, last: float) -> tuple:
    """The next critical point after ``last`` (NaN when none is left before ``hi``), the new state
    and an error flag (two zeros closer than the spacing of doubles: :data:`E_RESOLUTION`)."""
    osc, w, base, k, single = state
    if osc:
        if not (math.isfinite(base) and math.isfinite(w)):  # a NaN or infinite state has no critical point
            return NAN, (osc, w, base, k, single), False
        k = max(k, math.floor(-base / PI) - 1.0)  # skip the zeros before t = 0 (t < 0 up to there)
        while True:
            t = (base + k * PI) / w
            k += 1.0
            if not math.isfinite(t):
                return NAN, (osc, w, base, k, single), False
            if t > 0.0:
                if t >= hi:
                    return NAN, (osc, w, base, k, single), False
                if t <= last:
                    return t, (osc, w, base, k, single), True
                return t, (osc, w, base, k, single), False
    if math.isnan(single) or single <= last:
        return NAN, state, False
    return single, state, False


# -- root isolation --------------------------------------------------------------------------------
@_jit
def _h(f, t: float, cx: float, cv: float, d: float, w0: float, v0: float) -> float:
    w, v = advance(f, w0, v0, t)
    return cx * w + cv * v + d


@_jit
def brent(f, cx: float, cv: float, d: float, w0: float, v0: float, xa: float, xb: float, xtol: float,
          rtol: float, maxiter: int) -> tuple:
    """Brent's method (scipy's ``brentq``, the same steps) for the guard along the flow on
    ``[xa, xb]``; ``(root, converged)``."""
    xpre, xcur = xa, xb
    xblk = 0.0
    fblk = 0.0
    spre = 0.0
    scur = 0.0
    fpre = _h(f, xpre, cx, cv, d, w0, v0)
    fcur = _h(f, xcur, cx, cv, d, w0, v0)
    if fpre == 0.0:
        return xpre, True
    if fcur == 0.0:
        return xcur, True
    for _ in range(maxiter):
        if fpre != 0.0 and fcur != 0.0 and (math.copysign(1.0, fpre) != math.copysign(1.0, fcur)):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur, True
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        fcur = _h(f, xcur, cx, cv, d, w0, v0)
    return xcur, False


@_jit
def bracketed_root(f, cx: float, cv: float, d: float, w0: float, v0: float, hi: float, on_surface: bool) -> tuple:
    """The first sign change of the guard in ``(0, hi]``, bracketed between consecutive critical
    points (where it is monotone) and refined by :func:`brent`: ``(root or NaN, status)``."""
    left = 0.0
    h_left = 0.0 if on_surface else _h(f, 0.0, cx, cv, d, w0, v0)
    skip_first = on_surface
    state = crit_start(f, cx, cv, w0, v0, hi)
    last = -INF
    crit_done = False
    while True:
        right = NAN
        if not crit_done:
            right, state, bad = crit_next(state, hi, last)
            if bad:  # the half period, for the message
                return PI / state[1], E_RESOLUTION
            if math.isnan(right):
                crit_done = True
            else:
                last = right
        if math.isnan(right):
            right = hi
        h_right = _h(f, right, cx, cv, d, w0, v0)
        if skip_first:
            skip_first = False
        elif h_right == 0.0 and right > 0.0:
            return right, E_OK
        elif (h_left < 0.0 < h_right) or (h_right < 0.0 < h_left):
            root, ok = brent(f, cx, cv, d, w0, v0, left, right, max(1e-300, 1e-6 * EPS * right), RTOL, 400)
            return root, E_OK if ok else E_BRENT
        left, h_left = right, h_right
        if right >= hi:
            return NAN, E_OK


@_jit
def first_root(f, cx: float, cv: float, d_rel: float, w0: float, v0: float, hi: float, homogeneous: bool,
               on_surface: bool) -> tuple:
    """The first time in ``(0, hi]`` at which ``h = cx w + cv v + d_rel`` changes sign (NaN if none),
    and a status (see ``AffineFlow.first_root_rel``)."""
    mu2 = f[4]
    if homogeneous:
        d1 = cx * v0 + cv * accel(f, w0, v0)
        if on_surface:
            if mu2 < 0.0:  # skip the zero at t = 0: the next one is pi / w later
                lo = 0.5 * PI / math.sqrt(-mu2)
                return first_homogeneous_zero(mu2, 0.0, d1, lo, hi), E_OK
            return NAN, E_OK  # a non-oscillating homogeneous solution has at most one zero
        q0 = cx * w0 + cv * v0 + (0.0 if f[6] != 0.0 else d_rel)
        t = first_homogeneous_zero(mu2, q0, d1 - f[3] * q0, 0.0, INF)
        return (t if t <= hi else NAN), E_OK
    if not on_surface and abs(d_rel) > energy_reach(f, cx, cv, w0, v0) * (1.0 + 1e-12):
        return NAN, E_OK
    return bracketed_root(f, cx, cv, d_rel, w0, v0, hi, on_surface)


@_jit
def energy_reach(f, cx: float, cv: float, w0: float, v0: float) -> float:
    """A bound on ``|cx w + cv v|`` for all later times of the flow from ``(w0, v0)`` (infinite when
    there is none): with an equilibrium and ``beta >= 0``, ``E = v^2/2 + k w^2/2`` never increases,
    so ``|w| <= sqrt(2E/k)`` and ``|v| <= sqrt(2E)``. The one energy exclusion (roots, settling)."""
    if f[6] == 0.0 or f[1] < 0.0:
        return INF
    e2 = v0 * v0 + f[0] * w0 * w0
    return abs(cx) * math.sqrt(e2 / f[0]) + abs(cv) * math.sqrt(e2)


# -- guards ----------------------------------------------------------------------------------------
@_jit
def stiffness_surface(p, fl, code: int, ff: float) -> float:
    """``x_K = M_d (ff + K_e x_e) / (K_d + K_e)^2``, where sigma_K of (51) changes sign."""
    total = mode_stiffness(p, fl, code) + p[P_KE]
    if total <= 0.0:
        return INF
    return mode_mass(p, fl, code) * (ff + p[P_KE] * p[P_XE]) / (total * total)


@_jit
def has_guard(p, fl, code: int, surface: int) -> bool:
    """Whether the mode ``code`` has a guard on ``surface`` (``xdot = 0`` with any law, ``xddot = 0``
    with law (39), ``x = x_e`` always, ``f = 0`` in unilateral contact, ``x = x_K`` in contact under (52))."""
    if surface == S_V:
        return fl[F_MASS] != 0 or fl[F_FF] != 0 or fl[F_STIFF] != 0
    if surface == S_A:
        return fl[F_MASS] != 0
    if surface == S_C:
        return True
    if surface == S_F:
        return fl[F_UNI] != 0
    return fl[F_STIFF] != 0 and (code & 1) != 0


@_jit
def guard(p, fl, code: int, ff: float, f, surface: int) -> tuple:
    """``(cx, cv, d, homogeneous)`` of the guard of a mode on ``surface`` (the module table of
    :mod:`hybrid.automaton`)."""
    if surface == S_V:
        return 0.0, 1.0, 0.0, True
    if surface == S_A:
        return -f[0], -f[1], f[2], True
    if surface == S_C:
        return 1.0, 0.0, -p[P_XE], False
    if surface == S_F:
        return p[P_KE], p[P_BE], -p[P_KE] * p[P_XE], False
    return 1.0, 0.0, -stiffness_surface(p, fl, code, ff), False


@_jit
def offset_in(f, cx: float, d: float, homogeneous: bool) -> float:
    """The constant of a guard in the deviation coordinates of the flow ``f``."""
    return 0.0 if homogeneous and f[6] != 0.0 else d + cx * f[5]


@_jit
def is_zero_at(cx: float, cv: float, d: float, x: float, v: float) -> bool:
    """``cx x + cv v + d`` vanishes to rounding (relative to the size of its terms)."""
    return abs(cx * x + cv * v + d) <= ZTOL * (abs(cx * x) + abs(cv * v) + abs(d))


# -- signs -----------------------------------------------------------------------------------------
@_jit
def first_nonzero_derivative(f, cx: float, cv: float, w: float, v: float) -> tuple:
    """``(order, sign)`` of the first of the three first derivatives of ``cx x + cv v`` above its
    rounding level; ``(0, 0)`` if none."""
    k, beta = f[0], f[1]
    a = accel(f, w, v)
    a_scale = accel_scale(f, w, v)
    d = cx * v + cv * a
    if abs(d) > ZTOL * (abs(cx * v) + abs(cv) * a_scale):
        return 1, sign(d)
    j = -k * v - beta * a
    j_scale = abs(k * v) + beta * a_scale
    d = cx * a + cv * j
    if abs(d) > ZTOL * (abs(cx) * a_scale + abs(cv) * j_scale):
        return 2, sign(d)
    s_scale = k * a_scale + beta * j_scale
    d = cx * j + cv * (-k * a - beta * j)
    if abs(d) > ZTOL * (abs(cx) * j_scale + abs(cv) * s_scale):
        return 3, sign(d)
    return 0, 0


@_jit
def sign_after(f, cx: float, cv: float, h0: float, w: float, v: float) -> int:
    """Sign of ``h`` just after the instant along ``f`` (``h0`` its value; 0 on the surface)."""
    if h0 != 0.0:
        return sign(h0)
    return first_nonzero_derivative(f, cx, cv, w, v)[1]


@_jit
def sign_before(f, cx: float, cv: float, h0: float, w: float, v: float) -> int:
    """Sign of ``h`` just before the instant along ``f`` (odd derivatives flip)."""
    if h0 != 0.0:
        return sign(h0)
    order, s = first_nonzero_derivative(f, cx, cv, w, v)
    return -s if order % 2 else s


@_jit
def deviation(f, x: float, b_origin: float, b_w: float) -> float:
    """The deviation from the origin of ``f`` of the state carried as ``(b_origin, b_w)``, exact when
    the origins agree (``(0, x)`` is the state without a carried deviation)."""
    return b_w if b_origin == f[5] else (b_origin - f[5]) + b_w


@_jit
def signs(p, fl, code: int, ff: float, has_ref: bool, rcode: int, rff: float, x: float, v: float, on: int,
          forced: int, forced_value: int, b_origin: float, b_w: float) -> tuple:
    """Signs ``(v, a, xe, f, psi)`` just after the instant along the flow of the mode ``(code, ff)``
    (0 for unread signals); ``forced``: the index of a sign imposed as ``forced_value`` (-1: none)."""
    f = mode_flow(p, fl, code, ff)
    w = deviation(f, x, b_origin, b_w)
    sv = sa = sf = spsi = 0
    if fl[F_MASS] or fl[F_FF] or fl[F_STIFF]:
        sv = sign_after(f, 0.0, 1.0, 0.0 if on & S_V else v, w, v)
    if fl[F_MASS]:
        # xddot = g / M_d, g independent of M_d: a = 0 is shared by modes that differ in their mass
        same_a = (on & S_A) != 0 and has_ref and (rcode & 1) == (code & 1) and rff == ff and \
            mode_stiffness(p, fl, rcode) == mode_stiffness(p, fl, code)
        a0 = accel(f, w, v)
        if abs(a0) <= ZTOL * accel_scale(f, w, v):
            a0 = 0.0
        sa = sign_after(f, -f[0], -f[1], 0.0 if same_a else a0, w, v)
    xe = p[P_XE]
    gap = x - xe
    if abs(gap) <= ZTOL * (abs(x) + abs(xe)):
        gap = 0.0
    sxe = sign_after(f, 1.0, 0.0, 0.0 if on & S_C else gap, w, v)
    if fl[F_UNI]:
        sf = sign_after(f, p[P_KE], p[P_BE], 0.0 if on & S_F else p[P_KE] * (x - xe) + p[P_BE] * v, w, v)
    if fl[F_STIFF]:
        if has_ref and (rcode & 1):
            xk = stiffness_surface(p, fl, rcode, rff)
        else:
            xk = stiffness_surface(p, fl, code, ff)
        spsi = sign_after(f, -1.0, 0.0, 0.0 if on & S_S else xk - x, w, v)
    if forced == 0:
        sv = forced_value
    elif forced == 1:
        sa = forced_value
    elif forced == 4:
        spsi = forced_value
    return sv, sa, sxe, sf, spsi


# -- the laws --------------------------------------------------------------------------------------
@_jit
def readjusted_ff(policy: int, ff_min: float, force: float) -> float:
    """ff_max of a readjust policy: eq. (69) as printed, ``(f - ff_min)/2``, or the midpoint."""
    if policy == POLICY_PAPER:
        return (force - ff_min) / 2.0
    return (force + ff_min) / 2.0


@_jit
def law(p, fl, has_prev: bool, pcode: int, pff: float, kcode: int, kff: float, s: tuple, x: float,
        nominal: bool) -> tuple:
    """The mode ``(code, ff)`` the switching laws select for the signs ``s`` and the policy's action
    (-1, :data:`ACT_SKIPPED`, :data:`ACT_READJUSTED`). ``(kcode, kff)`` is the mode whose values an
    undecided component keeps (the previous mode, or the candidate at the start of a run)."""
    sv, sa, sxe, sf, spsi = s
    linear = fl[F_UNI] == 0
    if sxe == 0 and (linear or sf == 0):
        contact = (kcode & 1) != 0
    elif linear:
        contact = sxe > 0
    else:
        contact = sxe > 0 and sf > 0
    code = 1 if contact else 0
    if fl[F_MASS]:
        prod = sv * sa
        if prod > 0 or (prod == 0 and (kcode & 2)):
            code |= 2
    k = p[P_K]
    if fl[F_STIFF]:
        sigma = sv * spsi
        kmax = sigma < 0 or (sigma == 0 and (kcode & 4) != 0)
        if kmax and contact:
            code |= 4
        k = p[P_KMAX] if code & 4 else p[P_KMIN]
    ff = p[P_FF]
    action = -1
    if fl[F_FF]:
        keep_max = (kcode >> 3) != 0  # readjusted is of the max family
        want_max = sv < 0 or (sv == 0 and keep_max)
        ff = p[P_FFMAX] if want_max else p[P_FFMIN]
        state = 1 if want_max else 0
        prev_max = (pcode >> 3) != 0
        if has_prev and want_max == prev_max:
            ff, state = pff, pcode >> 3  # no switch: keep the value
        elif has_prev and not nominal and fl[F_POLICY] != POLICY_ALLOW:
            f_env = p[P_KE] * (x - p[P_XE]) if contact else 0.0
            margin = feedforward_sliding_margin(ff, x, k, f_env)  # M_d xddot(t_sw+) on xdot = 0
            if predicts_velocity_surface_sliding(1 if want_max else -1, margin):  # (63), (68)
                if fl[F_POLICY] == POLICY_SKIP:
                    ff, state, action = pff, pcode >> 3, ACT_SKIPPED
                elif want_max:
                    ff, state, action = readjusted_ff(fl[F_POLICY], p[P_FFMIN], f_env), 2, ACT_READJUSTED
        code |= state << 3
    return code, ff, action


@_jit
def ff_option(p, fl, has_prev: bool, pcode: int, pff: float, x: float, nominal: bool, j: int) -> tuple:
    """The ``j``-th feedforward candidate ``(ff, state)`` of :func:`select` (``state`` -1: no more):
    ff_min, ff_max, the previous readjusted value, and a readjust policy's values in free motion
    and in contact; the impedance's feedforward without law (56)."""
    if not fl[F_FF]:
        return (p[P_FF], 0) if j == 0 else (0.0, -1)
    if j == 0:
        return p[P_FFMIN], 0
    if j == 1:
        return p[P_FFMAX], 1
    j -= 2
    if has_prev and (pcode >> 3) == 2:
        if j == 0:
            return pff, 2
        j -= 1
    if has_prev and not nominal and (fl[F_POLICY] == POLICY_PAPER or fl[F_POLICY] == POLICY_MIDPOINT) and j < 2:
        force = p[P_KE] * (x - p[P_XE]) if j == 1 else 0.0
        return readjusted_ff(fl[F_POLICY], p[P_FFMIN], force), 2
    return 0.0, -1


@_jit
def _encode(s: tuple) -> int:
    return 1 + (s[0] + 1) + 3 * (s[1] + 1) + 9 * (s[2] + 1) + 27 * (s[3] + 1) + 81 * (s[4] + 1)


@_jit
def _decode(c: int) -> tuple:
    c -= 1
    return c % 3 - 1, (c // 3) % 3 - 1, (c // 9) % 3 - 1, (c // 27) % 3 - 1, (c // 81) % 3 - 1


@_jit
def select(p, fl, has_prev: bool, pcode: int, pff: float, x: float, v: float, on: int, nominal: bool,
           forced: int, forced_value: int, b_origin: float, b_w: float) -> tuple:
    """The consistent mode after the state ``(x, v)`` reached in the mode ``(pcode, pff)``:
    ``(found, code, ff, action)``. The candidates come in the order of ``HybridAutomaton`` (free
    motion, min values first); the previous mode wins among several consistent ones."""
    xe = p[P_XE]
    c_lo, c_hi = 0, 1
    if (on & S_C) == 0 and x != xe:  # contact is then decided by x alone
        force = p[P_KE] * (x - xe) + p[P_BE] * v
        if fl[F_UNI] == 0:
            c_lo = c_hi = 1 if x > xe else 0
        elif (on & S_F) == 0 and force != 0.0:
            c_lo = c_hi = 1 if (x > xe and force > 0.0) else 0
    nm = 2 if fl[F_MASS] else 1
    nk = 2 if fl[F_STIFF] else 1
    # the signs do not depend on the mass except through the force and stiffness surfaces: those
    # of the first mass serve the others (one byte per feedforward candidate)
    use_memo = (on & S_F) == 0 and fl[F_STIFF] == 0
    found = False
    first_code, first_ff, first_act = 0, 0.0, -1
    for contact in range(c_lo, c_hi + 1):
        memo = 0
        for im in range(nm):
            for jf in range(5):
                ff, state = ff_option(p, fl, has_prev, pcode, pff, x, nominal, jf)
                if state < 0:
                    break
                for ik in range(nk):
                    if contact == 0 and ik == 1:
                        continue
                    code = contact | (2 * im) | (4 * ik) | (state << 3)
                    cached = (memo >> (8 * jf)) & 255 if use_memo else 0
                    if cached:
                        s = _decode(cached)
                    else:
                        s = signs(p, fl, code, ff, has_prev, pcode, pff, x, v, on, forced, forced_value,
                                  b_origin, b_w)
                        if use_memo:
                            memo |= _encode(s) << (8 * jf)
                    if has_prev:
                        ccode, cff, act = law(p, fl, True, pcode, pff, pcode, pff, s, x, nominal)
                    else:
                        ccode, cff, act = law(p, fl, False, 0, 0.0, code, ff, s, x, nominal)
                    if ccode == code and cff == ff:
                        if has_prev and code == pcode and ff == pff:
                            return True, code, ff, act
                        if not found:
                            found = True
                            first_code, first_ff, first_act = code, ff, act
    return found, first_code, first_ff, first_act


# -- verdicts --------------------------------------------------------------------------------------
@_jit
def feedforward_sliding_margin(ff_after: float, position: float, stiffness_d: float, env_force: float) -> float:
    """``M_d xddot(t_sw+)`` on ``xdot = 0``: ``ff_after - K_d x - f`` (general (63), (68))."""
    return ff_after - stiffness_d * position - env_force


@_jit
def predicts_velocity_surface_sliding(side_before: int, margin: float) -> bool:
    """Sliding on ``xdot = 0`` iff the acceleration after the switch pushes back to the side the
    state came from: (63) for ``side_before = +1``, (68) for -1."""
    return sign(margin) == side_before


@_jit
def predicts_acceleration_surface_sliding(total_stiffness: float, velocity: float, m_before: float,
                                          m_after: float) -> bool:
    """Eqs. (47)-(48): ``Sdot_2 ~ -(K_d + K_e) xdot / M_d`` before and after a mass switch."""
    before = sign(-total_stiffness * velocity / m_before)
    after = sign(-total_stiffness * velocity / m_after)
    return before != 0 and after == -before


@_jit
def switch_verdict(p, fl, bcode: int, bff: float, surface: int, x: float, v: float, side_before: int, on: int,
                   has_actual: bool, acode: int, aff: float, aact: int, b_origin: float, b_w: float) -> tuple:
    """Analytic prediction and Filippov verdict of the law's switch at ``(x, v)``:
    ``(predicted (-1 none, 0, 1), equation (-1 none), filippov, has_after, after code, after ff)``."""
    if has_actual and aact < 0:
        found, ncode, nff = True, acode, aff
    else:
        idx = 0 if surface == S_V else 1 if surface == S_A else 4
        flip = -1 if surface == S_S else 1
        found, ncode, nff, _ = select(p, fl, True, bcode, bff, x, v, on, True, idx, -side_before * flip,
                                      b_origin, b_w)
    fb = mode_flow(p, fl, bcode, bff)
    cx, cv, _, _ = guard(p, fl, bcode, bff, fb, surface)
    filippov = False
    predicted, equation = -1, -1
    if found:
        fa = mode_flow(p, fl, ncode, nff)
        filippov = sign_after(fa, cx, cv, 0.0, deviation(fa, x, b_origin, b_w), v) == side_before
        ka = mode_stiffness(p, fl, ncode)
        total = ka + (p[P_KE] if ncode & 1 else 0.0)
        if surface == S_V:
            # ff - K_d x - f without cancellation: -(K_d + K_e)(x - x_inf) when there is an equilibrium
            if fa[0] > 0.0:
                margin = -total * deviation(fa, x, b_origin, b_w)
            else:
                margin = feedforward_sliding_margin(nff, x, ka, p[P_KE] * (x - p[P_XE]) if ncode & 1 else 0.0)
            if nff != bff:
                equation = EQ_63 if side_before > 0 else EQ_68
            else:
                equation = EQ_46
            predicted = 1 if predicts_velocity_surface_sliding(side_before, margin) else 0
        elif surface == S_A:
            slides = predicts_acceleration_surface_sliding(total, v, mode_mass(p, fl, bcode), mode_mass(p, fl, ncode))
            predicted = 1 if slides else 0
            equation = EQ_4748
    return predicted, equation, filippov, found, ncode, nff


# -- the run ---------------------------------------------------------------------------------------
@_jit
def _force(p, contact: bool, x: float, v: float) -> float:
    return p[P_KE] * (x - p[P_XE]) + p[P_BE] * v if contact else 0.0


@_jit
def _push_event(ev, n: int, t: float, kind: int, surface: int, bcode: int, bff: float, acode: int, aff: float,
                x: float, v: float, force: float, direction: int, pred: int, eq: int, fil: int, act: int) -> int:
    if n >= ev.shape[0]:
        return n + 1
    r = ev[n]
    r[EV_T], r[EV_KIND], r[EV_SURF], r[EV_BCODE], r[EV_BFF] = t, kind, surface, bcode, bff
    r[EV_ACODE], r[EV_AFF], r[EV_X], r[EV_V], r[EV_F], r[EV_DIR] = acode, aff, x, v, force, direction
    r[EV_PRED], r[EV_EQ], r[EV_FIL], r[EV_ACT], r[EV_BOUND] = pred, eq, fil, act, NAN
    return n + 1


@_jit
def _push_segment(sg, n: int, t0: float, t1: float, x0: float, v0: float, w0: float, code: int, ff: float,
                  contact: bool) -> int:
    if n >= sg.shape[0]:
        return n + 1
    r = sg[n]
    r[SG_T0], r[SG_T1], r[SG_X0], r[SG_V0], r[SG_W0], r[SG_CODE], r[SG_FF] = t0, t1, x0, v0, w0, code, ff
    r[SG_CONTACT] = 1.0 if contact else 0.0
    return n + 1


@_jit
def _bit_index(surface: int) -> int:
    i = 0
    while (surface >> i) != 1:
        i += 1
    return i


@_jit
def start_sliding(p, fl, has_before: bool, bcode: int, bff: float, x: float, v: float, t: float, ev, ne: int,
                  sg, ns: int, out) -> tuple:
    """Start the Filippov sliding regime on ``xdot = 0`` at ``(t, x)`` (a rest point with the
    equivalent feedforward between the modes either side): its event and segment, the summary's
    sliding fields; ``(ne, ns, status)``."""
    fm, mcode, mff, _ = select(p, fl, has_before, bcode, bff, x, v, S_V, True, 0, -1, 0.0, x)
    fp, pcode, pff, _ = select(p, fl, has_before, bcode, bff, x, v, S_V, True, 0, 1, 0.0, x)
    if not (fm and fp):
        out[O_I0] = t
        return ne, ns, E_SLIDING
    contact = (pcode & 1) != 0
    force = p[P_KE] * (x - p[P_XE]) if contact else 0.0
    ff_eq = mode_stiffness(p, fl, pcode) * x + force
    ecode, eff = (bcode, bff) if has_before else (pcode, pff)
    ne = _push_event(ev, ne, t, KIND_SLIDING, S_V, ecode, eff, SLIDING, NAN, x, 0.0, force, 0, -1, -1, -1, -1)
    ns = _push_segment(sg, ns, t, p[P_T], x, 0.0, 0.0, SLIDING, NAN, contact)
    out[O_SLT], out[O_SLX], out[O_SLF] = t, x, force
    out[O_SLMC], out[O_SLMFF], out[O_SLPC], out[O_SLPFF] = mcode, mff, pcode, pff
    out[O_SLFFEQ], out[O_SLCON] = ff_eq, 1.0 if contact else 0.0
    return ne, ns, E_OK


@_jit
def handle_event(p, fl, bcode: int, bff: float, x: float, v: float, b_origin: float, b_w: float, t: float,
                 on: int, ev, ne: int, sg, ns: int, out) -> tuple:
    """Handle the event at ``(t, x, v)`` on the surfaces ``on``: select the next mode (policies and
    verdicts), append its event; a sliding regime when no mode is consistent on ``xdot = 0``.
    Returns ``(ne, ns, status, sliding, code, ff)``."""
    found, acode, aff, act = select(p, fl, True, bcode, bff, x, v, on, False, -1, 0, b_origin, b_w)
    if found and (acode & 1) != (bcode & 1):
        if on & S_C:
            surface = S_C
        elif on & S_F:
            surface = S_F
        else:
            surface = on & (-on)  # the lowest bit
        kind = KIND_CONTACT if acode & 1 else KIND_SEPARATION
        fa = mode_flow(p, fl, acode, aff)
        direction = 0
        if has_guard(p, fl, acode, surface):
            cx, cv, _, _ = guard(p, fl, acode, aff, fa, surface)
            direction = sign_after(fa, cx, cv, 0.0, deviation(fa, x, b_origin, b_w), v)
        ne = _push_event(ev, ne, t, kind, surface, bcode, bff, acode, aff, x, v, _force(p, (acode & 1) != 0, x, v),
                         direction, -1, -1, -1, -1)
        return ne, ns, E_OK, False, acode, aff
    fb = mode_flow(p, fl, bcode, bff)
    for surface in (S_V, S_A, S_S):
        if (on & surface) == 0:
            continue
        cx, cv, _, _ = guard(p, fl, bcode, bff, fb, surface)
        side = sign_before(fb, cx, cv, 0.0, deviation(fb, x, b_origin, b_w), v)
        if side == 0:
            continue
        pred, eq, fil, has_n, ncode, nff = switch_verdict(p, fl, bcode, bff, surface, x, v, side, on, found, acode,
                                                          aff, act, b_origin, b_w)
        law_switches = has_n and not (ncode == bcode and nff == bff)
        if (not found) or law_switches or not (acode == bcode and aff == bff):
            if found:
                scode, sff = acode, aff
            elif has_n:
                scode, sff = ncode, nff
            else:
                scode, sff = bcode, bff
            ne = _push_event(ev, ne, t, KIND_SWITCH, surface, bcode, bff, scode, sff, x, v,
                             _force(p, (bcode & 1) != 0, x, v), -side, pred, eq, 1 if fil else 0, act)
            break
    if found:
        return ne, ns, E_OK, False, acode, aff
    if (on & S_V) == 0:
        out[O_I0], out[O_I1], out[O_I2], out[O_I3] = t, on, bcode, bff
        return ne, ns, E_NO_MODE, False, bcode, bff
    ne, ns, status = start_sliding(p, fl, True, bcode, bff, x, 0.0, t, ev, ne, sg, ns, out)
    return ne, ns, status, True, bcode, bff


@_jit
def _reach_ok(p, fl, sg, lo: int, ns: int) -> bool:
    """Every non-homogeneous guard of every segment from ``lo`` on is out of reach (energy bound)."""
    for i in range(lo, ns):
        code = int(sg[i, SG_CODE])
        if code == SLIDING:
            return False
        ff = sg[i, SG_FF]
        f = mode_flow(p, fl, code, ff)
        if f[6] == 0.0 or f[1] < 0.0:
            return False
        w0, v0 = sg[i, SG_W0], sg[i, SG_V0]
        e2 = v0 * v0 + f[0] * w0 * w0
        for surface in (S_C, S_F, S_S):
            if not has_guard(p, fl, code, surface):
                continue
            cx, cv, d, homogeneous = guard(p, fl, code, ff, f, surface)
            reach = abs(cx) * math.sqrt(e2 / f[0]) + abs(cv) * math.sqrt(e2)
            if not reach < abs(offset_in(f, cx, d, homogeneous)) * (1.0 - 1e-9):
                return False
    return True


@_jit
def fast_forward(p, fl, ev, ne: int, sg, ns: int, es: int, ss: int, ws: float, vs: float, w: float, v: float,
                 lo_s: float, lo_e: float, max_events: int, out) -> tuple:
    """Complete the run by repeating the cycle since the event ``es`` / segment ``ss`` scaled by
    ``lambda`` (:mod:`hybrid.cycles`); ``(done, ne, ns, status)``.

    ``lo_s`` and ``lo_e`` are the low parts of the compensated clock (:func:`run_into`) at the start
    and at the end of the cycle: the period ``P = (t_e - t_s) + (lo_e - lo_s)`` is the sum of the
    cycle's roots, not a difference of rounded clock values (whose rounding, ``ulp(t_e)``, would
    be multiplied by the number of cycles skipped).

    The event-time bound of the ``j``-th event of the ``n``-th repetition, at ``t = T_j + shift``
    (``shift = fl(n P)``), is that of its model ``T_j`` in the first cycle plus what the repetition
    adds (``EPS`` the machine epsilon)::

        B = B_j + 4 EPS shift + EPS (n P + 0.5 shift + 0.5 t)

    ``4 EPS shift`` is the error of the ``n`` periods themselves: each period is the cycle's roots
    summed, so it carries the same per-unit-time error as any stepped run (the ``4 EPS t`` term of
    the stepped bound), now ``n`` times (it grows with the cycles skipped, it is never copied);
    ``EPS n P`` bounds the rounding of ``P`` (two subtractions and a sum, at most ``ulp(P)``)
    multiplied by ``n``; ``0.5 EPS shift`` and ``0.5 EPS t`` the rounding of ``n P`` and of the
    sum ``T_j + shift``. The local term of ``B_j`` (the rounding of the guard over its slope) is
    invariant under the scaling ``z -> lambda^n z`` and is kept as is."""
    if fl[F_FF] or fl[F_STIFF]:
        return False, ne, ns, E_OK
    m = ns - ss
    if m <= 0 or ne - (es + 1) != m:
        return False, ne, ns, E_OK
    origin = NAN
    for i in range(ss, ns):
        code = int(sg[i, SG_CODE])
        if code == SLIDING:
            continue
        o = mode_flow(p, fl, code, sg[i, SG_FF])[5]
        if math.isnan(origin):
            origin = o
        elif o != origin:
            return False, ne, ns, E_OK
    if math.isnan(origin) or int(sg[ss, SG_CODE]) == SLIDING:
        return False, ne, ns, E_OK
    for i in range(es + 1, ne):
        s = int(ev[i, EV_SURF])
        if s != S_V and s != S_A:
            return False, ne, ns, E_OK
    f0 = mode_flow(p, fl, int(sg[ss, SG_CODE]), sg[ss, SG_FF])
    sw = math.sqrt(f0[0])
    a1, a2, b1, b2 = sw * ws, vs, sw * w, v
    norm2 = a1 * a1 + a2 * a2
    if norm2 == 0.0:
        return False, ne, ns, E_OK
    lam = (a1 * b1 + a2 * b2) / norm2
    if abs(a1 * b2 - a2 * b1) > 1e-13 * norm2 or not abs(lam) <= 1.0 or lam == 0.0:
        return False, ne, ns, E_OK
    if not _reach_ok(p, fl, sg, ss, ns):
        return False, ne, ns, E_OK
    for j in range(m):
        if ev[es + 1 + j, EV_T] != sg[ss + j, SG_T1]:
            return False, ne, ns, E_OK  # a crossing without an event record inside the cycle
    t_s, t_e = sg[ss, SG_T0], sg[ns - 1, SG_T1]
    period = t_e - t_s
    if not period > 0.0:
        return False, ne, ns, E_OK
    period = period + (lo_e - lo_s)
    T = p[P_T]
    ke, be, xe = p[P_KE], p[P_BE], p[P_XE]
    n = 1
    while True:
        scale, shift = math.pow(lam, float(n)), n * period  # libm pow in both compiled and interpreted runs
        flip = scale < 0.0
        for j in range(m):
            si, ei = ss + j, es + 1 + j
            t_start, t_end = sg[si, SG_T0] + shift, sg[si, SG_T1] + shift
            if t_start >= T:
                return True, ne, ns, E_OK
            w0 = sg[si, SG_W0]
            ns = _push_segment(sg, ns, t_start, min(t_end, T), origin + scale * w0, scale * sg[si, SG_V0],
                               scale * w0, int(sg[si, SG_CODE]), sg[si, SG_FF], sg[si, SG_CONTACT] != 0.0)
            if ns > sg.shape[0]:
                return True, ne, ns, E_CAPACITY
            if t_end > T:
                return True, ne, ns, E_OK
            nxt = ss + j + 1 if j + 1 < m else ss
            extra = 1.0 if j + 1 < m else lam
            we, ve = extra * sg[nxt, SG_W0], extra * sg[nxt, SG_V0]
            pos, vel = origin + scale * we, scale * ve
            contact = (int(ev[ei, EV_BCODE]) & 1) != 0
            force = ke * (pos - xe) + be * vel if contact else 0.0
            d = ev[ei, EV_DIR]
            if ne >= ev.shape[0]:
                return True, ne + 1, ns, E_CAPACITY
            r = ev[ne]
            r[:] = ev[ei]
            r[EV_T], r[EV_X], r[EV_V], r[EV_F], r[EV_DIR] = t_end, pos, vel, force, -d if flip else d
            r[EV_BOUND] = ev[ei, EV_BOUND] + 4.0 * EPS * shift + EPS * (n * period + 0.5 * shift + 0.5 * t_end)
            ne += 1
            if ne > max_events:
                out[O_I0], out[O_I1], out[O_I2] = ev[ei, EV_SURF], t_end, period
                return True, ne, ns, E_FF_LIMIT
            if t_end >= T:
                return True, ne, ns, E_OK
        n += 1


@_jit
def check_magnitudes(p, fl, out) -> int:
    """Every term of the dynamics at the start representable with room to spare, and the fastest
    oscillation resolvable at the end time (``hybrid.simulate.check_magnitudes`` words the errors)."""
    x, v = p[P_X0], p[P_V0]
    # the masses and stiffnesses the run uses: a law's replace the impedance's
    m_lo = p[P_MMIN] if fl[F_MASS] else p[P_M]
    k_d = p[P_KMAX] if fl[F_STIFF] else p[P_K]
    terms = (p[P_KE] * abs(x - p[P_XE]), k_d * abs(x), (p[P_B] + p[P_BE]) * abs(v), abs(p[P_FF]), abs(x),
             abs(v), p[P_KE] * abs(p[P_XE]))
    force = 0.0
    worst = 0
    for i in range(7):
        force += terms[i]
        if terms[i] > terms[worst]:
            worst = i
    acc = force / m_lo
    ok = math.isfinite(acc) and force <= MAX_MAGNITUDE and acc <= MAX_MAGNITUDE
    for i in range(7):
        ok = ok and terms[i] <= MAX_MAGNITUDE
    if not ok:
        out[O_I0], out[O_I1], out[O_I2] = worst, terms[worst], acc
        return E_MAGNITUDE
    w_max = math.sqrt((k_d + p[P_KE]) / m_lo)
    resolution = 64.0 * EPS * p[P_T]
    if w_max > 0.0 and not PI / w_max > resolution:
        out[O_I0], out[O_I1], out[O_I2] = w_max, resolution, 1.0 if k_d > p[P_KE] else 0.0  # which dominates
        return E_FREQUENCY
    return E_OK


@_jit
def run_one(p, fl, max_events: int, fast: bool, ev, sg, out) -> int:
    """Simulate one scenario exactly, event by event (the algorithm of :func:`hybrid.simulate`).

    Fills ``ev`` (events), ``sg`` (segments) and ``out`` (the summary: counts, status, error
    numbers, start mode, final state, sliding) and returns the status; :data:`E_CAPACITY` when
    ``ev`` or ``sg`` is too short (run again with longer ones).
    """
    return run_into(p, fl, max_events, fast, ev, sg, out, np.empty((64, 3)), np.empty((64, 5)))


@_jit
def run_into(p, fl, max_events: int, fast: bool, ev, sg, out, cyc_key, cyc_val) -> int:
    """:func:`run_one` with the scratch tables of the cycle detection given (``64 x 3`` keys,
    ``64 x 5`` values: a batch allocates them once per block).

    The clock is a compensated sum (``t + t_lo`` is the sum of the roots found, exact to about
    ``EPS^2 t``; ``t`` is reported): its rounding does not accumulate over the events.

    Each event gets an a-posteriori bound on the error of its time::

        B = 4 EPS t + sum over the guards that fire of (16 EPS terms / |h'| + 2 pi EPS / omega)

    The sum is local: the rounding of the guard ``h`` at the root (``terms``, the sum of the
    magnitudes of its terms at the start and at the end of the segment) over its slope --
    infinite when grazing (``h' = 0``) --, and for a homogeneous guard of an oscillating flow
    the rounding of its closed-form zero ``(base + k pi) / omega`` (``base`` is an angle of size
    ``pi``: an absolute error of a few ``EPS pi / omega`` however early the zero; 0 for the other
    guards, found by Brent's method to a relative ``RTOL``). The first term is the error carried
    from the earlier events: every root ``r_i`` is found to a few ``EPS r_i`` (closed-form zeros, or Brent's method to
    ``RTOL = 4 EPS``), the phase of the state at each event is off by its rounding (a few
    ``EPS / omega``, less than ``EPS`` times the time to the next zero), and the sum of the
    roots is kept exactly (the compensated clock) and rounded once (``0.5 EPS t``): summed over the
    events these give ``c EPS t`` with ``c`` below 4. :func:`fast_forward` extends the bound to
    the events it writes. Tested against a 40-digit reference on every mass-law example and on
    drawn cases, with and without the fast-forward (``tests/test_reference_mpmath.py``)."""
    out[:] = NAN
    ne = ns = 0
    status = check_magnitudes(p, fl, out)
    if status != E_OK:
        return _close(p, fl, ev, sg, ne, ns, status, out)
    T = p[P_T]
    t, x, v = 0.0, p[P_X0], p[P_V0]
    on = 0
    found, code, ff, _ = select(p, fl, False, 0, 0.0, x, v, on, False, -1, 0, 0.0, x)
    if not found:  # caught on xdot = 0 from the start
        out[O_SCODE], out[O_SFF] = SLIDING, NAN
        ne, ns, status = start_sliding(p, fl, False, 0, 0.0, x, v, 0.0, ev, ne, sg, ns, out)
        return _close(p, fl, ev, sg, ne, ns, status, out)
    out[O_SCODE], out[O_SFF] = code, ff
    f = mode_flow(p, fl, code, ff)
    origin = f[5]
    w = x - origin
    x_scale = abs(x)
    ncyc = 0
    t_lo = 0.0  # the low part of the compensated clock
    while True:
        best = T - t
        hits = 0
        for surface in (S_V, S_A, S_C, S_F, S_S):
            if not has_guard(p, fl, code, surface):
                continue
            cx, cv, d, homogeneous = guard(p, fl, code, ff, f, surface)
            on_s = (on & surface) != 0 or is_zero_at(cx, cv, d, x, v)
            r, st = first_root(f, cx, cv, offset_in(f, cx, d, homogeneous), w, v, best, homogeneous, on_s)
            if st != E_OK:
                out[O_I0], out[O_I1] = r, t
                return _close(p, fl, ev, sg, ne, ns, st, out)
            if math.isnan(r):
                continue
            if r < best - 4.0 * EPS * (t + best):
                best, hits = r, surface
            elif r <= best + 4.0 * EPS * (t + best):
                hits |= surface
        t_end, t_end_lo = T, 0.0
        if hits:  # t + best, compensated (TwoSum, then the low part renormalised)
            s = t + best
            bp = s - t
            lo = t_lo + ((t - (s - bp)) + (best - bp))
            t_end = s + lo
            t_end_lo = lo - (t_end - s)
        seg_x0, seg_w0, seg_v0 = x, w, v
        ns = _push_segment(sg, ns, t, t_end, x, v, w, code, ff, (code & 1) != 0)
        w, v = advance(f, w, v, best)
        x = origin + w
        if not (math.isfinite(x) and math.isfinite(v)):
            out[O_I0], out[O_I1], out[O_I2] = t_end, code, ff
            return _close(p, fl, ev, sg, ne, ns, E_NONFINITE, out)
        if not hits:
            break
        t, t_lo = t_end, t_end_lo
        # a-posteriori bound on the root: the rounding of h over its slope; infinite when grazing
        x_scale = max(x_scale, abs(x), abs(seg_x0), abs(origin))
        bound = 4.0 * EPS * t_end
        for surface in (S_V, S_A, S_C, S_F, S_S):
            if not has_guard(p, fl, code, surface):
                continue
            cx, cv, d, homogeneous = guard(p, fl, code, ff, f, surface)
            if (hits & surface) == 0 and not is_zero_at(cx, cv, d, x, v):
                continue
            d_rel = offset_in(f, cx, d, homogeneous)
            slope = abs(derivatives(f, cx, cv, w, v)[0])
            terms = max(abs(cx * w) + abs(cv * v), abs(cx * seg_w0) + abs(cv * seg_v0)) + abs(d_rel)
            if not homogeneous:
                terms += abs(cx) * x_scale
            bound += 16.0 * EPS * terms / slope if slope > 0.0 else INF
            if homogeneous and f[4] < 0.0:  # the closed-form zero (base + k pi) / omega: base ~ pi, rounded
                bound += 2.0 * PI * EPS / math.sqrt(-f[4])
        on = hits
        if on & S_V:
            v = 0.0
        if on & S_C:
            x = p[P_XE]
            w = p[P_XE] - origin
        n_before = ne
        ne, ns, status, sliding, ncode, nff = handle_event(p, fl, code, ff, x, v, origin, w, t, on, ev, ne, sg,
                                                           ns, out)
        for i in range(n_before, min(ne, ev.shape[0])):
            ev[i, EV_BOUND] = bound
        if status != E_OK or sliding:
            return _close(p, fl, ev, sg, ne, ns, status, out)
        if ne > ev.shape[0] or ns > sg.shape[0]:
            return _close(p, fl, ev, sg, ne, ns, E_CAPACITY, out)
        if fast and ne > n_before and (on & (on - 1)) == 0 and (ncode & 1):
            fn = mode_flow(p, fl, ncode, nff)
            w_new = w if fn[5] == origin else (origin - fn[5]) + w
            q = -1
            for i in range(ncyc):
                if cyc_key[i, 0] == ncode and cyc_key[i, 1] == nff and cyc_key[i, 2] == on:
                    q = i
                    break
            if q >= 0:
                done, ne, ns, st = fast_forward(p, fl, ev, ne, sg, ns, int(cyc_val[q, 0]), int(cyc_val[q, 1]),
                                                cyc_val[q, 2], cyc_val[q, 3], w_new, v, cyc_val[q, 4], t_lo,
                                                max_events, out)
                if done:
                    return _close(p, fl, ev, sg, ne, ns, st, out)
            else:
                if ncyc == 64:
                    q = 63
                else:
                    q = ncyc
                    ncyc += 1
                cyc_key[q, 0], cyc_key[q, 1], cyc_key[q, 2] = ncode, nff, on
            cyc_val[q, 0], cyc_val[q, 1], cyc_val[q, 2], cyc_val[q, 3], cyc_val[q, 4] = ne - 1, ns, w_new, v, t_lo
        if ne > max_events:
            out[O_I0] = t
            return _close(p, fl, ev, sg, ne, ns, E_LIMIT, out)
        if not (ncode == code and nff == ff):
            code, ff = ncode, nff
            f = mode_flow(p, fl, code, ff)
            if f[5] != origin:
                w = (origin - f[5]) + w
                origin = f[5]
        if t >= T:
            break
    return _close(p, fl, ev, sg, ne, ns, E_OK, out)


@_jit
def _close(p, fl, ev, sg, ne: int, ns: int, status: int, out) -> int:
    """The summary of a run: counts, status, final state (the end of the last segment)."""
    if ne > ev.shape[0] or ns > sg.shape[0]:
        status = E_CAPACITY
    out[O_NEV], out[O_NSG], out[O_STATUS] = ne, ns, status
    if status != E_OK or ns == 0:
        return status
    last = sg[ns - 1]
    code = int(last[SG_CODE])
    if code == SLIDING:
        x, v = last[SG_X0], 0.0
    else:
        f = mode_flow(p, fl, code, last[SG_FF])
        w, v = advance(f, last[SG_W0], last[SG_V0], last[SG_T1] - last[SG_T0])
        x = f[5] + w
    out[O_XT], out[O_VT], out[O_FT] = x, v, _force(p, last[SG_CONTACT] != 0.0, x, v)
    return status


# -- peaks and settling ----------------------------------------------------------------------------
PK_T0, PK_T1, PK_X0, PK_W0, PK_V0, PK_FLOW, PK_CONTACT = 0, 1, 2, 3, 4, 5, 12
NPK = 13  # the columns of a peak table: times, start state, the flow tuple (NaN: sliding), contact


@_jit
def segment_peaks(table, ke: float, be: float, xe: float, pk_t, pk_f) -> int:
    """The local maxima of the contact force ``K_e (x - x_e) + B_e xdot`` over the segments of
    ``table`` (rows: ``PK_*`` columns; any engine's segments), in time order: the closed-form
    critical points with the second-derivative test, and the joints where the slope turns from
    rising to falling. The one peak finder. Writes up to ``pk_t.size`` peaks; returns how many."""
    n = 0
    has_prev = False
    prev_slope = 0.0
    for i in range(table.shape[0]):
        row = table[i]
        if math.isnan(row[PK_FLOW]) or row[PK_CONTACT] == 0.0:
            has_prev = False
            continue
        f = (row[5], row[6], row[7], row[8], row[9], row[10], row[11])
        w0, v0, length = row[PK_W0], row[PK_V0], row[PK_T1] - row[PK_T0]
        start_slope = derivatives(f, ke, be, w0, v0)[0]
        if has_prev and prev_slope > 0.0 > start_slope:
            if n < pk_t.size:
                pk_t[n], pk_f[n] = row[PK_T0], ke * (row[PK_X0] - xe) + be * v0
            n += 1
            if n >= pk_t.size == 1:
                return n
        state = crit_start(f, ke, be, w0, v0, length)
        last = -INF
        while True:
            tc, state, bad = crit_next(state, length, last)
            if math.isnan(tc) or bad:
                break
            last = tc
            w, v = advance(f, w0, v0, tc)
            if derivatives(f, ke, be, w, v)[1] < 0.0:
                if n < pk_t.size:
                    pk_t[n], pk_f[n] = row[PK_T0] + tc, ke * (f[5] + w - xe) + be * v
                n += 1
                if n >= pk_t.size == 1:
                    return n
        we, ve = advance(f, w0, v0, length)
        prev_slope = derivatives(f, ke, be, we, ve)[0]
        has_prev = True
    return n


@_jit
def peak_table(p, fl, sg, ns: int):
    """The peak table (``PK_*`` columns) of a run's segments."""
    table = np.empty((ns, NPK))
    fill_peak_table(p, fl, sg, ns, table)
    return table


@_jit
def fill_peak_table(p, fl, sg, ns: int, table) -> None:
    """Write the peak table of a run's segments into the first ``ns`` rows of ``table``."""
    for i in range(ns):
        code = int(sg[i, SG_CODE])
        row = table[i]
        row[PK_T0], row[PK_T1], row[PK_X0], row[PK_W0], row[PK_V0] = (sg[i, SG_T0], sg[i, SG_T1], sg[i, SG_X0],
                                                                      sg[i, SG_W0], sg[i, SG_V0])
        row[PK_CONTACT] = sg[i, SG_CONTACT]
        if code == SLIDING:
            row[PK_FLOW:PK_CONTACT] = NAN
        else:
            f = mode_flow(p, fl, code, sg[i, SG_FF])
            for j in range(7):
                row[PK_FLOW + j] = f[j]


@_jit
def run_peaks(p, fl, sg, ns: int, pk_t, pk_f) -> int:
    """:func:`segment_peaks` of a run of the exact engine (a one-element ``pk_t``: the first only)."""
    return segment_peaks(peak_table(p, fl, sg, ns), p[P_KE], p[P_BE], p[P_XE], pk_t, pk_f)


@_jit
def table_settling_time(table, ke: float, be: float, xe: float, f_end: float, band: float) -> float:
    """The exact settling time over the segments of a peak table (``PK_*`` columns; any engine's
    segments): the last time ``|f - f(T)| > band |f(T)|`` for the contact force ``f`` (0 out of
    contact), 0 if never, NaN if ``f(T)`` is 0 or not finite. The one definition.

    Walks the segments backwards: a segment whose end is outside the band ends the search at its
    end; inside a contact segment the monotone pieces between the closed-form critical points are
    walked backwards, and the first piece that starts outside holds the crossing of the band's
    edge, a root refined by :func:`brent`.
    """
    return settling_walk(table, ke, be, xe, f_end, band, np.empty(16))


@_jit
def settling_walk(table, ke: float, be: float, xe: float, f_end: float, band: float, crit) -> float:
    """:func:`table_settling_time` with the scratch array of the critical points given (any size;
    grown when short: a batch allocates it once per block)."""
    if not math.isfinite(f_end) or f_end == 0.0:
        return NAN
    width = band * abs(f_end)
    for i in range(table.shape[0] - 1, -1, -1):
        row = table[i]
        t0, t1 = row[PK_T0], row[PK_T1]
        contact = row[PK_CONTACT] != 0.0
        if math.isnan(row[PK_FLOW]) or not contact:  # a rest point (sliding) or free motion: constant
            fc = ke * (row[PK_X0] - xe) if contact else 0.0
            if abs(fc - f_end) > width:
                return t1
            continue
        f = (row[5], row[6], row[7], row[8], row[9], row[10], row[11])
        w0, v0, length = row[PK_W0], row[PK_V0], t1 - t0
        d = ke * (f[5] - xe)  # force = ke w + be v + d
        if abs(d - f_end) + energy_reach(f, ke, be, w0, v0) * (1.0 + 1e-12) <= width * (1.0 - 1e-12):
            continue  # the whole segment stays in the band (no transcendental call needed)
        we, ve = advance(f, w0, v0, length)
        if abs(ke * we + be * ve + d - f_end) > width:
            return t1
        nc = 0
        state = crit_start(f, ke, be, w0, v0, length)
        last = -INF
        while True:
            tc, state, bad = crit_next(state, length, last)
            if math.isnan(tc) or bad:
                break
            last = tc
            if nc == crit.size:
                grown = np.empty(2 * crit.size)
                grown[:nc] = crit[:nc]
                crit = grown
            crit[nc] = tc
            nc += 1
        b = length
        for j in range(nc, -1, -1):
            a = crit[j - 1] if j > 0 else 0.0
            wa, va = advance(f, w0, v0, a)
            fa = ke * wa + be * va + d
            if abs(fa - f_end) > width:
                level = f_end + (width if fa > f_end else -width)
                if _h(f, b, ke, be, d - level, w0, v0) == 0.0:
                    return t0 + b
                root, _ = brent(f, ke, be, d - level, w0, v0, a, b, max(1e-300, 1e-6 * EPS * b), RTOL, 400)
                return t0 + root
            b = a
    return 0.0


@_jit
def settling_time(p, fl, sg, ns: int, f_end: float, band: float) -> float:
    """:func:`table_settling_time` of a run of the exact engine."""
    return table_settling_time(peak_table(p, fl, sg, ns), p[P_KE], p[P_BE], p[P_XE], f_end, band)


# -- many rows -------------------------------------------------------------------------------------
@_jit(parallel=True)
def run_rows(P, F, max_events: int, fast: bool, cap_events: int, cap_segments: int, band: float, record: bool,
             EV, SG, OUT) -> None:
    """:func:`run_one` on every row of ``P`` / ``F`` in parallel, with the first force peak and (with
    ``band > 0``) the settling time in the summary ``OUT``; with ``record`` the events and segments
    go to ``EV[i]`` / ``SG[i]`` (a run that does not fit them has the status :data:`E_CAPACITY`).

    The rows are cut into blocks, one scratch space per block (a ``prange`` over the blocks)."""
    n = P.shape[0]
    blocks = min(n, 64)
    for b in prange(blocks):
        ev_scratch = np.empty((cap_events, NEV))
        sg_scratch = np.empty((cap_segments, NSG))
        table = np.empty((cap_segments, NPK))
        pk_t = np.empty(1)
        pk_f = np.empty(1)
        # the row's parameters and summary copied into the block's own arrays (no view of the shared
        # tables per row), and the block's own scratch for the cycle table and the critical points
        cyc_key = np.empty((64, 3))
        cyc_val = np.empty((64, 5))
        crit = np.empty(16)
        p = np.empty(P.shape[1])
        fl = np.empty(F.shape[1], dtype=F.dtype)
        out = np.empty(OUT.shape[1])
        for i in range(b * n // blocks, (b + 1) * n // blocks):
            for j in range(p.size):
                p[j] = P[i, j]
            for j in range(fl.size):
                fl[j] = F[i, j]
            ev = EV[i] if record else ev_scratch
            sg = SG[i] if record else sg_scratch
            status = run_into(p, fl, max_events, fast, ev, sg, out, cyc_key, cyc_val)
            if status == E_OK:
                ns = int(out[O_NSG])
                if ns > table.shape[0]:
                    table = np.empty((ns, NPK))
                fill_peak_table(p, fl, sg, ns, table)
                rows = table[:ns]
                if segment_peaks(rows, p[P_KE], p[P_BE], p[P_XE], pk_t, pk_f) > 0:
                    out[O_PKT], out[O_PKF] = pk_t[0], pk_f[0]
                if band > 0.0:
                    out[O_SETTLE] = settling_walk(rows, p[P_KE], p[P_BE], p[P_XE], out[O_FT], band, crit)
            for j in range(out.size):
                OUT[i, j] = out[j]
