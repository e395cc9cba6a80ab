"""``impswitch reproduce``: every study of the paper, its figures, and a claim-by-claim report.

Runs the derivations (:mod:`proofs`), the sliding checks and studies (:mod:`hybrid`), the
certificates, writes the figures (PNG + CSV), the certificates (JSON), ``report.md`` and a
self-contained ``report.html`` (figures embedded), with a table of the paper's claims:
claim, where, what the paper says, what we measured, verdict (confirmed / contradicted /
refined).
"""

from __future__ import annotations

import base64
import dataclasses
import html
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hybrid import EventKind, FeedforwardSwitching, MassSwitching, Scenario, simulate

from . import figures as F
from .examples_index import example_names, load_example
from .studies import paper_case, rebound_study, summarize
from .text import first_sentence

__all__ = ["Claim", "Report", "reproduce", "render_markdown", "render_html", "certificate_verdict",
           "midpoint_verdict", "mass_impact_verdict", "fig05_verdict", "fig06_verdict", "fig09_verdict",
           "fig16_verdict", "switch_after_peak", "trend", "duration_verdict", "fig13_verdict", "VERDICTS"]


VERDICTS = ("confirmed", "contradicted", "refined", "not_checkable", "editorial")
"""Every verdict word of the report (those of :class:`proofs.symbolic.claims.ClaimVerdict`)."""


@dataclass(frozen=True)
class Claim:
    """One row of the claims table (``verdict`` is one of :data:`VERDICTS`)."""

    claim: str
    where: str
    paper: str
    measured: str
    verdict: str  # one of VERDICTS


@dataclass
class Report:
    """What :func:`reproduce` produced."""

    out: Path
    claims: list[Claim] = field(default_factory=list)
    figures: list[F.Figure] = field(default_factory=list)
    tables: dict[str, tuple[list[str], list[list[str]]]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)
    live_progress: bool = True  # live bars (the noise Monte Carlo) on stderr; False with --quiet


class StepProgress:
    """Progress lines of :func:`reproduce`, ``[ k/N] elapsed s  text``, as the steps start and end.

    :meth:`start` announces the next step; calling the object with the step's name marks it done.

    Parameters
    ----------
    steps
        ``N``, the number of steps.
    stream
        Where the lines go (flushed at once); ``None`` for none.
    """

    def __init__(self, steps: int, stream: Any) -> None:
        self.steps, self.done, self.stream, self.t0 = steps, 0, stream, time.perf_counter()

    def start(self, what: str) -> None:
        """A line when a step starts (the first ones take seconds before anything ends)."""
        self._line(self.done + 1, f"{what} ...")

    def __call__(self, what: str) -> None:
        self.done += 1
        self._line(self.done, f"{what}: done")

    def _line(self, step: int, text: str) -> None:
        if self.stream is not None:
            elapsed = time.perf_counter() - self.t0
            print(f"[{step:2d}/{self.steps}] {elapsed:6.1f} s  {text}", file=self.stream, flush=True)


def _fmt(x: float | None, digits: int = 4) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


# -- verdicts: pure functions of the measured values that the report prints -------------------
def certificate_verdict(status: str, alpha: float | None, exact_rate: tuple[float, float] | None,
                        baseline_rate: tuple[float, float], robust_status: str | None = None) -> str:
    """The claim "switching the mass by (39) dissipates faster, regardless of the environment".

    ``exact_rate`` and ``baseline_rate`` are rigorous enclosures ``(lo, hi)`` of the exact rates with
    and without switching (:func:`proofs.certificates.checkers.rates.rate_enclosure`); ``alpha`` is the certified
    (lower-bound) rate. ``contradicted`` if the exact rate is not above the rate without switching
    (its enclosure lies at or below the baseline's); ``confirmed`` if the exact rate is above it and
    the certified rate is above the baseline's enclosure, and the robust certificate, when one was
    computed, holds too; ``not_checkable`` otherwise (no certificate, enclosures that overlap, or a
    bound that does not separate the two rates).
    """
    if exact_rate is not None and exact_rate[1] <= baseline_rate[0]:
        return "contradicted"
    above = exact_rate is not None and exact_rate[0] > baseline_rate[1]
    certified = status == "certified" and alpha is not None and alpha > baseline_rate[1]
    if above and certified and robust_status in (None, "certified"):
        return "confirmed"
    return "not_checkable"


def midpoint_verdict(sliding_crossing: str | None) -> str:
    """The claim "the midpoint readjustment avoids the sliding regime", from the measured sliding.

    ``sliding_crossing`` is ``None`` (no sliding), ``"+-"`` (sliding entered at a + -> - switch, the
    (63) regime that the readjustment targets) or ``"-+"`` (at a - -> + switch, the (68) regime).
    """
    return {None: "confirmed", "-+": "refined", "+-": "contradicted"}[sliding_crossing]


def _sliding_crossing(traj: Any, ff_min: float) -> str | None:
    """Direction of the switch at which ``traj`` enters sliding: the mode before it is ff_min at + -> -."""
    if traj.sliding is None:
        return None
    switches = [e for e in traj.events if e.kind is EventKind.SWITCH and e.t <= traj.sliding.t + 1e-12]
    before = switches[-1].mode_before.feedforward if switches else ff_min
    return "+-" if abs(before - ff_min) <= 1e-9 * max(1.0, abs(ff_min)) else "-+"


def decreasing(values: list[float]) -> bool:
    """Strictly decreasing (each value below the previous one)."""
    return all(b < a for a, b in zip(values, values[1:], strict=False))


def increasing(values: list[float]) -> bool:
    """Strictly increasing (each value above the previous one)."""
    return all(b > a for a, b in zip(values, values[1:], strict=False))


def trend(values: list[float | None]) -> str:
    """``"falls"``, ``"grows"`` or ``"is not monotone"`` (``None``, never settled, is infinitely late)."""
    finite = [math.inf if v is None else v for v in values]
    return "falls" if decreasing(finite) else "grows" if increasing(finite) else "is not monotone"


