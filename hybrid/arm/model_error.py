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

__all__ = ["WeightEffect", "weight_effect", "ModelErrorReport", "axis_quantities", "axis_ratios",
           "model_error_along_run"]


def axis_quantities(J: np.ndarray, D_hat: np.ndarray, D: np.ndarray) -> dict[str, np.ndarray]:
    """The contact axis's quantities of the task Jacobians ``J`` (rows of the task frame, the normal
    first), the nominal ``D_hat`` and the plant's ``D``, batched over leading axes.

    Parameters
    ----------
    J
        ``E @ J(q)``, shape ``(..., k, nv)``.
    D_hat, D
        The joint-space inertias of the controller's model and of the plant, ``(..., nv, nv)``.

    Returns
    -------
    dict
        ``model_mass`` (``lambda_hat``), ``plant_mass`` (``lambda``), ``gamma``, ``gain`` and
        ``coupling`` (module docstring), each of shape ``(...)``.
    """
    JT = np.swapaxes(J, -1, -2)
    inv_hat = J @ np.linalg.solve(D_hat, JT)  # Lambda_hat^-1
    inv_true = J @ np.linalg.solve(D, JT)  # Lambda^-1
    C = inv_true @ np.linalg.inv(inv_hat)  # Lambda^-1 Lambda_hat
    diag = np.diagonal(C, axis1=-2, axis2=-1)
    if C.shape[-1] > 1:
        d = np.sqrt(np.abs(diag[..., :, None] * diag[..., None, :]))
        off = np.abs(C - diag[..., :, None] * np.eye(C.shape[-1])) / d
        coupling = off.max(axis=(-2, -1))
    else:
        coupling = np.zeros(C.shape[:-2])
    return {"model_mass": 1.0 / inv_hat[..., 0, 0], "plant_mass": 1.0 / inv_true[..., 0, 0],
            "gamma": inv_true[..., 0, 0] / inv_hat[..., 0, 0], "gain": C[..., 0, 0], "coupling": coupling}


def axis_ratios(nominal: Robot, true: Robot, q: np.ndarray, E: np.ndarray) -> tuple[float, float, float]:
    """``(gamma, normal_gain, coupling)`` at ``q`` for the task frame rows ``E`` (the normal first):
    ``lambda_hat / lambda``, ``(Lambda^-1 Lambda_hat)_nn`` and the off-axis coupling (module docstring,
    :func:`axis_quantities`)."""
    q = np.asarray(q, dtype=float)
    out = axis_quantities(E @ nominal.jacobian(q), nominal.mass_matrix(q), true.mass_matrix(q))
    return float(out["gamma"]), float(out["gain"]), float(out["coupling"])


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


@dataclass(frozen=True)
class WeightEffect:
    """What the uncompensated bias of a model error does along the normal at rest (:func:`weight_effect`).

    Attributes
    ----------
    acceleration
        ``d_n`` [m/s^2]: the normal task acceleration of ``J D^-1 (H_hat + G_hat - H - G)`` at ``q0`` and
        zero velocity (a payload's weight that eq. (14) does not compensate; > 0 into the surface).
    gain
        The normal gain ``(Lambda^-1 Lambda_hat)_nn`` at ``q0``.
    rest_forces
        The contact force at rest of each virtual mass ``M`` of the scenario (law (39): ``m_min``, ``m_max``;
        else the constant mass): where the commanded acceleration ``g (ff - f - K_d x) / M`` cancels ``d_n``,
        ``f* = K_e (x* - x_e)``, ``x* = (ff + M d_n / g + K_e x_e) / (K_e + K_d)``. With law (39) two different
        values: the two modes have different rest points, and the loop cannot converge to one.
    """

    acceleration: float
    gain: float
    rest_forces: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """The figures as JSON."""
        return {"acceleration_along_normal": self.acceleration, "gain": self.gain,
                "rest_forces": list(self.rest_forces)}


def weight_effect(task: Any) -> WeightEffect | None:
    """The rest points of the normal axis under the uncompensated bias of the task's model error at ``q0``
    (:class:`WeightEffect`), or ``None`` without a model error.

    At rest (``xdot = 0``) eq. (14) commands ``a = (ff - f - K_d x) / M`` along the normal and the plant
    moves by ``g a + d_n``; the rest force is where that vanishes (with ``K_d = 0``, as in the examples,
    ``f* = ff + M d_n / g``). ``d_n`` is evaluated at ``q0`` (the posture moves by millimetres in contact).

    See Also
    --------
    hybrid.arm.axis_intervals : The inertias and the gain over a posture region.
    proofs.certify_arm : States these rest forces as what its certificate does not cover.

    Examples
    --------
    >>> from hybrid.arm import load_arm_task, weight_effect
    >>> effect = weight_effect(load_arm_task("example:arm_ur5_1khz_payload"))  # 0.5 kg unknown to eq. (14)
    >>> round(effect.acceleration, 3), [round(f, 2) for f in effect.rest_forces]  # [m/s^2], [N]: M = 4, 8 kg
    (1.149, [25.21, 30.41])
    """
    if task.model_error is None:
        return None
    nominal = load_robot(task.robot)
    true = nominal.plant(task.model_error)
    q = np.asarray(task.q0, dtype=float)
    zero = np.zeros(nominal.nv)
    E = task.frame().E
    J = E @ nominal.jacobian(q)
    D, bias = true.dynamics(q, zero)
    _, bias_hat = nominal.dynamics(q, zero)
    d_n = float((J @ np.linalg.solve(D, bias_hat - bias))[0])
    g = float(axis_quantities(J, nominal.mass_matrix(q), D)["gain"])
    sc = task.scenario
    masses = (sc.mass_law.m_min, sc.mass_law.m_max) if sc.mass_law is not None else (sc.impedance.mass,)
    ke, kd, xe = sc.environment.stiffness, sc.impedance.stiffness, sc.environment.surface
    # at rest in contact: ff - K_e (x - x_e) - K_d x + M d_n / g = 0
    rest = tuple(ke * ((sc.impedance.feedforward + M * d_n / g + ke * xe) / (ke + kd) - xe) for M in masses)
    return WeightEffect(d_n, g, rest)
