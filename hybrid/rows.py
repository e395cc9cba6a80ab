"""A scenario as the engine's parameter row and flag row (the layout of :mod:`hybrid.kernel`)."""

from __future__ import annotations

import numpy as np

from .model import SLIDING_POLICIES
from .scenario import Scenario

__all__ = ["scenario_row"]


def scenario_row(sc: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's parameter row (:data:`hybrid.kernel.P_NAMES`) and flag row of ``sc``.

    A parameter that is not switched has its law's columns set to the impedance's value.
    """
    imp, env = sc.impedance, sc.environment
    ml, fl, kl = sc.mass_law, sc.feedforward_law, sc.stiffness_law
    p = np.array([imp.mass, imp.damping, imp.stiffness, imp.feedforward,
                  ml.m_min if ml else imp.mass, ml.m_max if ml else imp.mass,
                  fl.ff_min if fl else imp.feedforward, fl.ff_max if fl else imp.feedforward,
                  kl.k_min if kl else imp.stiffness, kl.k_max if kl else imp.stiffness,
                  env.stiffness, env.damping, env.surface, sc.initial_position, sc.initial_velocity, sc.duration])
    flags = np.array([ml is not None, fl is not None, kl is not None,
                      SLIDING_POLICIES.index(fl.sliding) if fl else 0, env.contact == "unilateral"],
                     dtype=np.int64)
    return p, flags