def fig05_verdict(peaks: list[float], settling: list[float | None]) -> str:
    """"Decreasing m_min reduces the force peaks and speeds up convergence" (values in decreasing m_min):
    ``confirmed`` iff the first peaks and the 5% settling times (``None``: never settles) both strictly
    decrease, ``contradicted`` otherwise."""
    times = [math.inf if t is None else t for t in settling]
    return "confirmed" if decreasing(peaks) and decreasing(times) else "contradicted"


def fig06_verdict(peaks: list[float], settling: list[float | None],
                  rates: list[tuple[float, float]]) -> str:
    """"Increasing m_max reduces the peaks but slows the convergence" (values in increasing m_max).

    ``rates`` are rigorous enclosures ``(lo, hi)`` of the exact decay rates
    (:func:`proofs.certificates.checkers.rates.rate_enclosure`). ``confirmed`` iff the first peaks strictly decrease
    and the
    convergence is slower by both measures the report prints: the exact decay rate strictly falling
    (each enclosure wholly below the previous one) and the 5% settling time strictly growing (``None``:
    never settles); ``contradicted`` iff the peaks do not decrease, or the settling times do not grow,
    or an exact rate provably does not fall (an enclosure wholly at or above the previous one);
    ``not_checkable`` when only overlapping enclosures leave the rate's trend undecided."""
    times = [math.inf if t is None else t for t in settling]
    falls = all(b[1] < a[0] for a, b in zip(rates, rates[1:], strict=False))
    not_falling = any(b[0] >= a[1] for a, b in zip(rates, rates[1:], strict=False))
    if not decreasing(peaks) or not increasing(times) or not_falling:
        return "contradicted"
    return "confirmed" if falls else "not_checkable"


def fig16_verdict(velocities: list[float], times: list[float]) -> str:
    """"Decreasing ff_min reduces the impact velocity and the time between contact loss and impact"
    (values in decreasing ff_min): ``confirmed`` iff both strictly decrease, ``contradicted`` otherwise (a
    sequence that is not monotone does not reduce)."""
    return "confirmed" if decreasing(velocities) and decreasing(times) else "contradicted"


def fig09_verdict(peaks_1200: int, sliding_ms_1200: float | None, peaks_2000: int, slides_2000: bool) -> str:
    """"With ff_max = 1200 N the system slides at the third peak (about 150 ms); with 2000 N at the first
    switch": ``confirmed`` iff the 1200 N run slides after 3 peaks, within 10 % of 150 ms
    (:func:`duration_verdict`), and the 2000 N run slides after its first peak; ``contradicted`` otherwise."""
    at_third = sliding_ms_1200 is not None and peaks_1200 == 3 and duration_verdict(sliding_ms_1200, 150.0) == \
        "confirmed"
    return "confirmed" if at_third and slides_2000 and peaks_2000 == 1 else "contradicted"


def switch_after_peak(traj: Any, n: int) -> Any:
    """The first switch at or after the ``n``-th force peak (1-based) of ``traj`` and before the next peak;
    ``None`` when there is no ``n``-th peak or no switch there."""
    if len(traj.peaks) < n:
        return None
    start = traj.peaks[n - 1].t
    end = traj.peaks[n].t if len(traj.peaks) > n else math.inf
    return next((e for e in traj.events if e.kind is EventKind.SWITCH and start <= e.t < end), None)


def mass_impact_verdict(v_mmax: list[float], v_mmin: list[float]) -> str:
    """The impact velocity falls as m_max rises (``v_mmax`` in increasing m_max) and as m_min falls
    (``v_mmin`` in decreasing m_min): ``confirmed`` iff both sequences decrease."""
    return "confirmed" if decreasing(v_mmax) and decreasing(v_mmin) else "contradicted"


def duration_verdict(measured_ms: float, printed_ms: float, rel_tol: float = 0.1) -> str:
    """A printed duration against the measured one: ``confirmed`` within ``rel_tol``."""
    return "confirmed" if abs(measured_ms - printed_ms) <= rel_tol * printed_ms else "contradicted"


def fig13_verdict(peaks: list[float], sliding_times: list[float | None]) -> str:
    """"Decreasing ff_min reduces the peaks, but the system slides sooner" (values in decreasing ff_min).

    ``confirmed`` if the peaks decrease and the sliding starts strictly sooner (never = infinitely late);
    ``refined`` if only the peaks decrease; ``contradicted`` if they do not.
    """
    if not decreasing(peaks):
        return "contradicted"
    times = [math.inf if t is None else t for t in sliding_times]
    sooner = decreasing(times) and math.isfinite(times[-1])
    return "confirmed" if sooner else "refined"


# -- the steps --------------------------------------------------------------------------------
def _derivations(rep: Report, pdf: bool) -> None:
    from proofs import write_outputs

    write_outputs(rep.out / "derivations", pdf=pdf)
    doc = json.loads((rep.out / "derivations" / "errata.json").read_text())
    counts: dict[str, int] = {}
    for e in doc["equations"]:
        counts[e["verdict"]] = counts.get(e["verdict"], 0) + 1

    def listed(category: str) -> str:
        return ", ".join(f"({e['number']})" for e in doc["equations"] if e.get("category") == category) or "none"

    n_math = sum(e.get("category") == "mathematical" for e in doc["equations"])
    n_notation = sum(e.get("category") == "notation" for e in doc["equations"])
    rep.notes.append(f"Derivations: {counts.get('verified', 0)} equations verified, {counts.get('differs', 0)} differ "
                     f"({n_math} mathematical errata: {listed('mathematical')}; {n_notation} notation slips: "
                     f"{listed('notation')}), {counts.get('not_checkable', 0)} not checkable; "
                     f"PDF {'written' if (rep.out / 'derivations' / 'derivations.pdf').exists() else 'not written'}.")
    for category, title in (("mathematical", "Mathematical errata (equations that differ from the derivation)"),
                            ("notation", "Notation slips (a symbol-level correction makes the equation verified)")):
        rows = [[str(e["number"]), e["verdict"], e["note"]] for e in doc["equations"]
                if e.get("category") == category]
        rep.tables[title] = (["eq.", "verdict", "note"], rows)
    for c in doc["claims"]:
        eqs = ", ".join(f"({n})" for n in c.get("equations", [])) or "text"
        scope = " [at the paper's values only]" if c.get("scope", "general") != "general" else ""
        reason = f" [{c['verdict']}: {c['reason']}]" if c.get("reason") else ""
        rep.claims.append(Claim(f"[{c['id']}] (algebra)", eqs, c["statement"],  # never shortened (P10)
                                c.get("note", "") + scope + reason, c["verdict"]))


