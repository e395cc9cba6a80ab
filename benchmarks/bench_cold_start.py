"""The first ten minutes: the commands a newcomer runs first, with an empty numba cache and again.

Each measurement runs in a fresh process with its own temporary ``NUMBA_CACHE_DIR``: *cold*
starts from an empty one, *warm* runs again on the cache the cold run left. Each command runs in
the default tier (``auto``: :mod:`hybrid.jit` interprets the kernels' source while compiling would
cost more, so a one-shot command compiles nothing) and, for the cost it avoids, in the compiled
tier (``IMPSWITCH_TIER=compiled``: every kernel the command needs is compiled first). The
commands, as the README and docs/guide/ci.md print them:

* ``impswitch sliding example:paper_mass``;
* a first ``hybrid.simulate(load_scenario("example:paper_mass"))`` in Python;
* ``examples/ci/gate.sh example:paper_mass CERT.json`` (``IMPSWITCH="python -m analysis.cli"``;
  the certificate is stored first with ``gate.sh --store``, as the docs say, on its own cache).

Then the two tiers' speed: one run of the paper's mass case interpreted and compiled (in one
process, the compiled kernel loaded), their ratio, and a loop of :data:`LOOP` runs in a fresh
process on an empty cache in each tier (what the automatic tier saves a short loop). Then where a
cold compile goes: each kernel numba compiles for one exact run and for one batch
(:func:`hybrid.simulate_batch`, the ``prange`` kernel), with its signature, whether it is
``parallel=True``, and its own compile time (the time of the kernels it calls excluded), from
numba's ``numba:compile`` events. Goals of P14 on 2 cores: cold sliding and simulate at most 10 s,
gate.sh at most 15 s; warm sliding at most 1 s. The load average is printed beside each figure:
the machine may be shared.

    python benchmarks/bench_cold_start.py [--repeat N] [--source DIR] [--busy N]

``--source DIR`` measures the package in ``DIR`` (e.g. an older checkout, for a before/after
comparison made on the same machine in the same hour). ``--busy N`` keeps N other processes
spinning on the CPU for the whole measurement: ``--busy 2`` on 2 cores is the newcomer's "2 busy
cores" of P14, reproducibly.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import ratio, seconds, summary, times, write_results  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
GOALS_COLD = {"sliding": 10.0, "simulate": 10.0, "gate.sh": 15.0}
GOALS_WARM = {"sliding": 1.0}
SIMULATE = "import hybrid; hybrid.simulate(hybrid.load_scenario('example:paper_mass'))"
LOOP = 2000
LOOP_CODE = (f"import hybrid; sc = hybrid.load_scenario('example:paper_mass')\n"
             f"for _ in range({LOOP}): hybrid.simulate(sc)")
SPEED = r"""
import json, time
import hybrid
from hybrid.jit import tier
sc = hybrid.load_scenario("example:paper_mass")
out = {}
for mode, n in (("compiled", 2000), ("interpreted", 200)):
    with tier(mode):
        hybrid.simulate(sc)
        times = []
        for _ in range(n):
            t = time.perf_counter(); hybrid.simulate(sc); times.append(time.perf_counter() - t)
    out[mode] = times
print(json.dumps(out))
"""

BREAKDOWN = r"""
import json, sys, time
from numba.core import event
stack, rec = [], {}
class Listener(event.Listener):
    def on_start(self, ev):
        stack.append([time.perf_counter(), 0.0])
    def on_end(self, ev):
        t0, inner = stack.pop()
        dt = time.perf_counter() - t0
        if stack:
            stack[-1][1] += dt
        d = ev.data["dispatcher"]
        key = (d.py_func.__module__ + "." + d.py_func.__qualname__, str(tuple(ev.data["args"])),
               bool(d.targetoptions.get("parallel")))
        r = rec.setdefault(key, [0, 0.0])
        r[0] += 1
        r[1] += dt - inner
event.register("numba:compile", Listener())
import hybrid
sc = hybrid.load_scenario("example:paper_mass")
phases = {}
t = time.perf_counter(); hybrid.simulate(sc); phases["simulate"] = time.perf_counter() - t
import hybrid.kernel as K
batch_compiled_by_simulate = bool(K.run_rows.signatures)
t = time.perf_counter(); hybrid.simulate_batch([sc, sc]); phases["simulate_batch"] = time.perf_counter() - t
print(json.dumps({"phases": phases, "batch_compiled_by_simulate": batch_compiled_by_simulate,
                  "kernels": [[*k, *v] for k, v in rec.items()]}))
