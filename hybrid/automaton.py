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
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, NamedTuple

from . import kernel as K
from .flows import AffineFlow
from .model import SLIDING_POLICIES, FeedforwardSwitching, MassSwitching, StiffnessSwitching
from .rows import scenario_row
from .scenario import Scenario

__all__ = ["Surface", "Mode", "Guard", "Transition", "HybridAutomaton", "build_automaton", "Selection", "mode_code",
           "mode_of", "sign_after", "sign_before", "readjusted_feedforward", "Signs"]

_ZERO_TOL = K.ZTOL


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
        return K.offset_in(flow.params, self.cx, self.d, self.homogeneous)

    def is_zero_at(self, x: float, v: float) -> bool:
        """``h(x, v)`` vanishes to rounding (relative to the size of its terms)."""
        return K.is_zero_at(self.cx, self.cv, self.d, float(x), float(v))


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
    _flows: dict = field(init=False, repr=False, compare=False)
    _intern: dict = field(init=False, repr=False, compare=False)
    _by_surface: dict = field(init=False, repr=False, compare=False)
    _guards: dict = field(init=False, repr=False, compare=False)
    row: tuple = field(init=False, repr=False, compare=False)  # the kernel's parameter and flag rows

    def __post_init__(self) -> None:
        sc = self.scenario
        object.__setattr__(self, "_flows", {})
        object.__setattr__(self, "_intern", {})
        object.__setattr__(self, "_by_surface", {})
        object.__setattr__(self, "_guards", {})
        object.__setattr__(self, "row", scenario_row(sc))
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
        """The affine flow of ``mode`` (eq. 16 in contact, eq. 22 in free motion;
        :func:`hybrid.kernel.mode_flow`)."""
        flow = self._flows.get(mode)
        if flow is None:
            k, beta, u, _, _, origin, rel = K.mode_flow(*self.row, *mode_code(mode))
            flow = AffineFlow(k, beta, u, origin if rel else None)
            self._flows[mode] = flow
        return flow

    def stiffness_surface(self, mode: Mode) -> float:
        """``x_K = M_d (ff + K_e x_e) / (K_d + K_e)^2``, where sigma_K of (51) changes sign."""
        return K.stiffness_surface(*self.row, *mode_code(mode))

    def guards(self, mode: Mode) -> tuple[Guard, ...]:
        """The guards active in ``mode`` (closed-form ones first; :func:`hybrid.kernel.guard`)."""
        guards = self._guards.get(mode)
        if guards is None:
            params = self.flow(mode).params
            code, ff = mode_code(mode)
            out = []
            for i, surface in enumerate(Surface):
                bit = 1 << i
                if K.has_guard(*self.row, code, bit):
                    out.append(Guard(surface, *K.guard(*self.row, code, ff, params, bit)))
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

    # -- the laws (computed by the kernel) ---------------------------------------------------
    def _law(self, prev: Mode, s: Signs, x: float, v: float, nominal: bool) -> tuple[Mode, str | None]:
        """The mode the switching laws select from ``prev`` for the signs ``s`` (and the policy's
        action): :func:`hybrid.kernel.law`."""
        code, ff = mode_code(prev)
        ncode, nff, action = K.law(*self.row, True, code, ff, code, ff, tuple(s), float(x), nominal)
        return mode_of(self.scenario, ncode, nff, self.mode), None if action < 0 else _ACTIONS[action]

    def select(self, prev: Mode | None, x: float, v: float, on: frozenset = frozenset(), *,
               nominal: bool = False, forced: dict | None = None,
               base: tuple[float, float] | None = None) -> Selection:
        """Choose the mode that follows the state ``(x, v)`` reached in mode ``prev``
        (:func:`hybrid.kernel.select`).

        Parameters
        ----------
        prev
            The mode before the instant (``None`` at the start of a run).
        on
            The surfaces the state is on (their guards are taken as exactly zero).
        nominal
            Apply the laws without the feedforward sliding policy (the law's own switch).
        forced
            Signs imposed on one signal (``{"v": -1}``; used to evaluate the mode across a surface).
        base
            ``(origin, w)``: the state as the deviation ``w = x - origin`` the run carries, so
            that modes with the same equilibrium see it without rounding.
        """
        pcode, pff = mode_code(prev) if prev is not None else (0, 0.0)
        index, value = -1, 0
        if forced:
            if len(forced) != 1:
                raise ValueError(f"forced: expected one signal, got {sorted(forced)}")
            (name, value), = forced.items()
            index = {"v": 0, "a": 1, "psi": 4}[name]
        b_origin, b_w = (0.0, float(x)) if base is None else (float(base[0]), float(base[1]))
        found, code, ff, action = K.select(*self.row, prev is not None, pcode, pff, float(x), float(v),
                                           surface_bits(on), nominal, index, int(value), b_origin, b_w)
        if not found:
            return Selection(None)
        return Selection(mode_of(self.scenario, code, ff, self.mode), None if action < 0 else _ACTIONS[action])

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


