"""The exact half-cycle return map of the mass-switched contact dynamics (law 39).

In the coordinates ``(xdot, xddot)`` the contact flow of either mass is linear,
``d/dt (v, a) = A_i (v, a)`` with ``A_i = [[0, 1], [-K/M_i, -B/M_i]]``; the law uses ``m_max`` in
the quadrants where ``v a > 0`` and ``m_min`` in the others, and ``a`` jumps by
``m_min / m_max`` where ``v`` changes sign (``M a`` is continuous). Trajectories turn
clockwise; starting on the positive ``a`` axis just after a switch to ``m_max``:

1. flow with ``m_max`` until ``a = 0``: ``tau_1 = atan2(w_1, beta_1/2) / w_1``;
2. flow with ``m_min`` until ``v = 0``: ``tau_2 = (pi - atan2(w_2, beta_2/2)) / w_2``;
3. jump ``a -> (m_min / m_max) a``.

The state is then on the negative ``a`` axis, scaled by ``-rho``: the map is linear and
ray-to-ray, so every half cycle multiplies the state by ``rho`` and lasts ``tau_1 + tau_2``,
and the exact exponential rate of the switched system is ``-ln(rho) / (tau_1 + tau_2)``.
Both modes must oscillate (otherwise the trajectory does not cycle).
The float functions have no error bound; :func:`proofs.certificates.checkers.rates.rate_enclosure` evaluates the same
formulas (:func:`half_cycle_formulas`) in interval arithmetic, a rigorous enclosure of the exact rate.

When the ``m_min`` mode does not oscillate (``B^2 >= 4 K m_min``) its real eigenvectors
``(1, lambda)``, ``lambda < 0``, lie in the quadrants where ``v a < 0`` -- its own. A trajectory
that enters such a quadrant across ``a = 0`` turns clockwise towards the slow eigenvector, which it
cannot cross (it is invariant), so it stays there and decays at the slow eigenvalue
``(B - sqrt(B^2 - 4 K m_min)) / (2 m_min)``; every trajectory off the fast eigenvector gets there
within one turn (the ``m_max`` mode's eigenvectors are not in its quadrants, so it never stops
turning). That is the exact rate then (:func:`exact_decay_rate`), and it is continuous with the
half-cycle rate at ``B^2 = 4 K m_min`` (both are ``sqrt(K / m_min)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["HalfCycle", "half_cycle_map", "half_cycle_formulas", "exact_decay_rate", "box_exact_rate", "grid_points",
           "HALF_CYCLE", "SLOW_EIGENVALUE"]


@dataclass(frozen=True)
class HalfCycle:
    """The exact half-cycle return map.

    Attributes
    ----------
    tau_max, tau_min
        Time spent with ``m_max`` (from ``v = 0`` to ``a = 0``) and with ``m_min``.
    rho
        Contraction factor of the state per half cycle (after the jump).
    period
        ``tau_max + tau_min``.
    rate
        ``-ln(rho) / period``: the exact exponential decay rate of the state [1/s].
    """

    tau_max: float
    tau_min: float
    rho: float
    period: float
    rate: float


def _mode(K: float, B: float, M: float) -> tuple[float, float, float]:
    k, beta = K / M, B / M
    mu2 = k - 0.25 * beta * beta
    if not mu2 > 0.0:
        raise ValueError(f"mass {M:g}: the contact mode does not oscillate (B^2 >= 4 K M); "
                         f"the switched trajectory does not cycle and has no half-cycle map")
    return k, beta, math.sqrt(mu2)


def half_cycle_formulas(ar: Any, m_min: Any, m_max: Any, stiffness: Any, damping: Any) -> tuple[Any, Any, Any, Any]:
    """``(tau_max, tau_min, rho, rate)`` of the half-cycle map in the arithmetic ``ar`` (:mod:`math`
    on floats, or ``mpmath.iv`` on intervals): the one implementation of the formulas."""
    k1, b1 = stiffness / m_max, damping / m_max
    k2, b2 = stiffness / m_min, damping / m_min
    w1, w2 = ar.sqrt(k1 - b1 * b1 / 4), ar.sqrt(k2 - b2 * b2 / 4)
    # phase 1, m_max from (v, a) = (0, a0): a(t) = a0 e^{-b t/2} (cos wt - b/2 sin(wt)/w)
    tau1 = ar.atan2(w1, b1 / 2) / w1
    v1 = ar.exp(-b1 * tau1 / 2) * ar.sin(w1 * tau1) / w1  # per unit a0
    # phase 2, m_min from (v1, 0): v(t) = v1 e^{-b t/2} (cos wt + b/2 sin(wt)/w)
    tau2 = (ar.pi - ar.atan2(w2, b2 / 2)) / w2
    a2 = k2 * ar.exp(-b2 * tau2 / 2) * ar.sin(w2 * tau2) / w2 * v1  # |a| after phase 2 (sin > 0 on (0, pi))
    rho = a2 * m_min / m_max
    return tau1, tau2, rho, -ar.log(rho) / (tau1 + tau2)


def half_cycle_map(m_min: float, m_max: float, stiffness: float, damping: float) -> HalfCycle:
    """The half-cycle map of law (39) in contact.

    Parameters
    ----------
    m_min, m_max
        The mass used while ``v a < 0`` and while ``v a > 0``. Law (39) has ``m_min <= m_max``;
        the reversed law (``m_min > m_max``) gives ``rho > 1``: a negative rate, unstable.
    stiffness, damping
        ``K = K_d + K_e`` and ``B = B_d + B_e`` of the contact mode (eq. 16).

    Raises
    ------
    ValueError
        When a mode does not oscillate.

    See Also
    --------
    proofs.exact_rate : The decay rate over a box, from this map.
    proofs.certify : A certified lower bound of the rate.

    Examples
    --------
    >>> import math
    >>> from hybrid import half_cycle_map
    >>> cycle = half_cycle_map(10.0, 20.0, 1.0e5, 10.0)
    >>> round(cycle.rho, 4), round(cycle.period, 5)
    (0.6977, 0.03792)
    >>> math.isclose(cycle.rate, -math.log(cycle.rho) / cycle.period)
    True
    """
    if not (m_min > 0.0 and m_max > 0.0):
        raise ValueError(f"masses: expected positive masses, got {m_min!r}, {m_max!r}")
    _mode(stiffness, damping, m_max)
    _mode(stiffness, damping, m_min)
    tau1, tau2, rho, rate = half_cycle_formulas(math, m_min, m_max, stiffness, damping)
    return HalfCycle(tau1, tau2, rho, tau1 + tau2, rate)


HALF_CYCLE = "half-cycle map"
SLOW_EIGENVALUE = "slow eigenvalue"


def exact_decay_rate(m_min: float, m_max: float, stiffness: float, damping: float) -> tuple[float, str] | None:
    """The exact decay rate [1/s] of law (39) in contact and where it comes from.

    ``(rate, "half-cycle map")`` when both modes oscillate (:func:`half_cycle_map`);
    ``(rate, "slow eigenvalue")`` when the ``m_min`` mode does not (``B^2 >= 4 K m_min``: the
    trajectory ends in an ``m_min`` quadrant on the slow eigenvector, see the module docstring;
    ``rate = 2 K / (B + sqrt(B^2 - 4 K m_min))``, the slow eigenvalue written without
    cancellation); ``None`` otherwise (only the reversed law, ``m_max < m_min``, can have an
    oscillating ``m_min`` mode and a non-oscillating ``m_max`` mode).
    """
    try:
        return half_cycle_map(m_min, m_max, stiffness, damping).rate, HALF_CYCLE
    except ValueError:
        disc = damping * damping - 4.0 * stiffness * m_min
        if not (m_min > 0.0 and stiffness > 0.0 and disc >= 0.0 and damping > 0.0):
            return None
        return 2.0 * stiffness / (damping + math.sqrt(disc)), SLOW_EIGENVALUE


def grid_points(lo: float, hi: float, grid: int, geometric: bool) -> list[float]:
    """``grid`` points from ``lo`` to ``hi``, both included (geometric when ``lo > 0``)."""
    if grid <= 1 or lo == hi:
        return [lo]
    if geometric and lo > 0:
        points = [lo * (hi / lo) ** (i / (grid - 1)) for i in range(grid)]
    else:
        points = [lo + (hi - lo) * i / (grid - 1) for i in range(grid)]
    return [min(max(p, lo), hi) for p in points]  # rounding never puts a point outside [lo, hi]


def box_exact_rate(m_min: float, m_max: float, stiffness: tuple[float, float], damping: tuple[float, float],
                   grid: int = 1) -> tuple[float | None, str | None]:
    """The smallest :func:`exact_decay_rate` over a ``grid x grid`` sampling of a box of contact
    stiffness ``K = K_d + K_e`` (geometric) and damping ``B = B_d + B_e`` (linear), corners included
    (``grid = 1``: the corner ``(K_lo, B_lo)``), and its source:
    ``"half-cycle map"``, ``"slow eigenvalue"``, or both joined by ``" and "`` when the grid has
    points of either kind; ``(None, None)`` if a grid point has neither. A float without an error
    bound (:func:`proofs.certificates.checkers.rates.box_rate_enclosure` encloses it), and, for ``grid > 1``, an
    **estimate** of the
    box's minimum: an upper bound of it, since the grid may miss a lower rate between its points."""
    rates, sources = [], []
    for K in grid_points(*stiffness, grid, geometric=True):
        for B in grid_points(*damping, grid, geometric=False):
            found = exact_decay_rate(m_min, m_max, K, B)
            if found is None:
                return None, None
            rates.append(found[0])
            sources.append(found[1])
    return min(rates) + 0.0, " and ".join(s for s in (HALF_CYCLE, SLOW_EIGENVALUE) if s in sources)