def _sliding_checks(rep: Report) -> None:
    from hybrid import ScenarioError

    rows, agree, instants, other = [], 0, 0, []
    for name in example_names():
        try:
            scenario = load_example(name)
        except ScenarioError:  # intervals (certify) or a [robot] table (arm): not a 1-DOF simulation
            other.append(name)
            continue
        traj = simulate(scenario)
        switches = [e for e in traj.events if e.kind is EventKind.SWITCH]
        both = [e for e in switches if e.predicted_sliding is not None]
        instants += len(both)
        agree += sum(e.predicted_sliding == e.filippov_sliding for e in both)
        s = traj.sliding
        rows.append([name, str(len(switches)), "-" if s is None else f"{s.t * 1e3:.2f} ms, {s.force:.1f} N",
                     f"{sum(e.predicted_sliding == e.filippov_sliding for e in both)}/{len(both)}"])
    rep.tables["Sliding checks (impswitch sliding) on every example"] = (
        ["example", "switches", "sliding regime", "analytic = Filippov"], rows)
    rep.notes.append(f"Sliding checks: the analytic prediction ((63), (68), (46), (47)-(48)) and the Filippov "
                     f"verdict agree at {agree} of {instants} switching instants over {len(rows)} examples"
                     + (f" (not 1-DOF simulations, checked elsewhere: {', '.join(other)})." if other else "."))


def _certificates(rep: Report, sectors: int, robust: bool) -> dict:
    from hybrid import EnvironmentBox
    from proofs import certify

    folder = rep.out / "certificates"
    folder.mkdir(parents=True, exist_ok=True)
    sc = paper_case(MassSwitching(10.0, 20.0))
    cert = certify(sc, sectors=sectors)
    (folder / "paper_mass.json").write_text(json.dumps(cert.document, indent=1) + "\n")
    rows = [["paper mass case (m 10/20 kg)", cert.status, _fmt(cert.document.get("alpha")),
             _fmt(cert.document.get("exact_rate")), _fmt(cert.document.get("rate_ratio"), 3),
             cert.document["cqlf"]["verdict"]]]
    if robust:
        from proofs.certificates.checkers.exact import EXACT_RATE_GRID as GRID

        box = EnvironmentBox((1.0e4, 1.0e6), (5.0, 50.0))
        rc = certify(sc, box, sectors=sectors)
        (folder / "paper_mass_robust.json").write_text(json.dumps(rc.document, indent=1) + "\n")
        rows.append(["K_e in [1e4, 1e6], B_e in [5, 50]", rc.status, _fmt(rc.document.get("alpha")),
                     _fmt(rc.document.get("exact_rate")) + f" (estimated: least over a {GRID} x {GRID} grid)",
                     _fmt(rc.document.get("rate_ratio"), 3),
                     rc.document["cqlf"]["verdict"]])
    band = certify(paper_case(FeedforwardSwitching(1000.0, 1200.0)))
    (folder / "feedforward_band.json").write_text(json.dumps(band.document, indent=1) + "\n")
    rows.append(["feedforward 1000/1200 N (band)", band.status, "-", "-", "-", "-"])
    if robust:  # the sampled loop over a small box of environments: its map (cells, rates) is a figure
        from hybrid import Sampling

        sampled = dataclasses.replace(sc, sampling=Sampling(1.0e3, 20.0))
        sbox = EnvironmentBox((1.0e4, 1.02e4), (0.0, 2.0))
        sb = certify(sampled, sbox, sectors=8)
        (folder / "sampled_box.json").write_text(json.dumps(sb.document, indent=1) + "\n")
        rows.append(["sampled 1 kHz, robot 20 kg, K_e in [1e4, 1.02e4], B_e in [0, 2]", sb.status,
                     _fmt(sb.document.get("rate")), "-", "-", "-"])
        rep.figures.append(F.sampled_box_figure(rep.out, sb.document))
    rep.tables[f"Stability certificates ({sectors} sectors, exactly re-verified)"] = (
        ["system", "status", "certified rate [1/s]", "exact rate [1/s]", "ratio", "common quadratic V exists"], rows)
    from fractions import Fraction

    from proofs.certificates.checkers.rates import rate_enclosure

    K, B = (Fraction(sc.impedance.stiffness) + Fraction(sc.environment.stiffness),
            Fraction(sc.impedance.damping) + Fraction(sc.environment.damping))
    base = rate_enclosure(10.0, 10.0, K, B)  # the same contact with M_d = 10 kg, no switching
    switched = rate_enclosure(10.0, 20.0, K, B)
    assert base is not None and switched is not None
    baseline = base.hi
    doc = cert.document
    alpha, exact = doc.get("alpha"), doc.get("exact_rate")
    rep.claims.append(Claim(
        "Switching the mass by (39) dissipates the energy faster, regardless of the environment",
        "3.2.1, 5", "improves the damping regardless of the characteristics of the environment (no proof)",
        f"{cert.status}: certified exponential rate {_fmt(alpha)} 1/s ({_fmt(100 * (doc.get('rate_ratio') or 0), 3)}% "
        f"of the exact {_fmt(exact)} 1/s) vs {baseline:.4g} 1/s without switching; common quadratic Lyapunov "
        f"function: {doc['cqlf'].get('verdict', '-')}" + ("; robust certificate over K_e in [1e4, 1e6], B_e in "
                                                          "[5, 50]: " + rows[1][1] if robust
                                                          else "; no robust certificate computed: the paper's "
                                                          "environment only"),
        certificate_verdict(cert.status, alpha, (switched.lo, switched.hi), (base.lo, base.hi),
                            rows[1][1] if robust else None)))
    return cert.document


