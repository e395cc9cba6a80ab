"""The multi-DOF algebra of section 2, eqs. (2)-(8), (13), (14), on a generic robot.

The relations are checked on a generic instance with ``N_DOF = 2`` joints: every matrix and
vector of :mod:`proofs.symbolic.symbols` is replaced by an explicit matrix of fresh symbols (the joint
inertia ``D`` symmetric, the others arbitrary), so that an identity that holds here holds
for generic 2x2 data; this is an algebraic check, not a proof for every dimension.

The only physics taken as given is the rigid-body equation (1), as printed,
``tau - J^T F = D qddot + H + G``, and the kinematics (3) ``Xdot = J qdot``. Note on signs:
with ``F`` the force *acting on* the end effector (the text's definition, and the
convention of (11) and (15)), virtual work gives ``tau + J^T F``; (1) holds if ``F`` is the
force the robot *exerts*. That choice is where the minus sign of (7)-(8) comes from.
"""

from __future__ import annotations

import sympy as sp

from .derivation import Derivation
from .symbols import (
    N_DOF,
    B_dmat,
    D,
    F_ext_vec,
    F_vec,
    FF_vec,
    G,
    H,
    J,
    J_dot,
    K_dmat,
    M_dmat,
    X_ddot_d_vec,
    X_ddot_vec,
    X_dot_vec,
    X_vec,
    q_ddot,
    q_ddot_d,
    q_dot,
    t,
    tau,
    x_dot_vec,
    x_vec,
)

__all__ = ["explicit_robot", "derive_robot"]

_MATRICES = (J, J_dot, D, M_dmat, B_dmat, K_dmat)
_VECTORS = (
    tau,
    F_vec,
    F_ext_vec,
    FF_vec,
    H,
    G,
    q_dot,
    q_ddot,
    q_ddot_d,
    X_vec,
    X_dot_vec,
    X_ddot_vec,
    X_ddot_d_vec,
    x_vec,
    x_dot_vec,
)


def _plain(name: str) -> str:
    return "".join(ch for ch in name if ch.isalnum() or ch == "_")


def explicit_robot() -> dict[sp.MatrixSymbol, sp.Matrix]:
    """Explicit generic matrices for every matrix symbol of section 2 (``D`` symmetric)."""
    out: dict[sp.MatrixSymbol, sp.Matrix] = {}
    n = N_DOF
    for sym in _MATRICES:
        base = "r" + _plain(sym.name)
        if sym is D:
            def entry(i: int, j: int, b: str = base) -> sp.Symbol:
                return sp.Symbol(f"{b}_{min(i, j)}{max(i, j)}", real=True)

            out[sym] = sp.Matrix(n, n, entry)
        else:
            out[sym] = sp.Matrix(n, n, lambda i, j, b=base: sp.Symbol(f"{b}_{i}{j}", real=True))
    for sym in _VECTORS:
        base = "r" + _plain(sym.name)
        out[sym] = sp.Matrix(n, 1, lambda i, j, b=base: sp.Symbol(f"{b}_{i}", real=True))
    return out


def _solve(a: sp.Matrix, b: sp.Matrix) -> sp.Matrix:
    """``a^-1 b`` by the adjugate (entries stay polynomials over det a)."""
    return a.adjugate() * b / a.det()


def _mm(*factors: sp.Basic) -> sp.MatMul:
    return sp.MatMul(*factors, evaluate=False)


