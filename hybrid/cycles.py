"""Exact fast-forward of a repeating cycle of linear homogeneous dynamics: the method.

When every mode of a stretch of the run shares one equilibrium (a mass switch: ``x_p = c/K``
does not depend on ``M_d``) and the laws read only the signs of ``xdot`` and ``xddot`` (law 39,
or no switching), the dynamics in the deviation ``z = (x - x_p, xdot)`` is linear, every
switching guard is a line through ``z = 0``, and the law is invariant under ``z -> lambda z``
(``lambda`` of either sign: ``sign(xdot xddot)`` is even). If the run reaches a state
``z_e = lambda z_s`` in the same mode and on the same surface as an earlier event ``s``, the
future from ``z_e`` is therefore exactly the future from ``z_s`` scaled by ``lambda`` and
shifted by ``T = t_e - t_s``; by induction every later cycle is the first one scaled by
``lambda^n`` -- the half-cycle return map of :mod:`hybrid.return_map`, found by the run.

The guards that do not pass through ``z = 0`` (``x = x_e``, ``f = 0``) must not fire in any
later cycle: with ``|lambda| <= 1`` it is enough that they are out of reach during the first
one, by the energy bound ``|w| <= sqrt(E/k)``, ``|v| <= sqrt(E)`` (``E = v^2 + k w^2`` never
increases in a mode with ``beta >= 0``), checked at the start of every segment of the cycle.

The implementation is :func:`hybrid.kernel.fast_forward`, run by every path of the engine
(:func:`hybrid.simulate`, :func:`hybrid.simulate_batch`, :func:`hybrid.simulate_grid`); this
module holds its explanation.
"""

__all__: list[str] = []