def _force_studies(rep: Report) -> dict:
    trajs = {}
    for name in ("fig05", "fig06", "fig09", "fig13"):
        fig, tr = F.force_cases(rep.out, name)
        rep.figures.append(fig)
        trajs[name] = tr
    summaries = {name: {label: summarize(traj) for label, traj in tr.items()} for name, tr in trajs.items()}
    rows = []
    for name, by_label in summaries.items():
        for label, s in by_label.items():
            rows.append([name, label, _fmt(s.first_peak, 5), _fmt(s.max_force, 5),
                         "-" if s.settling_time is None else f"{s.settling_time * 1e3:.0f} ms",
                         "-" if s.sliding_t is None else f"{s.sliding_t * 1e3:.1f} ms / {s.sliding_force:.1f} N"])
    rep.tables["Force studies (exact simulation, 0.5 s)"] = (
        ["figure", "case", "first peak [N]", "largest peak [N]", "settling (5%)", "sliding"], rows)

    def peaks(name: str) -> list[float]:
        return [s.first_peak for s in summaries[name].values()]

    def settle(name: str) -> list[float | None]:
        return [s.settling_time for s in summaries[name].values()]

    def ms(values: list[float | None]) -> str:
        return " / ".join("-" if x is None else f"{x * 1e3:.0f} ms" for x in values)

    p5, s5 = peaks("fig05"), settle("fig05")
    rep.claims.append(Claim("Decreasing m_min reduces the force peaks and speeds up convergence", "Fig. 5",
                            "peaks reduced, faster convergence",
                            f"first peak {p5[0]:.0f} / {p5[1]:.0f} / {p5[2]:.0f} N for m_min 10 / 5 / 1 "
                            f"({trend(p5)}); 5% settling {ms(s5)} ({trend(s5)})", fig05_verdict(p5, s5)))
    p6, s6 = peaks("fig06"), settle("fig06")
    from hybrid import half_cycle_map
    from proofs.certificates.checkers.rates import rate_enclosure

    maps = [half_cycle_map(10.0, m, 1.0e5, 20.0) for m in (10.0, 20.0, 50.0)]
    rates = [m.rate for m in maps]  # printed; the verdict reads their rigorous enclosures
    enclosures = [rate_enclosure(10.0, m, 1.0e5, 20.0) for m in (10.0, 20.0, 50.0)]
    rep.claims.append(Claim("Increasing m_max reduces the peaks but slows the convergence", "Fig. 6",
                            "peaks reduced, slower convergence",
                            f"first peak {p6[0]:.0f} / {p6[1]:.0f} / {p6[2]:.0f} N for m_max 10 / 20 / 50 "
                            f"({trend(p6)}); the exact decay rate (half-cycle map) {trend(rates)}, "
                            + " / ".join(f"{r:.2f}" for r in rates) + f" 1/s; the 5% settling time {trend(s6)}, "
                            + ms(s6) + f"; the half period {trend([m.period for m in maps])}, "
                            + " / ".join(f"{m.period * 1e3:.1f}" for m in maps) + " ms",
                            fig06_verdict(p6, s6, [(e.lo, e.hi) for e in enclosures])))
    p9 = peaks("fig09")
    rep.claims.append(Claim("ff_max has no influence on the first peak", "Fig. 9",
                            "not activated until after the first peak",
                            f"first peaks {' / '.join(f'{p:.3f}' for p in p9)} N",
                            "confirmed" if max(p9) - min(p9) < 1e-6 * max(p9) else "contradicted"))
    b, c = list(trajs["fig09"].values())[1:]
    imp, env = b.scenario.impedance, b.scenario.environment
    omega_d = math.sqrt((imp.stiffness + env.stiffness) / imp.mass
                        - ((imp.damping + env.damping) / (2 * imp.mass)) ** 2)  # the contact's (16)

    def slides(traj: Any) -> str:
        s = traj.sliding
        return "no sliding" if s is None else f"sliding from {s.t * 1e3:.2f} ms at {s.force:.1f} N"

    rep.claims.append(Claim(
        "With ff_max = 1200 N the system slides at the third peak (about 150 ms); with 2000 N at the first switch",
        "Fig. 9, (63)", "third peak after approximately 150 ms; first switching",
        f"1200 N: {slides(b)} after {len(b.peaks)} peaks (5 pi / omega_d = {5 * math.pi / omega_d * 1e3:.2f} ms); "
        f"2000 N: {slides(c)} after {len(c.peaks)} peak(s)",
        fig09_verdict(len(b.peaks), None if b.sliding is None else b.sliding.t * 1e3, len(c.peaks),
                      c.sliding is not None)))
    p13 = peaks("fig13")
    sl13 = [t.sliding.t if t.sliding else None for t in trajs["fig13"].values()]
    rep.claims.append(Claim("Decreasing ff_min reduces the peaks, but the system slides sooner", "Fig. 13",
                            "smaller peaks, sooner sliding",
                            f"first peak {' / '.join(f'{p:.0f}' for p in p13)} N; sliding from "
                            + " / ".join("never" if x is None else f"{x * 1e3:.1f} ms" for x in sl13),
                            fig13_verdict(p13, sl13)))
    return trajs


