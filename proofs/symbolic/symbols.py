"""The sympy symbols of the paper, with the assumptions the model gives them.

Names follow the paper (``M_d``, ``B_e``, ``x_inf``...). Assumptions matter: the
derivations divide by ``M_d`` and ``K_d + K_e``, so ``M_d`` and ``K_e`` are positive and
``K_d`` is nonnegative (the model's :class:`hybrid.Impedance` and
:class:`hybrid.Environment` validate the same ranges). ``B_d`` is positive because
section 2.3 sets it to ``ff / v_ref`` (eq. 24) and section 4 divides by it.

Two dimensionless conventions are worth stating once:

* ``f`` is the contact force **on the environment**, ``K_e (x - x_e) + B_e xdot``, as in
  eqs. (20), (63), (68) and in :mod:`hybrid`; ``F`` is the external force **on the robot**
  of eq. (11), which in contact is the reaction (15), ``F = -f``.
* ``xddot``, ``x3`` are the second and third time derivatives of ``x`` treated as
  independent symbols; the model relations that tie them to ``(x, xdot)`` are applied
  explicitly where a check needs them.
"""

from __future__ import annotations

import sympy as sp

__all__ = [
    "M_d",
    "B_d",
    "K_d",
    "K_e",
    "B_e",
    "x_e",
    "ff",
    "x",
    "xdot",
    "xddot",
    "x3",
    "t",
    "s",
    "F",
    "f",
    "F_ext",
    "x_inf",
    "f_inf",
    "xdot_inf",
    "v_ref",
    "X_ref",
    "Xdot_ref",
    "Xddot_ref",
    "X",
    "Xdot",
    "Xddot",
    "Xddot_d",
    "FF",
    "E",
    "k",
    "m",
    "x_max",
    "xdot_max",
    "V",
    "Vdot",
    "S",
    "S_dot",
    "S_dot1",
    "S_dot2",
    "m_min",
    "m_max",
    "ff_min",
    "ff_max",
    "k_min",
    "k_max",
    "N_0",
    "bandwidth",
    "v0",
    "d",
    "eps",
    "M",
    "B",
    "K",
    "X_s",
    "N_DOF",
    "tau",
    "J",
    "J_dot",
    "D",
    "H",
    "G",
    "q_dot",
    "q_ddot",
    "q_ddot_d",
    "F_vec",
    "F_ext_vec",
    "FF_vec",
    "X_vec",
    "X_dot_vec",
    "X_ddot_vec",
    "X_ddot_d_vec",
    "x_vec",
    "x_dot_vec",
    "M_dmat",
    "B_dmat",
    "K_dmat",
    "M_q",
]

# impedance (11) and environment (15)
M_d = sp.Symbol("M_d", positive=True)
B_d = sp.Symbol("B_d", positive=True)
K_d = sp.Symbol("K_d", nonnegative=True)
K_e = sp.Symbol("K_e", positive=True)
B_e = sp.Symbol("B_e", nonnegative=True)
x_e = sp.Symbol("x_e", real=True)
ff = sp.Symbol("ff", real=True)

# state and its derivatives
x = sp.Symbol("x", real=True)
xdot = sp.Symbol("xdot", real=True)
xddot = sp.Symbol("xddot", real=True)
x3 = sp.Symbol("x3", real=True)  # third derivative, d^3 x / dt^3
t = sp.Symbol("t", nonnegative=True)
s = sp.Symbol("s")  # Laplace variable

# forces
F = sp.Symbol("F", real=True)  # external force on the robot, eq. (11)
F_ext = sp.Symbol("F_ext", real=True)  # the same force in (12)-(14)
f = sp.Symbol("f", real=True)  # contact force on the environment

# final values (19)-(24)
x_inf = sp.Symbol("x_inf", real=True)
f_inf = sp.Symbol("f_inf", real=True)
xdot_inf = sp.Symbol("xdot_inf", real=True)
v_ref = sp.Symbol("v_ref", positive=True)

