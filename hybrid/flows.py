"""Closed-form solutions of the 2x2 affine flows and rigorous root isolation on them.

Every mode of the model is ``zdot = A z + b`` with ``z = (x, xdot)`` and::

    A = [[0, 1], [-k, -beta]],  b = [0, u],   k = K/M,  beta = B/M,  u = c/M

(eq. 16 in contact, eq. 22 in free motion). With ``sigma = -beta/2`` and
``mu2 = beta^2/4 - k`` (the discriminant (18) over ``4 M^2``) the matrix exponential is,
for every case (under-, critically and over-damped, ``k = 0``, ``beta = 0``)::

    exp(A t) = exp(sigma t) [ C(t) I + S(t) (A - sigma I) ]

with ``C = cos(w t), S = sin(w t)/w`` (``mu2 = -w^2 < 0``), ``C = cosh(m t),
S = sinh(m t)/m`` (``mu2 = m^2 > 0``) or ``C = 1, S = t`` (``mu2 = 0``). These forms have no
cancellation near critical damping.

States are carried as the deviation ``w = x - x_p`` from the mode's equilibrium
``x_p = c/K`` (``x_p = 0`` when ``k = 0``): the acceleration is then ``-k w - beta v``, with
no cancellation however small the motion, and modes with the same equilibrium (a mass
switch) hand the deviation over exactly.

A guard ``h(z) = cx x + cv v + d`` evaluated along the flow is
``h(t) = h_p + exp(sigma t) (C q0 + S q1)`` when ``k > 0`` (``h_p`` its value at the
equilibrium), and its derivative ``h'(t) = c^T exp(A t) zdot(0)`` is a homogeneous solution
of the same form in every case. The zeros of such a homogeneous solution are known in
closed form, so the critical points of ``h`` are exact; between two consecutive critical
points ``h`` is monotone, and a sign change brackets exactly one root.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from .errors import HybridModelError

__all__ = ["AffineFlow", "homogeneous_zeros"]

_EPS = float(np.finfo(float).eps)
_RTOL = 4.0 * _EPS
FAR_EQUILIBRIUM = 1.0e6  # beyond |x_p| = 1e6 (m) the deviation coordinates would lose precision


def homogeneous_zeros(mu2: float, q0: float, q1: float, lo: float, hi: float) -> Iterator[float]:
    """Zeros in ``(lo, hi)`` of ``g(t) = C(t) q0 + S(t) q1``, in increasing order.

    ``C`` and ``S`` are the functions of the module docstring for the given ``mu2``. The
    positive factor ``exp(sigma t)`` of a homogeneous solution does not change its zeros.
    ``g`` identically zero yields nothing.
    """
    if q0 == 0.0 and q1 == 0.0:
        return
    if mu2 < 0.0:
        w = math.sqrt(-mu2)
        phi = math.atan2(q1 / w, q0)  # g = R cos(w t - phi)
        base = phi + 0.5 * math.pi
        k = math.ceil((w * lo - base) / math.pi)
        last = -math.inf
        while True:
            t = (base + k * math.pi) / w
            if t > lo:
                if t >= hi:
                    return
                if t <= last:  # pi / w below the spacing of doubles near t: the zeros cannot be told apart
                    raise HybridModelError(f"an oscillation of half period {math.pi / w:.3g} s at t = {t:.6g} s is "
                                           "below the resolution of double precision; the exact engine cannot "
                                           "resolve it (reduce the stiffness-to-mass ratio)")
                last = t
                yield t
            k += 1
    elif mu2 > 0.0:
        m = math.sqrt(mu2)
        if q1 == 0.0:
            return
        r = -q0 * m / q1  # tanh(m t) = r
        if -1.0 < r < 1.0:
            t = math.atanh(r) / m
            if lo < t < hi:
                yield t
    else:
        if q1 == 0.0:
            return
        t = -q0 / q1
        if lo < t < hi:
            yield t


def first_homogeneous_zero(mu2: float, q0: float, q1: float, lo: float, hi: float) -> float | None:
    """The first zero in ``(lo, hi)`` of ``C(t) q0 + S(t) q1`` (see :func:`homogeneous_zeros`)."""
    if q0 == 0.0 and q1 == 0.0:
        return None
    if mu2 < 0.0:
        w = math.sqrt(-mu2)
        base = math.atan2(q1 / w, q0) + 0.5 * math.pi
        k = math.ceil((w * lo - base) / math.pi)
        t = (base + k * math.pi) / w
        if t <= lo:
            t = (base + (k + 1) * math.pi) / w
        return t if t < hi else None
    return next(homogeneous_zeros(mu2, q0, q1, lo, hi), None)


@dataclass(frozen=True)
class AffineFlow:
    """The flow ``xddot = u - k x - beta xdot`` of one mode, solved in closed form.

    Parameters
    ----------
    k, beta, u
        ``K/M``, ``B/M`` and ``c/M`` of the mode (``k, beta >= 0``).
    xp
        The equilibrium position ``c/K`` computed from the unscaled parameters (so that modes
        that differ only in their mass have the same one); defaults to ``u/k``. Ignored when
        ``k = 0``.

    Notes
    -----
    Methods whose names end in ``_rel`` take and return the deviation ``w = x - origin``;
    the others take absolute positions. ``origin`` is the equilibrium when the flow has one
    within :data:`FAR_EQUILIBRIUM` (``relative`` is then ``True``); otherwise (a tiny ``k``,
    whose equilibrium is far away) it is 0 and the affine solution is the exponential of the
    augmented matrix, which costs no precision in ``k`` (slower; such modes are rare).
    """

    k: float
    beta: float
    u: float
    xp: float | None = None
    sigma: float = field(init=False)
    mu2: float = field(init=False)
    origin: float = field(init=False)
    relative: bool = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma", -0.5 * self.beta)
        object.__setattr__(self, "mu2", 0.25 * self.beta * self.beta - self.k)
        xp = (self.u / self.k if self.xp is None else float(self.xp)) if self.k > 0.0 else math.inf
        relative = math.isfinite(xp) and abs(xp) <= FAR_EQUILIBRIUM
        object.__setattr__(self, "relative", relative)
        object.__setattr__(self, "origin", xp if relative else 0.0)

    # -- matrices, for inspection and the certificate code --------------------------------
    @property
    def A(self) -> np.ndarray:
        """The flow matrix ``A_q``."""
        return np.array([[0.0, 1.0], [-self.k, -self.beta]])

    @property
    def b(self) -> np.ndarray:
        """The affine term ``b_q``."""
        return np.array([0.0, self.u])

    @property
    def equilibrium(self) -> tuple[float, float] | None:
        """``(x_p, 0)`` when ``k > 0``; ``None`` when the mode has no equilibrium point."""
        if self.k <= 0.0:
            return None
        return (self.origin if self.relative else self.u / self.k), 0.0

    # -- relative coordinates (the engine's) ----------------------------------------------
    def accel_rel(self, w: float, v: float) -> float:
        """``xddot`` at deviation ``w``: ``-k w - beta v`` (``u - k x - beta v`` without origin)."""
        if self.relative:
            return -self.k * w - self.beta * v
        return self.u - self.k * w - self.beta * v

    def _ecs(self, t: float) -> tuple[float, float]:
        """``exp(sigma t) C(t)`` and ``exp(sigma t) S(t)``. Overdamped, for ``m t > 1``, as
        ``(e^{(sigma+m)t} +- e^{(sigma-m)t}) / 2`` (``cosh`` alone overflows for ``m t > 710``
        while the product is small)."""
        mu2, sigma = self.mu2, self.sigma
        if mu2 < 0.0:
            w = math.sqrt(-mu2)
            e = math.exp(sigma * t)
            return e * math.cos(w * t), e * math.sin(w * t) / w
        if mu2 > 0.0:
            m = math.sqrt(mu2)
            if m * t <= 1.0:
                e = math.exp(sigma * t)
                return e * math.cosh(m * t), e * math.sinh(m * t) / m
            e1, e2 = math.exp((sigma + m) * t), math.exp((sigma - m) * t)
            return 0.5 * (e1 + e2), 0.5 * (e1 - e2) / m
        return math.exp(sigma * t), t * math.exp(sigma * t)

    def _advance_far(self, x0: float, v0: float, t: float) -> tuple[float, float]:
        """Absolute-coordinate solution when the equilibrium is far or at infinity (tiny k):
        the exponential of the augmented matrix ``[[A, b], [0, 0]] t`` (scipy's expm), which
        has no cancellation in ``k``."""
        m = np.array([[0.0, t, 0.0], [-self.k * t, -self.beta * t, self.u * t], [0.0, 0.0, 0.0]])
        x, v, _ = expm(m) @ np.array([x0, v0, 1.0])
        return float(x), float(v)

    def advance_rel(self, w0: float, v0: float, t: float) -> tuple[float, float]:
        """``(w(t), v(t))`` from ``(w0, v0)``."""
        if self.relative:
            c, s = self._ecs(t)
            h = 0.5 * self.beta  # A - sigma I = [[h, 1], [-k, -h]]
            return c * w0 + s * (h * w0 + v0), c * v0 + s * (-self.k * w0 - h * v0)
        if self.k > 0.0:
            return self._advance_far(w0, v0, t)
        if self.beta > 0.0:
            vinf = self.u / self.beta
            decay = -math.expm1(-self.beta * t)  # 1 - exp(-beta t)
            return w0 + vinf * t + (v0 - vinf) * decay / self.beta, v0 + (vinf - v0) * decay
        return w0 + v0 * t + 0.5 * self.u * t * t, v0 + self.u * t

    def advance_many_rel(self, w0: float, v0: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`advance_rel` over an array of times."""
        t = np.asarray(t, dtype=float)
        if self.k > 0.0 and not self.relative:
            pairs = [self._advance_far(w0, v0, float(ti)) for ti in t.ravel()]
            return (np.array([p[0] for p in pairs]).reshape(t.shape),
                    np.array([p[1] for p in pairs]).reshape(t.shape))
        if self.k > 0.0:
            mu2, sigma = self.mu2, self.sigma
            if mu2 < 0.0:
                w = math.sqrt(-mu2)
                e = np.exp(sigma * t)
                c, s = e * np.cos(w * t), e * np.sin(w * t) / w
            elif mu2 > 0.0:
                m = math.sqrt(mu2)
                small = m * t <= 1.0
                ts = np.where(small, t, 0.0)
                e = np.exp(sigma * ts)
                e1, e2 = np.exp((sigma + m) * t), np.exp((sigma - m) * t)
                c = np.where(small, e * np.cosh(m * ts), 0.5 * (e1 + e2))
                s = np.where(small, e * np.sinh(m * ts) / m, 0.5 * (e1 - e2) / m)
            else:
                e = np.exp(sigma * t)
                c, s = e, t * e
            h = 0.5 * self.beta
            return c * w0 + s * (h * w0 + v0), c * v0 + s * (-self.k * w0 - h * v0)
        if self.beta > 0.0:
            vinf = self.u / self.beta
            decay = -np.expm1(-self.beta * t)
            return w0 + vinf * t + (v0 - vinf) * decay / self.beta, v0 + (vinf - v0) * decay
        return w0 + v0 * t + 0.5 * self.u * t * t, v0 + self.u * t

    def derivatives_rel(self, cx: float, cv: float, w: float, v: float) -> tuple[float, float, float]:
        """First three time derivatives of the linear part ``cx x + cv v`` of a guard."""
        a = self.accel_rel(w, v)
        j = -self.k * v - self.beta * a  # jerk
        s = -self.k * a - self.beta * j  # snap
        return cx * v + cv * a, cx * a + cv * j, cx * j + cv * s

    def maxima_rel(self, cx: float, cv: float, w0: float, v0: float, hi: float) -> list[tuple[float, float, float]]:
        """The interior local maxima in ``(0, hi)`` of ``cx x + cv v`` (the contact force of the
        peaks): ``(t, w(t), v(t))`` at each zero of its derivative where the second derivative is
        negative. The one peak test of the exact engine and of the sampled loop."""
        out = []
        for tc in self.critical_points_rel(cx, cv, w0, v0, hi):
            w, v = self.advance_rel(w0, v0, tc)
            if self.derivatives_rel(cx, cv, w, v)[1] < 0.0:
                out.append((tc, w, v))
        return out

    def critical_points_rel(self, cx: float, cv: float, w0: float, v0: float, hi: float) -> Iterator[float]:
        """Zeros in ``(0, hi)`` of the time derivative of ``h = cx x + cv v + d``."""
        d1, d2, _ = self.derivatives_rel(cx, cv, w0, v0)
        # h'(t) = exp(sigma t) (C r0 + S r1) with r0 = h'(0), r1 = h''(0) - sigma h'(0)
        return homogeneous_zeros(self.mu2, d1, d2 - self.sigma * d1, 0.0, hi)

    def first_root_rel(
        self,
        cx: float,
        cv: float,
        d_rel: float,
        w0: float,
        v0: float,
        hi: float,
        *,
        homogeneous: bool = False,
        on_surface: bool = False,
    ) -> float | None:
        """The first time in ``(0, hi]`` at which ``h = cx w + cv v + d_rel`` changes sign.

        Parameters
        ----------
        d_rel
            The guard's constant in relative coordinates, ``d + cx origin``.
        homogeneous
            ``True`` when ``h`` is a linear function of ``zdot`` (``xdot``, and ``xddot`` of this
            mode): ``h(t) = c^T exp(A t) zdot(0)`` then solves the homogeneous equation and its
            zeros are computed in closed form. With ``k > 0``, ``d_rel`` is then zero in exact
            arithmetic and is not used.
        on_surface
            ``True`` when the run starts on ``h = 0`` (after an event on it, or at ``t = 0``):
            the departure from the surface is not a root, and ``h`` is monotone up to its
            first critical point, so the search starts there.

        Returns
        -------
        float or None
            The root, or ``None`` when ``h`` keeps its sign on ``(0, hi]``.
        """
        if homogeneous:
            d1 = cx * v0 + cv * self.accel_rel(w0, v0)
            if on_surface:
                if self.mu2 < 0.0:  # skip the zero at t = 0: the next one is pi / w later
                    lo = 0.5 * math.pi / math.sqrt(-self.mu2)
                    return first_homogeneous_zero(self.mu2, 0.0, d1, lo, hi)
                return None  # a non-oscillating homogeneous solution has at most one zero
            q0 = cx * w0 + cv * v0 + (0.0 if self.relative else d_rel)
            t = first_homogeneous_zero(self.mu2, q0, d1 - self.sigma * q0, 0.0, math.inf)
            return t if t is not None and t <= hi else None
        if self.relative and self.beta >= 0.0:
            # E = v^2/2 + k w^2/2 never increases, so |w| <= sqrt(2E/k) and |v| <= sqrt(2E):
            # a guard whose constant exceeds that reach has no root (a rigorous exclusion)
            e2 = v0 * v0 + self.k * w0 * w0
            reach = abs(cx) * math.sqrt(e2 / self.k) + abs(cv) * math.sqrt(e2)
            if abs(d_rel) > reach * (1.0 + 1e-12) and not on_surface:
                return None
        return self._bracketed_root(cx, cv, d_rel, w0, v0, hi, on_surface)

    def _h(self, t: float, cx: float, cv: float, d: float, w0: float, v0: float) -> float:
        w, v = self.advance_rel(w0, v0, t)
        return cx * w + cv * v + d

    def _bracketed_root(
        self, cx: float, cv: float, d: float, w0: float, v0: float, hi: float, on_surface: bool
    ) -> float | None:
        left = 0.0
        h_left = 0.0 if on_surface else self._h(0.0, cx, cv, d, w0, v0)
        skip_first = on_surface
        for right in itertools.chain(self.critical_points_rel(cx, cv, w0, v0, hi), (hi,)):  # lazily: may be many
            h_right = self._h(right, cx, cv, d, w0, v0)
            if skip_first:
                skip_first = False
            elif h_right == 0.0 and right > 0.0:
                return right
            elif (h_left < 0.0 < h_right) or (h_right < 0.0 < h_left):
                return brentq(self._h, left, right, args=(cx, cv, d, w0, v0),
                              xtol=max(1e-300, 1e-6 * _EPS * right), rtol=_RTOL, maxiter=400)
            left, h_left = right, h_right
            if right >= hi:
                break
        return None

    def deviation(self, x: float, base: tuple[float, float] | None = None) -> float:
        """The state's deviation from :attr:`origin`: from ``base = (origin, w)``, the deviation a
        run carries (exact when the origins agree, e.g. across a mass switch), else ``x - origin``."""
        if base is None:
            return x - self.origin
        return base[1] if base[0] == self.origin else (base[0] - self.origin) + base[1]

    # -- absolute coordinates (convenience) ------------------------------------------------
    def acceleration(self, x: float, v: float) -> float:
        """``xddot = u - k x - beta v`` at the absolute position ``x``."""
        return self.accel_rel(x - self.origin, v)

    def state(self, x0: float, v0: float, t: float) -> tuple[float, float]:
        """``z(t)`` from ``z(0) = (x0, v0)``, absolute positions."""
        w, v = self.advance_rel(x0 - self.origin, v0, t)
        return self.origin + w, v

    def states(self, x0: float, v0: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`state`."""
        w, v = self.advance_many_rel(x0 - self.origin, v0, t)
        return self.origin + w, v

    def derivatives(self, cx: float, cv: float, x: float, v: float) -> tuple[float, float, float]:
        """:meth:`derivatives_rel` at the absolute position ``x``."""
        return self.derivatives_rel(cx, cv, x - self.origin, v)

    def critical_points(self, cx: float, cv: float, x0: float, v0: float, hi: float) -> Iterator[float]:
        """:meth:`critical_points_rel` from the absolute position ``x0``."""
        return self.critical_points_rel(cx, cv, x0 - self.origin, v0, hi)

    def first_root(self, cx: float, cv: float, d: float, x0: float, v0: float, hi: float, *,
                   homogeneous: bool = False, on_surface: bool = False) -> float | None:
        """:meth:`first_root_rel` for ``h = cx x + cv v + d`` from the absolute position ``x0``."""
        return self.first_root_rel(cx, cv, d + cx * self.origin, x0 - self.origin, v0, hi,
                                   homogeneous=homogeneous, on_surface=on_surface)
