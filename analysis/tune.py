"""``impswitch tune``: choose the impedance parameters for a spec, screened by simulation and
certified (:func:`tune`).

1. **Screening.** Every candidate (the decision vector of :class:`~analysis.tune_spec.Decision`)
   is simulated by :func:`hybrid.simulate_grid` at every point of a grid of the environment box and
   of the impact velocity (``grid_stiffness`` values of ``K_e``, geometric; ``grid_damping`` of
   ``B_e``; ``grid_velocity`` of ``v0`` in ``[0, v0]``), many candidates in one call. Its score is
   the **worst ratio** over the requirements: ``peak / force_max``, ``settling / settling_time``,
   the final force's distance to the band's middle over its half-width, ``rate_min / r`` with ``r``
   the slowest decay of the contact modes over the grid and the masses (the roots (17) of
   ``M s^2 + (B_d + B_e) s + K_e``: for a fixed mass the exact rate, a screening estimate under law
   39), and ``2 +`` the fraction of failed runs (or of runs with a contact loss under
   ``contact_loss = "none"``), ``2`` for a structure whose certificate cannot cover contact loss
   under ``contact_loss = "covered"`` (:func:`proofs.certificates.checkers.scope.certificate_scope`
   decides it). A score ``<= 1`` meets every screened requirement.
2. **Optimiser.** :func:`scipy.optimize.differential_evolution` minimises the score over the
   decision ranges: bounded, derivative-free (the score has kinks), deterministic for a seed, and
   its ``workers`` takes any ``map``, so :func:`analysis.sweep.parallel_map` runs a generation's
   candidates on local processes or a Dask cluster; scipy is already a dependency (optuna and
   nevergrad would add one for no gain here).
3. **Certification.** The best screened candidate and the screened-feasible candidates farthest apart
   (:func:`_pick`) are certified by :func:`proofs.certify` (another such batch while none meets the
   spec, up to ``rounds``)
   over the box with ``impact_velocity``; a candidate meets the spec when its certificate is certified
   (certify re-checks every finished document with :func:`proofs.verify_certificate`, and tune the chosen
   one once more), its ``force_bound <= force_max``, its ``rate >= rate_min``, it covers contact loss
   where asked, and its screening meets the simulated requirements.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hybrid.errors import ScenarioError

from .tune_spec import TuneSpec

__all__ = ["Candidate", "Screening", "TuneResult", "tune", "candidate_document", "screen", "rules_candidate",
           "worst_certified",
           "EXIT_MET", "EXIT_MISSED", "EXIT_NOT_COVERED"]

EXIT_MET, EXIT_MISSED, EXIT_NOT_COVERED = 0, 1, 3
_ROWS = 200_000  # rows per simulate_grid call (the recorded events of contact_loss = "none" take memory)
_DISTINCT = 0.01  # two candidates closer than this in the normalised decision box are one


# -- candidates ----------------------------------------------------------------------------------------------


def candidate_values(spec: TuneSpec, x: Sequence[float]) -> dict[str, float]:
    """The parameters of the decision vector ``x`` (fixed ones filled in; ``m_max >= m_min`` and
    ``ff_max >= ff_min`` by clipping)."""
    d = spec.decision
    values = {n: r[0] for n in ("m_min", "m_max", "damping", "feedforward", "ff_min", "ff_max")
              if (r := getattr(d, n)) is not None}
    for (name, _), xi in zip(d.free(), x, strict=True):
        values[name] = float(xi)
    if "m_max" in values:
        values["m_max"] = max(values["m_max"], values["m_min"])
    if "ff_max" in values:
        values["ff_max"] = max(values["ff_max"], values["ff_min"])
    return values


def candidate_document(spec: TuneSpec, values: dict[str, float], *, box: bool = True) -> dict[str, Any]:
    """The scenario document (the TOML tables) of a candidate: an impact at the surface at ``v0``,
    the environment as the box's intervals (``box``) or its nominal point."""
    r = spec.requirements
    ff = values.get("feedforward", values.get("ff_min"))
    doc: dict[str, Any] = {
        "impedance": {"mass": values["m_min"], "damping": values["damping"], "stiffness": 0.0, "feedforward": ff},
        "environment": {"stiffness": list(spec.stiffness) if box else spec.stiffness[0],
                        "damping": list(spec.damping) if box else spec.damping[0],
                        "surface": spec.surface, "contact": spec.contact},
        "simulation": {"duration": spec.search.duration, "initial_position": spec.surface,
                       "initial_velocity": r.impact_velocity},
    }
    switching: dict[str, Any] = {}
    if values.get("m_max", values["m_min"]) > values["m_min"]:
        switching["mass"] = {"min": values["m_min"], "max": values["m_max"]}
    if "ff_min" in values:
        switching["feedforward"] = {"min": values["ff_min"], "max": values["ff_max"], "sliding": "allow"}
    if switching:
        doc["switching"] = switching
    if spec.sample_rate is not None:
        doc["simulation"]["sample_rate"] = spec.sample_rate
        doc["simulation"]["robot_mass"] = spec.robot_mass
        if spec.noise is not None:
            doc["noise"] = dict(spec.noise)
    return doc