def derive_robot() -> dict[int, Derivation]:
    """Derivations of (2), (4)-(8), (13), (14) from (1) and (3), with their explicit relations."""
    e = explicit_robot()
    Jm, Jdm, Dm = e[J], e[J_dot], e[D]
    qd = e[q_dot]
    # (1) solved for the joint acceleration
    qdd_1 = _solve(Dm, e[tau] - Jm.T * e[F_vec] - e[H] - e[G])
    # (4): differentiate (3) with J = J(q(t)) and qdot = qdot(t) arbitrary functions of time
    jt = sp.Matrix(N_DOF, N_DOF, lambda i, j: sp.Function(f"J{i}{j}")(t))
    qt = sp.Matrix(N_DOF, 1, lambda i, j: sp.Function(f"qd{i}")(t))
    accel_4 = (jt * qt).diff(t)
    given_4 = {J: jt, J_dot: jt.diff(t), q_dot: qt, q_ddot: qt.diff(t), X_ddot_vec: accel_4}
    qdd_5 = _solve(Jm, e[X_ddot_vec] - Jdm * qd)
    xdd_6 = Jm * qdd_1 + Jdm * qd
    # (7): tau cancels H, G and the Jdot qdot term: J D^-1 (tau - H - G) + Jdot qdot = 0
    tau_7 = e[H] + e[G] - Dm * _solve(Jm, Jdm * qd)
    xdd_7 = (Jm * _solve(Dm, tau_7 - Jm.T * e[F_vec] - e[H] - e[G]) + Jdm * qd).applyfunc(sp.expand)
    # (12) in vector form and (13), (14): the torque that makes qddot = qddot_d
    xdd_12 = _solve(e[M_dmat], e[F_ext_vec] + e[FF_vec] - e[B_dmat] * e[X_dot_vec] - e[K_dmat] * e[X_vec])
    qdd_13 = _solve(Jm, xdd_12 - Jdm * qd)
    tau_14 = Dm * _solve(Jm, xdd_12 - Jdm * qd) + e[H] + e[G] + Jm.T * e[F_vec]
    inv = sp.Inverse
    return {
        2: Derivation(
            2,
            sp.Eq(q_ddot, _mm(inv(D), tau - J.T * F_vec - H - G)),
            {**e, q_ddot: qdd_1},
            note="(1) solved for qddot.",
        ),
        4: Derivation(
            4,
            sp.Eq(X_ddot_vec, J * q_ddot + J_dot * q_dot),
            given_4,
            note="time derivative of (3), product rule.",
        ),
        5: Derivation(
            5,
            sp.Eq(q_ddot, _mm(inv(J), X_ddot_vec - J_dot * q_dot)),
            {**e, q_ddot: qdd_5},
            note="(4) solved for qddot.",
        ),
        6: Derivation(
            6,
            sp.Eq(X_ddot_vec, _mm(J, inv(D), tau - J.T * F_vec - H - G) + J_dot * q_dot),
            {**e, X_ddot_vec: xdd_6},
            note="(2) in (4).",
        ),
        7: Derivation(
            7,
            sp.Eq(F_vec, _mm(-1, inv(_mm(J, inv(D), J.T)), X_ddot_vec)),
            {**e, X_ddot_vec: xdd_7},
            note="(6) with tau = H + G - D J^-1 Jdot qdot (the text says 'the term J(q) qdot': it is "
            "Jdot qdot); then solved for F. Algebraically right given (1).",
        ),
        8: Derivation(
            8,
            _mm(-1, inv(_mm(J, inv(D), J.T))),
            e,
            note="the matrix of (7): -(J D^-1 J^T)^-1 = -J^-T D J^-1, negative definite because D is "
            "positive definite; minus the Cartesian inertia J^-T D J^-1 (see the claim on (8)).",
        ),
        13: Derivation(
            13,
            sp.Tuple(
                sp.Eq(q_ddot_d, _mm(inv(J), X_ddot_d_vec - J_dot * q_dot)),
                sp.Eq(
                    q_ddot_d,
                    _mm(
                        inv(J),
                        _mm(inv(M_dmat), F_ext_vec + FF_vec - B_dmat * X_dot_vec - K_dmat * X_vec)
                        - J_dot * q_dot,
                    ),
                ),
            ),
            {**e, q_ddot_d: qdd_13, X_ddot_d_vec: xdd_12},
            note="(5) for the desired acceleration, then (12) in vector form.",
        ),
        14: Derivation(
            14,
            sp.Eq(tau, _mm(D, q_ddot_d) + H + G + _mm(J.T, F_vec)),
            {**e, tau: tau_14, q_ddot_d: qdd_13, X_ddot_d_vec: xdd_12},
            note="(1) solved for tau with qddot = qddot_d of (13).",
        ),
    }
