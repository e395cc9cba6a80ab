"""An independent high-precision reference for the event times of the mass-switching case.

Nothing here comes from :mod:`hybrid`: the model is re-derived from the paper. In contact
(``x > x_e = 0``) the 1-DOF model is::

    M xddot + B xdot + K x = ff,      B = B_d + B_e,  K = K_d + K_e,

with the mass switched by law (39): ``M = m_max`` while ``xdot * xddot > 0`` and ``m_min``
while ``xdot * xddot < 0``; the switching surfaces are ``xdot = 0`` and ``xddot = 0``.

Within a mode ``z = (x, xdot)`` solves ``zdot = A z + b`` with ``A = [[0, 1], [-K/M, -B/M]]``
and ``b = (0, ff/M)``. It is solved by eigen-decomposition in complex arithmetic::

    z(t) = z_p + V diag(exp(lambda t)) V^{-1} (z0 - z_p),   z_p = (ff/K, 0),

so ``zdot(t) = (xdot, xddot)(t) = V diag(lambda exp(lambda t)) V^{-1} (z0 - z_p)``. The next
zero of ``xdot`` or ``xddot`` is located by scanning a grid of step ``(pi/2)/omega/20`` (the
zeros of either are ``pi/omega`` apart, so no sign change can be missed) and refined with
``mp.findroot`` (Anderson-Bjoerk on the bracket), then checked: the sign must change across
``root -/+ 10^-(dps-10)``. All the work is done at ``dps = 50`` digits; the event times are
accurate to at least 40 significant digits as long as the oscillation has not decayed by more
than ~10 orders of magnitude relative to the equilibrium ``ff/K`` (the state is carried in
absolute coordinates, so about ``log10(ff/K / |x - ff/K|)`` digits are lost; pass a larger
``dps`` for longer runs).

Only the underdamped contact case is covered (``K/M > (B/2M)^2`` for both masses), and the
contact must last the whole run (checked: ``x > 0`` at every ``xdot = 0`` event, where ``x``
has its minima, and at the end).
"""

from __future__ import annotations

from dataclasses import dataclass

from mpmath import mp

__all__ = ["DPS", "VELOCITY", "ACCELERATION", "mass_case_event_times"]

DPS = 50
VELOCITY = "v=0"
ACCELERATION = "a=0"
_GRID_PER_QUARTER = 20


def _sign(value) -> int:
    return (value > 0) - (value < 0)


@dataclass
class _Mode:
    """The closed-form flow of one mode from ``(x0, v0)`` at local time 0."""

    mass: object
    x0: object
    v0: object
    B: object
    K: object
    ff: object

    def __post_init__(self) -> None:
        M, B, K = self.mass, self.B, self.K
        disc = (B / (2 * M)) ** 2 - K / M
        if disc >= 0:
            raise ValueError(f"mode M = {M}: not underdamped (B^2/(4M^2) - K/M = {disc} >= 0)")
        sigma = -B / (2 * M)
        self.omega = mp.sqrt(-disc)
        # eigenvalues of A (roots of lambda^2 + (B/M) lambda + K/M) and eigenvectors (1, lambda)
        self.lam = (mp.mpc(sigma, self.omega), mp.mpc(sigma, -self.omega))
        V = mp.matrix([[1, 1], [self.lam[0], self.lam[1]]])
        w = mp.matrix([self.x0 - self.ff / K, self.v0])  # z0 - z_p
        self.V = V
        self.c = mp.inverse(V) * w  # V^{-1} (z0 - z_p)

    def state(self, t):
        """``(x, xdot)`` at local time ``t``."""
        e = mp.matrix([self.c[0] * mp.exp(self.lam[0] * t), self.c[1] * mp.exp(self.lam[1] * t)])
        z = self.V * e
        return self.ff / self.K + mp.re(z[0]), mp.re(z[1])

    def rates(self, t):
        """``(xdot, xddot)`` at local time ``t``: ``V diag(lambda exp(lambda t)) V^{-1} (z0 - z_p)``."""
        e = mp.matrix([self.lam[0] * self.c[0] * mp.exp(self.lam[0] * t),
                       self.lam[1] * self.c[1] * mp.exp(self.lam[1] * t)])
        z = self.V * e
        return mp.re(z[0]), mp.re(z[1])

    def signal(self, surface: str):
        index = 0 if surface == VELOCITY else 1
        return lambda t: self.rates(t)[index]


def _signs_after(M, B, K, ff, x, v, on: str | None) -> tuple[int, int]:
    """Signs of ``xdot`` and ``xddot`` just after the instant, for the flow with mass ``M``.

    The sign of a signal that sits on its surface (``on``) is the sign of its first
    non-vanishing time derivative.
    """
    a = (ff - B * v - K * x) / M
    j = (-B * a - K * v) / M
    s = (-B * j - K * a) / M
    snap_rate = (-B * s - K * j) / M
    if on == ACCELERATION:
        a = mp.zero
    v_seq = [mp.zero, a, j, s] if on == VELOCITY or v == 0 else [v]
    a_seq = [mp.zero, j, s, snap_rate] if on == ACCELERATION or a == 0 else [a]
    sv = next((_sign(d) for d in v_seq if d != 0), 0)
    sa = next((_sign(d) for d in a_seq if d != 0), 0)
    return sv, sa


