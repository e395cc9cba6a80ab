"""``certify``: the certificate of a scenario, as a self-contained document.

Which certificate a scenario gets:

* mass law (39) alone, or no switching: a piecewise-quadratic Lyapunov function of the
  contact dynamics with a certified decay rate (:mod:`proofs.certificates`), exactly
  re-verified, beside the common-quadratic-function search and the exact rate;
* feedforward law (56) alone: convergence to the sliding band by the energy argument
  (:mod:`proofs.band`) -- there is no certificate of convergence to a point;
* anything else (mass and feedforward together, the analysis-only stiffness law): not
  covered, reported as inconclusive.

Certificates cover the contact dynamics (eq. 16): contact loss is not part of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from hybrid import EnvironmentBox, Scenario, simulate

from .band import certify_feedforward_band
from .certificates import SOLVER, build_problem, exact_rate, search_cqlf, search_pwq
from .exact import frac

__all__ = ["Certificate", "certify", "lyapunov_value", "check_along_trajectory"]


@dataclass(frozen=True)
class Certificate:
    """The result of :func:`certify`.

    Attributes
    ----------
    status
        ``"certified"`` (exactly verified), ``"infeasible"`` or ``"inconclusive"``.
    kind
        ``"piecewise-quadratic"``, ``"feedforward-band"`` or ``"not-covered"``.
    summary
        What was proved, for which parameter box, with which rate (or why not).
    document
        The JSON document (self-contained; see :mod:`proofs.exact` to re-verify).
    """

    status: str
    kind: str
    summary: str
    document: dict[str, Any]

    @property
    def certified(self) -> bool:
        return self.status == "certified"


def _box_text(box: EnvironmentBox) -> str:
    return (f"K_e in [{box.stiffness[0]:g}, {box.stiffness[1]:g}] N/m, "
            f"B_e in [{box.damping[0]:g}, {box.damping[1]:g}] N s/m")


def certify(scenario: Scenario, box: EnvironmentBox | None = None, *, sectors: int = 32) -> Certificate:
    """Certify the stability of ``scenario``'s contact dynamics over the environment ``box``.

    Parameters
    ----------
    scenario
        The scenario (its environment is the nominal point of the box).
    box
        Intervals of K_e and B_e; default the scenario's point values.
    sectors
        Number of sectors of the piecewise-quadratic function (a multiple of 4).
    """
    env = scenario.environment
    box = box or EnvironmentBox((env.stiffness, env.stiffness), (env.damping, env.damping))
    base = {"scenario": scenario.to_dict(), "environment_box": box.to_dict(), "solver": SOLVER,
            "covers": "the contact dynamics (eq. 16); contact loss is not covered"}
    laws = {type(law).__name__ for law in scenario.switching}
    if laws == {"FeedforwardSwitching"}:
        band = certify_feedforward_band(scenario, box)
        doc = {**base, "kind": "feedforward-band", "status": band.status, **band.to_dict()}
        summary = (f"{band.status}: law (56) with ff in [{scenario.feedforward_law.ff_min:g}, "
                   f"{scenario.feedforward_law.ff_max:g}] N, {_box_text(box)}: {band.reason}")
        return Certificate(band.status, "feedforward-band", summary, doc)
    if laws - {"MassSwitching"}:
        reason = ("inconclusive: certificates cover law (39) alone, law (56) alone, or no switching; "
                  f"this scenario switches {sorted(laws)}")
        return Certificate("inconclusive", "not-covered", reason, {**base, "kind": "not-covered",
                                                                     "status": "inconclusive", "reason": reason})
    problem = build_problem(scenario, box, sectors=sectors)
    cqlf = search_cqlf(problem)
    result = search_pwq(problem)
    rate = exact_rate(problem, grid=9 if not box.is_point else 1)
    alpha_n = result.alpha
    alpha = alpha_n * problem.worst_time_scale if alpha_n is not None else None
    m_text = (f"law (39) with m_min = {float(problem.m_min):g}, m_max = {float(problem.m_max):g} kg"
              if scenario.mass_law else f"constant mass {float(problem.m_min):g} kg")
    cqlf_text = ("a common quadratic function exists" if cqlf.sdp_exists else
                 "no common quadratic function exists (SDP margin "
                 f"{cqlf.margin:.2g}; Shorten-Narendra {'agrees' if not cqlf.analytic_exists else 'DISAGREES'})")
    doc = {**base, "kind": "piecewise-quadratic", "status": result.status, "reason": result.reason,
           "coordinates": ("w_K = sqrt((K_d + K_e) / m_min), tau = w_K t, y = (xdot, xddot / w_K); "
                           "dy/dtau = A(mode, zeta) y with A(M, zeta) = [[0, 1], [-m_min/M, -2 zeta m_min/M]], "
                           "zeta = (B_d + B_e) / (2 sqrt((K_d + K_e) m_min)); V(y) = y^T P_s y on sector s"),
           "zeta": [f"{z.numerator}/{z.denominator}" for z in problem.zeta],
           "zeta_float": [float(z) for z in problem.zeta],
           "m_min": float(problem.m_min), "m_max": float(problem.m_max),
           "sectors": sectors, "alpha_normalized": alpha_n, "alpha": alpha, "exact_rate": rate,
           "rate_ratio": (alpha / rate) if alpha and rate else None,
           "solver_status": result.solver_status, "solves": result.solves, "seconds": result.seconds,
           "cqlf": cqlf.to_dict(), "lyapunov": result.document,
           "margins": dict(result.check.margins) if result.check else None,
           "exact_check": None if result.check is None else {"ok": result.check.ok,
                                                            "conditions": result.check.checked}}
    if result.status == "certified":
        ratio = f" ({100 * alpha / rate:.1f}% of the exact rate {rate:.6g} 1/s)" if rate else ""
        summary = (f"certified and exactly verified ({result.check.checked} conditions in rational "
                   f"arithmetic): {m_text}, every constant environment with {_box_text(box)}: "
                   f"V(t) <= V(0) exp(-2 alpha t) with alpha = {alpha:.6g} 1/s{ratio} "
                   f"(normalised: {alpha_n:.6g} w_K), {sectors} sectors; {cqlf_text}")
    else:
        summary = f"{result.reason}; {m_text}, {_box_text(box)}; {cqlf_text}"
    return Certificate(result.status, "piecewise-quadratic", summary, doc)


def lyapunov_value(lyapunov: dict[str, Any], w_K: float, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``V(y)`` of a piecewise-quadratic certificate at ``y = (v, a / w_K)`` (floats)."""
    y1, y2 = np.asarray(v, float), np.asarray(a, float) / w_K
    rays = [[float(frac(c)) for c in s["rays"][0]] for s in lyapunov["sectors"]]
    angles = np.array([math.atan2(r[1], r[0]) % (2 * math.pi) for r in rays])
    theta = np.arctan2(y2, y1) % (2 * math.pi)
    idx = np.searchsorted(angles, theta, side="right") - 1
    out = np.empty_like(y1)
    for s, sector in enumerate(lyapunov["sectors"]):
        sel = idx == s
        P = np.array(sector["P_float"])
        out[sel] = P[0, 0] * y1[sel] ** 2 + 2 * P[0, 1] * y1[sel] * y2[sel] + P[1, 1] * y2[sel] ** 2
    return out


def check_along_trajectory(scenario: Scenario, cert: Certificate, *, points: int = 4000) -> float:
    """Simulate ``scenario`` (its environment must lie in the certificate's box) with
    :func:`hybrid.simulate` and return the largest ``V(t) / (V(0) exp(-2 alpha w_K t))`` along
    the run: at most 1 when the certified rate holds."""
    doc = cert.document
    imp, env = scenario.impedance, scenario.environment
    w_K = math.sqrt((imp.stiffness + env.stiffness) / doc["m_min"])
    traj = simulate(scenario)
    t = np.linspace(0.0, scenario.duration, points)[1:]
    s = traj.sample(t)
    V = lyapunov_value(doc["lyapunov"], w_K, s["velocity"], s["acceleration"])
    return float(np.max(V / (V[0] * np.exp(-2 * doc["alpha_normalized"] * w_K * (t - t[0])))))