_ACTIONS = ("skipped", "readjusted")


def surface_bits(on: frozenset) -> int:
    """The kernel's bit set of the surfaces ``on`` (bit ``i`` for the ``i``-th :class:`Surface`)."""
    bits = 0
    for i, surface in enumerate(Surface):
        if surface in on:
            bits |= 1 << i
    return bits


def mode_code(mode: Mode) -> tuple[int, float]:
    """The kernel's ``(code, ff)`` of a :class:`Mode` (see :mod:`hybrid.kernel`)."""
    code = int(mode.contact) | (2 if mode.mass_state == "max" else 0) | (4 if mode.stiffness_state == "max" else 0)
    code |= {None: 0, "min": 0, "max": 1, "readjusted": 2}[mode.feedforward_state] << 3
    return code, float(mode.feedforward)


def mode_of(sc: Scenario, code: int, ff: float, intern: Callable[..., Mode] = Mode) -> Mode:
    """The :class:`Mode` of the kernel's mode ``(code, ff)`` in ``sc`` (``intern``: an automaton's
    :meth:`HybridAutomaton.mode`, so that equal modes are one object)."""
    imp, ml, fl, kl = sc.impedance, sc.mass_law, sc.feedforward_law, sc.stiffness_law
    mass, ms = (imp.mass, None) if ml is None else ((ml.m_max, "max") if code & 2 else (ml.m_min, "min"))
    k, ks = (imp.stiffness, None) if kl is None else ((kl.k_max, "max") if code & 4 else (kl.k_min, "min"))
    fs = None if fl is None else ("min", "max", "readjusted")[code >> 3]
    return intern(bool(code & 1), mass, float(ff), k, ms, fs, ks)


def sign_after(flow: AffineFlow, cx: float, cv: float, h0: float, w: float, v: float) -> int:
    """Sign of ``h = cx x + cv xdot + d`` just after the instant, along ``flow``
    (:func:`hybrid.kernel.sign_after`).

    ``w`` is the deviation of the state from ``flow.origin``. ``h0`` is the value of ``h``
    now (pass 0 for a state on the surface). When it is zero the first derivative that does
    not vanish (to rounding) decides; all vanishing means that ``h`` stays identically zero
    (2x2 linear flow), and 0 is returned.
    """
    return int(K.sign_after(flow.params, float(cx), float(cv), float(h0), float(w), float(v)))


def sign_before(flow: AffineFlow, cx: float, cv: float, h0: float, w: float, v: float) -> int:
    """Sign of ``h`` just before the instant, along ``flow`` (odd derivatives flip)."""
    return int(K.sign_before(flow.params, float(cx), float(cv), float(h0), float(w), float(v)))


def readjusted_feedforward(law: FeedforwardSwitching, force: float) -> float:
    """ff_max of a readjust policy: eq. (69) as printed, ``(f - ff_min)/2``, or the midpoint
    ``(f + ff_min)/2`` (:func:`hybrid.kernel.readjusted_ff`)."""
    return K.readjusted_ff(SLIDING_POLICIES.index(law.sliding), law.ff_min, float(force))


def build_automaton(scenario: Scenario) -> HybridAutomaton:
    """Build the :class:`HybridAutomaton` of ``scenario``.

    See Also
    --------
    hybrid.simulate : Runs the automaton.
    hybrid.switch_verdict : The verdicts at one switching instant of it.

    Examples
    --------
    >>> from hybrid import build_automaton, load_scenario
    >>> automaton = build_automaton(load_scenario("example:paper_mass"))
    >>> [(mode.contact, mode.mass) for mode in automaton.modes]
    [(False, 10.0), (False, 20.0), (True, 10.0), (True, 20.0)]
    """
    return HybridAutomaton(scenario)