def _policy_studies(rep: Report) -> dict:
    out = {}
    for name, policy, title in (
            ("fig10_allow", "allow", "Fig. 10: ff 1000/1200 N, switching always: sliding at the third peak"),
            ("fig11_skip", "skip", "Fig. 11: switching skipped where (63)/(68) predict sliding"),
            ("fig12_readjust_paper", "readjust-paper", "Fig. 12: ff_max readjusted by (69) as printed, (f - ff_min)/2"),
            ("fig12_readjust_midpoint", "readjust-midpoint", "Fig. 12 corrected: ff_max = (f + ff_min)/2")):
        fig, traj = F.feedforward_policy(rep.out, name, policy, title)
        rep.figures.append(fig)
        out[policy] = traj
    skip, paper, mid = out["skip"], out["readjust-paper"], out["readjust-midpoint"]
    amp = np.ptp(skip.sample(np.linspace(0.4, 0.5, 2001))["force"]) / 2
    rep.claims.append(Claim("Skipping the predicted switches avoids the sliding regime, but the damping is poor",
                            "Fig. 11", "sliding avoided, poor damping",
                            ("no sliding regime" if skip.sliding is None else
                             f"sliding from {skip.sliding.t * 1e3:.1f} ms at {skip.sliding.force:.1f} N")
                            + f"; {sum(e.action == 'skipped' for e in skip.events)} switches skipped; "
                            f"force amplitude still {amp:.0f} N at 0.4-0.5 s",
                            "confirmed" if skip.sliding is None else "contradicted"))
    seps = [e for e in paper.events if e.kind is EventKind.SEPARATION]
    max_paper = max((p.force for p in paper.peaks), default=0.0)
    third = switch_after_peak(paper, 3)
    at_third = ("no switch at a third force peak" if third is None else
                f"as printed, (69) gives ff_max = {third.mode_after.feedforward:.1f} N at the third force peak "
                f"({paper.peaks[2].force:.1f} N, switch at {third.t * 1e3:.2f} ms)")
    rep.claims.append(Claim("Readjusting ff_max by (69) avoids the sliding regimes and improves the damping",
                            "Fig. 12, (69)", "ff_max = (f - ff_min)/2: always smaller than the force; sliding avoided",
                            f"{at_third}: {len(seps)} contact losses, re-impact peaks up to {max_paper:.0f} N",
                            "contradicted" if seps else "confirmed"))
    crossing = _sliding_crossing(mid, 1000.0)
    measured = {None: "no sliding regime",
                "-+": "avoids the (63) regime at the third peak, but the next minimum lands inside the band: sliding "
                      "by (68) at a - -> + switch",
                "+-": "sliding by (63) at a + -> - switch"}[crossing]
    if mid.sliding is not None:
        measured += f", from {mid.sliding.t * 1e3:.1f} ms at {mid.sliding.force:.1f} N"
    rep.claims.append(Claim("The midpoint readjustment (f + ff_min)/2 avoids the sliding regime", "Fig. 12 (corrected)",
                            "(the paper's intent: ff_min < ff_max < f)", measured, midpoint_verdict(crossing)))
    return out


def _rebound_studies(rep: Report) -> None:
    specs = (("fig14_rebound_mmax", "m_max", (10.0, 20.0, 50.0, 100.0),
              "Fig. 14: switching m_max (m_min = 10 kg)", "kg"),
             ("fig15_rebound_mmin", "m_min", (10.0, 5.0, 2.0, 1.0), "Fig. 15: switching m_min (m_max = 10 kg)", "kg"),
             ("fig16_rebound_ffmin", "ff_min", (1000.0, 500.0, 200.0, 100.0),
              "Fig. 16: switching ff_min (ff_max = 1000 N)", "N"),
             ("fig17_rebound_ffmax", "ff_max", (1000.0, 2000.0, 5000.0, 10000.0),
              "Fig. 17: switching ff_max (ff_min = 1000 N)", "N"))
    rows, results = [], {}
    for name, kind, values, title, unit in specs:
        res = rebound_study(kind, values)
        results[kind] = res
        rep.figures.append(F.rebound_figure(rep.out, name, res, title, unit))
        for r in res:
            rows.append([kind, f"{r.parameter:g}", f"{r.impact_velocity_sim:.9f}", f"{r.impact_velocity_closed:.9f}",
                         f"{abs(r.impact_velocity_sim / r.impact_velocity_closed - 1):.1e}",
                         f"{r.return_time_sim * 1e3:.4f}", f"{r.small_damping_velocity:.6f}"])
    rep.tables["Contact loss at -0.1 m/s (eq. 70): impact velocity, simulation vs closed form (Lambert W)"] = (
        ["switched", "value", "simulated [m/s]", "closed form [m/s]", "rel. diff.", "loss to impact [ms]",
         "B_d -> 0 limit [m/s]"], rows)
    mm = results["m_max"] + results["m_min"][1:]
    v_mmax = [r.impact_velocity_sim for r in results["m_max"]]
    v_mmin = [r.impact_velocity_sim for r in results["m_min"]]
    rep.claims.append(Claim("Switching the mass reduces the impact velocity after a contact loss", "4.1, Figs. 14-15",
                            "increasing m_max and decreasing m_min reduce the impact velocity",
                            "impact " + " / ".join(f"{r.impact_velocity_sim:.4f}" for r in results["m_max"])
                            + f" m/s for m_max 10 / 20 / 50 / 100 ({trend(v_mmax)}), "
                            + " / ".join(f"{r.impact_velocity_sim:.4f}" for r in results["m_min"])
                            + f" m/s for m_min 10 / 5 / 2 / 1 ({trend(v_mmin)}) (closed form agrees to "
                            f"{max(abs(r.impact_velocity_sim / r.impact_velocity_closed - 1) for r in mm):.0e})",
                            mass_impact_verdict(v_mmax, v_mmin)))
    t_min = [r.return_time_sim for r in results["m_min"]]
    rep.claims.append(Claim("Decreasing m_min makes the time from contact loss to the new impact shorter", "Fig. 15",
                            "shorter", " / ".join(f"{t * 1e3:.3f}" for t in t_min) + f" ms for m_min 10 / 5 / 2 / 1 "
                            f"({trend(t_min)})", "confirmed" if decreasing(t_min) else "contradicted"))
    t_ff = [r.return_time_sim for r in results["ff_min"]]
    v_ff = [r.impact_velocity_sim for r in results["ff_min"]]
    rep.claims.append(Claim("Decreasing ff_min reduces the impact velocity and the time between contact loss and "
                            "impact", "Fig. 16", "both reduced",
                            "impact " + " / ".join(f"{v:.4f}" for v in v_ff) + " m/s, time "
                            + " / ".join(f"{t * 1e3:.3f}" for t in t_ff) + " ms for ff_min 1000 / 500 / 200 / 100 N: "
                            f"the velocity {trend(v_ff)}, the time {trend(t_ff)}", fig16_verdict(v_ff, t_ff)))
    t1 = results["m_max"][0].stop_time_sim
    rep.claims.append(Claim("The first phase of the rebound lasts 1000 ms", "Fig. 14 text", "1000 milliseconds",
                            f"{t1 * 1e3:.4f} ms with the paper's set (M_d = 10 kg, ff = 1000 N, B_d = 10 N s/m)",
                            duration_verdict(t1 * 1e3, 1000.0)))