# -- screening -----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Screening:
    """The screening of candidates over the grid (one entry per candidate; NaN where every run failed).

    Attributes
    ----------
    score
        The worst requirement ratio (``<= 1``: every screened requirement met).
    peak, settling, final_lo, final_hi
        The largest force peak [N] (the first peak, or the final force of a run without one), the
        largest settling time [s], the least and largest final force [N] over the grid.
    rate_estimate
        The slowest decay of the contact modes over the grid and the masses [1/s].
    failed, lost
        The fraction of runs that failed, and of runs with a contact loss (``nan`` when not recorded).
    ratios
        Per requirement, the ratio that enters ``score``.
    """

    score: np.ndarray
    peak: np.ndarray
    settling: np.ndarray
    final_lo: np.ndarray
    final_hi: np.ndarray
    rate_estimate: np.ndarray
    failed: np.ndarray
    lost: np.ndarray
    ratios: dict[str, np.ndarray]

    def row(self, i: int) -> dict[str, Any]:
        """Candidate ``i``'s figures as JSON."""
        def f(a: np.ndarray) -> float | None:
            return None if not math.isfinite(float(a[i])) else float(a[i])
        return {"score": f(self.score), "peak": f(self.peak), "settling_time": f(self.settling),
                "final_force": [f(self.final_lo), f(self.final_hi)], "rate_estimate": f(self.rate_estimate),
                "failed_fraction": f(self.failed), "contact_loss_fraction": f(self.lost),
                "ratios": {k: f(v) for k, v in self.ratios.items()}}


def grid_points(spec: TuneSpec) -> dict[str, np.ndarray]:
    """The screening grid: ``K_e`` (geometric), ``B_e`` (linear), impact velocity in ``[0, v0]``
    (``[v0]`` for one point), every combination (columns of equal length)."""
    s = spec.search
    (k0, k1), (b0, b1) = spec.stiffness, spec.damping
    ke = np.geomspace(k0, k1, s.grid_stiffness) if k0 < k1 else np.array([k0])
    be = np.linspace(b0, b1, s.grid_damping) if b0 < b1 else np.array([b0])
    v0 = spec.requirements.impact_velocity
    vv = np.linspace(0.0, v0, s.grid_velocity) if s.grid_velocity > 1 and v0 > 0 else np.array([v0])
    K, B, V = np.meshgrid(ke, be, vv, indexing="ij")
    return {"environment.stiffness": K.ravel(), "environment.damping": B.ravel(),
            "simulation.initial_velocity": V.ravel()}


def _decay(mass: np.ndarray, c: np.ndarray, k: np.ndarray) -> np.ndarray:
    """The decay rate of the slow root of ``mass s^2 + c s + k`` (17): ``c / 2M`` when complex."""
    with np.errstate(all="ignore"):  # an overflow (a hostile spec) is an inf or nan rate, scored as a miss
        disc = c * c - 4.0 * mass * k
        return np.where(disc > 0.0, 2.0 * k / (c + np.sqrt(np.maximum(disc, 0.0))), c / (2.0 * mass))


