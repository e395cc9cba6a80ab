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

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from . import kernel as K
from .errors import HybridModelError

__all__ = ["AffineFlow", "homogeneous_zeros"]

FAR_EQUILIBRIUM = K.FAR_EQUILIBRIUM  # beyond |x_p| = 1e6 (m) the deviation coordinates would lose precision


def homogeneous_zeros(mu2: float, q0: float, q1: float, lo: float, hi: float) -> Iterator[float]:
    """Zeros in ``(lo, hi)`` of ``g(t) = C(t) q0 + S(t) q1``, in increasing order.

    ``C`` and ``S`` are the functions of the module docstring for the given ``mu2``. The
    positive factor ``exp(sigma t)`` of a homogeneous solution does not change its zeros.
    ``g`` identically zero yields nothing. Each zero is :func:`hybrid.kernel.first_homogeneous_zero`
    after the previous one.

    Raises
    ------
    HybridModelError
        When two zeros are closer than the spacing of doubles near them.

    See Also
    --------
    hybrid.AffineFlow : The closed-form flow whose events it finds.

    Examples
    --------
    >>> import math
    >>> from hybrid import homogeneous_zeros
    >>> zeros = list(homogeneous_zeros(-4.0, 1.0, 0.0, 0.0, 4.0))  # cos(2 t) on (0, 4)
    >>> [round(t / math.pi, 12) for t in zeros]
    [0.25, 0.75, 1.25]
    """
    last = lo
    while True:
        t = K.first_homogeneous_zero(float(mu2), float(q0), float(q1), float(last), float(hi))
        if math.isnan(t):
            return
        if t <= last:  # pi / w below the spacing of doubles near t: the zeros cannot be told apart
            raise HybridModelError(f"an oscillation of half period {math.pi / math.sqrt(-mu2):.3g} s at t = {t:.6g} s "
                                   "is below the resolution of double precision; the exact engine cannot resolve it "
                                   "(reduce the stiffness-to-mass ratio)")
        yield t
        last = t
        if mu2 >= 0.0:  # at most one zero
            return


def first_homogeneous_zero(mu2: float, q0: float, q1: float, lo: float, hi: float) -> float | None:
    """The first zero in ``(lo, hi)`` of ``C(t) q0 + S(t) q1`` (see :func:`homogeneous_zeros`)."""
    t = K.first_homogeneous_zero(float(mu2), float(q0), float(q1), float(lo), float(hi))
    return None if math.isnan(t) else t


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

    params: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        xp = 0.0 if self.xp is None else float(self.xp)
        params = K.make_flow(float(self.k), float(self.beta), float(self.u), xp, self.xp is not None)
        object.__setattr__(self, "params", params)  # the kernel's flow tuple
        object.__setattr__(self, "sigma", params[3])
        object.__setattr__(self, "mu2", params[4])
        object.__setattr__(self, "origin", params[5])
        object.__setattr__(self, "relative", params[6] != 0.0)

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

    # -- relative coordinates (the engine's), computed by the kernel ---------------------
    def accel_rel(self, w: float, v: float) -> float:
        """``xddot`` at deviation ``w``: ``-k w - beta v`` (``u - k x - beta v`` without origin)."""
        return K.accel(self.params, float(w), float(v))

    def advance_rel(self, w0: float, v0: float, t: float) -> tuple[float, float]:
        """``(w(t), v(t))`` from ``(w0, v0)`` (:func:`hybrid.kernel.advance`)."""
        return K.advance(self.params, float(w0), float(v0), float(t))

    def advance_many_rel(self, w0: float, v0: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`advance_rel` over an array of times."""
        t = np.asarray(t, dtype=float)
        flat = np.ascontiguousarray(t.ravel())
        w, v = np.empty(flat.shape), np.empty(flat.shape)
        K.advance_many(self.params, float(w0), float(v0), flat, w, v)
        return w.reshape(t.shape), v.reshape(t.shape)

    def derivatives_rel(self, cx: float, cv: float, w: float, v: float) -> tuple[float, float, float]:
        """First three time derivatives of the linear part ``cx x + cv v`` of a guard."""
        return K.derivatives(self.params, float(cx), float(cv), float(w), float(v))

    def maxima_rel(self, cx: float, cv: float, w0: float, v0: float, hi: float) -> list[tuple[float, float, float]]:
        """The interior local maxima in ``(0, hi)`` of ``cx x + cv v`` (the contact force of the
        peaks): ``(t, w(t), v(t))`` at each zero of its derivative where the second derivative is
        negative (the test of :func:`hybrid.kernel.segment_peaks`)."""
        out = []
        for tc in self.critical_points_rel(cx, cv, w0, v0, hi):
            w, v = self.advance_rel(w0, v0, tc)
            if self.derivatives_rel(cx, cv, w, v)[1] < 0.0:
                out.append((tc, w, v))
        return out

    def critical_points_rel(self, cx: float, cv: float, w0: float, v0: float, hi: float) -> Iterator[float]:
        """Zeros in ``(0, hi)`` of the time derivative of ``h = cx x + cv v + d``
        (:func:`hybrid.kernel.crit_next`)."""
        state = K.crit_start(self.params, float(cx), float(cv), float(w0), float(v0), float(hi))
        last = -math.inf
        while True:
            t, state, bad = K.crit_next(state, float(hi), last)
            if bad:
                raise HybridModelError(f"an oscillation of half period {math.pi / state[1]:.3g} s at t = {t:.6g} s is "
                                       "below the resolution of double precision; the exact engine cannot resolve "
                                       "it (reduce the stiffness-to-mass ratio)")
            if math.isnan(t):
                return
            yield t
            last = t

    def first_root_rel(self, cx: float, cv: float, d_rel: float, w0: float, v0: float, hi: float, *,
                       homogeneous: bool = False, on_surface: bool = False) -> float | None:
        """The first time in ``(0, hi]`` at which ``h = cx w + cv v + d_rel`` changes sign
        (:func:`hybrid.kernel.first_root`).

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
        r, status = K.first_root(self.params, float(cx), float(cv), float(d_rel), float(w0), float(v0), float(hi),
                                 bool(homogeneous), bool(on_surface))
        if status == K.E_RESOLUTION:
            raise HybridModelError(f"an oscillation of half period {r:.3g} s is below the resolution of double "
                                   "precision; the exact engine cannot resolve it (reduce the stiffness-to-mass "
                                   "ratio)")
        if status != K.E_OK:
            raise HybridModelError("the root isolation of a guard did not converge")
        return None if math.isnan(r) else r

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