def _design_claim(rep: Report) -> None:
    rows, ok = [], True
    for Ke in (1.0e4, 1.0e5, 1.0e6):
        sc = load_example("full_task")
        sc = Scenario(sc.impedance, type(sc.environment)(Ke, sc.environment.damping, 0.0, "unilateral"), (),
                      3.0, sc.initial_position, 0.0)  # K_e = 1e4: slowest contact pole ~ K_e / B = 5 1/s
        traj = simulate(sc)
        hit = next(e for e in traj.events if e.kind is EventKind.CONTACT)
        ok &= abs(hit.velocity / 0.05 - 1) < 1e-3 and abs(traj.final.force / 100.0 - 1) < 1e-3
        rows.append([f"{Ke:g}", f"{hit.velocity:.6f}", f"{traj.final.force:.4f}",
                     "overdamped" if not traj.peaks else f"peak {traj.peaks[0].force:.1f} N"])
    rep.tables["Section 2.4 rules (F_ref = 100 N, v_ref = 0.05 m/s, M_d from (25) for K_e = 1e5)"] = (
        ["K_e [N/m]", "impact velocity [m/s]", "final force [N]", "contact"], rows)
    rep.claims.append(Claim("With ff = F_ref, K_d = 0 and B_d = F_ref / v_ref, both references are reached whatever "
                            "the environment", "2.4, (21), (24)", "velocity and force references reached",
                            "approach at " + " / ".join(r[1] for r in rows) + " m/s, final force "
                            + " / ".join(r[2] for r in rows) + " N for K_e = 1e4 / 1e5 / 1e6",
                            "confirmed" if ok else "contradicted"))


TUNE_TABLE = "Certified design: impswitch tune against the rules of section 2.4 (P16)"
"""The title of the report's table of :func:`analysis.tune_compare.compare_specs`."""


def _tune_comparison(rep: Report, names: tuple[Any, ...] | None = None) -> None:
    """Section 3 of P16: tune and section 2.4's design on the shipped specs, on the same certified force
    bound, certified rate and simulated peak (files in ``tune/``: the CSV, the markdown, a Pareto figure
    per spec). The verdict is computed: confirmed if section 2.4's design meets every spec, contradicted if
    its simulated peak exceeds a spec's ``force_max``, refined otherwise (within it in simulation, not
    certified)."""
    from .tune_compare import compare_specs
    from .tune_spec import COMPARED_SPECS, load_spec

    names = COMPARED_SPECS if names is None else names
    (rep.out / "tune").mkdir(exist_ok=True)
    rows = compare_specs(rep.out / "tune", names)

    def cell(x: Any) -> str:
        return "none" if x is None else f"{x:.5g}" if isinstance(x, float) else str(x)

    rep.tables[TUNE_TABLE] = (
        ["spec", "design", "M_d [kg]", "B_d [N s/m]", "certified force bound [N]", "certified rate [1/s]",
         "simulated peak [N]", "meets the spec", "misses"],
        [[r["spec"], r["design"], cell(r["m_min"]) if r["m_max"] == r["m_min"] else
          f"{cell(r['m_min'])}..{cell(r['m_max'])}", cell(r["damping"]), cell(r["force_bound"]), cell(r["rate"]),
          cell(r["simulated_peak"]), "yes" if r["meets"] else "no", r["misses"] or "-"] for r in rows])
    rules = [r for r in rows if r["design"] == "section 2.4"]
    if not rules:
        return
    specs = [load_spec(f"spec:{n}") if isinstance(n, str) else n for n in names]
    fmax = {spec.name: spec.requirements.force_max for spec in specs}
    over = [r for r in rules if fmax[r["spec"]] is not None and r["simulated_peak"] is not None
            and r["simulated_peak"] > fmax[r["spec"]]]
    verdict = "confirmed" if all(r["meets"] for r in rules) else "contradicted" if over else "refined"
    tuned = {r["spec"]: r for r in rows if r["design"].startswith("tune")}
    measured = "; ".join(
        f"{r['spec']}: section 2.4 certified bound {cell(r['force_bound'])} N, rate {cell(r['rate'])} 1/s, "
        f"simulated peak {cell(r['simulated_peak'])} N ({'meets' if r['meets'] else 'misses'} the spec); tune "
        f"{cell(tuned[r['spec']]['force_bound'])} N, {cell(tuned[r['spec']]['rate'])} 1/s, "
        f"{cell(tuned[r['spec']]['simulated_peak'])} N ({'meets' if tuned[r['spec']]['meets'] else 'misses'})"
        for r in rules)
    rep.claims.append(Claim("The rules of section 2.4 choose parameters that limit the force at the impact",
                            "2.4, (24), (25)", "rules of thumb for B_d and M_d", measured, verdict))


def _extra_figures(rep: Report, cert_doc: dict | None) -> None:
    traj = simulate(load_example("fig09b_ffmax1200"))
    rep.figures.append(F.sliding_phase_plane(rep.out, traj))
    if cert_doc is not None and cert_doc.get("status") == "certified":
        rep.figures.append(F.certified_decay(rep.out, cert_doc, simulate(paper_case(MassSwitching(10.0, 20.0)))))
    rep.figures[0:0] = [*F.phase_ellipses(rep.out), F.quadrant_portrait(rep.out)]


