"""The hybrid automaton of a scenario: modes, affine flows, guards, transitions.

A *mode* is a discrete state: contact or free motion (eqs. 16 / 22) times the state of
each switching law (mass (39), feedforward (56), stiffness (52)). Each mode has an affine
flow ``zdot = A_q z + b_q`` on ``z = (x, xdot)`` and a list of *guards*, affine functions
``h(z) = cx x + cv xdot + d`` whose zero sets are the surfaces of the model:

======== ============================================ =====================================
surface  guard                                        used by
======== ============================================ =====================================
``v=0``  ``xdot``                                     laws (39), (52), (56); eq. (45) S_1
``a=0``  ``xddot`` of the mode (affine in z)          law (39); eq. (45) S_2
``x=xe`` ``x - x_e``                                  contact and free motion (eq. 15)
``f=0``  ``K_e (x - x_e) + B_e xdot``                 unilateral contact only
``x=xk`` ``x - M_d (ff + K_e x_e) / (K_d + K_e)^2``   law (52), from eq. (51)
======== ============================================ =====================================

Resets are the identity (position and velocity are continuous across every switch).

The mode that follows an event is chosen as the unique *consistent* mode: the mode whose
own flow, leaving the event state, produces the signs of ``xdot``, ``xddot``, ``x - x_e``,
... from which the switching laws select that same mode (signs are taken from the first
non-vanishing time derivative, so a state on a surface leaves it the way the flow goes).
No consistent mode on ``xdot = 0`` is a Filippov sliding regime.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, NamedTuple

import numpy as np

from .flows import AffineFlow
from .model import FeedforwardSwitching, MassSwitching, StiffnessSwitching
from .scenario import Scenario

__all__ = ["Surface", "Mode", "Guard", "Transition", "HybridAutomaton", "build_automaton", "Selection"]

_EPS = float(np.finfo(float).eps)
_ZERO_TOL = 64.0 * _EPS


class Surface(StrEnum):
    """The surfaces on which events happen (their JSON names are the values)."""

    VELOCITY = "v=0"
    ACCELERATION = "a=0"
    CONTACT = "x=xe"
    FORCE = "f=0"
    STIFFNESS = "x=xk"


@dataclass(frozen=True)
class Mode:
    """A discrete state of the automaton.

    Attributes
    ----------
    contact
        ``True`` in contact (eq. 16), ``False`` in free motion (eq. 22).
    mass, feedforward, stiffness
        The active M_d, ff and K_d.
    mass_state, feedforward_state, stiffness_state
        ``"min"`` / ``"max"`` (``"readjusted"`` for a feedforward changed by a readjust
        policy), or ``None`` when that parameter is not switched.
    """

    contact: bool
    mass: float
    feedforward: float
    stiffness: float
    mass_state: str | None = None
    feedforward_state: str | None = None
    stiffness_state: str | None = None
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_hash", hash((self.contact, self.mass, self.feedforward, self.stiffness,
                                                self.mass_state, self.feedforward_state,
                                                self.stiffness_state)))

    def __hash__(self) -> int:
        return self._hash

    def to_dict(self) -> dict[str, Any]:
        """The mode as JSON: contact, the active parameters and their switching states."""
        return {
            "contact": self.contact,
            "mass": self.mass,
            "feedforward": self.feedforward,
            "stiffness": self.stiffness,
            "mass_state": self.mass_state,
            "feedforward_state": self.feedforward_state,
            "stiffness_state": self.stiffness_state,
        }

    @property
    def label(self) -> str:
        """A short text for messages, e.g. ``"contact M=20(max) ff=1000(min)"``.

        Only the switched parameters are shown.
        """
        parts = ["contact" if self.contact else "free"]
        for name, value, state in (
            ("M", self.mass, self.mass_state),
            ("ff", self.feedforward, self.feedforward_state),
            ("K", self.stiffness, self.stiffness_state),
        ):
            if state is not None:
                parts.append(f"{name}={value:g}({state})")
        return " ".join(parts)


@dataclass(frozen=True)
class Guard:
    """An affine guard ``h(z) = cx x + cv xdot + d`` of one mode.

    ``homogeneous`` is ``True`` when ``h`` is a linear function of ``zdot`` (``xdot`` and
    ``xddot``): along the flow ``zdot(t) = exp(A t) zdot(0)``, so ``h(t)`` solves the
    homogeneous equation and its zeros are known in closed form.
    """

    surface: Surface
    cx: float
    cv: float
    d: float
    homogeneous: bool = False

    def value(self, x: float, v: float) -> float:
        """The guard ``h = cx x + cv xdot + d`` at position ``x`` and velocity ``v``."""
        return self.cx * x + self.cv * v + self.d

    def offset_in(self, flow: AffineFlow) -> float:
        """The constant of the guard in the deviation coordinates of ``flow``."""
        return 0.0 if self.homogeneous and flow.relative else self.d + self.cx * flow.origin

    def is_zero_at(self, x: float, v: float) -> bool:
        """``h(x, v)`` vanishes to rounding (relative to the size of its terms)."""
        terms = abs(self.cx * x) + abs(self.cv * v) + abs(self.d)
        return abs(self.value(x, v)) <= _ZERO_TOL * terms


@dataclass(frozen=True)
class Transition:
    """Crossing ``surface`` from ``source`` so that its guard takes the sign ``direction``
    (+1 or -1) leads to ``target``; the reset is the identity."""

    source: Mode
    surface: Surface
    direction: int
    target: Mode

    reset = staticmethod(lambda x, v: (x, v))


class Signs(NamedTuple):
    """Signs (+1, 0, -1) just after an instant of the signals the laws read."""

    v: int
    a: int
    xe: int
    f: int
    psi: int


class Selection(NamedTuple):
    """The outcome of choosing the mode after an event.

    ``mode`` is ``None`` when no mode is consistent (a sliding regime); ``action`` is
    ``"skipped"`` or ``"readjusted"`` when a feedforward sliding policy acted.
    """

    mode: Mode | None
    action: str | None = None
    memo_key: tuple | None = None


def _sign(x: float) -> int:
    return (x > 0.0) - (x < 0.0)


@dataclass(frozen=True)
class HybridAutomaton:
    """The hybrid automaton of a :class:`~hybrid.Scenario` (see the module docstring).

    Attributes
    ----------
    scenario
        The scenario it was built from.
    modes
        The nominal modes (a readjusted feedforward creates further modes at run time).
    transitions
        For every mode, guard and crossing direction, the mode the laws select, assuming a
        single, transversal crossing (a property, computed on first use).
    """

    scenario: Scenario
    modes: tuple[Mode, ...] = field(init=False)
    _mass_law: MassSwitching | None = field(init=False, repr=False, compare=False)
    _ff_law: FeedforwardSwitching | None = field(init=False, repr=False, compare=False)
    _stiffness_law: StiffnessSwitching | None = field(init=False, repr=False, compare=False)
    _reads_v: bool = field(init=False, repr=False, compare=False)
    _unilateral: bool = field(init=False, repr=False, compare=False)
    _flows: dict = field(init=False, repr=False, compare=False)
    _intern: dict = field(init=False, repr=False, compare=False)
    _selections: dict = field(init=False, repr=False, compare=False)
    _specs: dict = field(init=False, repr=False, compare=False)
    _by_surface: dict = field(init=False, repr=False, compare=False)
    memo: dict = field(init=False, repr=False, compare=False)  # for the engine's own memos
    _guards: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        sc = self.scenario
        object.__setattr__(self, "_mass_law", sc.mass_law)
        object.__setattr__(self, "_ff_law", sc.feedforward_law)
        object.__setattr__(self, "_stiffness_law", sc.stiffness_law)
        object.__setattr__(self, "_reads_v", bool(sc.switching))
        object.__setattr__(self, "_unilateral", sc.environment.contact == "unilateral")
        object.__setattr__(self, "_flows", {})
        object.__setattr__(self, "_intern", {})
        object.__setattr__(self, "_selections", {})
        object.__setattr__(self, "_specs", {})
        object.__setattr__(self, "_by_surface", {})
        object.__setattr__(self, "memo", {})
        object.__setattr__(self, "_guards", {})
        object.__setattr__(self, "modes", tuple(self._nominal_modes()))

    # -- modes and flows --------------------------------------------------------------------
    def _component_options(self) -> tuple[list, list, list]:
        cached = self.__dict__.get("_options")
        if cached is not None:
            return cached
        imp = self.scenario.impedance
        ml: MassSwitching | None = self.scenario.mass_law
        fl: FeedforwardSwitching | None = self.scenario.feedforward_law
        kl: StiffnessSwitching | None = self.scenario.stiffness_law
        masses = [(ml.m_min, "min"), (ml.m_max, "max")] if ml else [(imp.mass, None)]
        ffs = [(fl.ff_min, "min"), (fl.ff_max, "max")] if fl else [(imp.feedforward, None)]
        ks = [(kl.k_min, "min"), (kl.k_max, "max")] if kl else [(imp.stiffness, None)]
        object.__setattr__(self, "_options", (masses, ffs, ks))
        return masses, ffs, ks

    def _nominal_modes(self) -> list[Mode]:
        masses, ffs, ks = self._component_options()
        modes = []
        for contact, (m, ms), (ff, fs), (k, ks_) in itertools.product((False, True), masses, ffs, ks):
            if not contact and ks_ == "max":
                continue  # law (52) acts in contact only; free motion uses k_min
            modes.append(self.mode(contact, m, ff, k, ms, fs, ks_))
        return modes

    def mode(self, contact: bool, mass: float, feedforward: float, stiffness: float,
             mass_state: str | None = None, feedforward_state: str | None = None,
             stiffness_state: str | None = None) -> Mode:
        """The (interned) :class:`Mode` with these values: equal modes are the same object."""
        key = (contact, mass, feedforward, stiffness, mass_state, feedforward_state, stiffness_state)
        mode = self._intern.get(key)
        if mode is None:
            mode = Mode(*key)
            self._intern[key] = mode
        return mode

    def flow(self, mode: Mode) -> AffineFlow:
        """The affine flow of ``mode`` (eq. 16 in contact, eq. 22 in free motion)."""
        flow = self._flows.get(mode)
        if flow is None:
            imp, env = self.scenario.impedance, self.scenario.environment
            K, B, c = mode.stiffness, imp.damping, mode.feedforward
            xp = c / K if K > 0.0 else None
            if mode.contact:
                K, B, c = K + env.stiffness, B + env.damping, c + env.stiffness * env.surface
                # x_inf = (ff + K_e x_e)/(K_d + K_e), written as an offset from the surface so
                # that its rounding cannot put it on the wrong side of x_e
                xp = env.surface + (mode.feedforward - mode.stiffness * env.surface) / K if K > 0.0 else None
            flow = AffineFlow(K / mode.mass, B / mode.mass, c / mode.mass, xp)
            self._flows[mode] = flow
        return flow

    def stiffness_surface(self, mode: Mode) -> float:
        """``x_K = M_d (ff + K_e x_e) / (K_d + K_e)^2``, where sigma_K of (51) changes sign."""
        env = self.scenario.environment
        total = mode.stiffness + env.stiffness
        if total <= 0.0:
            return math.inf
        return mode.mass * (mode.feedforward + env.stiffness * env.surface) / (total * total)

    def guards(self, mode: Mode) -> tuple[Guard, ...]:
        """The guards active in ``mode`` (closed-form ones first)."""
        guards = self._guards.get(mode)
        if guards is None:
            sc, env = self.scenario, self.scenario.environment
            flow = self.flow(mode)
            out = []
            # xdot and xddot are components of zdot(t) = exp(A t) zdot(0): homogeneous
            if sc.switching:
                out.append(Guard(Surface.VELOCITY, 0.0, 1.0, 0.0, True))
            if sc.mass_law:
                out.append(Guard(Surface.ACCELERATION, -flow.k, -flow.beta, flow.u, True))
            out.append(Guard(Surface.CONTACT, 1.0, 0.0, -env.surface))
            if env.contact == "unilateral":
                out.append(Guard(Surface.FORCE, env.stiffness, env.damping, -env.stiffness * env.surface))
            if sc.stiffness_law and mode.contact:
                out.append(Guard(Surface.STIFFNESS, 1.0, 0.0, -self.stiffness_surface(mode)))
            guards = tuple(out)
            self._guards[mode] = guards
        return guards

    def guard(self, mode: Mode, surface: Surface) -> Guard:
        """The guard of ``mode`` on ``surface`` (``KeyError`` if the mode has none)."""
        table = self._by_surface.get(mode)
        if table is None:
            table = {g.surface: g for g in self.guards(mode)}
            self._by_surface[mode] = table
        return table[surface]

    def root_specs(self, mode: Mode) -> tuple:
        """``(guard, cx, cv, d, d_rel, homogeneous)`` per guard of ``mode``, ``d_rel`` being the
        constant in the deviation coordinates of its flow (for the event loop)."""
        specs = self._specs.get(mode)
        if specs is None:
            flow = self.flow(mode)
            specs = tuple((g, g.cx, g.cv, g.d, g.offset_in(flow), g.homogeneous) for g in self.guards(mode))
            self._specs[mode] = specs
        return specs

    # -- the laws ---------------------------------------------------------------------------
    def _signs(self, mode: Mode, ref: Mode | None, x: float, v: float, on: frozenset,
               forced: dict | None, base: tuple[float, float] | None) -> Signs:
        """Signs just after the instant, along the flow of ``mode`` (0 for unread signals).

        ``base = (origin, w)`` is the state as a deviation ``w`` from ``origin`` (exact when
        the run carried it), from which the deviation in this mode's coordinates is formed.
        """
        env = self.scenario.environment
        flow = self.flow(mode)
        w = flow.deviation(x, base)
        sv = sa = sf = spsi = 0
        if self._reads_v:
            sv = sign_after(flow, 0.0, 1.0, 0.0 if Surface.VELOCITY in on else v, w, v)
        if self._mass_law is not None:
            # xddot = g / M_d with g independent of M_d: the surface a = 0 is shared by modes
            # that differ only in their mass
            same_a = Surface.ACCELERATION in on and ref is not None and (
                ref.contact, ref.feedforward, ref.stiffness
            ) == (mode.contact, mode.feedforward, mode.stiffness)
            a0 = flow.accel_rel(w, v)
            if abs(a0) <= _ZERO_TOL * _accel_scale(flow, w, v):
                a0 = 0.0  # on xddot = 0 to rounding: the derivatives decide
            sa = sign_after(flow, -flow.k, -flow.beta, 0.0 if same_a else a0, w, v)
        gap = x - env.surface
        if abs(gap) <= _ZERO_TOL * (abs(x) + abs(env.surface)):
            gap = 0.0
        sxe = sign_after(flow, 1.0, 0.0, 0.0 if Surface.CONTACT in on else gap, w, v)
        if self._unilateral:
            sf = sign_after(flow, env.stiffness, env.damping,
                            0.0 if Surface.FORCE in on else env.force(x, v), w, v)
        if self._stiffness_law is not None:
            psi_mode = ref if ref is not None and ref.contact else mode
            xk = self.stiffness_surface(psi_mode)
            spsi = sign_after(flow, -1.0, 0.0, 0.0 if Surface.STIFFNESS in on else xk - x, w, v)
        signs = Signs(sv, sa, sxe, sf, spsi)
        if forced:
            signs = signs._replace(**forced)
        return signs

    def _law(self, prev: Mode | None, s: Signs, x: float, v: float, nominal: bool,
             cand: Mode | None = None) -> tuple[Mode, str | None]:
        """The mode the switching laws select for the signs ``s`` (and the policy's action).

        A component whose signal stays identically zero is not decided by the law: it keeps
        the value of ``prev`` (hysteresis), or at the start of a run that of ``cand`` (any
        value is then consistent; candidates come with min and free motion first).
        """
        keep = prev if prev is not None else cand
        env, imp = self.scenario.environment, self.scenario.impedance
        if s.xe == 0 and (env.contact == "linear" or s.f == 0):
            contact = keep.contact if keep is not None else False
        elif env.contact == "linear":
            contact = s.xe > 0
        else:
            contact = s.xe > 0 and s.f > 0
        mass, mass_state = imp.mass, None
        ml = self._mass_law
        if ml is not None:
            prod = s.v * s.a
            mass_state = "max" if prod > 0 else "min" if prod < 0 else (keep.mass_state if keep else "min")
            mass = ml.m_max if mass_state == "max" else ml.m_min
        k, k_state = imp.stiffness, None
        kl = self._stiffness_law
        if kl is not None:
            sigma = s.v * s.psi
            undecided = keep.stiffness_state if keep else "min"
            k_state = "max" if sigma < 0 else "min" if sigma > 0 else undecided
            if not contact:
                k_state = "min"
            k = kl.k_max if k_state == "max" else kl.k_min
        ff, ff_state, action = imp.feedforward, None, None
        fl = self._ff_law
        if fl:
            prev_family = None
            if prev is not None:
                prev_family = "min" if prev.feedforward_state == "min" else "max"
            keep_family = None if keep is None else ("min" if keep.feedforward_state == "min" else "max")
            want = "max" if s.v < 0 else "min" if s.v > 0 else (keep_family or "min")
            ff_state = want
            ff = fl.ff_max if want == "max" else fl.ff_min
            if prev is not None and want == prev_family:
                ff, ff_state = prev.feedforward, prev.feedforward_state  # no switch: keep the value
            elif prev is not None and not nominal and fl.sliding != "allow":
                f_env = env.stiffness * (x - env.surface) if contact else 0.0
                margin = ff - k * x - f_env  # M_d xddot(t_sw+) on xdot = 0: (63), (68)
                side_before = 1 if want == "max" else -1
                if _sign(margin) == side_before:  # sliding predicted
                    if fl.sliding == "skip":
                        ff, ff_state, action = prev.feedforward, prev.feedforward_state, "skipped"
                    elif want == "max":
                        ff = readjusted_feedforward(fl, f_env)
                        ff_state, action = "readjusted", "readjusted"
        return self.mode(contact, mass, ff, k, mass_state, ff_state, k_state), action

    def select(self, prev: Mode | None, x: float, v: float, on: frozenset = frozenset(), *,
               nominal: bool = False, forced: dict | None = None,
               base: tuple[float, float] | None = None) -> Selection:
        """Choose the mode that follows the state ``(x, v)`` reached in mode ``prev``.

        Parameters
        ----------
        prev
            The mode before the instant (``None`` at the start of a run).
        on
            The surfaces the state is on (their guards are taken as exactly zero).
        nominal
            Apply the laws without the feedforward sliding policy (the law's own switch).
        forced
            Signs imposed on some signals (used to evaluate the mode across a surface).
        base
            ``(origin, w)``: the state as the deviation ``w = x - origin`` the run carries, so
            that modes with the same equilibrium see it without rounding.
        """
        memo_key = None
        if prev is not None and self._ff_law is None and self._stiffness_law is None:
            # every candidate then differs from prev in the mass alone (contact is decided by
            # the position away from x = x_e): the outcome is a function of the signs along
            # prev's flow, and is memoised on them
            env = self.scenario.environment
            if Surface.CONTACT not in on and Surface.FORCE not in on and x != env.surface and (
                    not self._unilateral or env.force(x, v) != 0.0):
                signs = self._signs(prev, prev, x, v, on, forced, base)
                memo_key = (prev, on, signs, nominal, tuple(sorted(forced.items())) if forced else None)
                hit = self._selections.get(memo_key)
                if hit is not None:
                    return hit
        selection = self._select(prev, x, v, on, nominal, forced, base)
        if memo_key is not None:
            selection = Selection(selection.mode, selection.action, memo_key)
            self._selections[memo_key] = selection
        return selection

    def _select(self, prev: Mode | None, x: float, v: float, on: frozenset, nominal: bool,
                forced: dict | None, base: tuple[float, float] | None) -> Selection:
        consistent: list[tuple[Mode, str | None]] = []
        # the signs do not depend on the mass (xddot = g / M_d, and its derivatives scale
        # with powers of 1 / M_d), except through the force and stiffness surfaces
        memo: dict | None = {} if Surface.FORCE not in on and self._stiffness_law is None else None
        for cand in self._candidates(prev, x, v, on, nominal):
            key = (cand.contact, cand.feedforward, cand.stiffness)
            signs = memo.get(key) if memo is not None else None
            if signs is None:
                signs = self._signs(cand, prev, x, v, on, forced, base)
                if memo is not None:
                    memo[key] = signs
            chosen, action = self._law(prev, signs, x, v, nominal, cand)
            if chosen is cand:
                consistent.append((chosen, action))
        if not consistent:
            return Selection(None)
        for mode, action in consistent:
            if mode is prev:
                return Selection(mode, action)
        return Selection(*consistent[0])

    def _candidates(self, prev: Mode | None, x: float, v: float, on: frozenset,
                    nominal: bool) -> list[Mode]:
        masses, ffs, ks = self._component_options()
        fl = self.scenario.feedforward_law
        if fl and prev is not None:
            if prev.feedforward_state == "readjusted":
                ffs = [*ffs, (prev.feedforward, "readjusted")]
            if not nominal and fl.sliding.startswith("readjust"):
                env = self.scenario.environment
                for contact in (False, True):
                    f = env.stiffness * (x - env.surface) if contact else 0.0
                    ffs = [*ffs, (readjusted_feedforward(fl, f), "readjusted")]
        env = self.scenario.environment
        contacts: tuple[bool, ...] = (False, True)
        if Surface.CONTACT not in on and x != env.surface:  # contact is then decided by x alone
            if not self._unilateral:
                contacts = (x > env.surface,)
            elif Surface.FORCE not in on and env.force(x, v) != 0.0:
                contacts = (x > env.surface and env.force(x, v) > 0.0,)
        out = []
        for contact, (m, ms), (ff, fs), (k, kst) in itertools.product(contacts, masses, ffs, ks):
            if not contact and kst == "max":
                continue
            out.append(self.mode(contact, m, ff, k, ms, fs, kst))
        return out

    # -- static transition table ------------------------------------------------------------
    @property
    def transitions(self) -> tuple[Transition, ...]:
        """For every mode, guard and crossing direction, the mode the laws select, assuming a
        single, transversal crossing (computed on first use)."""
        table = self.__dict__.get("_transitions")
        if table is None:
            table = tuple(self._transition_table())
            object.__setattr__(self, "_transitions", table)
        return table

    def _transition_table(self) -> list[Transition]:
        out: set[Transition] = set()
        order = {m: i for i, m in enumerate(self.modes)}
        for mode in self.modes:
            for guard in self.guards(mode):
                name = {Surface.VELOCITY: "v", Surface.ACCELERATION: "a", Surface.CONTACT: "xe",
                        Surface.FORCE: "f", Surface.STIFFNESS: "psi"}[guard.surface]
                flip = -1 if guard.surface is Surface.STIFFNESS else 1  # psi = -(x - x_K)
                for pattern in itertools.product((-1, 1), repeat=5):
                    s = Signs(*pattern)
                    law_mode, _ = self._law(mode, s, 0.0, 0.0, True)
                    if law_mode != mode:
                        continue  # the pattern is not a region of this mode
                    for direction in (-1, 1):
                        if getattr(s, name) == flip * direction:
                            continue
                        s2 = s._replace(**{name: flip * direction})
                        target, _ = self._law(mode, s2, 0.0, 0.0, True)
                        if target != mode:
                            out.add(Transition(mode, guard.surface, direction, target))
        return sorted(out, key=lambda t: (order.get(t.source, 99), t.surface.value, t.direction,
                                          order.get(t.target, 99)))

    def describe(self) -> str:
        """A human-readable listing of modes, flows, guards and transitions."""
        lines = []
        for mode in self.modes:
            flow = self.flow(mode)
            lines.append(f"mode [{mode.label}]: xddot = {flow.u:.6g} - {flow.k:.6g} x - {flow.beta:.6g} xdot")
            for g in self.guards(mode):
                lines.append(f"  guard {g.surface.value}: {g.cx:.6g} x + {g.cv:.6g} xdot + {g.d:.6g}")
        for tr in self.transitions:
            arrow = "rises" if tr.direction > 0 else "falls"
            lines.append(f"[{tr.source.label}] --{tr.surface.value} {arrow}--> [{tr.target.label}]")
        return "\n".join(lines)


def _accel_scale(flow: AffineFlow, w: float, v: float) -> float:
    """Sum of the magnitudes of the terms of ``xddot`` (its rounding scale)."""
    if flow.relative:
        return abs(flow.k * w) + abs(flow.beta * v)
    return abs(flow.u) + abs(flow.k * w) + abs(flow.beta * v)


def _first_nonzero_derivative(flow: AffineFlow, cx: float, cv: float, w: float, v: float) -> tuple[int, int]:
    """``(order, sign)`` of the first of the three first time derivatives of ``cx x + cv xdot``
    that exceeds its rounding level, at deviation ``w`` and velocity ``v``; ``(0, 0)`` if none."""
    a = flow.accel_rel(w, v)
    a_scale = _accel_scale(flow, w, v)
    d = cx * v + cv * a
    if abs(d) > _ZERO_TOL * (abs(cx * v) + abs(cv) * a_scale):
        return 1, _sign(d)
    j = -flow.k * v - flow.beta * a
    j_scale = abs(flow.k * v) + flow.beta * a_scale
    d = cx * a + cv * j
    if abs(d) > _ZERO_TOL * (abs(cx) * a_scale + abs(cv) * j_scale):
        return 2, _sign(d)
    s_scale = flow.k * a_scale + flow.beta * j_scale
    d = cx * j + cv * (-flow.k * a - flow.beta * j)
    if abs(d) > _ZERO_TOL * (abs(cx) * j_scale + abs(cv) * s_scale):
        return 3, _sign(d)
    return 0, 0


def sign_after(flow: AffineFlow, cx: float, cv: float, h0: float, w: float, v: float) -> int:
    """Sign of ``h = cx x + cv xdot + d`` just after the instant, along ``flow``.

    ``w`` is the deviation of the state from ``flow.origin``. ``h0`` is the value of ``h``
    now (pass 0 for a state on the surface). When it is zero the first derivative that does
    not vanish (to rounding) decides; all vanishing means that ``h`` stays identically zero
    (2x2 linear flow), and 0 is returned.
    """
    if h0 != 0.0:
        return _sign(h0)
    return _first_nonzero_derivative(flow, cx, cv, w, v)[1]


def sign_before(flow: AffineFlow, cx: float, cv: float, h0: float, w: float, v: float) -> int:
    """Sign of ``h`` just before the instant, along ``flow`` (odd derivatives flip)."""
    if h0 != 0.0:
        return _sign(h0)
    order, sign = _first_nonzero_derivative(flow, cx, cv, w, v)
    return -sign if order % 2 else sign


def readjusted_feedforward(law: FeedforwardSwitching, force: float) -> float:
    """ff_max of a readjust policy: eq. (69) as printed, ``(f - ff_min)/2``, or the midpoint
    ``(f + ff_min)/2``."""
    if law.sliding == "readjust-paper":
        return (force - law.ff_min) / 2.0
    return (force + law.ff_min) / 2.0


def build_automaton(scenario: Scenario) -> HybridAutomaton:
    """Build the :class:`HybridAutomaton` of ``scenario``."""
    return HybridAutomaton(scenario)

