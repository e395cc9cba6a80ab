"""The compiled stepper of the sampled-data loop (:mod:`hybrid.sampled`).

One kernel, :func:`run_block`, advances the loop sample by sample; :func:`hybrid.simulate_sampled`
calls it once for one noise stream and :func:`hybrid.noise_monte_carlo` calls it for every seed
(:func:`run_seeds`, a ``numba.prange`` over the seeds), so both give the same numbers by
construction. Every function is ``numba.njit(cache=True, error_model="numpy")``: compiled on
first use (tens of seconds for the whole module in a fresh environment), then loaded from the
on-disk cache (``__pycache__``, or ``NUMBA_CACHE_DIR``); a division by zero gives inf or NaN,
as in C, instead of raising.

Sections
--------
1. *Flow helpers*: the 2x2 affine flow of one interval (eq. 15 in contact, ``k = K_e/m_r``,
   ``beta = B_e/m_r``, ``u = tau_k/m_r``; free motion ``k = beta = 0``) in the closed form of
   :mod:`hybrid.flows` (``exp(A t) = exp(sigma t) [C I + S (A - sigma I)]``, deviation
   coordinates ``w = y - origin``), the zeros of homogeneous solutions, the first sign change
   of a guard (critical points + Brent's method) and the local maxima of a guard. They are the
   scalar counterparts of :class:`~hybrid.flows.AffineFlow` and
   :func:`~hybrid.flows.homogeneous_zeros` (same formulas, same branches; only a far
   equilibrium's augmented exponential is a Taylor scaling and squaring here, scipy's Pade
   there) and the only flow code of the sampled path. A flow is passed as the scalars ``(k, beta, u, relative)`` plus
   its ``origin``.
2. *Contact rules*: the surfaces a state is on and the contact just after an instant.
3. *The stepper*: the controller at the sample (eqs. 12, 14, 15 with mass law (39) and
   feedforward law (56), the noise draw added to the measured acceleration), the closed-form
   interval and the exact contact changes inside it.
4. *Peaks and dense output* of a finished run.

Errors are not raised inside the kernels: they return a status code (``STATUS_*``) and the
Python callers raise the library's exceptions.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from . import kernel as K
from .jit import jit as _jit

__all__ = [
    "FAR_EQUILIBRIUM", "MAX_SUBPIECES", "ON_CONTACT", "ON_FORCE",
    "STATUS_OK", "STATUS_EVENT_LIMIT", "STATUS_ZENO", "STATUS_RESOLUTION", "STATUS_NO_CONVERGENCE",
    "STATUS_LEFT_CONTACT", "STATUS_STARTS_FREE", "STATUS_BUFFERS_FULL", "MODE_SIMULATE", "MODE_MONTE_CARLO",
    "N_PARAMS", "N_STATE", "N_FIELDS", "N_MC_FIELDS", "N_CHANGE", "N_PIECE",
    "flow_of", "ecs", "advance", "accel", "derivatives", "first_root", "peak_table",
    "on_surfaces", "contact_after", "init_state", "run_block", "run_seeds", "n_threads", "parallel_chunksize",
    "dense",
]

_ZERO_TOL = K.ZTOL  # as Guard.is_zero_at
MAX_SUBPIECES = 1000  # contact changes within one sample interval before giving up
FAR_EQUILIBRIUM = K.FAR_EQUILIBRIUM  # as hybrid.flows: beyond |x_p| = 1e6 m the absolute coordinates are used

# the surfaces a state is on, as bits
ON_CONTACT = 1  # x = x_e (Surface.CONTACT)
ON_FORCE = 2  # K_e (x - x_e) + B_e xdot = 0 (Surface.FORCE)

STATUS_OK = 0
STATUS_EVENT_LIMIT = 1  # more contact changes than max_events
STATUS_ZENO = 2  # more than MAX_SUBPIECES contact changes within one interval
STATUS_RESOLUTION = 3  # an oscillation faster than double precision can resolve
STATUS_NO_CONVERGENCE = 4  # Brent's method did not converge
STATUS_LEFT_CONTACT = 5  # Monte Carlo mode: the run left contact
STATUS_STARTS_FREE = 6  # Monte Carlo mode: the run starts in free motion
STATUS_BUFFERS_FULL = 7  # simulate mode: grow the records ch, pc and resume at st[S_INFO_K]

MODE_SIMULATE = 0  # record the contact changes and the pieces, stop at max_events
MODE_MONTE_CARLO = 1  # stop at the first contact change (runs that stay in contact)

# -- the constants of a scenario: p[P_*] --------------------------------------------------------
P_KE, P_BE, P_XE, P_MR, P_BD, P_KD = 0, 1, 2, 3, 4, 5
P_M_LO, P_M_HI, P_FF_LO, P_FF_HI = 6, 7, 8, 9
P_RATE, P_TS, P_LAST, P_LAST_FULL, P_N = 10, 11, 12, 13, 14
P_UNILATERAL, P_MASS_LAW, P_FF_LAW, P_ONE_ZERO = 15, 16, 17, 18
N_PARAMS = 19

# -- the state carried from block to block: st[S_*] ----------------------------------------------
S_Y, S_V, S_TAU, S_M, S_FF, S_CONTACT, S_ON = 0, 1, 2, 3, 4, 5, 6
S_STATUS, S_INFO_T, S_INFO_K, S_INFO_X = 7, 8, 9, 10  # the status and what the error message needs
N_STATE = 11

# -- the recorded fields: rec[R_*, row] (the Monte Carlo records the first N_MC_FIELDS) ----------
R_Y, R_V, R_F, R_M, R_FF, R_A, R_AM, R_U, R_TAU, R_CONTACT = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9
N_MC_FIELDS = 5
N_FIELDS = 10

# -- the records of contact changes (ch[i, C_*]) and of extra pieces (pc[i, Q_*]) ------------------
C_T, C_K, C_BEFORE, C_AFTER, C_SURFACE, C_Y, C_V = 0, 1, 2, 3, 4, 5, 6  # C_SURFACE: ON_CONTACT or ON_FORCE
N_CHANGE = 7
Q_T, Q_Y, Q_V, Q_TAU, Q_CONTACT, Q_K = 0, 1, 2, 3, 4, 5
N_PIECE = 6


# =================================================================================================
# 1. Flow helpers: ``xddot = u - k x - beta xdot`` of one interval, in closed form -- adapters of the
#    engine's kernels (hybrid.kernel), the one implementation of the flows, roots and signs
# =================================================================================================
@_jit
def _flow(k: float, beta: float, u: float, relative: bool) -> tuple:
    """The engine's flow tuple (:func:`hybrid.kernel.make_flow`) of ``(k, beta, u, relative)``; its
    origin is not used by the closed forms of deviations."""
    return (k, beta, u, -0.5 * beta, 0.25 * beta * beta - k, 0.0, 1.0 if relative else 0.0)


@_jit
def flow_of(contact: bool, ke: float, be: float, mr: float, tau: float) -> tuple[float, float, float, float, bool]:
    """The flow of one interval under the held actuator force ``tau`` (eq. 15), positions about the
    surface: ``(k, beta, u, origin, relative)``, in contact ``k = K_e/m_r``, ``beta = B_e/m_r``,
    ``u = tau/m_r`` and the equilibrium ``tau/K_e`` as origin (:func:`hybrid.kernel.make_flow`
    decides when it is near enough to carry deviations); in free motion ``k = beta = 0``."""
    if contact:
        k, beta, u = ke / mr, be / mr, tau / mr
        f = K.make_flow(k, beta, u, tau / ke if ke > 0.0 else 0.0, ke > 0.0)
        return k, beta, u, f[5], f[6] != 0.0
    return 0.0, 0.0, tau / mr, 0.0, False


@_jit
def ecs(k: float, beta: float, t: float) -> tuple[float, float]:
    """``exp(sigma t) C(t)`` and ``exp(sigma t) S(t)`` (:func:`hybrid.kernel.ecs`)."""
    return K.ecs(_flow(k, beta, 0.0, True), t)


@_jit
def advance(k: float, beta: float, u: float, relative: bool, w0: float, v0: float, t: float) -> tuple[float, float]:
    """``(w(t), v(t))`` from ``(w0, v0)`` (:func:`hybrid.kernel.advance`)."""
    return K.advance(_flow(k, beta, u, relative), w0, v0, t)


@_jit
def accel(k: float, beta: float, u: float, relative: bool, w: float, v: float) -> float:
    """``xddot`` at deviation ``w`` (:func:`hybrid.kernel.accel`)."""
    return K.accel(_flow(k, beta, u, relative), w, v)


@_jit
def derivatives(k: float, beta: float, u: float, relative: bool, cx: float, cv: float, w: float,
                v: float) -> tuple[float, float, float]:
    """The first three time derivatives of ``cx x + cv v`` (:func:`hybrid.kernel.derivatives`)."""
    return K.derivatives(_flow(k, beta, u, relative), cx, cv, w, v)


@_jit
def first_root(k: float, beta: float, u: float, origin: float, relative: bool, cx: float, cv: float, y0: float,
               v0: float, hi: float, on_surface: bool) -> tuple[float, int]:
    """The first time in ``(0, hi]`` at which ``h = cx y + cv v`` changes sign along the flow
    (:func:`hybrid.kernel.first_root`, with the position ``y0`` about the surface); ``(t or NaN,
    status)``."""
    t, status = K.first_root(_flow(k, beta, u, relative), cx, cv, cx * origin, y0 - origin, v0, hi, False,
                             on_surface)
    if status == K.E_RESOLUTION:
        return t, STATUS_RESOLUTION
    if status != K.E_OK:
        return t, STATUS_NO_CONVERGENCE
    return t, STATUS_OK


@_jit
def _first_nonzero_sign(k: float, beta: float, u: float, relative: bool, cx: float, cv: float, w: float,
                        v: float) -> int:
    """The sign just after the instant of ``cx x + cv xdot`` on its surface
    (:func:`hybrid.kernel.first_nonzero_derivative`)."""
    return K.first_nonzero_derivative(_flow(k, beta, u, relative), cx, cv, w, v)[1]


# =================================================================================================
# 2. Contact rules
# =================================================================================================
@_jit
def on_surfaces(ke: float, be: float, unilateral: bool, y: float, v: float) -> int:
    """The contact surfaces the state is on (to rounding), as bits ``ON_CONTACT | ON_FORCE``."""
    on = 0
    if y == 0.0:
        on |= ON_CONTACT
    if unilateral:
        h = ke * y + be * v
        if abs(h) <= _ZERO_TOL * (abs(ke * y) + abs(be * v)):
            on |= ON_FORCE
    return on


@_jit
def contact_after(ke: float, be: float, mr: float, unilateral: bool, y: float, v: float, tau: float, on: int) -> bool:
    """Whether the robot is in contact just after the instant, under the actuator force ``tau``.

    Off the surfaces the signs of ``y`` (and of the force, unilateral) decide; on one, the
    first non-vanishing time derivative along the contact flow (at ``x = x_e`` the contact and
    free flows agree to the order that decides, and at ``f = 0`` they coincide).
    """
    k, beta, u, origin, relative = flow_of(True, ke, be, mr, tau)
    w = y - origin
    if on & ON_CONTACT:
        sy = _first_nonzero_sign(k, beta, u, relative, 1.0, 0.0, w, v)
    else:
        sy = K.sign(y)
    if not unilateral or sy <= 0:
        return sy > 0
    if on & ON_FORCE:
        sf = _first_nonzero_sign(k, beta, u, relative, ke, be, w, v)
    else:
        sf = K.sign(ke * y + be * v)
    return sf > 0


@_jit
def sampled_laws(mass_law: bool, ff_law: bool, m_lo: float, m_hi: float, ff_lo: float, ff_hi: float, mass: float,
                 ff: float, v: float, a_measured: float) -> tuple[float, float]:
    """The controller's ``(M_k, ff_k)`` at a sample ``k >= 1`` from ``(M_k-1, ff_k-1)``: law (39),
    ``m_max`` if ``v_k a_k > 0``, ``m_min`` if ``< 0``, unchanged if 0 (``a_k`` as measured, noise
    included); law (56), ``ff_max`` if ``v_k < 0``, ``ff_min`` if ``> 0``, unchanged if 0. The one
    implementation of the sampled laws (the 1-DOF loop and the arm's, :mod:`hybrid.arm.sampled_run`)."""
    if mass_law:  # law (39)
        prod = v * a_measured
        if prod > 0.0:
            mass = m_hi
        elif prod < 0.0:
            mass = m_lo
    if ff_law:  # law (56)
        if v < 0.0:
            ff = ff_hi
        elif v > 0.0:
            ff = ff_lo
    return mass, ff


# =================================================================================================
# 3. The stepper
# =================================================================================================
@_jit
def init_state(p: np.ndarray, y0: float, v0: float, st: np.ndarray) -> None:
    """Fill the carried state ``st`` for a run from ``y0 = x_0 - x_e``, ``v0``.

    The actuator force before the start is 0, ``M_0 = m_min``, ``ff_0`` by the sign of ``v_0``
    (``ff_min`` if 0); in contact when ``y0 > 0`` (and the force is positive, unilateral), decided
    on a surface at the first sample.
    """
    unilateral = p[P_UNILATERAL] != 0.0
    ke, be = p[P_KE], p[P_BE]
    st[:] = 0.0
    st[S_Y], st[S_V], st[S_TAU] = y0, v0, 0.0
    st[S_M] = p[P_M_LO]
    st[S_FF] = p[P_FF_HI] if v0 < 0.0 else p[P_FF_LO]
    st[S_CONTACT] = 1.0 if (y0 > 0.0 and (not unilateral or ke * y0 + be * v0 > 0.0)) else 0.0
    st[S_ON] = on_surfaces(ke, be, unilateral, y0, v0)


@_jit
def _guards(unilateral: bool, contact: bool, ke: float, be: float, i: int) -> tuple[int, float, float]:
    """The ``i``-th guard ``(surface, cx, cv)`` whose roots may change the contact; surface 0: none left."""
    if not unilateral:
        if i == 0:
            return ON_CONTACT, 1.0, 0.0
        return 0, 0.0, 0.0
    if contact:
        if i == 0:
            return ON_FORCE, ke, be
        return 0, 0.0, 0.0
    if i == 0:
        return ON_CONTACT, 1.0, 0.0
    if i == 1:
        return ON_FORCE, ke, be
    return 0, 0.0, 0.0


@_jit
def _interval(p: np.ndarray, kk: int, t0: float, length: float, y: float, v: float, tau: float, contact: bool,
              on: int, mode: int, ch: np.ndarray, n_ch: int, pc: np.ndarray, n_pc: int,
              st: np.ndarray) -> tuple[float, float, bool, int, int, int, int]:
    """Integrate one sample interval exactly, switching the flow at every change of contact.

    Each piece: the first root of the guards (:func:`first_root`) within the remaining time;
    none: the closed form to the end; one: the state there (on the surface exactly for
    ``x = x_e``), the contact after it (:func:`contact_after`), a change recorded in ``ch`` and a
    piece in ``pc`` (``MODE_SIMULATE``; the caller leaves room for ``MAX_SUBPIECES`` of each). In
    ``MODE_MONTE_CARLO`` the first change stops the run.

    Returns
    -------
    tuple
        ``(y, v, contact, on, status, n_ch, n_pc)`` at the end of the interval (``on``: the
        surfaces it ends on). An error status fills ``st[S_INFO_*]``.
    """
    ke, be, mr = p[P_KE], p[P_BE], p[P_MR]
    unilateral = p[P_UNILATERAL] != 0.0
    t = 0.0
    for _ in range(MAX_SUBPIECES):
        k, beta, u, origin, relative = flow_of(contact, ke, be, mr, tau)
        rem = length - t
        best, hit = rem, 0
        for i in range(2):
            surface, cx, cv = _guards(unilateral, contact, ke, be, i)
            if surface == 0:
                break
            h = cx * y + cv * v
            on_s = (on & surface) != 0 or abs(h) <= _ZERO_TOL * (abs(cx * y) + abs(cv * v))
            r, status = first_root(k, beta, u, origin, relative, cx, cv, y, v, best, on_s)
            if status != STATUS_OK:
                st[S_INFO_T], st[S_INFO_K] = t0 + t, kk
                st[S_INFO_X] = math.pi / math.sqrt(max(k - 0.25 * beta * beta, 0.0)) if k > 0.0 else math.inf
                return y, v, contact, on, status, n_ch, n_pc
            if not math.isnan(r) and (hit == 0 or r < best):
                best, hit = r, surface
        if hit == 0:
            w, v = advance(k, beta, u, relative, y - origin, v, rem)
            return origin + w, v, contact, 0, STATUS_OK, n_ch, n_pc
        at_end = rem - best <= 4.0 * K.EPS * (t0 + length)
        w, v = advance(k, beta, u, relative, y - origin, v, rem if at_end else best)
        y = origin + w
        t = length if at_end else t + best
        if hit == ON_CONTACT:
            y = 0.0
        on = on_surfaces(ke, be, unilateral, y, v) | hit
        after = contact_after(ke, be, mr, unilateral, y, v, tau, on)
        if after != contact:
            if mode == MODE_MONTE_CARLO:
                st[S_INFO_T], st[S_INFO_K] = t0 + t, kk
                return y, v, after, on, STATUS_LEFT_CONTACT, n_ch, n_pc
            ch[n_ch, C_T], ch[n_ch, C_K], ch[n_ch, C_BEFORE], ch[n_ch, C_AFTER] = t0 + t, kk, contact, after
            ch[n_ch, C_SURFACE], ch[n_ch, C_Y], ch[n_ch, C_V] = hit, y, v
            n_ch += 1
            contact = after
        if at_end:
            return y, v, contact, on, STATUS_OK, n_ch, n_pc
        if mode == MODE_SIMULATE:
            pc[n_pc, Q_T], pc[n_pc, Q_Y], pc[n_pc, Q_V] = t0 + t, y, v
            pc[n_pc, Q_TAU], pc[n_pc, Q_CONTACT], pc[n_pc, Q_K] = tau, contact, kk
            n_pc += 1
    st[S_INFO_T], st[S_INFO_K] = t0, kk
    return y, v, contact, on, STATUS_ZENO, n_ch, n_pc


@_jit
def run_block(p: np.ndarray, st: np.ndarray, k0: int, k1: int, noise: np.ndarray, record_every: int,
              rec: np.ndarray, ch: np.ndarray, n_ch: int, pc: np.ndarray, n_pc: int, max_events: int,
              mode: int) -> tuple[int, int, int]:
    """Advance the sampled loop over the samples ``k0 <= k < k1`` from the carried state ``st``.

    At each sample ``t_k = k T_s`` the controller measures ``y_k, v_k``, the force ``f_k``
    (0 in free motion) and ``a_k = (tau_k-1 - f_k)/m_r`` (the physical ``xddot(t_k^-)``) plus the
    noise draw ``noise[k - k0]``; selects ``M_k`` by law (39) (``m_max`` if ``v_k a_k > 0``,
    ``m_min`` if ``< 0``, unchanged if 0) and ``ff_k`` by law (56) (``ff_max`` if ``v_k < 0``,
    ``ff_min`` if ``> 0``, unchanged if 0), from ``k = 1`` on; and holds over the interval the
    command (12) and the force-compensated actuator force (14)::

        u_k = (ff_k - f_k - B_d v_k - K_d x_k) / M_k,    tau_k = m_r u_k + f_k.

    The interval is the closed-form flow (eq. 15): in contact, when the endpoint slopes exclude
    a root of the contact guard (one extremum at most in an interval shorter than half the
    contact period), one step ``P z + g tau_k`` of the closed form of :func:`advance` over
    ``T_s`` (its ``C``, ``S`` from :func:`ecs` computed once; equal to :func:`advance` to
    rounding, see the comment in the code); in free motion, when the parabola stays below the
    surface, one step; otherwise :func:`_interval` locates the contact changes exactly with
    :func:`first_root` and :func:`advance`.

    Parameters
    ----------
    p
        The scenario's constants (``P_*``).
    st
        The carried state (``S_*``), updated in place; :func:`init_state` before ``k0 = 0``.
    noise
        The accelerometer noise of the samples ``k0 .. k1 - 1`` [m/s^2].
    record_every, rec
        Every ``record_every``-th sample ``k`` is written to the column ``k // record_every`` of
        ``rec``, the first ``rec.shape[0]`` of the fields ``R_*``.
    ch, n_ch, pc, n_pc
        The records of the contact changes (``C_*``) and of the extra pieces (``Q_*``) and how
        many rows are filled (``MODE_SIMULATE``). When fewer than ``MAX_SUBPIECES + 2`` rows are
        free at a sample, the run stops before it with ``STATUS_BUFFERS_FULL`` (``st[S_INFO_K]``:
        the sample): grow them and call again from there.
    max_events
        ``MODE_SIMULATE``: stop with ``STATUS_EVENT_LIMIT`` when an interval brings the contact
        changes above this number.
    mode
        ``MODE_SIMULATE`` or ``MODE_MONTE_CARLO`` (stop at the first contact change, or when the
        run starts in free motion).

    Returns
    -------
    tuple
        ``(status, n_ch, n_pc)``; the status is also stored in ``st[S_STATUS]``.
    """
    ke, be, xe, mr, bd, kd = p[P_KE], p[P_BE], p[P_XE], p[P_MR], p[P_BD], p[P_KD]
    m_lo, m_hi, ff_lo, ff_hi = p[P_M_LO], p[P_M_HI], p[P_FF_LO], p[P_FF_HI]
    rate, ts, last = p[P_RATE], p[P_TS], p[P_LAST]
    n = int(p[P_N])
    last_full = p[P_LAST_FULL] != 0.0
    unilateral, mass_law, ff_law = p[P_UNILATERAL] != 0.0, p[P_MASS_LAW] != 0.0, p[P_FF_LAW] != 0.0
    one_zero = p[P_ONE_ZERO] != 0.0
    n_fields = rec.shape[0]
    # a full interval in contact: the closed form about the equilibrium origin = tau/K_e (advance()),
    #   y1 = origin + p00 (y - origin) + p01 v,   v1 = p10 (y - origin) + p11 v,
    # P = exp(A T_s) = exp(sigma T_s) [C I + S (A - sigma I)] (ecs), written as y1 = p00 y + p01 v + g0 tau,
    # v1 = p10 y + p11 v + g1 tau with g0 = (1 - p00)/K_e and g1 = S/m_r (= -p10/K_e): 1 - p00 is exact for
    # p00 in [1/2, 1] and consistent with the rounded p00, so the equilibrium is a fixed point to rounding,
    # and the step needs no division by K_e after tau (the loop's critical path)
    kc, betac = ke / mr, be / mr
    c_full, s_full = ecs(kc, betac, ts)
    h_full = 0.5 * betac
    p00, p01 = c_full + s_full * h_full, s_full
    p10, p11 = -kc * s_full, c_full - s_full * h_full
    g0 = (1.0 - p00) / ke if kc > 0.0 else 0.0
    g1 = s_full / mr
    y, v, tau_prev, M, ff = st[S_Y], st[S_V], st[S_TAU], st[S_M], st[S_FF]
    contact, on = st[S_CONTACT] != 0.0, int(st[S_ON])
    status = STATUS_OK
    next_record = -(-k0 // record_every) * record_every  # the first recorded sample at or after k0
    for kk in range(k0, k1):
        if mode == MODE_SIMULATE and (ch.shape[0] - n_ch <= MAX_SUBPIECES + 1 or pc.shape[0] - n_pc <= MAX_SUBPIECES):
            st[S_INFO_K] = kk  # the records may not hold this sample's: stop before it, to be resumed
            status = STATUS_BUFFERS_FULL
            break
        f = ke * y + be * v if contact else 0.0
        a = (tau_prev - f) / mr
        am = a + noise[kk - k0]
        if kk:
            M, ff = sampled_laws(mass_law, ff_law, m_lo, m_hi, ff_lo, ff_hi, M, ff, v, am)
        num = ff - f - bd * v
        if kd != 0.0:  # (without K_d the same number: subtracting K_d x = 0 changes nothing)
            num -= kd * (xe + y)
        u = num / M  # (12)
        tau = mr * u + f  # (14)
        if on:
            t0 = kk / rate
            after = contact_after(ke, be, mr, unilateral, y, v, tau, on)
            if after != contact:
                if kk:
                    if mode == MODE_MONTE_CARLO:  # the run left contact at t_k, the end of the interval before
                        st[S_INFO_T], st[S_INFO_K] = t0, kk - 1
                        status = STATUS_LEFT_CONTACT
                        break
                    ch[n_ch, C_T], ch[n_ch, C_K], ch[n_ch, C_BEFORE], ch[n_ch, C_AFTER] = t0, kk, contact, after
                    ch[n_ch, C_SURFACE] = ON_CONTACT if on & ON_CONTACT else ON_FORCE
                    ch[n_ch, C_Y], ch[n_ch, C_V] = y, v
                    n_ch += 1
                contact = after
                f = ke * y + be * v if contact else 0.0
                if not kk:
                    a = (tau_prev - f) / mr
                    am = a + noise[kk - k0]
                u = (ff - f - bd * v - kd * (xe + y)) / M
                tau = mr * u + f
        if kk == 0 and mode == MODE_MONTE_CARLO and not contact:
            status = STATUS_STARTS_FREE
            break
        if kk == next_record:
            row = kk // record_every
            next_record += record_every
            rec[R_Y, row], rec[R_V, row], rec[R_F, row], rec[R_M, row], rec[R_FF, row] = y, v, f, M, ff
            if n_fields > N_MC_FIELDS:
                rec[R_A, row], rec[R_AM, row], rec[R_U, row], rec[R_TAU, row] = a, am, u, tau
                rec[R_CONTACT, row] = contact
        full = kk < n - 1 or last_full
        if full and not on:
            if contact:
                if kc > 0.0 and abs(tau / ke) <= FAR_EQUILIBRIUM:  # flow_of's relative flow: the form above
                    y1 = p00 * y + p01 * v + g0 * tau
                    v1 = p10 * y + p11 * v + g1 * tau
                else:
                    k, beta, uf, origin, relative = flow_of(True, ke, be, mr, tau)
                    w1, v1 = advance(k, beta, uf, relative, y - origin, v, ts)
                    y1 = origin + w1
                if one_zero:
                    if unilateral:
                        f1 = ke * y1 + be * v1
                        s0 = ke * v + be * ((tau - f) / mr)
                        s1 = ke * v1 + be * ((tau - f1) / mr)
                        inside = f1 > 0.0 and not (s0 < 0.0 <= s1)
                    else:
                        inside = y1 > 0.0 and not (v < 0.0 <= v1)
                    if inside:  # no root of the contact guard on [t_k, t_k+1]: rigorous (one extremum at most)
                        y, v, tau_prev = y1, v1, tau
                        continue
            else:
                acc = tau / mr  # free motion: y(t) = y + v t + acc t^2 / 2
                y1 = y + v * ts + 0.5 * acc * ts * ts
                top = max(y, y1, y - v * v / (2.0 * acc) if acc < 0.0 < v < -acc * ts else y)
                if top < -4.0 * K.EPS * (abs(y) + abs(v * ts) + abs(acc * ts * ts)):  # no root of x - x_e: rigorous
                    y, v, tau_prev = y1, v + acc * ts, tau
                    continue
        n_before = n_ch
        y, v, contact, on, status, n_ch, n_pc = _interval(
            p, kk, kk / rate, ts if full else last, y, v, tau, contact, on, mode, ch, n_ch, pc, n_pc, st)
        tau_prev = tau
        if status != STATUS_OK:
            break
        if mode == MODE_SIMULATE and n_ch > max_events and n_ch > n_before:
            status = STATUS_EVENT_LIMIT
            break
    st[S_Y], st[S_V], st[S_TAU], st[S_M], st[S_FF] = y, v, tau_prev, M, ff
    st[S_CONTACT], st[S_ON], st[S_STATUS] = contact, on, status
    return status, n_ch, n_pc


@_jit(parallel=True)  # under PARALLEL_LOCK
def run_seeds(p: np.ndarray, st: np.ndarray, k0: int, k1: int, noise: np.ndarray, record_every: int,
              rec: np.ndarray) -> None:
    """:func:`run_block` in ``MODE_MONTE_CARLO`` for every seed, in parallel (``numba.prange``).

    ``st[s]``, ``noise[s]`` (samples ``k0 .. k1 - 1``) and ``rec[s]`` are seed ``s``'s carried
    state, noise and recorded fields; a seed whose ``st[s, S_STATUS]`` is not ``STATUS_OK`` is
    not advanced.
    """
    # int64 variables, not constants: a literal argument would compile a second specialisation of run_block
    zero, mode = np.int64(0), np.int64(MODE_MONTE_CARLO)
    for s in numba.prange(st.shape[0]):
        if st[s, S_STATUS] == STATUS_OK:
            ch = np.empty((1, N_CHANGE))  # not written in MODE_MONTE_CARLO
            pc = np.empty((1, N_PIECE))
            run_block(p, st[s], k0, k1, noise[s], record_every, rec[s], ch, zero, pc, zero, zero, mode)


def n_threads() -> int:
    """The number of threads :func:`run_seeds` runs on (``numba.get_num_threads()``)."""
    return numba.get_num_threads()


parallel_chunksize = numba.parallel_chunksize  # with parallel_chunksize(c): prange hands out c iterations at a time


# =================================================================================================
# 4. Peaks and dense output of a finished run
# =================================================================================================
@_jit
def peak_table(ke: float, be: float, mr: float, pt: np.ndarray, t1: np.ndarray, py: np.ndarray, pv: np.ndarray,
               ptau: np.ndarray, pc: np.ndarray) -> np.ndarray:
    """The engine's peak table (:data:`hybrid.kernel.NPK` columns) of the pieces of a sampled run,
    positions about the surface: piece ``i`` from ``(py[i], pv[i])`` at ``pt[i]`` to ``t1[i]`` under
    ``ptau[i]``, in contact when ``pc[i]``. :func:`hybrid.kernel.segment_peaks` (the one peak
    finder) and :func:`hybrid.kernel.table_settling_time` read it."""
    n = pt.size
    table = np.empty((n, K.NPK))
    for i in range(n):
        row = table[i]
        k, beta, u, origin, relative = flow_of(pc[i], ke, be, mr, ptau[i])
        row[K.PK_T0], row[K.PK_T1], row[K.PK_X0] = pt[i], t1[i], py[i]
        row[K.PK_W0], row[K.PK_V0] = py[i] - origin, pv[i]
        f = _flow(k, beta, u, relative)
        for j in range(7):
            row[K.PK_FLOW + j] = f[j]
        row[K.PK_FLOW + 5] = origin
        row[K.PK_CONTACT] = 1.0 if pc[i] else 0.0
    return table


@_jit
def dense(ke: float, be: float, mr: float, y0: np.ndarray, v0: np.ndarray, tau: np.ndarray, contact: np.ndarray,
          dt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position about the surface, velocity and acceleration ``dt[j]`` after the start of a piece.

    Piece ``j`` starts from ``(y0[j], v0[j])`` under the actuator force ``tau[j]``, in contact or
    not; the closed-form flow (:func:`advance`) and its acceleration ``(tau - f)/m_r``
    (:func:`accel`).
    """
    m = dt.size
    y, v, a = np.empty(m), np.empty(m), np.empty(m)
    for j in range(m):
        k, beta, u, origin, relative = flow_of(contact[j], ke, be, mr, tau[j])
        w, vj = advance(k, beta, u, relative, y0[j] - origin, v0[j], dt[j])
        y[j], v[j] = origin + w, vj
        a[j] = accel(k, beta, u, relative, w, vj)
    return y, v, a
