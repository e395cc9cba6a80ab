"""How tight the certified force bound is: the bound against the largest simulated force peak.

The certificate's ``force_bound`` (:mod:`proofs.certificates.checkers.force_bound`) holds for every
impact at the surface with a velocity in ``[0, v0]`` and every constant environment of the box. The
largest force the exact engine finds over a dense grid of that set (:func:`hybrid.simulate_grid`, one
call for the whole grid) is a lower bound of the true worst case, so ``bound / peak >= 1`` and the
ratio says how much the level set of the certificate's function gives away.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from hybrid import EnvironmentBox, Scenario, simulate_grid

__all__ = ["ForceTightness", "force_tightness", "GRID"]

GRID = (9, 9, 31)
"""Default grid of the initial set and the box: ``K_e`` (log-spaced), ``B_e`` and the impact velocity."""


@dataclass(frozen=True)
class ForceTightness:
    """The certified bound and the largest simulated peak over the grid.

    Attributes
    ----------
    bound
        The certificate's ``force_bound`` [N].
    peak
        The largest force over the grid [N]: the largest of each run's peaks (not only its first) and of its
        final force (a contact without overshoot has no peak).
    ratio
        ``bound / peak`` (>= 1 when the bound holds).
    at
        Where the largest peak is: ``{"stiffness", "damping", "impact_velocity"}``.
    rows
        The number of runs simulated.
    rate
        The certificate's rate [1/s] (or ``None``).
    document
        The certificate document.
    """

    bound: float
    peak: float
    ratio: float
    at: dict[str, float]
    rows: int
    rate: float | None
    document: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """The figures as JSON (without the document)."""
        return {"force_bound": self.bound, "largest_simulated_peak": self.peak, "ratio": self.ratio, "at": self.at,
                "rows": self.rows, "rate": self.rate}


def _grid(box: EnvironmentBox, v0: float, grid: tuple[int, int, int]) -> dict[str, np.ndarray]:
    (k0, k1), (b0, b1) = box.stiffness, box.damping
    ks = np.geomspace(k0, k1, grid[0]) if k1 > k0 else np.array([k0])
    bs = np.linspace(b0, b1, grid[1]) if b1 > b0 else np.array([b0])
    vs = np.linspace(0.0, v0, grid[2]) if v0 > 0 else np.array([0.0])
    K, B, V = (a.ravel() for a in np.meshgrid(ks, bs, vs, indexing="ij"))
    return {"environment.stiffness": K, "environment.damping": B, "simulation.initial_velocity": V}


def force_tightness(scenario: Scenario, box: EnvironmentBox, impact_velocity: float, *, sectors: int = 40,
                    grid: tuple[int, int, int] = GRID, document: dict[str, Any] | None = None) -> ForceTightness:
    """Certify ``scenario`` over ``box`` for impacts up to ``impact_velocity`` and compare its force bound
    with the largest force peak simulated over a grid of the box and of ``[0, impact_velocity]``.

    Parameters
    ----------
    scenario, box
        The scenario (its start is moved to the surface) and the environment box.
    impact_velocity
        ``v0`` [m/s]: the initial set is every impact at the surface with a velocity in ``[0, v0]``.
    sectors
        The certificate's sectors.
    grid
        Points along ``K_e`` (log-spaced), ``B_e`` and the velocity (:data:`GRID`).
    document
        A certificate already issued for the same set (else :func:`proofs.certify` is run).

    Returns
    -------
    ForceTightness

    Raises
    ------
    ValueError
        When the scenario has no force bound (its kind states none, or it is not certified).
    """
    from proofs import certify

    if document is None:
        document = certify(scenario, box, sectors=sectors, impact_velocity=impact_velocity).document
    if document.get("force_bound") is None:
        raise ValueError(f"scenario: expected a certificate with a force bound, got a {document.get('kind')} "
                         f"document with status {document.get('status')!r}")
    base = dataclasses.replace(scenario, initial_position=scenario.environment.surface)
    values = _grid(box, impact_velocity, grid)
    result = simulate_grid(base, values, errors="raise", settling_band=None)
    # the largest force of a run: a peak (a local maximum), or its end (an overdamped contact rises to the
    # final force without a peak); the first peak screens the rows, the runs' every peak decides
    screen = np.fmax(np.where(result.ok, result.first_peak_force, np.nan), np.where(result.ok, result.final_force,
                                                                                   np.nan))
    order = np.argsort(-np.nan_to_num(screen, nan=-np.inf))
    best, where = -np.inf, 0
    for i in order[:8]:  # the largest first peaks: the run's largest peak may come later
        run = result[int(i)]
        top = max([p.force for p in run.peaks] + [run.final.force])
        if top > best:
            best, where = top, int(i)
    at = {"stiffness": float(values["environment.stiffness"][where]),
          "damping": float(values["environment.damping"][where]),
          "impact_velocity": float(values["simulation.initial_velocity"][where])}
    bound = float(document["force_bound"])
    return ForceTightness(bound, float(best), bound / float(best), at, len(result), document.get("rate"), document)