"""


CPU: list[float] = []  # the CPU seconds (user + system) of each _run, in order


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run(argv: list[str], cache: str, source: Path, cwd: Path, tier: str = "auto"
         ) -> tuple[float, subprocess.CompletedProcess]:
    """Wall seconds and the process of ``argv`` on the numba cache ``cache`` in the tier ``tier``
    (its CPU seconds, its children's included, appended to :data:`CPU`)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(source),
           "IMPSWITCH": f"{sys.executable} -m analysis.cli", "IMPSWITCH_TIER": tier}
    cpu = _children_cpu()
    start = time.perf_counter()
    proc = subprocess.run(argv, capture_output=True, text=True, env=env, cwd=cwd, check=False)
    wall = time.perf_counter() - start
    CPU.append(_children_cpu() - cpu)
    return wall, proc


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def doc_rows(figures: dict) -> list[tuple[str, str]]:
    """The rows of the docs' table (docs/guide/benchmarks.md) from the ``figures`` of a run."""
    label = {"sliding": "`impswitch sliding example:paper_mass`", "simulate": "first `hybrid.simulate(...)`",
             "gate.sh": "`examples/ci/gate.sh example:paper_mass CERT.json`"}
    doc = [("processes spinning on the CPU during the measurement (`--busy`)", str(figures["busy_processes"])),
           ("`python -c pass` (the interpreter's start)", seconds(figures["python_start_s"]))]
    for name, r in figures["commands"].items():
        loads = ", ".join(map(str, r["load_average_1min"]))
        doc.append((f"{label[name]}, cold, wall (goal at most {GOALS_COLD[name]:g} s; load {loads})",
                    seconds(r["cold_s"])))
        doc.append((f"{label[name]}, cold, CPU", seconds(r["cold_cpu_s"])))
        doc.append((f"{label[name]}, warm" + (f" (goal at most {GOALS_WARM[name]:g} s)" if name in GOALS_WARM else ""),
                    seconds(r["warm_s"])))
        doc.append((f"{label[name]}, cold, compiled tier (`IMPSWITCH_TIER=compiled`: the compile it avoids)",
                    seconds(r["cold_compiled_s"])))
    sp = figures["tiers"]
    doc.append(("one run of the mass case, compiled (kernel loaded)", seconds(sp["run_compiled_s"])))
    doc.append(("one run of the mass case, interpreted", seconds(sp["run_interpreted_s"])))
    doc.append(("interpreted / compiled (medians)", times(sp["interpreted_over_compiled"])))
    doc.append((f"{LOOP:,} runs in a fresh process, empty cache, default tier", seconds(sp["loop_auto_s"])))
    doc.append((f"{LOOP:,} runs in a fresh process, empty cache, compiled tier", seconds(sp["loop_compiled_s"])))
    c = figures["compile"]
    doc.append((f"cold compile of one exact run, then of a batch (`prange`; load {c['load_average_1min']})",
                f"{c['phases_s']['simulate']:.1f} s, then {c['phases_s']['simulate_batch']:.1f} s; "
                f"{c['compiles']} compiles; the batch kernel compiled by the one run: "
                f"{'yes' if c['batch_kernel_compiled_by_one_run'] else 'no'}"))
    return doc


def _tiers(py: str, tmp: str, source: Path) -> dict:
    """One run interpreted and compiled (one warm process), and :data:`LOOP` runs in a fresh process
    on an empty cache in each tier."""
    _, proc = _run([py, "-c", SPEED], str(Path(tmp) / "speed"), source, source)
    if proc.returncode != 0:
        raise SystemExit(f"tiers: exit {proc.returncode}: {proc.stderr.strip()}")
    runs = json.loads(proc.stdout.strip().splitlines()[-1])
    compiled, interpreted = summary(runs["compiled"]), summary(runs["interpreted"])
    loops = {}
    for mode in ("auto", "compiled"):
        dt, proc = _run([py, "-c", LOOP_CODE], str(Path(tmp) / f"loop-{mode}"), source, source, mode)
        if proc.returncode != 0:
            raise SystemExit(f"loop ({mode}): exit {proc.returncode}: {proc.stderr.strip()}")
        loops[mode] = summary([dt])
        print(f"{LOOP} runs, {mode} tier: {dt:.1f} s (load {_load()})", file=sys.stderr)
    return {"run_compiled_s": compiled, "run_interpreted_s": interpreted,
            "interpreted_over_compiled": ratio(interpreted, compiled),
            "loop_runs": LOOP, "loop_auto_s": loops["auto"], "loop_compiled_s": loops["compiled"],
            "load_average_1min": _load()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2, help="cold runs per command (warm: 3 per cold run)")
    parser.add_argument("--source", type=Path, default=ROOT, help="the package's source tree (default: this one)")
    parser.add_argument("--busy", type=int, default=0, metavar="N",
                        help="N processes spinning on the CPU during the measurement (default 0)")
    args = parser.parse_args()
    spinners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(args.busy)]
    try:
        figures = _measure(args)
    finally:
        for p in spinners:
            p.kill()
    figures["busy_processes"] = args.busy
    write_results("bench_cold_start", figures, doc_rows(figures))


