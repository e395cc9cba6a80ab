"""What a model error does along the contact normal (P15 section 2): the controller's inertia over the
plant's, and the coupling of the task axes it brings.

The controller of eq. (14) computes its torque on the nominal model (``D_hat``, ``H_hat + G_hat``);
the plant moves on the true one (``D``, :class:`hybrid.arm.task.ModelError`). With the task-space
inertias ``Lambda = (J D^-1 J^T)^-1`` and ``Lambda_hat = (J D_hat^-1 J^T)^-1`` (rows ``J`` of the
task frame, the normal first) the task acceleration the torque produces is
``Lambda^-1 Lambda_hat`` times the commanded one (plus the uncompensated ``J D^-1 (H_hat + G_hat -
H - G)``, e.g. a payload's weight). Along the normal the ratio of the nominal to the true inertia
is ``gamma(q) = lambda_hat(q) / lambda(q)`` with ``lambda = 1 / (n^T J D^-1 J^T n)``. What the
commanded normal acceleration is multiplied by is the normal gain ``(Lambda^-1 Lambda_hat)_nn``;
the two are equal when ``Lambda_hat`` is diagonal in the task frame, and differ otherwise (by
4.5 % for a 0.4 kg payload on the Panda of ``examples/arm_panda_1khz.toml``: gamma 0.873, gain
0.912), so both are reported. The off-axis coupling is the largest off-diagonal entry of
``Lambda^-1 Lambda_hat`` relative to its diagonal, ``max |C_ij| / sqrt(|C_ii C_jj|)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .robots import Robot, load_robot

__all__ = ["ModelErrorReport", "axis_ratios", "model_error_along_run"]


def axis_ratios(nominal: Robot, true: Robot, q: np.ndarray, E: np.ndarray) -> tuple[float, float, float]:
    """``(gamma, normal_gain, coupling)`` at ``q`` for the task frame rows ``E`` (the normal first):
    ``lambda_hat / lambda``, ``(Lambda^-1 Lambda_hat)_nn`` and the off-axis coupling (module docstring)."""
    q = np.asarray(q, dtype=float)
    zero = np.zeros(nominal.nv)
    J = E @ nominal.kinematics(q, zero).J
    inv_hat = J @ np.linalg.solve(nominal.dynamics(q, zero)[0], J.T)  # Lambda_hat^-1
    inv_true = J @ np.linalg.solve(true.dynamics(q, zero)[0], J.T)  # Lambda^-1
    C = inv_true @ np.linalg.inv(inv_hat)  # Lambda^-1 Lambda_hat
    gamma = float(inv_true[0, 0] / inv_hat[0, 0])
    d = np.sqrt(np.abs(np.outer(np.diag(C), np.diag(C))))
    off = np.abs(C - np.diag(np.diag(C))) / d
    return gamma, float(C[0, 0]), float(off.max()) if C.shape[0] > 1 else 0.0


@dataclass(frozen=True)
class ModelErrorReport:
    """``gamma``, the normal gain and the coupling of a model error along a run, on ``times``."""

    times: np.ndarray
    gamma: np.ndarray
    normal_gain: np.ndarray
    coupling: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """The ranges as JSON."""
        return {"gamma_min": float(self.gamma.min()), "gamma_max": float(self.gamma.max()),
                "gamma_q0": float(self.gamma[0]), "normal_gain_min": float(self.normal_gain.min()),
                "normal_gain_max": float(self.normal_gain.max()), "coupling_max": float(self.coupling.max()),
                "samples": int(self.times.size)}


def model_error_along_run(run: Any, samples: int = 101) -> ModelErrorReport | None:
    """:func:`axis_ratios` on ``samples`` postures of a run (continuous or sampled); ``None`` when the
    task has no model error."""
    task = run.task
    if task.model_error is None:
        return None
    nominal = load_robot(task.robot)
    true = nominal.plant(task.model_error)
    E = task.frame().E
    t = np.linspace(0.0, task.scenario.duration, samples)
    rows = np.array([axis_ratios(nominal, true, q, E) for q in run.sample(t)["q"]])
    return ModelErrorReport(t, rows[:, 0], rows[:, 1], rows[:, 2])