# the general impedance (10)-(12), 1-DOF
X = sp.Symbol("X", real=True)
Xdot = sp.Symbol("Xdot", real=True)
Xddot = sp.Symbol("Xddot", real=True)
Xddot_d = sp.Symbol("Xddot_d", real=True)
X_ref = sp.Symbol("X_ref", real=True)
Xdot_ref = sp.Symbol("Xdot_ref", real=True)
Xddot_ref = sp.Symbol("Xddot_ref", real=True)
FF = sp.Symbol("FF", real=True)

# the ideal oscillator of section 3.1, (26)-(30)
E = sp.Symbol("E", positive=True)
k = sp.Symbol("k", positive=True)
m = sp.Symbol("m", positive=True)
x_max = sp.Symbol("x_max", real=True)
xdot_max = sp.Symbol("xdot_max", real=True)

# Lyapunov-like function (31) and switching surfaces (40)-(58)
V = sp.Symbol("V", real=True)
Vdot = sp.Symbol("Vdot", real=True)
S = sp.Symbol("S", real=True)
S_dot = sp.Symbol("Sdot", real=True)
S_dot1 = sp.Symbol("Sdot_1", real=True)
S_dot2 = sp.Symbol("Sdot_2", real=True)

# switched values (39), (52), (56)
m_min = sp.Symbol("m_min", positive=True)
m_max = sp.Symbol("m_max", positive=True)
ff_min = sp.Symbol("ff_min", real=True)
ff_max = sp.Symbol("ff_max", real=True)
k_min = sp.Symbol("k_min", nonnegative=True)
k_max = sp.Symbol("k_max", nonnegative=True)

# accelerometer noise (49)
N_0 = sp.Symbol("N_0", positive=True)
bandwidth = sp.Symbol("B_w", positive=True)

# rebound (section 4)
v0 = sp.Symbol("v_0", positive=True)
d = sp.Symbol("d", positive=True)
eps = sp.Symbol("epsilon", positive=True)

# a generic mass-damper-spring and its Laplace transform, eq. (9)
M = sp.Symbol("M", positive=True)
B = sp.Symbol("B", nonnegative=True)
K = sp.Symbol("K", nonnegative=True)
X_s = sp.Symbol("X(s)")  # Laplace transform of x

# the robot of section 2, eqs. (1)-(8) and (12)-(14): a generic instance with N_DOF joints
N_DOF = 2
tau = sp.MatrixSymbol(r"\tau", N_DOF, 1)
J = sp.MatrixSymbol("J", N_DOF, N_DOF)
J_dot = sp.MatrixSymbol(r"\dot{J}", N_DOF, N_DOF)
D = sp.MatrixSymbol("D", N_DOF, N_DOF)
H = sp.MatrixSymbol("H", N_DOF, 1)
G = sp.MatrixSymbol("G", N_DOF, 1)
q_dot = sp.MatrixSymbol(r"\dot{q}", N_DOF, 1)
q_ddot = sp.MatrixSymbol(r"\ddot{q}", N_DOF, 1)
q_ddot_d = sp.MatrixSymbol(r"\ddot{q}_d", N_DOF, 1)
F_vec = sp.MatrixSymbol("F", N_DOF, 1)
F_ext_vec = sp.MatrixSymbol("F_{ext}", N_DOF, 1)
FF_vec = sp.MatrixSymbol("FF", N_DOF, 1)
X_vec = sp.MatrixSymbol("X", N_DOF, 1)
X_dot_vec = sp.MatrixSymbol(r"\dot{X}", N_DOF, 1)
X_ddot_vec = sp.MatrixSymbol(r"\ddot{X}", N_DOF, 1)
X_ddot_d_vec = sp.MatrixSymbol(r"\ddot{X}_d", N_DOF, 1)
x_vec = sp.MatrixSymbol("x", N_DOF, 1)  # lower case, as printed in the second line of (13)
x_dot_vec = sp.MatrixSymbol(r"\dot{x}", N_DOF, 1)
M_dmat = sp.MatrixSymbol("M_d", N_DOF, N_DOF)
B_dmat = sp.MatrixSymbol("B_d", N_DOF, N_DOF)
K_dmat = sp.MatrixSymbol("K_d", N_DOF, N_DOF)
M_q = sp.MatrixSymbol("M", N_DOF, N_DOF)