def screen(spec: TuneSpec, values: Sequence[dict[str, float]]) -> Screening:
    """Simulate every candidate at every grid point (:func:`hybrid.simulate_grid`, ``C x G`` rows, one
    call per structure of the candidates: law (39) or one mass, law (56) or one ff; calls of at most
    200,000 rows when the events are recorded) and score it (module docstring)."""
    from hybrid import simulate_grid
    from hybrid.engine import KINDS
    from hybrid.records import EventKind
    from hybrid.scenario import scenario_from_dict

    r = spec.requirements
    grid = grid_points(spec)
    G, C = len(grid["environment.stiffness"]), len(values)
    record = r.contact_loss == "none"
    first = np.full((C, G), np.nan)
    settle = np.full((C, G), np.nan)
    final = np.full((C, G), np.nan)
    ok = np.zeros((C, G), dtype=bool)
    lost = np.full((C, G), np.nan)
    sep = KINDS.index(EventKind.SEPARATION)
    groups: dict[tuple[str, ...], list[int]] = {}
    for i, v in enumerate(values):  # one simulate_grid per structure (law 39 or one mass, law 56 or one ff)
        doc = candidate_document(spec, v, box=False)
        groups.setdefault(tuple(sorted(doc.get("switching", {}))), []).append(i)
    for idx in groups.values():
        base_doc = candidate_document(spec, values[idx[0]], box=False)
        base_doc.pop("noise", None)  # screening runs the ideal continuous loop (simulate_grid has no sampled loop)
        for key in ("sample_rate", "robot_mass"):
            base_doc["simulation"].pop(key, None)
        base = scenario_from_dict(base_doc)
        vs = [values[i] for i in idx]
        cand = {"impedance.damping": [v["damping"] for v in vs]}
        if base.mass_law is not None:
            cand["switching.mass.min"] = [v["m_min"] for v in vs]
            cand["switching.mass.max"] = [v["m_max"] for v in vs]
        else:
            cand["impedance.mass"] = [v["m_min"] for v in vs]
        if base.feedforward_law is not None:
            cand["switching.feedforward.min"] = [v["ff_min"] for v in vs]
            cand["switching.feedforward.max"] = [v["ff_max"] for v in vs]
        else:
            cand["impedance.feedforward"] = [v["feedforward"] for v in vs]
        step = max(1, _ROWS // G) if record else len(vs)  # candidates per call
        for a in range(0, len(vs), step):
            rows = idx[a:a + step]
            cols = {k: np.repeat(np.asarray(v[a:a + step], dtype=float), G) for k, v in cand.items()}
            cols.update({k: np.tile(v, len(rows)) for k, v in grid.items()})
            res = simulate_grid(base, cols, settling_band=r.settling_band, record=record)
            shape = (len(rows), G)
            ok[rows] = res.ok.reshape(shape)
            first[rows] = res.first_peak_force.reshape(shape)
            settle[rows] = res.settling_time.reshape(shape)
            final[rows] = res.final_force.reshape(shape)
            if record:
                lost[rows] = np.any(res.kind == sep, axis=1).reshape(shape)
    shape = (C, G)
    ok2 = ok
    failed = 1.0 - ok2.mean(axis=1)

    def worst(a: np.ndarray, fn: Callable[..., np.ndarray]) -> np.ndarray:
        m = np.where(ok2, a.reshape(shape), np.nan)
        with np.errstate(all="ignore"):
            out = fn(np.where(np.isnan(m), -np.inf if fn is np.max else np.inf, m), axis=1)
        return np.where(ok2.any(axis=1), out, np.nan)

    peak = worst(np.fmax(first, final), np.max)  # no overshoot (no peak): the force ends at its largest
    settling = worst(settle, np.max)
    flo, fhi = worst(final, np.min), worst(final, np.max)
    masses = [np.asarray([v["m_min"] for v in values]), np.asarray([v.get("m_max", v["m_min"]) for v in values])]
    Bd = np.asarray([v["damping"] for v in values])[:, None]
    ke, be = grid["environment.stiffness"][None, :], grid["environment.damping"][None, :]
    rate = np.min([_decay(m[:, None], Bd + be, ke).min(axis=1) for m in masses], axis=0)
    ratios: dict[str, np.ndarray] = {"failed": np.where(failed > 0.0, 2.0 + failed, 0.0)}
    if r.force_max is not None:
        ratios["force_max"] = peak / r.force_max
    if r.settling_time is not None:
        ratios["settling_time"] = settling / r.settling_time
    if r.final_force is not None:
        mid, half = 0.5 * (r.final_force[0] + r.final_force[1]), 0.5 * (r.final_force[1] - r.final_force[0])
        ratios["final_force"] = np.maximum(np.abs(flo - mid), np.abs(fhi - mid)) / half
    if r.rate_min is not None:
        ratios["rate_min"] = r.rate_min / rate
    frac_lost = np.full(C, np.nan)
    if record:
        frac_lost = np.where(ok2, lost.reshape(shape), 0.0).mean(axis=1)
        ratios["contact_loss"] = np.where(frac_lost > 0.0, 2.0 + frac_lost, 0.0)
    if r.contact_loss == "covered":  # the certificate's scope decides it from the structure alone
        from hybrid.scenario import scenario_box_from_dict
        from proofs.certificates.checkers.scope import certificate_scope

        covered = np.array([certificate_scope(*scenario_box_from_dict(candidate_document(spec, v)))
                            .covers_contact_loss for v in values])
        ratios["contact_loss"] = np.where(covered, 0.0, 2.0)
    if len(ratios) == 1:  # nothing screened but the runs: the lowest peak relative to the force held
        ratios["peak"] = peak / spec.force_ref
    stack = np.vstack([np.nan_to_num(v, nan=np.inf) for v in ratios.values()])
    return Screening(stack.max(axis=0), peak, settling, flo, fhi, rate, failed, frac_lost, ratios)


def _score_chunk(spec: TuneSpec, xs: list[np.ndarray]) -> list[float]:
    """The scores of a chunk of decision vectors (one :func:`screen`): what the workers run."""
    return [float(s) for s in screen(spec, [candidate_values(spec, x) for x in xs]).score]


class _Population:
    """The ``workers`` of :func:`scipy.optimize.differential_evolution`: a generation is cut into one
    chunk per worker, each screened in one vectorised call through ``map``; every evaluation is kept."""

    def __init__(self, spec: TuneSpec, map: Callable[..., list], chunks: int) -> None:
        self.spec, self.map, self.chunks = spec, map, max(1, chunks)
        self.xs: list[np.ndarray] = []
        self.scores: list[float] = []

    def __call__(self, func: Any, iterable: Any) -> list[float]:
        xs = [np.asarray(x, dtype=float) for x in iterable]
        k = min(self.chunks, len(xs))
        parts = [xs[i::k] for i in range(k)]
        out = self.map(_score_chunk, [self.spec] * k, parts)
        scores = [0.0] * len(xs)
        for i in range(k):
            scores[i::k] = out[i]
        self.xs += xs
        self.scores += scores
        return scores


# -- certification -------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Candidate:
    """One certified candidate: its parameters, screening, certificate and the requirements it misses.

    Attributes
    ----------
    values
        ``m_min``, ``m_max``, ``damping``, ``feedforward`` or ``ff_min``/``ff_max``.
    screening
        :meth:`Screening.row` of the candidate.
    status, kind
        The certificate's status and kind.
    verified
        Certified: :func:`proofs.certify` re-checked the finished document with
        :func:`proofs.verify_certificate` (its status is "certified" only then).
    force_bound, rate, covers_contact_loss
        From the certificate (``None`` when it has none).
    misses
        One line per requirement not met (empty: the candidate meets the spec).
    not_covered
        The misses that no certificate of this structure can meet (exit 3 when every candidate has one).
    document
        The certificate document (JSON).
    label
        ``"tune"`` or ``"section 2.4"``.
    """

    values: dict[str, float]
    screening: dict[str, Any]
    status: str
    kind: str
    verified: bool
    force_bound: float | None
    rate: float | None
    covers_contact_loss: bool
    misses: tuple[str, ...]
    not_covered: tuple[str, ...]
    document: dict[str, Any] = field(repr=False)
    label: str = "tune"

    @property
    def meets(self) -> bool:
        """Every requirement met, with a verified certificate."""
        return not self.misses

    def to_dict(self) -> dict[str, Any]:
        """The candidate as JSON (without the certificate document)."""
        return {"label": self.label, "values": self.values, "screening": self.screening, "status": self.status,
                "kind": self.kind, "verified": self.verified, "force_bound": self.force_bound, "rate": self.rate,
                "covers_contact_loss": self.covers_contact_loss, "misses": list(self.misses),
                "not_covered": list(self.not_covered), "meets": self.meets}


def _certify(spec: TuneSpec, values: dict[str, float], screening: dict[str, Any], label: str = "tune") -> Candidate:
    """Certify one candidate over the box (:func:`proofs.certify` with ``impact_velocity``), re-check its
    document and list the requirements it misses."""
    from hybrid.scenario import scenario_box_from_dict
    from proofs import certify

    r = spec.requirements
    scenario, box = scenario_box_from_dict(candidate_document(spec, values))
    cert = certify(scenario, box, sectors=spec.search.sectors, impact_velocity=r.impact_velocity,
                   **_objective(spec, scenario, box))
    first = (cert.document.get("force_objective") or {}).get("rate_optimal")
    if (r.rate_min is not None and first and cert.document.get("rate") is not None and first["rate"] is not None
            and cert.document["rate"] < r.rate_min <= first["rate"]):  # keep just the rate the spec asks for
        cert = certify(scenario, box, sectors=spec.search.sectors, impact_velocity=r.impact_velocity,
                       objective="force", rate_fraction=min(1.0, 1.01 * r.rate_min / first["rate"]))
    doc = cert.document
    # certify re-checks the finished document with verify_certificate (status "certified" only if it passes);
    # tune re-checks the chosen one once more in its own process
    verified = cert.status == "certified"
    fb, rate = doc.get("force_bound"), doc.get("rate")
    loss = bool(doc.get("covers_contact_loss"))
    misses, uncovered = [], []
    if cert.status != "certified":
        misses.append(f"certificate: {cert.status} ({cert.kind})")
        if cert.status == "not-covered":
            uncovered.append(misses[-1])
    if r.force_max is not None and cert.status == "certified":
        if fb is None:
            misses.append(f"force_max: no certified force bound in a {cert.kind} certificate")
            uncovered.append(misses[-1])
        elif fb > r.force_max:
            misses.append(f"force_max: certified force bound {fb:.6g} N > {r.force_max:g} N")
    if r.rate_min is not None and cert.status == "certified":
        if rate is None:
            misses.append(f"rate_min: no certified rate in a {cert.kind} certificate")
            uncovered.append(misses[-1])
        elif rate < r.rate_min:
            misses.append(f"rate_min: certified rate {rate:.6g} 1/s < {r.rate_min:g} 1/s")
    if r.contact_loss == "covered" and not loss:
        misses.append("contact_loss: the certificate does not cover contact loss")
    ratios = screening["ratios"]
    if (ratios.get("failed") or 0.0) > 0.0:
        misses.append(f"screening: {100 * screening['failed_fraction']:.3g} % of the runs failed")
    if r.contact_loss == "none" and (ratios.get("contact_loss") or 0.0) > 0.0:
        misses.append(f"contact_loss: contact lost in {100 * screening['contact_loss_fraction']:.3g} % of the runs")
    if r.final_force is not None and (ratios.get("final_force") is None or ratios["final_force"] > 1.0):
        lo, hi = screening["final_force"]
        misses.append(f"final_force: simulated final force in [{lo:.6g}, {hi:.6g}] N, not inside "
                      f"[{r.final_force[0]:g}, {r.final_force[1]:g}] N")
    if r.settling_time is not None and (ratios.get("settling_time") is None or ratios["settling_time"] > 1.0):
        st = screening["settling_time"]
        misses.append(f"settling_time: simulated settling time {'n/a' if st is None else f'{st:.4g}'} s > "
                      f"{r.settling_time:g} s")
    return Candidate(values, screening, cert.status, cert.kind, verified, fb, rate, loss, tuple(misses),
                     tuple(uncovered), doc, label)


FORCE_RATE_FRACTION = 0.5
"""With a ``force_max``, a piecewise-quadratic candidate is certified with ``objective="force"`` at this
fraction of its largest rate (more when ``rate_min`` needs it): the function of the smallest certified
bound, not the one of the largest rate, whose level sets are shaped for the decay
(:mod:`proofs.certificates.issuers.force_search`)."""


def _objective(spec: TuneSpec, scenario: Any, box: Any) -> dict[str, Any]:
    """The certify options of a candidate: the force objective where a force bound is asked of a
    piecewise-quadratic certificate."""
    from proofs.certificates.checkers.scope import PIECEWISE_QUADRATIC, certificate_scope

    if spec.requirements.force_max is None or certificate_scope(scenario, box).kind != PIECEWISE_QUADRATIC:
        return {}
    return {"objective": "force", "rate_fraction": FORCE_RATE_FRACTION}


def _certify_job(args: tuple[TuneSpec, dict[str, float], dict[str, Any], str]) -> Candidate:
    return _certify(*args)


def rules_candidate(spec: TuneSpec) -> tuple[dict[str, float] | None, str]:
    """Section 2.4's design for the spec (:func:`analysis.design.select_parameters`): ``F_ref`` =
    :attr:`~analysis.tune_spec.TuneSpec.force_ref`, ``v_ref`` = the impact velocity, the box's largest
    ``K_e`` and least ``B_e`` (the smallest critical mass, eq. 25); a fixed mass, constant ff. Returns
    the values (``None`` when the rules do not apply) and how they were obtained."""
    from .design import select_parameters

    v0 = spec.requirements.impact_velocity
    try:
        d = select_parameters(spec.force_ref, v0, env_stiffness=spec.stiffness[1], env_damping=spec.damping[0])
    except ScenarioError as err:
        return None, f"section 2.4 does not apply: {err}"
    how = (f"select_parameters(F_ref={spec.force_ref:g}, v_ref={v0:g}, K_e={spec.stiffness[1]:g}, "
           f"B_e={spec.damping[0]:g}): M_d = {d.mass:.6g} kg, B_d = {d.damping:.6g} N s/m, ff = {d.feedforward:g} N")
    return {"m_min": d.mass, "damping": d.damping, "feedforward": d.feedforward}, how


# -- the search ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TuneResult:
    """The outcome of :func:`tune`.

    Attributes
    ----------
    spec
        The spec.
    chosen
        The candidate that meets the spec (the least worst certified ratio among those that do), or ``None``.
    candidates
        Every certified candidate, in screening order.
    rules, rules_note
        Section 2.4's design certified and screened the same way (``None`` when the rules do not apply),
        and how it was obtained.
    screened, screen_seconds, certify_seconds
        Candidates screened (each over the whole grid), and the time of screening and certification [s].
    grid_points
        Runs per candidate.
    exit_code, reason
        0 met, 1 missed (the closest candidates with their misses), 3 not covered; one line why.
    evaluated, scores
        Every decision vector the optimiser evaluated, in order, and its screening score.
    """

    spec: TuneSpec
    chosen: Candidate | None
    candidates: tuple[Candidate, ...]
    rules: Candidate | None
    rules_note: str
    screened: int
    screen_seconds: float
    certify_seconds: float
    grid_points: int
    exit_code: int
    reason: str
    evaluated: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    scores: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    @property
    def rate_screened(self) -> float:
        """Candidates screened per second."""
        return self.screened / self.screen_seconds if self.screen_seconds > 0 else math.inf

    def scenario_toml(self, candidate: Candidate | None = None) -> str:
        """The scenario file of ``candidate`` (default the chosen one): the environment as the box's
        intervals (``impswitch certify`` reads them), with the spec and its certified figures as comments."""
        from .design import toml_value

        c = candidate or self.chosen
        if c is None:
            raise ValueError("candidate: expected a candidate (no candidate meets the spec)")
        doc = candidate_document(self.spec, c.values)
        fb = "none" if c.force_bound is None else f"{c.force_bound:.6g} N"
        rate = "none" if c.rate is None else f"{c.rate:.6g} 1/s"
        lines = [f"# impswitch tune {self.spec.name}: {c.label} candidate, certificate {c.status} ({c.kind}),",
                 f"#   certified force bound {fb} for impacts up to {self.spec.requirements.impact_velocity:g} m/s,"
                 f" certified rate {rate}, over the box below",
                 "# the environment's intervals are the box (impswitch certify reads them; impswitch simulate needs "
                 "one value)"]

        def table(name: str, values: dict[str, Any]) -> None:
            lines.append(f"[{name}]")
            for k, v in values.items():
                lines.append(f"{k} = [{toml_value(v[0])}, {toml_value(v[1])}]" if isinstance(v, list)
                             else f"{k} = {toml_value(v)}")

        for name in ("impedance", "environment"):
            table(name, doc[name])
        for law, values in doc.get("switching", {}).items():
            table(f"switching.{law}", values)
        table("simulation", doc["simulation"])
        if "noise" in doc:
            table("noise", doc["noise"])
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON (the candidates without their certificate documents)."""
        return {"spec": self.spec.name, "exit_code": self.exit_code, "reason": self.reason,
                "chosen": None if self.chosen is None else self.chosen.to_dict(),
                "candidates": [c.to_dict() for c in self.candidates],
                "rules": None if self.rules is None else self.rules.to_dict(), "rules_note": self.rules_note,
                "screened": self.screened, "grid_points": self.grid_points, "screen_seconds": self.screen_seconds,
                "certify_seconds": self.certify_seconds, "candidates_per_second": self.rate_screened}


def _pick(spec: TuneSpec, xs: list[np.ndarray], scores: list[float], k: int,
          taken: Sequence[int] = ()) -> list[int]:
    """The indices of the (at most ``k``) next candidates to certify, besides those ``taken`` already:
    the best score first (when nothing is taken), then, among the candidates that meet every screened
    requirement (score <= 1), the one farthest (max-min distance in the normalised decision box) from
    those already picked, so that the certificates sample the whole screened feasible region; when
    none is left there, the best scores at least :data:`_DISTINCT` from every one picked."""
    free = spec.decision.free()
    if not free:
        return [] if taken else [0]
    lo = np.array([r[0] for _, r in free])
    span = np.array([r[1] - r[0] for _, r in free])
    z = (np.asarray(xs) - lo) / span
    score = np.asarray(scores)
    order = [int(i) for i in np.argsort(score, kind="stable")]
    kept, new = list(taken), []
    if not kept:
        kept.append(order[0])
        new.append(order[0])
    pool = [i for i in order if score[i] <= 1.0 and i not in kept]
    if pool:
        while len(new) < k and pool:
            dist = np.min(np.max(np.abs(z[pool][:, None, :] - z[kept][None, :, :]), axis=2), axis=1)
            j = int(np.argmax(dist))
            if dist[j] <= _DISTINCT:
                break
            kept.append(pool[j])
            new.append(pool.pop(j))
        return new
    for i in order:
        if len(new) == k:
            break
        if i not in kept and np.min(np.max(np.abs(z[kept] - z[i]), axis=1)) > _DISTINCT:
            kept.append(i)
            new.append(i)
    return new


def worst_certified(spec: TuneSpec, c: Candidate) -> float:
    """The worst ratio of ``c`` over the requirements, the certified force bound and rate in place of
    their screening estimates (``<= 1`` for a candidate that meets the spec)."""
    r = spec.requirements
    ratios = [v for v in c.screening["ratios"].values() if v is not None]
    if r.force_max is not None and c.force_bound is not None:
        ratios.append(c.force_bound / r.force_max)
    if r.rate_min is not None and c.rate:
        ratios.append(r.rate_min / c.rate)
    return max(ratios, default=0.0)


def tune(spec: TuneSpec, workers: int | None = None, dask: Any = None, *,
         progress: Callable[[str], None] | None = None) -> TuneResult:
    """Choose parameters meeting ``spec``: screen by simulation, optimise, certify (module docstring).

    Parameters
    ----------
    spec
        A :class:`~analysis.tune_spec.TuneSpec` (:func:`analysis.load_spec`).
    workers, dask
        Run the screening chunks and the certifications in ``workers`` local processes or on the Dask
        scheduler ``dask`` (:func:`analysis.sweep.parallel_map`); the result is the same as serial.
    progress
        Called with a line at each stage.

    Returns
    -------
    TuneResult
        With ``exit_code`` 0 (met), 1 (missed: the closest candidates and their misses) or 3 (not covered).

    See Also
    --------
    analysis.load_spec : Read a spec file.
    analysis.plot_pareto : The figure of the certified candidates.
    proofs.certify : The certificate of each candidate.

    Examples
    --------
    >>> from analysis import load_spec, tune
    >>> result = tune(load_spec("spec:quick"))  # B_d in [10, 400] N s/m for a certified rate >= 80 1/s
    >>> result.exit_code, result.chosen.status
    (0, 'certified')
    >>> 160.0 <= result.chosen.values["damping"] <= 205.0  # where the slowest root decays at >= 80 1/s
    True
    >>> result.chosen.rate >= 80.0
    True
    """
    from scipy.optimize import differential_evolution

    from .sweep import parallel_map

    say = progress or (lambda _line: None)
    if spec.arm is not None:
        return TuneResult(spec, None, (), None, "", 0, 0.0, 0.0, 0, EXIT_NOT_COVERED,
                          f"robot.arm: an arm task ('{spec.arm}') is not covered by tune (the 1-DOF loop only: "
                          "give robot.mass and robot.sample_rate of the contact axis)")
    free = spec.decision.free()
    G = len(grid_points(spec)["environment.stiffness"])
    s = spec.search
    with parallel_map(workers, dask) as pmap:
        pop = _Population(spec, pmap, workers or (1 if dask is None else 4))
        t0 = time.perf_counter()
        if free:
            differential_evolution(lambda x: 0.0, [r for _, r in free], seed=s.seed, maxiter=s.maxiter,
                                   popsize=s.popsize, workers=pop, updating="deferred", polish=False, tol=0.0)
        else:
            pop(None, [np.zeros(0)])
        screen_s = time.perf_counter() - t0
        say(f"screened {len(pop.xs)} candidates x {G} runs in {screen_s:.3g} s")
        rule_values, rules_note = rules_candidate(spec)
        picked: list[int] = []
        cands_list: list[Candidate] = []
        rules = None
        t1 = time.perf_counter()
        for round_ in range(s.rounds):  # another round of candidates while none meets the spec
            best = _pick(spec, pop.xs, pop.scores, s.candidates, picked)
            if not best:
                break
            picked += best
            values = [candidate_values(spec, pop.xs[i]) for i in best]
            screening = screen(spec, values)
            jobs = [(spec, v, screening.row(j), "tune") for j, v in enumerate(values)]
            if round_ == 0 and rule_values is not None:
                jobs.append((spec, rule_values, screen(spec, [rule_values]).row(0), "section 2.4"))
            certified = pmap(_certify_job, jobs)
            if round_ == 0 and rule_values is not None:
                rules = certified.pop()
            cands_list += certified
            say(f"round {round_ + 1}: certified {len(jobs)} candidates")
            if any(c.meets for c in cands_list) or (rules is not None and rules.meets):
                break
        cert_s = time.perf_counter() - t1
    say(f"certified {len(cands_list) + (rules is not None)} candidates in {cert_s:.3g} s")
    cands = tuple(cands_list)
    meeting = [c for c in cands if c.meets]
    if rules is not None and rules.meets:
        meeting.append(rules)
    if meeting:
        from proofs import verify_certificate

        chosen = min(meeting, key=lambda c: worst_certified(spec, c))
        code, reason = EXIT_MET, f"{chosen.label} candidate meets the spec"
        if not verify_certificate(chosen.document).ok:  # the re-check of the document --out gets
            raise AssertionError("the chosen certificate failed verify_certificate after certify accepted it")
    elif all(c.not_covered for c in cands):
        chosen, code = None, EXIT_NOT_COVERED
        reason = f"not covered: {cands[0].not_covered[0]}"
    else:
        chosen, code = None, EXIT_MISSED
        closest = min(cands, key=lambda c: (len(c.misses), worst_certified(spec, c)))
        reason = f"no candidate meets the spec; the closest misses {'; '.join(closest.misses)}"
    return TuneResult(spec, chosen, cands, rules, rules_note, len(pop.xs), screen_s, cert_s, G, code, reason,
                      np.asarray(pop.xs), np.asarray(pop.scores))