def _mass_never_slides(rep: Report, runs: int) -> None:
    rng = np.random.default_rng(20261212)
    instants, slid = 0, 0
    for _ in range(runs):
        m_min = float(rng.uniform(0.5, 20))
        law = MassSwitching(m_min, m_min * float(rng.uniform(1, 10)))
        sc = paper_case(law, duration=0.3)
        traj = simulate(sc)
        for e in traj.events:
            if e.kind is EventKind.SWITCH:
                instants += 1
                slid += bool(e.filippov_sliding) or bool(e.predicted_sliding)
    rep.claims.append(Claim("Switching the mass never produces a sliding regime", "3.2.1.1, (46)-(48), 5",
                            "the system never enters a sliding regime",
                            f"{instants} switching instants over {runs} random runs: {slid} sliding verdicts; on "
                            "xddot = 0 the (B/M) xddot term of (48) vanishes exactly, so the argument is exact",
                            "confirmed" if slid == 0 else "contradicted"))


# -- the report -------------------------------------------------------------------------------
Step = tuple[str, Callable[[], Any]]


def reproduce(out: str | Path, *, quick: bool = False, pdf: bool = True, progress: Any = sys.stderr,
              noise: Callable[[Report, bool], None] | None = None,
              arm: Callable[[Report, bool], None] | None = None) -> Report:
    """Run everything and write ``out/report.md`` and ``out/report.html``.

    Parameters
    ----------
    quick
        A fast subset (for tests): no PDF, 8 sectors, no robust certificate, fewer runs, no tune
        comparison (``impswitch tune`` on three specs takes minutes).
    noise
        The noise study (Fig. 8), given by the caller when the sampled-data engine is available.
    arm
        The arm's payload study (:func:`analysis.arm_study.payload_study`), given by the caller when
        the ``robot`` extra is installed.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rep = Report(out, live_progress=progress is not None)
    state: dict[str, Any] = {}
    steps: list[Step] = [
        ("derivations (sympy) and errata", lambda: _derivations(rep, pdf and not quick)),
        ("sliding checks on every example", lambda: _sliding_checks(rep)),
        ("certificates (cvxpy + Clarabel, exact re-check)",
         lambda: state.__setitem__("cert", _certificates(rep, 8 if quick else 32, not quick))),
        ("force studies: Figs. 5, 6, 9, 13", lambda: _force_studies(rep)),
        ("feedforward policies: Figs. 10-12", lambda: _policy_studies(rep)),
        ("contact loss: Figs. 14-17 against the closed form", lambda: _rebound_studies(rep)),
        ("section 2.4 design rules on the full task", lambda: _design_claim(rep)),
        ("mass law never slides (random runs)", lambda: _mass_never_slides(rep, 20 if quick else 200)),
        ("phase portraits and our figures", lambda: _extra_figures(rep, state.get("cert"))),
    ]
    if not quick:
        steps.append(("certified design: impswitch tune against section 2.4 on three specs",
                      lambda: _tune_comparison(rep)))
    if noise is not None:
        steps.append(("accelerometer noise and sampled-data control: Fig. 8", lambda: noise(rep, quick)))
    if arm is not None:
        steps.append(("arm at 1 kHz with a payload its controller does not know", lambda: arm(rep, quick)))
    tick = StepProgress(len(steps) + 1, progress)
    for what, fn in steps:
        tick.start(what)
        t0 = time.perf_counter()
        fn()
        rep.seconds[what] = time.perf_counter() - t0
        tick(what)
    _write(rep)
    tick(f"report written: {out / 'report.html'}")
    return rep


FOLD = 240
"""Cells longer than this many characters are folded: ``<details><summary>first sentence</summary>full
text</details>`` (HTML, and the Markdown, where GitHub renders it); the text is never shortened."""

SECTIONS = (("claims", "Claims"), ("errata", "Errata"), ("sliding-checks", "Sliding checks"),
            ("certificates", "Certificates"), ("studies", "Studies"), ("figures", "Figures"),
            ("time", "Time per step"))
"""The navigation bar of ``report.html``: section id and link text."""
_TABLE_IDS = (("Mathematical errata", "errata"), ("Notation slips", "notation-slips"),
              ("Sliding checks", "sliding-checks"), ("Stability certificates", "certificates"),
              ("Force studies", "studies"))

CSV_NOTE = ("Every figure's data is in the CSV file named under it. CSV column names are snake_case with the "
            "unit as suffix, SI symbols in their own case: time_s, force_N, velocity_m_per_s, "
            "force_m_min_5_N (the force of the case m_min = 5 kg); a normalised (dimensionless) quantity ends "
            "in _norm (analysis.columns).")


def _one_line(text: str) -> str:
    """``text`` on one line (a heading, a caption): every run of whitespace, newlines too, as one space."""
    return " ".join(str(text).split())


def _slug(title: str) -> str:
    """The id of a section from its title (a table of :attr:`Report.tables`)."""
    for prefix, ident in _TABLE_IDS:
        if title.startswith(prefix):
            return ident
    head = title.split("(")[0]
    return "-".join("".join(ch if ch.isalnum() else " " for ch in head.lower()).split()) or "section"


def _figure_order(fig: F.Figure) -> tuple[int, int]:
    """The paper's figures in its order (Fig. 2, 3, 4, ..., 17; a variant after its figure), then ours."""
    name = fig.name
    if name.startswith("fig") and name[3:5].isdigit():
        return 0, int(name[3:5])
    return 1, 0


def _md_cell(text: str) -> str:
    text = _one_line(text).replace("|", "\\|")
    if len(text) <= FOLD:
        return text
    return f"<details><summary>{first_sentence(text)}</summary>{text}</details>"


def _html_cell(text: str) -> str:
    text = _one_line(text)
    if len(text) <= FOLD:
        return html.escape(text)
    return (f"<details><summary><span>{html.escape(first_sentence(text))}</span></summary>"
            f"{html.escape(text)}</details>")


