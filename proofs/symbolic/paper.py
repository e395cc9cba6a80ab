"""The paper AS PRINTED: its equations, tables and checkable sentences, as data.

Nothing here is derived. Each entry transcribes one numbered equation exactly as printed,
mistakes included, with sympy constructors (no string parsing); :mod:`proofs.symbolic.derivations`
derives the same objects from the model and :mod:`proofs.symbolic.verdicts` compares the two.
A transcription is never edited to make a check pass.

How an equation is transcribed
------------------------------
* a printed value ``lhs = expr`` is the expression ``expr`` (the left side is in ``latex``);
* a printed relation whose sides are both functions of the state (``a = b``, or a chain
  ``a = b = c``) is an ``Eq`` or a ``Tuple`` of ``Eq``;
* several printed lines of one number are a ``Tuple`` (different quantities) or a
  ``Piecewise`` with the printed cases (one quantity, ``if K_d != 0`` / ``if K_d = 0``);
* a switching law is a ``Piecewise`` whose conditions are the printed ones;
* a printed number is an exact ``Rational`` with the printed digits (``decimals`` of them);
* an inequality is a sympy relational;
* a line that states a definition only, or is not an equation of the model, has
  ``expression=None`` and says why in ``reason``.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .symbols import (
    FF,
    N_0,
    B,
    B_d,
    B_dmat,
    B_e,
    D,
    E,
    F,
    F_ext,
    F_ext_vec,
    F_vec,
    FF_vec,
    G,
    H,
    J,
    J_dot,
    K,
    K_d,
    K_dmat,
    K_e,
    M,
    M_d,
    M_dmat,
    S,
    S_dot,
    S_dot1,
    S_dot2,
    X,
    X_ddot_d_vec,
    X_ddot_vec,
    X_dot_vec,
    X_ref,
    X_s,
    X_vec,
    Xddot,
    Xddot_d,
    Xddot_ref,
    Xdot,
    Xdot_ref,
    bandwidth,
    f,
    ff,
    ff_max,
    ff_min,
    k,
    k_max,
    k_min,
    m,
    m_max,
    m_min,
    q_ddot,
    q_ddot_d,
    q_dot,
    s,
    tau,
    v_ref,
    x,
    x_dot_vec,
    x_e,
    x_inf,
    x_max,
    x_vec,
    xddot,
    xdot,
    xdot_max,
)

__all__ = ["Printed", "PrintedTable", "EQUATIONS", "TABLES", "QUOTES", "GLOSSARY", "printed"]

half = sp.Rational(1, 2)
inv = sp.Inverse


def _mm(*factors: sp.Basic) -> sp.MatMul:
    """A matrix product kept exactly as printed (no canonical reordering)."""
    return sp.MatMul(*factors, evaluate=False)


GLOSSARY: dict[str, str] = {
    "M_d": "desired (impedance) mass",
    "B_d": "desired damping",
    "K_d": "desired stiffness",
    "ff": "feedforward term (FF)",
    "K_e": "environment stiffness",
    "B_e": "environment damping",
    "x_e": "position of the environment's surface",
    "x": "position (positive into the environment)",
    "xdot": "velocity",
    "xddot": "acceleration",
    "x3": "third derivative of x",
    "f": "contact force (on the environment in (20), (63), (68); the reaction on the robot in (15))",
    "F": "external force on the robot",
    "F_ext": "external force, as used in (12)-(14)",
    "x_inf": "final position",
    "f_inf": "final force",
    "xdot_inf": "final velocity",
    "v_ref": "reference velocity",
    "s": "Laplace variable",
    "M, B, K": "mass, damping, stiffness",
    "X(s)": "Laplace transform of x",
    "E": "total energy",
    "k, m": "stiffness and mass of (26)",
    "x_max, xdot_max": "extreme position and velocity",
    "V": "Lyapunov-like function",
    "S, Sdot": "switching function and its derivative",
    "m_min, m_max": "switched masses",
    "k_min, k_max": "switched stiffnesses",
    "ff_min, ff_max": "switched feedforwards",
    "N_0": "noise density [ug/sqrt(Hz)]",
    "B_w": "bandwidth [Hz]",
    "tau": "joint torques",
    "J, Jdot": "Jacobian and its derivative",
    "D": "joint inertia matrix",
    "H": "centrifugal and Coriolis torques",
    "G": "gravity torques",
    "q": "joint positions",
    "X": "Cartesian position",
    "FF": "feedforward vector",
}


@dataclass(frozen=True)
class Printed:
    """One numbered equation as printed.

    Parameters
    ----------
    number
        The paper's equation number.
    expression
        The printed content as a sympy object (see the module docstring), or ``None``.
    latex
        The printed LaTeX, for display.
    symbols
        Keys of :data:`GLOSSARY` for the symbols that appear.
    reason
        Why ``expression`` is ``None`` (or a remark on the transcription).
    decimals
        For printed numbers: how many decimals were printed.
    """

    number: int
    expression: sp.Basic | None
    latex: str
    symbols: tuple[str, ...] = ()
    reason: str = ""
    decimals: int | None = None

    @property
    def meaning(self) -> dict[str, str]:
        """The meaning of each symbol of the entry."""
        return {name: GLOSSARY[name] for name in self.symbols}


@dataclass(frozen=True)
class PrintedTable:
    """A sign table as printed (Tables 1-5): rows ``(label, before, after)``."""

    number: int
    caption: str
    rows: tuple[tuple[str, str, str], ...]


_IMP = ("M_d", "B_d", "K_d", "ff", "K_e", "B_e", "x_e", "x", "xdot")
_ROBOT = ("tau", "J, Jdot", "D", "H", "G", "q", "F")
_Bt = B_d + B_e  # "B_d + B_e" as printed
_Kt = K_d + K_e


def _acc(feed: sp.Expr) -> sp.Expr:
    """The printed right side shared by (34), (46), (61), (62), (66), (67)."""
    return (feed + K_e * x_e) / M_d - _Bt / M_d * xdot - _Kt / M_d * x


_EQ36_VDOT = (
    (ff + K_e * x_e) / M_d * xdot
    - _Bt / M_d * xdot**2
    - _Kt / M_d * x * xdot
    + xdot * (x - (ff + K_e * x_e) / _Kt)
)
_EQ51_SIGMA = -1 / M_d * xdot * x + xdot * (ff + K_e * x_e) / _Kt**2

_ENTRIES: tuple[Printed, ...] = (
    Printed(
        1,
        sp.Eq(tau - _mm(J.T, F_vec), D * q_ddot + H + G),
        r"\tau - J^T(q)F = D(q)\ddot{q} + H(q,\dot{q}) + G(q)",
        _ROBOT,
    ),
    Printed(
        2,
        sp.Eq(q_ddot, _mm(inv(D), tau - J.T * F_vec - H - G)),
        r"\ddot{q} = D^{-1}(q)(\tau - J^T(q)F - H(q,\dot{q}) - G(q))",
        _ROBOT,
    ),
    Printed(3, sp.Eq(X_dot_vec, J * q_dot), r"\dot{X} = J(q)\dot{q}", ("J, Jdot", "q", "X")),
    Printed(
        4,
        sp.Eq(X_ddot_vec, J * q_ddot + J_dot * q_dot),
        r"\ddot{X} = J(q)\ddot{q} + \dot{J}(q)\dot{q}",
        ("J, Jdot", "q", "X"),
    ),
    Printed(
        5,
        sp.Eq(q_ddot, inv(J) * X_ddot_vec - _mm(inv(J), J_dot, q_dot)),
        r"\ddot{q} = J^{-1}(q)\ddot{X} - J^{-1}(q)\dot{J}(q)\dot{q}",
        ("J, Jdot", "q", "X"),
    ),
    Printed(
        6,
        sp.Eq(X_ddot_vec, _mm(J, inv(D), tau - J.T * F_vec - H - G) + J_dot * q_dot),
        r"\ddot{X} = J(q)D^{-1}(q)(\tau - J^T(q)F - H(q,\dot{q}) - G(q)) + \dot{J}(q)\dot{q}",
        _ROBOT + ("X",),
    ),
    Printed(
        7,
        sp.Tuple(
            sp.Eq(X_ddot_vec, _mm(-1, J, inv(D), J.T, F_vec)),
            sp.Eq(F_vec, _mm(-1, inv(_mm(J, inv(D), J.T)), X_ddot_vec)),
            sp.Eq(F_vec, _mm(-1, inv(J.T), D, inv(J), X_ddot_vec)),
        ),
        r"\ddot{X} = -J D^{-1} J^T F \Leftrightarrow F = -(J D^{-1} J^T)^{-1}\ddot{X}"
        r" = -J^{-T} D J^{-1}\ddot{X} = M(q)\ddot{X}",
        _ROBOT + ("X",),
    ),
    Printed(8, _mm(-1, inv(J.T), D, inv(J)), r"M(q) = -J(q)^{-T}D(q)J^{-1}(q)", ("J, Jdot", "D")),
    Printed(
        9,
        sp.Tuple((M * s**2 * X_s + B * s * X_s + K * X_s) / (s * X_s), M * s + B + K / s),
        r"Z(s) = \frac{f(s)}{v(s)} = \frac{Ms^2X(s) + BsX(s) + KX(s)}{sX(s)} = Ms + B + \frac{K}{s}",
        ("M, B, K", "s", "X(s)"),
    ),
    Printed(
        10,
        sp.Tuple(
            sp.Eq(F, M_d * (Xddot - Xddot_ref) + B_d * (Xdot - Xdot_ref) + K_d * (X - X_ref)),
            sp.Eq(F, M_d * Xddot + B_d * (Xdot - Xdot_ref) + K_d * (X - X_ref)),
            sp.Eq(F, M_d * Xddot + B_d * Xdot + K_d * (X - X_ref)),
            sp.Eq(F, B_d * Xdot + K_d * (X - X_ref)),
            sp.Eq(F, B_d * (Xdot - Xdot_ref) + K_d * (X - X_ref)),
            sp.Eq(F, M_d * Xddot + B_d * Xdot),
        ),
        r"F = M_d(\ddot{X}-\ddot{X}_{ref}) + B_d(\dot{X}-\dot{X}_{ref}) + K_d(X-X_{ref}),\ \ldots,"
        r"\ F = M_d\ddot{X} + B_d\dot{X}",
        ("M_d", "B_d", "K_d", "F", "X"),
        reason="six formulations quoted from the literature: definitions, nothing to derive",
    ),
    Printed(
        11,
        sp.Tuple(
            sp.Eq(F, M_d * Xddot - M_d * Xddot_ref + B_d * Xdot - B_d * Xdot_ref + K_d * X - K_d * X_ref),
            sp.Eq(F, M_d * Xddot + B_d * Xdot + K_d * X - FF),
        ),
        r"F = M_d\ddot{X} - M_d\ddot{X}_{ref} + B_d\dot{X} - B_d\dot{X}_{ref} + K_dX - K_dX_{ref}"
        r" \Leftrightarrow F = M_d\ddot{X} + B_d\dot{X} + K_dX - FF",
        ("M_d", "B_d", "K_d", "F", "X", "FF"),
    ),
    Printed(
        12,
        sp.Eq(Xddot_d, (F_ext + FF - B_d * Xdot - K_d * X) / M_d),
        r"\ddot{X}_d = M_d^{-1}(F_{ext} + FF - B_d\dot{X} - K_dX)",
        ("M_d", "B_d", "K_d", "F_ext", "X"),
    ),
    Printed(
        13,
        sp.Tuple(
            sp.Eq(q_ddot_d, _mm(inv(J), X_ddot_d_vec - J_dot * q_dot)),
            sp.Eq(
                q_ddot_d,
                _mm(
                    inv(J),
                    _mm(inv(M_dmat), F_ext_vec + FF_vec - B_dmat * x_dot_vec - K_dmat * x_vec)
                    - J_dot * q_dot,
                ),
            ),
        ),
        r"\ddot{q}_d = J^{-1}(\ddot{X}_d - \dot{J}\dot{q}) = J^{-1}(M_d^{-1}(F_{ext} + FF - B_d\dot{x}"
        r" - K_d x) - \dot{J}\dot{q})",
        _ROBOT + ("X", "M_d", "B_d", "K_d"),
        reason="the second line is printed with lower-case x, xdot (transcribed as such)",
    ),
    Printed(
        14,
        sp.Eq(
            tau,
            _mm(
                D,
                inv(J),
                _mm(inv(M_dmat), F_ext_vec + FF_vec - B_dmat * X_dot_vec - K_dmat * X_vec) - J_dot * q_dot,
            )
            + H
            + G
            + _mm(J.T, F_vec),
        ),
        r"\tau = DJ^{-1}(M_d^{-1}(F_{ext} + FF - B_d\dot{X} - K_dX) - \dot{J}\dot{q}) + H + G + J^TF",
        _ROBOT + ("X", "M_d", "B_d", "K_d"),
    ),
    Printed(15, -K_e * (x - x_e) - B_e * xdot, r"f = -K_e(x - x_e) - B_e\dot{x}", ("f", "K_e", "B_e", "x_e")),
    Printed(
        16,
        sp.Eq(ff + K_e * x_e, M_d * xddot + _Bt * xdot + _Kt * x),
        r"ff + K_e x_e = M_d \ddot{x} + (B_d + B_e)\dot{x} + (K_d + K_e)x",
        _IMP + ("xddot",),
    ),
    Printed(
        17,
        sp.FiniteSet(
            (-_Bt + sp.sqrt(_Bt**2 - 4 * _Kt * M_d)) / (2 * M_d),
            (-_Bt - sp.sqrt(_Bt**2 - 4 * _Kt * M_d)) / (2 * M_d),
        ),
        r"s_{1,2} = \frac{-(B_d + B_e) \pm \sqrt{(B_d + B_e)^2 - 4(K_d + K_e)M_d}}{2M_d}",
        ("M_d", "B_d", "K_d", "K_e", "B_e", "s"),
    ),
    Printed(
        18, _Bt**2 - 4 * _Kt * M_d, r"(B_d + B_e)^2 - 4(K_d + K_e)M_d", ("M_d", "B_d", "K_d", "K_e", "B_e")
    ),
    Printed(
        19,
        sp.Piecewise(((ff + _Kt * x_e) / _Kt, sp.Ne(K_d, 0)), ((ff + K_e * x_e) / K_e, sp.Eq(K_d, 0))),
        r"x_\infty = \frac{ff + (K_d + K_e)x_e}{K_d + K_e}\ \text{if } K_d \neq 0;\quad"
        r" x_\infty = \frac{ff + K_e x_e}{K_e}\ \text{if } K_d = 0",
        ("x_inf", "ff", "K_d", "K_e", "x_e"),
    ),
    Printed(20, K_e * (x_inf - x_e), r"f_\infty = K_e(x_\infty - x_e)", ("f_inf", "x_inf", "K_e", "x_e")),
    Printed(
        21,
        sp.Piecewise((K_e * (ff + K_d * x_e) / _Kt, sp.Ne(K_d, 0)), (ff, sp.Eq(K_d, 0))),
        r"f_\infty = K_e \frac{ff + K_d x_e}{K_d + K_e}\ \text{if } K_d \neq 0;\quad"
        r" f_\infty = ff\ \text{if } K_d = 0",
        ("f_inf", "ff", "K_d", "K_e", "x_e"),
    ),
    Printed(
        22,
        sp.Eq(ff, M_d * xddot + B_d * xdot + K_d * x),
        r"ff = M_d \ddot{x} + B_d \dot{x} + K_d x",
        ("M_d", "B_d", "K_d", "ff", "x", "xdot", "xddot"),
    ),
    Printed(
        23,
        sp.Tuple(ff / K_d, ff / B_d),
        r"x_\infty = \frac{ff}{K_d}\ (K_d \neq 0);\quad \dot{x}_\infty = \frac{ff}{B_d}\ (K_d = 0"
        r" \wedge B_d \neq 0)",
        ("x_inf", "xdot_inf", "ff", "K_d", "B_d"),
    ),
    Printed(24, ff / v_ref, r"B_d = \frac{ff}{v_{ref}}", ("B_d", "ff", "v_ref")),
    Printed(
        25,
        sp.StrictLessThan(M_d, _Bt**2 / (4 * _Kt)),
        r"M_d < \frac{(B_d + B_e)^2}{4(K_d + K_e)}",
        ("M_d", "B_d", "K_d", "K_e", "B_e"),
    ),
    Printed(
        26,
        half * k * x**2 + half * m * xdot**2,
        r"E = E_k + E_p = \frac{1}{2}kx^2 + \frac{1}{2}m\dot{x}^2",
        ("E", "k, m", "x", "xdot"),
    ),
    Printed(27, half * k * x_max**2, r"E = E_p = \frac{1}{2}kx_{\max}^2", ("E", "k, m", "x_max, xdot_max")),
    Printed(
        28,
        sp.FiniteSet(sp.sqrt(2 * E / k), -sp.sqrt(2 * E / k)),
        r"x_{\text{extreme}} = \pm \sqrt{\frac{2E}{k}}",
        ("E", "k, m"),
    ),
    Printed(
        29,
        half * m * xdot_max**2,
        r"E = E_k = \frac{1}{2}m\dot{x}_{\max}^2",
        ("E", "k, m", "x_max, xdot_max"),
    ),
    Printed(
        30,
        sp.FiniteSet(sp.sqrt(2 * E / m), -sp.sqrt(2 * E / m)),
        r"\dot{x}_{\text{extreme}} = \pm \sqrt{\frac{2E}{m}}",
        ("E", "k, m"),
    ),
    Printed(
        31,
        half * xdot**2 + half * (x**2 - x_inf) ** 2,
        r"V = \frac{1}{2} \dot{x}^2 + \frac{1}{2} (x^2 - x_\infty)^2",
        ("V", "x", "xdot", "x_inf"),
    ),
    Printed(
        32,
        xddot * xdot + xdot * (x - x_inf),
        r"\dot{V} = \ddot{x}\dot{x} + \dot{x}(x - x_\infty)",
        ("V", "x", "xdot", "xddot", "x_inf"),
    ),
    Printed(
        33,
        sp.Eq(M_d * xddot + _Bt * xdot + _Kt * x, ff + K_e * x_e),
        r"M_d \ddot{x} + (B_d + B_e) \dot{x} + (K_d + K_e) x = ff + K_e x_e",
        _IMP + ("xddot",),
    ),
    Printed(
        34,
        _acc(ff),
        r"\ddot{x} = \frac{ff + K_e x_e}{M_d} - \frac{B_d + B_e}{M_d} \dot{x}"
        r" - \frac{K_d + K_e}{M_d} x",
        _IMP + ("xddot",),
    ),
    Printed(
        35,
        (ff + K_e * x_e) / M_d * xdot - _Bt / M_d * xdot**2 - _Kt / M_d * x * xdot + xdot * (x - x_inf),
        r"\dot{V} = \frac{ff + K_e x_e}{M_d} \dot{x} - \frac{B_d + B_e}{M_d} \dot{x}^2"
        r" - \frac{K_d + K_e}{M_d} x \dot{x} + \dot{x}(x - x_\infty)",
        _IMP + ("V", "x_inf"),
    ),
    Printed(
        36,
        _EQ36_VDOT,
        r"\dot{V} = \frac{ff + K_e x_e}{M_d} \dot{x} - \frac{B_d + B_e}{M_d} \dot{x}^2"
        r" - \frac{K_d + K_e}{M_d} x \dot{x} + \dot{x} \left(x - \frac{ff + K_e x_e}{K_d + K_e} \right)",
        _IMP + ("V",),
    ),
    Printed(
        37,
        -(ff + K_e * x_e) / M_d**2 * xdot + _Bt / M_d**2 * xdot**2 + _Kt / M_d**2 * x * xdot,
        r"\frac{\partial \dot{V}}{\partial M_d} = - \frac{ff + K_e x_e}{M_d^2} \dot{x}"
        r" + \frac{B_d + B_e}{M_d^2} \dot{x}^2 + \frac{K_d + K_e}{M_d^2} x \dot{x}",
        _IMP + ("V",),
    ),
    Printed(
        38,
        -xddot / M_d,
        r"\frac{\partial \dot{V}}{\partial M_d} = - \frac{\ddot{x}}{M_d}",
        ("V", "M_d", "xddot"),
    ),
    Printed(
        39,
        sp.Piecewise((m_min, xddot < 0), (m_max, xddot > 0)),
        r"M_d = \begin{cases} m_{\min} & \text{if } \ddot{x} < 0 \\ m_{\max} & \text{if } \ddot{x} > 0"
        r" \end{cases}",
        ("M_d", "m_min, m_max", "xddot"),
    ),
    Printed(40, sp.Eq(S, 0), r"S = 0", ("S, Sdot",), reason="definition of the switching surface"),
    Printed(
        41,
        sp.And(S < 0, S_dot > 0),
        r"S < 0 \text{ and } \dot{S} > 0",
        ("S, Sdot",),
        reason="one of the four cases off the surface: a definition",
    ),
    Printed(
        42,
        sp.And(S > 0, S_dot < 0),
        r"S > 0 \text{ and } \dot{S} < 0",
        ("S, Sdot",),
        reason="one of the four cases off the surface: a definition",
    ),
    Printed(
        43,
        sp.And(S > 0, S_dot > 0),
        r"S > 0 \text{ and } \dot{S} > 0",
        ("S, Sdot",),
        reason="one of the four cases off the surface: a definition",
    ),
    Printed(
        44,
        sp.And(S < 0, S_dot < 0),
        r"S < 0 \text{ and } \dot{S} < 0",
        ("S, Sdot",),
        reason="one of the four cases off the surface: a definition",
    ),
    Printed(45, sp.Tuple(xdot, xddot), r"S_1 = \dot{x} = 0,\quad S_2 = \ddot{x} = 0", ("xdot", "xddot")),
    Printed(
        46,
        sp.Tuple(sp.Eq(S_dot1, xddot), sp.Eq(xddot, _acc(ff))),
        r"\dot{S}_1 = \ddot{x} = \frac{ff + K_e x_e}{M_d} - \frac{B_d + B_e}{M_d} \dot{x}"
        r" - \frac{K_d + K_e}{M_d} x",
        _IMP + ("xddot", "S, Sdot"),
    ),
    Printed(
        47,
        sp.Tuple(sp.Eq(S_dot2, xddot), sp.Eq(xddot, -_Bt / M_d * xddot - _Kt / M_d * xdot)),
        r"\dot{S}_2 = \ddot{x} = -\frac{B_d + B_e}{M_d} \ddot{x} - \frac{K_d + K_e}{M_d} \dot{x}",
        _IMP + ("xddot", "S, Sdot"),
    ),
    Printed(
        48,
        -_Kt / M_d * xdot,
        r"\ddot{x} \approx 0;\quad \frac{B_d + B_e}{M_d} \ddot{x} \ll \frac{K_d + K_e}{M_d} \dot{x};\quad"
        r" \dot{S}_2 \approx -\frac{K_d + K_e}{M_d} \dot{x}",
        _IMP + ("xddot", "S, Sdot"),
        reason="transcribed: the resulting approximation of Sdot_2 (third line)",
    ),
    Printed(
        49,
        N_0 * sp.sqrt(sp.Rational(16, 10) * bandwidth),
        r"N = N_0 \sqrt{1.6B}",
        ("N_0", "B_w"),
        reason="the ADXL330 datasheet's noise formula: a fact about the sensor, not the model",
    ),
    Printed(
        50,
        sp.Rational(4272, 10**5),
        r"N = 350 \times 10^{-6} \sqrt{1.6 \times 10000} = 0.04272g",
        ("N_0", "B_w"),
        decimals=5,
    ),
    Printed(
        51,
        _EQ51_SIGMA,
        r"\frac{\partial \dot{V}}{\partial K_d} = -\frac{1}{M_d} \dot{x}x + \dot{x}"
        r" \frac{ff + K_e x_e}{(K_d + K_e)^2}",
        _IMP + ("V",),
    ),
    Printed(
        52,
        sp.Piecewise((k_max, _EQ51_SIGMA < 0), (k_min, _EQ51_SIGMA > 0)),
        r"K_d = \begin{cases} k_{\max} & \text{if } -\frac{1}{M_d} \dot{x}x + \dot{x}"
        r" \frac{ff + K_e x_e}{(K_d + K_e)^2} < 0 \\ k_{\min} & \text{if } -\frac{1}{M_d} \dot{x}x"
        r" + \dot{x} \frac{ff + K_e x_e}{(K_d + K_e)^2} > 0 \end{cases}",
        _IMP + ("k_min, k_max",),
    ),
    Printed(
        53,
        -1 / M_d * xdot**2,
        r"\frac{\partial \dot{V}}{\partial B_d} = -\frac{1}{M_d} \dot{x}^2",
        ("V", "M_d", "xdot"),
    ),
    Printed(
        54,
        xdot / M_d - xdot / _Kt,
        r"\frac{\partial \dot{V}}{\partial ff} = \frac{\dot{x}}{M_d}"
        r" - \frac{\dot{x}}{K_d + K_e}",
        ("V", "M_d", "K_d", "K_e", "xdot"),
    ),
    Printed(
        55,
        xdot / M_d,
        r"M_d \ll K_d + K_e \Rightarrow \frac{\partial \dot{V}}{\partial ff} \approx"
        r" \frac{\dot{x}}{M_d}",
        ("V", "M_d", "xdot"),
    ),
    Printed(
        56,
        sp.Piecewise((ff_max, xdot < 0), (ff_min, xdot > 0)),
        r"ff = \begin{cases} ff_{\max} & \text{if } \dot{x} < 0 \\ ff_{\min} & \text{if } \dot{x} > 0"
        r" \end{cases}",
        ("ff", "ff_min, ff_max", "xdot"),
    ),
    Printed(57, xdot, r"S = \dot{x} = 0", ("S, Sdot", "xdot")),
    Printed(
        58, sp.Tuple(sp.Eq(S_dot, xddot), sp.Eq(xddot, 0)), r"\dot{S} = \ddot{x} = 0", ("S, Sdot", "xddot")
    ),
    Printed(
        59,
        None,
        r"\dot{x}(t_{sw-}) > 0 \wedge \dot{x}(t_{sw+}) < 0",
        ("xdot",),
        reason="defines the crossing direction (+ to -) that is analysed next",
    ),
    Printed(
        60,
        sp.Tuple(ff_min, ff_max),
        r"ff(t_{sw-}) = ff_{min} \wedge ff(t_{sw+}) = ff_{max}",
        ("ff", "ff_min, ff_max"),
    ),
    Printed(
        61,
        _acc(ff_min),
        r"\ddot{x}(t_{sw-}) = \frac{ff_{min} + K_e x_e}{M_d} - \frac{B_d + B_e}{M_d}"
        r" \dot{x} - \frac{K_d + K_e}{M_d} x < 0",
        _IMP + ("ff_min, ff_max",),
        reason="the value; the sign '< 0' is checked as a claim",
    ),
    Printed(
        62,
        _acc(ff_max),
        r"\ddot{x}(t_{sw+}) = \frac{ff_{max} + K_e x_e}{M_d} - \frac{B_d + B_e}{M_d}"
        r" \dot{x} - \frac{K_d + K_e}{M_d} x > 0",
        _IMP + ("ff_min, ff_max",),
        reason="the value; the sign '> 0' (the sliding condition) is checked as a claim",
    ),
    Printed(
        63,
        sp.Tuple((ff_max + K_e * x_e) / M_d - K_e / M_d * x, (ff_max - f) / M_d),
        r"\ddot{x}(t_{sw+}) = \frac{ff_{max} + K_e x_e}{M_d} - \frac{K_e}{M_d} x > 0 \Leftrightarrow"
        r" \frac{ff_{max} - f}{M_d} > 0",
        _IMP + ("ff_min, ff_max", "f"),
        reason="the two printed values; the sign '> 0' is checked as a claim",
    ),
    Printed(
        64,
        None,
        r"\dot{x}(t_{sw-}) < 0 \wedge \dot{x}(t_{sw+}) > 0",
        ("xdot",),
        reason="defines the crossing direction (- to +) that is analysed next",
    ),
    Printed(
        65,
        sp.Tuple(ff_max, ff_min),
        r"ff(t_{sw-}) = ff_{max} \wedge ff(t_{sw+}) = ff_{min}",
        ("ff", "ff_min, ff_max"),
    ),
    Printed(
        66,
        _acc(ff_max),
        r"\ddot{x}(t_{sw-}) = \frac{ff_{max} + K_e x_e}{M_d} - \frac{B_d + B_e}{M_d}"
        r" \dot{x} - \frac{K_d + K_e}{M_d} x > 0",
        _IMP + ("ff_min, ff_max",),
        reason="the value; the sign '> 0' is checked as a claim",
    ),
    Printed(
        67,
        _acc(ff_min),
        r"\ddot{x}(t_{sw+}) = \frac{ff_{min} + K_e x_e}{M_d} - \frac{B_d + B_e}{M_d}"
        r" \dot{x} - \frac{K_d + K_e}{M_d} x < 0",
        _IMP + ("ff_min, ff_max",),
        reason="the value; the sign '< 0' (the sliding condition) is checked as a claim",
    ),
    Printed(
        68,
        sp.Tuple((ff_min + K_e * x_e) / M_d - K_e / M_d * x, (ff_min - f) / M_d),
        r"\ddot{x}(t_{sw+}) = \frac{ff_{min} + K_e x_e}{M_d} - \frac{K_e}{M_d} x < 0 \Leftrightarrow"
        r" \frac{ff_{min} - f}{M_d} < 0",
        _IMP + ("ff_min, ff_max", "f"),
        reason="the two printed values; the sign '< 0' is checked as a claim",
    ),
    Printed(
        69,
        (f - ff_min) / 2,
        r"ff_{max} = \frac{f - ff_{min}}{2}",
        ("ff_min, ff_max", "f"),
        reason="a design choice for the readjusted ff_max, not a consequence of the model",
    ),
    Printed(
        70,
        sp.Eq(ff, M_d * xddot + B_d * xdot),
        r"ff = M_d \ddot{x} + B_d \dot{x}",
        ("ff", "M_d", "B_d", "xdot", "xddot"),
    ),
)

EQUATIONS: dict[int, Printed] = {entry.number: entry for entry in _ENTRIES}
"""Every numbered equation (1)-(70), as printed."""

TABLES: dict[int, PrintedTable] = {
    1: PrintedTable(
        1,
        "acceleration changes its sign from positive to negative",
        (
            ("Acceleration", ">0", "<0"),
            ("Velocity", ">0", ">0"),
            (r"\dot{x}\ddot{x}", ">0", "<0"),
            ("mass", "m_max", "m_min"),
        ),
    ),
    2: PrintedTable(
        2,
        "acceleration changes its sign from negative to positive",
        (
            ("Acceleration", "<0", ">0"),
            ("Velocity", "<0", "<0"),
            (r"\dot{x}\ddot{x}", ">0", "<0"),
            ("mass", "m_max", "m_min"),
        ),
    ),
    3: PrintedTable(
        3,
        "velocity changes its sign from positive to negative",
        (
            ("Velocity", ">0", "<0"),
            ("Acceleration", "<0", "<0"),
            (r"\ddot{x}", "<0", ">0"),
            ("mass", "m_min", "m_max"),
        ),
    ),
    4: PrintedTable(
        4,
        "velocity changes its sign from negative to positive",
        (
            ("Velocity", "<0", ">0"),
            ("Acceleration", ">0", ">0"),
            (r"\ddot{x}", "<0", ">0"),
            ("mass", "m_min", "m_max"),
        ),
    ),
    5: PrintedTable(
        5,
        "the two phases of a rebound (first phase, second phase)",
        (
            ("Acceleration", ">0", ">0"),
            ("Velocity", "<0", ">0"),
            (r"\ddot{x}", "<0", ">0"),
            ("mass", "m_min", "m_max"),
        ),
    ),
}
"""Tables 1-5 as printed; for Table 5 the two columns are the first and second phase."""

QUOTES: dict[str, str] = {
    "damped-parameters": "In order to make the system as damped as possible, it is convenient to assign a "
    "high value to B_d and low values to M_d and K_d.",
    "kd-zero-force": "choosing K_d = 0 not only damps the system, but also allows us to reach the reference "
    "value of force regardlessly of the characteristics of the environment.",
    "25-underdamped": "If the stiffness of the environment is known, the value of the mass that makes the "
    "system underdamped may be obtained from (18)",
    "ellipse-axes": "It is obvious from (28) that decreasing k will make ellipse higher and from (30) that "
    "decreasing the mass will make it wider",
    "quadrant-switching": "Assigning a high mass and low stiffness in the second and fourth quadrant, and "
    "doing the opposite in the first and the third one, the system will be closer "
    "to the equilibrium point every time it intersects any of the axes.",
    "8-inertia": "M(q) ... Represents the real Cartesian inertia matrix of the system, i.e. the relation "
    "between the force and the acceleration.",
    "31-distance": "It represents the Euclidian distance from the equilibrium point x_inf in the phase "
    "plane.",
    "31-any-quadratic": "Any quadratic function of velocity and distance of the origin would have the same "
    "effect.",
    "39-derivative": "It should be noticed that xddot corresponds to the derivative of the square of the "
    "velocity and thus of the kinetic energy.",
    "tables-1-4": "Summarizing, the mass switches to: m_min when the acceleration changes its sign; m_max "
    "when the velocity changes its sign.",
    "opposite-signs": "If their signs are opposite, the distance is increasing.",
    "46-no-sliding": "the switching of the mass cannot change the sign of the surface nor provoke the "
    "appearance of a sliding regime.",
    "48-no-sliding": "the switching of the mass would not change the sign of the derivative of the surface "
    "S_2, and thus there cannot be sliding regime in this surface.",
    "noise-100k": "a value of r.m.s. noise of 0.14g has been obtained for 100 KHz",
    "noise-1M": "and 0.44272g for 1MHz.",
    "52-needs-ke": "the criteria depend on the environment stiffness ... the switching of the stiffness "
    "according to (52) cannot be implemented.",
    "53-dissipative": "Since it is always negative, this term is always dissipative. As consequence, the "
    "switching of the damping does not improve the performance of the impact control.",
    "55-mass-small": "Since in the practical robotic applications: M_d << K_d + K_e",
    "61-sign": "xddot < 0, otherwise the first statement could not be satisfied. [(61): xddot(t_sw-) ... "
    "< 0]",
    "62-sliding": "The sliding regime occurs if Sdot changes its sign when the feedforward is switched. "
    "[(62): xddot(t_sw+) ... > 0]",
    "63-lower": "Therefore, a sliding regime happens if the assigned feedforward is lower than the actual "
    "force.",
    "63-alternative": "Another alternative is assigning ff_max a value lower than the actual force.",
    "fig9-sliding": "It happens because the force in the instant of switching is lower than ff_max (1200N).",
    "68-avoid": "Therefore, the sliding regime can be avoided by assigning to ff_min a value higher than the "
    "actual force.",
    "62-reference": "In this case, a solution could be assigning a higher value to ff_min according to (62).",
    "69-smaller": "In this way it is always smaller than the actual force, and condition (63) is not "
    "verified.",
    "69-law": "[implicit in (56) and (69): the readjusted value still plays the role of ff_max, i.e. "
    "ff_max >= ff_min]",
    "table-5": "Therefore the mass is m_min while the robot is rebounding and m_max while it is returning "
    "back to the surface.",
    "phase1-duration": "during the first phase the mass has the value of m_min according to table 5 (In this "
    "simulation it corresponds to 1000 milliseconds).",
    "constant-acceleration": "Since the damping is relatively small compared to the mass and the "
    "feedforward, the acceleration is practically constant during each phase.",
    "mmax-velocity": "increasing m_max the impact velocity is decreased.",
    "mmin-velocity": "decreasing m_min reduces impact velocity. It also makes shorter the time from contact "
    "loss to the new impact.",
    "ff-brake": "[The feedforward] will be high while the robot is bouncing back. Thus the robot will be "
    "stopped faster limiting the traveled distance. ... low when the robot is heading for the "
    "surface ... reach a lower velocity in the instant of the impact.",
    "ffmin-time": "decreasing ff_min, reduces both the impact velocity and the duration the time between the "
    "contact loss and the next impact.",
    "21-tracking": "The value of ff should be selected equal to the reference force in order to achieve "
    "tracking error zero according to (21).",
}
"""Sentences of the paper that make checkable claims, quoted (brackets: context added)."""


def printed(number: int) -> Printed:
    """The printed entry of equation ``number``.

    Raises
    ------
    KeyError
        If the paper has no equation ``number`` (it has (1)-(70)).

    See Also
    --------
    proofs.derive : The derivation of the same equation.
    proofs.check_equation : The two compared.

    Examples
    --------
    >>> from proofs import printed
    >>> printed(39).expression  # law (39) as printed: on the sign of xddot alone
    Piecewise((m_min, xddot < 0), (m_max, xddot > 0))
    """
    try:
        return EQUATIONS[number]
    except KeyError:
        raise KeyError(f"equation: expected a number in 1..70, got {number!r}") from None
