"""The sampled-data certificate over an environment box (P13 sections 1 and 2).

Section 1: the paper's set (law (39), M_d in [10, 20] kg, B_d = 10 N s/m, ff = 1000 N), a robot of
20 kg sampled at 1 kHz, ``K_e`` in [1e4, 1e6] N/m, ``B_e`` in [0, 100] N s/m: the box certificate
(:func:`proofs.certificates.issuers.sampled_box.issue_sampled_box`, cells run in ``--workers``
processes), its cell count, time per cell, box rate and certified fraction, against the least decay
rate of the simulated loop (:func:`proofs.certificates.issuers.sampled.simulated_rate`) over a 20 x 5
grid of the box (20 K_e log-spaced, 5 B_e), measured in the same run; the issue's targets (120 s on 2
cores; box rate >= 90 % of that least decay, or the uncertified cells shown to diverge) are printed
beside the figures as reached or not.

Section 2 (``--rates``): over ``K_e`` in [1e4, 1e6] N/m (``B_e`` = 10 N s/m, the paper's), the
box's ``min_sample_rate`` (:func:`proofs.certificates.issuers.sampled_box.find_min_box_sample_rate`)
against the point answer at each corner (:func:`proofs.find_min_sample_rate`) and the per-mode
eigenvalue rule (the lowest rate at which every mode's one-sample map has spectral radius < 1 at both
corners, :func:`hybrid.sampled_stability`: neither necessary nor sufficient for the switched loop).

Usage: ``python benchmarks/bench_sampled_box.py [--workers N] [--sectors N] [--min-width W] [--rates]``;
prints one JSON object and writes it to ``benchmarks/results/bench_sampled_box.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import sys
import time
import warnings
from fractions import Fraction
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from timing import seconds, write_results  # noqa: E402

from analysis.sweep import parallel_map  # noqa: E402
from hybrid import EnvironmentBox, Sampling, load_scenario, sampled_stability  # noqa: E402
from proofs import find_min_sample_rate, verify_certificate  # noqa: E402
from proofs.certificates.checkers.scope import certificate_scope  # noqa: E402
from proofs.certificates.issuers.certify import document_base  # noqa: E402
from proofs.certificates.issuers.sampled import simulated_rate  # noqa: E402
from proofs.certificates.issuers.sampled_box import (  # noqa: E402
    BoxOptions,
    find_min_box_sample_rate,
    issue_sampled_box,
)

OUT = ROOT / "benchmarks" / "results" / "bench_sampled_box.json"


def _at(sc, ke: float, be: float):  # noqa: ANN001, ANN202
    return dataclasses.replace(sc, environment=dataclasses.replace(sc.environment, stiffness=ke, damping=be))


def simulated_least(sc, box: EnvironmentBox, nk: int = 20, nb: int = 5) -> dict:  # noqa: ANN001
    """The least simulated decay rate over an nk x nb grid of the box (log K_e, linear B_e)."""
    grid = []
    for ke in np.geomspace(*box.stiffness, nk):
        for be in np.linspace(*box.damping, nb):
            rate, _ = simulated_rate(_at(sc, float(ke), float(be)))
            grid.append((float(ke), float(be), rate))
    valid = [g for g in grid if g[2] is not None]
    least = min(valid, key=lambda g: g[2]) if valid else None
    return {"grid": f"{nk} x {nb}", "computed": len(valid), "least_rate": None if least is None else least[2],
            "at": None if least is None else {"K_e": least[0], "B_e": least[1]}}


def section1(args: argparse.Namespace) -> dict:
    base = load_scenario(ROOT / "examples" / "paper_mass.toml")
    sc = dataclasses.replace(base, sampling=Sampling(1.0e3, 20.0))
    box = EnvironmentBox((1.0e4, 1.0e6), (0.0, 100.0))
    t2 = time.perf_counter()
    sim = simulated_least(sc, box)  # first: the target rate of the split is 90 % of it (--target)
    sim_s = time.perf_counter() - t2
    target = args.target * sim["least_rate"] if args.target else None
    options = BoxOptions(sectors=args.sectors, initial=_initial(args.initial), min_width=args.min_width,
                         target_rate=target)
    scope = certificate_scope(sc, box)
    t0, cpu0, load0 = time.perf_counter(), _cpu(), os.getloadavg()[0]
    with parallel_map(args.workers) as cells_map:  # its processes end here: their CPU time is counted
        cert = issue_sampled_box(sc, box, scope, document_base(sc, box, scope), sectors=args.sectors,
                                 map=cells_map, options=options)
    seconds, cpu = time.perf_counter() - t0, _cpu() - cpu0
    load = max(load0, os.getloadavg()[0])
    doc = json.loads(json.dumps(cert.document))
    t1 = time.perf_counter()
    check = verify_certificate(doc)
    verify_s = time.perf_counter() - t1
    cells = doc["cells"]
    open_cells = [c for c in cells if c["status"] != "certified"]
    ratio = (doc["rate"] / sim["least_rate"]) if doc["rate"] and sim["least_rate"] else None
    diverging = [c for c in open_cells if c["reason"].startswith("diverges")]
    return {
        "scenario": "paper's set (law (39), 10/20 kg), robot 20 kg, 1 kHz, K_e in [1e4, 1e6] N/m, "
                    "B_e in [0, 100] N s/m",
        "options": options.to_dict(), "workers": args.workers, "status": cert.status, "cells": len(cells),
        "cells_tried": doc["min_width"]["cells_tried"], "certified_cells": len(cells) - len(open_cells),
        "uncertified_cells": len(open_cells), "uncertified_diverging": len(diverging),
        "box_rate": doc["rate"], "covered_fraction": doc["covered_fraction"], "certify_s": seconds,
        "certify_cpu_s": cpu, "certify_cpu_s_over_cores": cpu / args.workers,
        "load_average_1min": load,
        "s_per_cell_tried": seconds / doc["min_width"]["cells_tried"],
        "cell_cpu_s_mean": float(np.mean(doc["cell_seconds"])), "verify_s": verify_s, "verified": check.ok,
        "conditions": check.checked, "simulated": sim, "simulation_s": sim_s,
        "box_rate_over_least_simulated": ratio,
        "targets": {"within_120_s": seconds <= 120.0, "cpu_over_cores_within_120_s": cpu / args.workers <= 120.0,
                    "rate_at_least_90_percent": ratio is not None and ratio >= 0.9 and not open_cells,
                    "uncertified_shown_to_diverge": bool(open_cells) and len(diverging) == len(open_cells)},
        "cell_widths": _widths(cells),
        "cell_rates": [[float(Fraction(c["stiffness"][0])), float(Fraction(c["damping"][0])), c.get("rate")]
                       for c in cells],
    }


def _cpu() -> float:
    """CPU seconds of this process and of its ended children (the cells' worker processes)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _widths(cells: list[dict]) -> dict:
    """The narrowest and the widest cell along ``K_e`` (``K_hi/K_lo - 1``) with where they lie."""
    def one(c: dict) -> dict:
        k0, k1 = (float(Fraction(x)) for x in c["stiffness"])
        b0, b1 = (float(Fraction(x)) for x in c["damping"])
        return {"K_e": [k0, k1], "B_e": [b0, b1], "relative_width_K_e": k1 / k0 - 1, "rate": c.get("rate")}

    rel = sorted(cells, key=lambda c: Fraction(c["stiffness"][1]) / Fraction(c["stiffness"][0]))
    return {"narrowest": one(rel[0]), "widest": one(rel[-1])}


def cell_scaling(args: argparse.Namespace) -> dict:
    """How the certified rate of one cell falls with its width: cells [K, K (1 + r)] x [0, b] at K = 1e4, 1e5,
    1e6 N/m, against the point certificate's rate at (K, 0) (same sectors), with the time of each cell."""
    from proofs.certificates.issuers.certify import certify
    from proofs.certificates.issuers.sampled_box import certify_cell

    base = load_scenario(ROOT / "examples" / "paper_mass.toml")
    sc = dataclasses.replace(base, sampling=Sampling(1.0e3, 20.0))
    options = BoxOptions(sectors=args.sectors)
    rows = []
    for ke in (1.0e4, 1.0e5, 1.0e6):
        point = certify(_at(sc, ke, 0.0), sectors=args.sectors).document.get("rate")
        for rel, b in ((0.0025, 0.5), (0.01, 2.0), (0.04, 8.0)):
            cell = ((Fraction(ke), Fraction(ke * (1 + rel))), (Fraction(0.0), Fraction(b)))
            t = time.perf_counter()
            res = certify_cell(sc, cell, options)
            rows.append({"K_e": ke, "relative_width": rel, "B_e_width": b, "status": res["status"],
                         "rate": res.get("rate"), "point_rate": point,
                         "kept": (res["rate"] / point) if res.get("rate") and point else None,
                         "seconds": time.perf_counter() - t})
    return {"sectors": args.sectors, "rows": rows}


def eigenvalue_rule(sc, corners) -> dict:  # noqa: ANN001
    """The per-mode eigenvalue rule: for each corner and mode, the sample rate at and above which that
    mode's one-sample map alone is stable (:attr:`hybrid.ModeStability.stable_rate`, bisection upward
    from 1 Hz; a mode already stable at 1 Hz needs no more), and their largest: the rate the rule asks."""
    per = {}
    for k, b in corners:
        for m in sampled_stability(dataclasses.replace(_at(sc, k, b), sampling=Sampling(1.0, 20.0))):
            per[f"K_e = {k:g}, M_d = {m.mass:g} kg"] = m.stable_rate if m.stable_rate is not None else 1.0
    return {"per_mode": per, "rate": max(per.values())}


def section2(args: argparse.Namespace, stiffness: tuple[float, float] = (1.0e4, 1.0e6)) -> dict:
    """``min_sample_rate`` of the box ``K_e`` in ``stiffness``, ``B_e`` = 10 N s/m, against the point answer
    at each corner and the per-mode eigenvalue rule."""
    base = load_scenario(ROOT / "examples" / "paper_mass.toml")
    sc = dataclasses.replace(base, sampling=Sampling(1.0e3, 20.0))
    box = EnvironmentBox(stiffness, (10.0, 10.0))
    options = BoxOptions(sectors=args.sectors, initial=(_initial(args.initial)[0], 1), min_width=args.min_width)
    t0 = time.perf_counter()
    with parallel_map(args.workers) as cells_map:
        search = find_min_box_sample_rate(sc, box, options, cells_map)
    box_s = time.perf_counter() - t0
    corners = {}
    for k, b in box.vertices:
        t = time.perf_counter()
        s = find_min_sample_rate(_at(sc, k, b), sectors=args.sectors)
        corners[f"K_e = {k:g}"] = {"certified_rate": s.certified_rate, "bracket": list(s.bracket),
                                   "seconds": time.perf_counter() - t}
    warnings.simplefilter("ignore")
    return {"box": f"K_e in [{stiffness[0]:g}, {stiffness[1]:g}] N/m, B_e = 10 N s/m", "sectors": args.sectors,
            "min_sample_rate": search.certified_rate,
            "bracket": list(search.bracket), "tried": search.to_dict()["tried"], "statement": search.statement(),
            "box_search_s": box_s, "corners": corners, "eigenvalue_rule_rate": eigenvalue_rule(sc, box.vertices)}


def corners_only(args: argparse.Namespace) -> dict:
    """Section 2 without the box's search: the point answer at each corner of K_e in [1e4, 1e6] (B_e = 10)
    and the per-mode eigenvalue rule."""
    base = load_scenario(ROOT / "examples" / "paper_mass.toml")
    sc = dataclasses.replace(base, sampling=Sampling(1.0e3, 20.0))
    box = EnvironmentBox((1.0e4, 1.0e6), (10.0, 10.0))
    corners = {}
    for k, b in box.vertices:
        t = time.perf_counter()
        s = find_min_sample_rate(_at(sc, k, b), sectors=args.sectors)
        corners[f"K_e = {k:g}"] = {"certified_rate": s.certified_rate, "bracket": list(s.bracket),
                                   "seconds": time.perf_counter() - t}
    return {"box": "K_e in [1e4, 1e6] N/m, B_e = 10 N s/m", "corners": corners,
            "eigenvalue_rule_rate": eigenvalue_rule(sc, box.vertices),
            "min_sample_rate": "not computed: the whole box is not certified at 1 kHz at the minimum width tried "
                               "(section 1), so the box's search has no certified rate to find in this budget"}


def main() -> None:
    warnings.simplefilter("ignore")
    p = argparse.ArgumentParser()
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--sectors", type=int, default=16)
    p.add_argument("--min-width", type=float, default=1.0 / 128)
    p.add_argument("--initial", default="32x4", metavar="KxB", help="initial cells along log K_e and B_e")
    p.add_argument("--target", type=float, default=0.9, metavar="F",
                   help="split certified cells slower than F times the least simulated decay (BoxOptions.target_rate)")
    p.add_argument("--rates", action="store_true", help="also section 2 (minutes)")
    p.add_argument("--no-box", action="store_true", help="skip section 1 (keep its stored result)")
    p.add_argument("--subbox", action="store_true", help="section 2 on K_e in [1e4, 1.01e4] (about a minute)")
    p.add_argument("--cells", action="store_true", help="the rate of one cell against its width")
    p.add_argument("--corners", action="store_true", help="section 2 without the box search: the point answer "
                   "at each corner and the eigenvalue rule")
    args = p.parse_args()
    stored = json.loads(OUT.read_text()) if OUT.exists() else {}
    out = stored.get("figures", stored)  # the sections measured before (write_results's shape, or bare)
    if not args.no_box:
        out["box"] = section1(args)
    if args.cells:
        out["cell_scaling"] = cell_scaling(args)
    if args.rates:
        out["sample_rate"] = section2(args)
    elif args.corners:
        out["sample_rate_corners"] = corners_only(args)
    if args.subbox:
        out["sample_rate_subbox"] = section2(args, (1.0e4, 1.01e4))
    write_results("bench_sampled_box", out, doc_rows(out))


def _initial(text: str) -> tuple[int, int]:
    k, _, b = text.partition("x")
    return int(k), int(b or 1)


def one(s: float) -> dict[str, float]:
    """One measured run as a timing (the box is certified once: its range is the run)."""
    return {"median": s, "min": s, "max": s, "runs": 1}


def doc_rows(out: dict) -> list[tuple[str, str]]:
    """The rows of docs/guide/benchmarks.md (benchmarks/render_docs.py) from the stored sections."""
    rows = []
    box = out.get("box")
    if box:
        o = box["options"]
        ratio = box["box_rate_over_least_simulated"]
        rows += [
            (f"paper's box, {o['sectors']} sectors, {o['initial'][0]}x{o['initial'][1]} initial cells, min width "
             f"{o['min_width']:g}, target rate "
             + (f"{o['target_rate']:.4g} 1/s" if o.get("target_rate") else "none"),
             f"{box['certified_cells']} of {box['cells']} cells certified ({box['cells_tried']} tried), fraction "
             f">= {box['covered_fraction']:.4g}, verified: {box['verified']}"),
            ("box rate vs the least simulated decay (20 x 5 grid)",
             f"{box['box_rate'] or 0:.4g} vs {box['simulated']['least_rate']:.4g} 1/s"
             + (f" ({100 * ratio:.1f} %; target >= 90 %)" if ratio is not None else " (target >= 90 %)")),
            (f"certify on {box['workers']} processes (target <= 120 s)", seconds(one(box["certify_s"]))),
            ("certify: its CPU time (all processes) over the 2 processes, and the load average during the run",
             f"{box.get('certify_cpu_s_over_cores', 0):.0f} s, {box.get('load_average_1min', 0):.1f}"),
            ("certify: per cell tried (the run's wall time over the cells tried), per cell in its process (wall)",
             f"{box['s_per_cell_tried']:.2f} s, "
             f"{box['cell_cpu_s_mean']:.2f} s"),
            ("verify the box document", seconds(one(box["verify_s"]))),
        ]
        widths = box.get("cell_widths")
        if widths:
            rows += [(f"{name} cell in K_e", f"{100 * w['relative_width_K_e']:.3g} % wide at K_e = {w['K_e'][0]:.4g} "
                      f"N/m, B_e in [{w['B_e'][0]:g}, {w['B_e'][1]:g}] N s/m, rate {w['rate']:.4g} 1/s")
                     for name, w in widths.items()]
    whole = out.get("sample_rate")
    if whole:
        rows.append(("min_sample_rate of the box K_e in [1e4, 1e6] N/m (B_e = 10), "
                     f"{whole.get('sectors', 8)} sectors",
                     f"{whole['min_sample_rate']:.4g} Hz, bracket [{whole['bracket'][0]:.4g}, "
                     f"{whole['bracket'][1]:.4g}] Hz (search {whole['box_search_s']:.0f} s)"
                     if isinstance(whole.get("min_sample_rate"), float) else str(whole.get("min_sample_rate"))))
        rows.append(("the same box: point answer at the corners; per-mode eigenvalue rule",
                     ", ".join(f"{k}: {v['certified_rate']:.4g} Hz" for k, v in whole["corners"].items())
                     + f"; {whole['eigenvalue_rule_rate']['rate']:.4g} Hz"))
    corners = out.get("sample_rate_corners")
    if corners and not whole:
        rows.append(("K_e in [1e4, 1e6]: point answer at the corners; per-mode eigenvalue rule",
                     ", ".join(f"{k}: {v['certified_rate']:.4g} Hz" for k, v in corners["corners"].items())
                     + f"; {corners['eigenvalue_rule_rate']['rate']:.4g} Hz"))
    sub = out.get("sample_rate_subbox")
    if sub:
        rows.append(("min_sample_rate of the sub-box K_e in [1e4, 1.01e4] (B_e = 10)",
                     f"{sub.get('min_sample_rate')} Hz (search {sub.get('box_search_s', 0):.0f} s)"))
    return rows


if __name__ == "__main__":
    main()