def _select_mass(prev, m_min, m_max, B, K, ff, x, v, on):
    """The mass law (39), as the consistent mode: the mass whose own flow produces the signs
    from which the law selects it; a vanishing product keeps the previous mass (m_min at t=0)."""
    consistent = []
    for cand in (m_min, m_max):
        sv, sa = _signs_after(cand, B, K, ff, x, v, on)
        prod = sv * sa
        chosen = m_max if prod > 0 else m_min if prod < 0 else (prev if prev is not None else m_min)
        if chosen == cand:
            consistent.append(cand)
    if not consistent:
        raise ValueError(f"no consistent mass at x = {x}, v = {v} (sliding: not covered by the reference)")
    if prev is not None and prev in consistent:
        return prev
    return consistent[0]


def _refine(f, lo, hi, dps: int):
    """The root of ``f`` in the sign-change bracket ``[lo, hi]``, to full working precision."""
    if f(hi) == 0:
        return hi
    root = mp.findroot(f, (lo, hi), solver="anderson", tol=mp.mpf(10) ** (-(dps + 5)), maxsteps=500,
                       verify=False)
    root = mp.re(root)
    delta = mp.mpf(10) ** (-(dps - 10))
    if not lo - delta <= root <= hi + delta:
        raise ArithmeticError(f"findroot left the bracket [{lo}, {hi}]: {root}")
    # a zero on a grid point (f(hi) within rounding of 0) may be found just past the bracket
    root = min(max(root, lo), hi)
    # the zeros of xdot and xddot are pi/omega apart: one sign change in root -/+ delta isolates it
    a, b = root - delta, root + delta
    if f(root) != 0 and _sign(f(a)) == _sign(f(b)):
        raise ArithmeticError(f"root {root} not isolated to {delta}")
    return root


def _next_event(mode: _Mode, horizon, left: str | None, dps: int):
    """The first zero in ``(0, horizon]`` of ``xdot`` or ``xddot``, skipping the surface just
    left at ``t = 0+``; ``None`` when neither vanishes before the horizon."""
    step = (mp.pi / 2) / mode.omega / _GRID_PER_QUARTER
    signals = {VELOCITY: mode.signal(VELOCITY), ACCELERATION: mode.signal(ACCELERATION)}
    prev_t = mp.zero
    prev = {s: f(prev_t) for s, f in signals.items()}
    k = 0
    while prev_t < horizon:
        k += 1
        t = min(k * step, horizon)
        cur = {s: f(t) for s, f in signals.items()}
        found = []
        for s, f in signals.items():
            if s == left and k == 1:
                continue  # the departure from the surface just left is not a root
            if cur[s] == 0 or _sign(prev[s]) * _sign(cur[s]) < 0:
                found.append((_refine(f, prev_t, t, dps), s))
        if found:
            return min(found)
        prev_t, prev = t, cur
    return None


def mass_case_event_times(m_min, m_max, B, K, ff, x0=0, v0=0, duration=0.5, *, dps: int = DPS):
    """Event times of the mass-switching law (39) in contact, at ``dps`` digits.

    Parameters
    ----------
    m_min, m_max
        The two masses of law (39) [kg] (floats are taken exactly, as binary numbers).
    B, K
        ``B_d + B_e`` and ``K_d + K_e`` (surface at ``x_e = 0``).
    ff
        The feedforward [N].
    x0, v0
        The initial state at ``t = 0``.
    duration
        The length of the run [s].

    Returns
    -------
    list of (mpmath.mpf, str, mass)
        For every crossing of ``xdot = 0`` (``"v=0"``) or ``xddot = 0`` (``"a=0"``) in
        ``(0, duration]``: its time, the surface, and the mass selected after it (the
        ``m_min`` or ``m_max`` object passed in). Every transversal crossing flips the sign
        of ``xdot * xddot``, so every crossing is a switch of the law.
    """
    with mp.workdps(dps):
        mn, mx = mp.mpf(m_min), mp.mpf(m_max)
        Bm, Km, ffm = mp.mpf(B), mp.mpf(K), mp.mpf(ff)
        T = mp.mpf(duration)
        t, x, v = mp.zero, mp.mpf(x0), mp.mpf(v0)
        if not (mn > 0 and mx >= mn and Km > 0 and Bm >= 0 and T > 0):
            raise ValueError("expected 0 < m_min <= m_max, K > 0, B >= 0, duration > 0")
        masses = {mn: m_min, mx: m_max}
        left = VELOCITY if v == 0 else None
        if v == 0 and ffm - Km * x == 0:
            return []  # at rest at the equilibrium: nothing happens
        mass = _select_mass(None, mn, mx, Bm, Km, ffm, x, v, left)
        events = []
        while t < T:
            mode = _Mode(mass, x, v, Bm, Km, ffm)
            hit = _next_event(mode, T - t, left, dps)
            if hit is None:
                x, v = mode.state(T - t)
                break
            tau, surface = hit
            t += tau
            x, v = mode.state(tau)
            if surface == VELOCITY:
                v = mp.zero
                if x <= 0:
                    raise ValueError(f"contact lost (x = {x} at t = {t}): not covered by the reference")
            mass = _select_mass(mass, mn, mx, Bm, Km, ffm, x, v, surface)
            events.append((t, surface, masses[mass]))
            left = surface
        if x <= 0:
            raise ValueError(f"contact lost (x = {x} at the end): not covered by the reference")
        return events