def _md_table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(_md_cell(h) for h in head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _claim_summary(claims: list[Claim]) -> str:
    """``Claims: 20 confirmed, 9 contradicted, ...`` with every verdict word."""
    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    return "Claims: " + ", ".join(f"{n} {v.replace('_', ' ')}" for v, n in counts.items()) + "."


_CLAIM_HEAD = ["claim", "where", "the paper", "measured", "verdict"]
TITLE = "impedance-switching: the paper reproduced"


def render_markdown(rep: Report) -> str:
    """``report.md``: every heading on one line, every cell in full (long ones folded), the figures in
    the paper's order."""
    claims = [[c.claim, c.where, c.paper, c.measured, c.verdict] for c in rep.claims]
    md = [f"# {TITLE}", "", _claim_summary(rep.claims), ""]
    md += [f"- {_one_line(n)}" for n in rep.notes] + [""]
    md += ["## The paper's claims", "", _md_table(_CLAIM_HEAD, claims), ""]
    for title, (head, rows) in rep.tables.items():
        md += [f"## {_one_line(title)}", "", _md_table(head, rows), ""]
    md += ["## Figures", "", CSV_NOTE, ""]
    for f in sorted(rep.figures, key=_figure_order):
        md += [f"### {_one_line(f.caption)}", "", f"![{f.name}]({f.png.name})", "", f"Data: `{f.csv.name}`", ""]
    md += ["## Time per step", "", _md_table(["step", "seconds"], [[k, f"{v:.1f}"] for k, v in rep.seconds.items()])]
    return "\n".join(md) + "\n"


_CSS = (
    "html{scroll-padding-top:3.5em}"
    "body{font-family:sans-serif;max-width:1200px;margin:0 auto;padding:0 1em 2em;color:#222;line-height:1.4}"
    "nav{position:sticky;top:0;z-index:1;background:#fff;border-bottom:1px solid #ccc;padding:.6em 0;"
    "display:flex;flex-wrap:wrap;gap:.3em 1.2em;font-size:14px}"
    "nav a{color:#1a4f8b;text-decoration:none}nav a:hover{text-decoration:underline}"
    "table{border-collapse:collapse;margin:1em 0;font-size:13px}table.wide{width:100%}"
    "td,th{border:1px solid #ccc;padding:4px 6px;vertical-align:top;text-align:left;overflow-wrap:break-word}"
    "th{background:#f0f0f0}td.verdict{white-space:nowrap}.confirmed{background:#e3f6e3}.contradicted{background:#fbe3e3}"
    ".refined{background:#fff4d6}.not_checkable,.editorial{background:#eeeeee}"
    "summary{cursor:pointer}summary::after{content:' more';color:#1a4f8b}"
    "details[open] summary span{display:none}details[open] summary::after{content:'less'}"
    "img{max-width:100%;height:auto;border:1px solid #ddd}figure{margin:1.5em 0}"
    "figcaption{font-size:14px;margin-top:.3em}"
)


def render_html(rep: Report) -> str:
    """``report.html``: self-contained (figures embedded), a navigation bar to the sections, every cell in
    full (long ones folded in ``<details>``), the figures in the paper's order."""

    def table(head: list[str], rows: list[list[str]], verdict_col: int | None = None) -> str:
        h = "".join(f"<th>{html.escape(x)}</th>" for x in head)
        body = []
        for row in rows:
            cells = []
            for i, c in enumerate(row):
                cls = f' class="verdict {html.escape(c)}"' if i == verdict_col else ""
                cells.append(f"<td{cls}>{_html_cell(str(c))}</td>")
            body.append("<tr>" + "".join(cells) + "</tr>")
        wide = any(len(str(c)) > 60 for row in rows for c in row)  # prose: the full width; numbers: their own
        return f"<table{' class=wide' if wide else ''}><tr>{h}</tr>{''.join(body)}</table>"

    claims = [[c.claim, c.where, c.paper, c.measured, c.verdict] for c in rep.claims]
    ids = {_slug(t) for t in rep.tables} | {"claims", "figures", "time"}
    nav = "".join(f"<a href='#{i}'>{html.escape(text)}</a>" for i, text in SECTIONS if i in ids)
    parts = [f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(TITLE)}</title>"
             "<meta name='viewport' content='width=device-width, initial-scale=1'>",
             f"<style>{_CSS}</style></head><body>", f"<nav aria-label='sections'>{nav}</nav>",
             f"<h1>{html.escape(TITLE)}</h1>",
             f"<p>{html.escape(_claim_summary(rep.claims))}</p><ul>"
             + "".join(f"<li>{html.escape(_one_line(n))}</li>" for n in rep.notes) + "</ul>",
             "<section id='claims'><h2>The paper's claims</h2>", table(_CLAIM_HEAD, claims, verdict_col=4),
             "</section>"]
    seen: set[str] = set()
    for title, (head, rows) in rep.tables.items():
        ident = _slug(title)
        attr = "" if ident in seen else f" id='{ident}'"  # the first section of a kind (ids are unique)
        seen.add(ident)
        parts += [f"<section{attr}><h2>{html.escape(_one_line(title))}</h2>", table(head, rows), "</section>"]
    parts.append(f"<section id='figures'><h2>Figures</h2><p>{html.escape(CSV_NOTE)}</p>")
    for f in sorted(rep.figures, key=_figure_order):
        data = base64.b64encode(f.png.read_bytes()).decode("ascii")
        caption = html.escape(_one_line(f.caption))
        parts.append(f"<figure><img alt='{html.escape(f.name)}: {caption}' src='data:image/png;base64,{data}'>"
                     f"<figcaption>{caption} (data: {html.escape(f.csv.name)})</figcaption></figure>")
    parts.append("</section><section id='time'><h2>Time per step</h2>"
                 + table(["step", "seconds"], [[k, f"{v:.1f}"] for k, v in rep.seconds.items()]) + "</section>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _write(rep: Report) -> None:
    rep.figures[:] = sorted(rep.figures, key=_figure_order)
    (rep.out / "report.md").write_text(render_markdown(rep), encoding="utf-8")
    (rep.out / "report.html").write_text(render_html(rep), encoding="utf-8")