def _measure(args: argparse.Namespace) -> dict:
    """Every figure of the benchmark (the module's docstring)."""
    source = args.source.resolve()
    py = sys.executable
    gate = str(source / "examples" / "ci" / "gate.sh")
    with tempfile.TemporaryDirectory() as tmp:
        cert = str(Path(tmp) / "paper_mass.json")
        _, proc = _run([gate, "--store", "example:paper_mass", cert], str(Path(tmp) / "store-cache"), source, source)
        if proc.returncode != 0:
            raise SystemExit(f"gate.sh --store failed ({proc.returncode}): {proc.stderr.strip()}")
        commands = {"sliding": [py, "-m", "analysis.cli", "sliding", "example:paper_mass"],
                    "simulate": [py, "-c", SIMULATE],
                    "gate.sh": [gate, "example:paper_mass", cert]}
        baseline = summary([_run([py, "-c", "pass"], str(Path(tmp) / "none"), source, source)[0] for _ in range(3)])
        rows: dict[str, dict] = {}
        for name, argv in commands.items():
            cold, cold_cpu, warm, loads, notes = [], [], [], [], []
            for i in range(args.repeat):
                cache = str(Path(tmp) / f"{name}-{i}")
                dt, proc = _run(argv, cache, source, source)
                if proc.returncode != 0:
                    raise SystemExit(f"{name}: exit {proc.returncode}: {proc.stderr.strip()}")
                cold.append(dt)
                cold_cpu.append(CPU[-1])
                loads.append(_load())
                notes.append(proc.stderr.strip().splitlines()[0] if proc.stderr.strip() else "")
                print(f"{name}: cold {dt:.1f} s, CPU {CPU[-1]:.1f} s (load {loads[-1]})", file=sys.stderr)
                warm += [_run(argv, cache, source, source)[0] for _ in range(3)]
            compiled = []
            for i in range(args.repeat):
                dt, proc = _run(argv, str(Path(tmp) / f"{name}-compiled-{i}"), source, source, "compiled")
                if proc.returncode != 0:
                    raise SystemExit(f"{name} (compiled tier): exit {proc.returncode}: {proc.stderr.strip()}")
                compiled.append(dt)
                print(f"{name}: cold, compiled tier {dt:.1f} s (load {_load()})", file=sys.stderr)
            rows[name] = {"cold_s": summary(cold), "cold_cpu_s": summary(cold_cpu), "warm_s": summary(warm),
                          "load_average_1min": loads,
                          "stderr_first_line": notes[0],
                          "cold_compiled_s": summary(compiled),
                          "cold_goal_s": GOALS_COLD[name],
                          "meets_cold_goal": summary(cold)["median"] <= GOALS_COLD[name],
                          "warm_goal_s": GOALS_WARM.get(name),
                          "meets_warm_goal": (summary(warm)["median"] <= GOALS_WARM[name]) if name in GOALS_WARM
                          else None}
        tiers = _tiers(py, tmp, source)
        _, proc = _run([py, "-c", BREAKDOWN], str(Path(tmp) / "breakdown"), source, source, "compiled")
        if proc.returncode != 0:
            raise SystemExit(f"breakdown: exit {proc.returncode}: {proc.stderr.strip()}")
        breakdown = json.loads(proc.stdout.strip().splitlines()[-1])
        breakdown["load_average_1min"] = _load()
    kernels = sorted(breakdown["kernels"], key=lambda k: -k[4])
    print(f"\nper-kernel compile (own time, callees excluded; {len(kernels)} compiles):", file=sys.stderr)
    for name, sig, parallel, _n, own in kernels[:25]:
        print(f"  {own:6.2f} s  {'parallel ' if parallel else ''}{name} {sig[:100]}", file=sys.stderr)
    per_function: dict[str, list] = {}
    for name, _sig, parallel, n, own in kernels:
        f = per_function.setdefault(name, [0, 0.0, parallel])
        f[0] += n
        f[1] += own
    figures = {"repeat": args.repeat, "python_start_s": baseline, "commands": rows, "tiers": tiers,
               "compile": {"phases_s": breakdown["phases"],
                           "batch_kernel_compiled_by_one_run": breakdown["batch_compiled_by_simulate"],
                           "load_average_1min": breakdown["load_average_1min"],
                           "compiles": sum(k[3] for k in kernels),
                           "functions": {name: {"compiles": n, "own_s": own, "parallel": par}
                                         for name, (n, own, par) in sorted(per_function.items(),
                                                                             key=lambda kv: -kv[1][1])},
                           "signatures": [{"kernel": k[0], "signature": k[1], "parallel": k[2], "own_s": k[4]}
                                          for k in kernels]}}
    return figures


if __name__ == "__main__":
    main()
