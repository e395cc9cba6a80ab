"""The two tiers of :mod:`hybrid.jit`: the kernels' own source interpreted, and compiled by numba.

An interpreted run is the compiled run bit for bit (every array the kernels write, the peaks, the
settling time, the samples), on the examples and on random scenarios of the paper's families,
exact and sampled; then the rules that choose the tier.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from test_batch import paper_family

import hybrid.jit as J
from analysis.cli import main
from hybrid import (
    EventLimitError,
    HybridModelError,
    Sampling,
    Scenario,
    ScenarioError,
    example_names,
    load_scenario,
    simulate,
)
from hybrid import kernel as K
from hybrid.jit import COUNTERS, KernelDispatcher, tier
from hybrid.noise import AccelerometerNoise
from hybrid.runtime import set_compile_notice

ROOT = Path(__file__).resolve().parents[2]
OPTIONS = {"nopython": True, "nogil": True, "error_model": "numpy"}


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a).view(np.uint64)


def _outcome(sc: Scenario, mode: str) -> dict:
    """Everything a run gives, computed in the tier ``mode``: its arrays (bit patterns), its
    dictionary, peaks, settling time and samples; or the failure's type and message."""
    with tier(mode):
        try:
            traj = simulate(sc)
        except (EventLimitError, HybridModelError) as err:
            return {"error": (type(err).__name__, str(err))}
        arrays = [getattr(traj._run, name) for name in ("ev", "sg", "out")] if sc.sampling is None else []
        ts = np.linspace(0.0, sc.duration, 41)
        return {"arrays": [_bits(a).tolist() for a in arrays],
                "dict": traj.to_dict(), "peaks": traj.peaks,
                "settling": repr(traj.settling_time(0.05)),
                "samples": {k: _bits(v).tolist() for k, v in traj.sample(ts).items()}}


def _assert_same_in_both_tiers(sc: Scenario) -> None:
    calls, fallbacks = COUNTERS.interpreted_calls, COUNTERS.fallbacks
    interpreted = _outcome(sc, "interpreted")
    assert COUNTERS.interpreted_calls > calls  # it did run interpreted
    assert COUNTERS.fallbacks == fallbacks  # and never needed the compiled kernel
    assert interpreted == _outcome(sc, "compiled")


def _runnable(name: str) -> bool:
    """An example :func:`simulate` runs (not an arm's, nor one with an environment box)."""
    try:
        load_scenario(f"example:{name}")
    except ScenarioError:
        return False
    return True


RUNNABLE = [name for name in example_names() if _runnable(name)]


def test_the_examples_compared_are_the_runnable_ones() -> None:
    assert len(RUNNABLE) >= 20 and "paper_mass" in RUNNABLE and "fig10_allow" in RUNNABLE


@pytest.mark.parametrize("name", RUNNABLE)
def test_every_example_runs_the_same_interpreted_and_compiled(name: str) -> None:
    _assert_same_in_both_tiers(load_scenario(f"example:{name}"))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(batch=paper_family())
def test_random_scenarios_run_the_same_in_both_tiers(batch: list[Scenario]) -> None:
    """Mass, feedforward and stiffness laws, every sliding policy, linear and unilateral contact,
    impacts, rebounds and approaches (``test_batch.paper_family``)."""
    for sc in batch:
        _assert_same_in_both_tiers(sc)


@pytest.mark.filterwarnings("ignore::hybrid.SampledDataWarning")  # an unstable loop is compared too
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(batch=paper_family(), rate=st.floats(200.0, 5000.0), robot=st.floats(5.0, 40.0),
       noise=st.sampled_from([None, 1.0e3, 1.0e5]), seed=st.integers(0, 2**31))
def test_sampled_runs_with_noise_run_the_same_in_both_tiers(batch: list[Scenario], rate: float, robot: float,
                                                            noise: float | None, seed: int) -> None:
    try:
        sc = replace(batch[0], duration=min(batch[0].duration, 0.05), sampling=Sampling(rate, robot))
        if noise is not None:
            sc = replace(sc, noise=AccelerometerNoise("z", noise, seed))
        with tier("compiled"):
            simulate(sc)
    except ScenarioError:  # what the sampled loop does not run (law (52), which needs K_e; a sliding policy)
        assume(False)
    except (EventLimitError, HybridModelError):
        pass
    _assert_same_in_both_tiers(sc)


# -- the rules ---------------------------------------------------------------------------------------
def _pair() -> tuple[KernelDispatcher, KernelDispatcher]:
    """A callee and its caller, compiled by nobody yet and cached nowhere."""

    def callee(x):
        return 2.0 * x

    inner = KernelDispatcher(py_func=callee, locals={}, targetoptions=OPTIONS)

    def caller(x):
        return inner(x) + 1.0

    return inner, KernelDispatcher(py_func=caller, locals={}, targetoptions=OPTIONS)


def test_an_interpreted_kernel_interprets_its_callees() -> None:
    inner, outer = _pair()
    with tier("interpreted"):
        assert outer(3.0) == 7.0
    assert inner.signatures == [] and outer.signatures == []
    with tier("compiled"):
        assert outer(3.0) == 7.0
    assert len(outer.signatures) == 1


def test_an_interpreted_run_stays_interpreted_even_through_a_compiled_callee(monkeypatch: pytest.MonkeyPatch) -> None:
    """A run stays in one tier: a callee compiled under :func:`tier` (not yet a :class:`CompiledKernel`)
    is interpreted inside an interpreted caller. Seen here through ``1.0 / 0.0``: interpreted it
    raises, so the caller is run again compiled; had the compiled callee been used, it would have
    returned inf to the interpreted caller."""
    monkeypatch.setattr(J, "_ENV_TIER", "auto")
    monkeypatch.setattr(COUNTERS, "interpreted_s", 0.0)

    def reciprocal(x):
        return 1.0 / x

    inner = KernelDispatcher(py_func=reciprocal, locals={}, targetoptions=OPTIONS)

    def caller(x):
        return inner(x)

    outer = KernelDispatcher(py_func=caller, locals={}, targetoptions=OPTIONS)
    with tier("compiled"):
        assert inner(0.0) == math.inf
    fallbacks = COUNTERS.fallbacks
    assert outer(0.0) == math.inf
    assert COUNTERS.fallbacks == fallbacks + 1 and len(outer.signatures) == 1


def test_a_kernel_compiled_in_the_automatic_tier_is_called_by_numba_directly(monkeypatch: pytest.MonkeyPatch) -> None:
    """After its first compiled call in the automatic tier a kernel is a :class:`CompiledKernel` (no
    Python frame between the caller and numba); :func:`tier` makes it choose again at each call."""
    monkeypatch.setattr(J, "_ENV_TIER", "auto")
    monkeypatch.setattr(COUNTERS, "interpreted_s", J.COMPILE_BUDGET_S + 1.0)
    _, outer = _pair()
    assert outer(1.0) == 3.0 and type(outer) is J.CompiledKernel
    with tier("interpreted"):
        assert type(outer) is KernelDispatcher
        calls = COUNTERS.interpreted_calls
        assert outer(1.0) == 3.0 and COUNTERS.interpreted_calls == calls + 1
    assert outer(1.0) == 3.0 and type(outer) is J.CompiledKernel


def test_auto_interprets_until_the_budget_is_spent(monkeypatch: pytest.MonkeyPatch) -> None:
    """Uncached: interpreted below :data:`COMPILE_BUDGET_S` of interpreted time, compiled above; cached:
    the same with :data:`LOAD_BUDGET_S`."""
    monkeypatch.setattr(J, "_ENV_TIER", "auto")
    monkeypatch.setattr(COUNTERS, "interpreted_s", J.COMPILE_BUDGET_S - 0.01)
    _, outer = _pair()
    assert outer(1.0) == 3.0 and outer.signatures == []
    monkeypatch.setattr(COUNTERS, "interpreted_s", J.COMPILE_BUDGET_S + 0.01)
    assert outer(1.0) == 3.0 and len(outer.signatures) == 1
    assert outer(2.0) == 5.0  # compiled once, compiled from then on
    monkeypatch.setattr(COUNTERS, "interpreted_s", 0.0)
    assert outer(2.0) == 5.0 and COUNTERS.interpreted_s == 0.0

    _, cached = _pair()
    monkeypatch.setattr(J, "on_disk", lambda disp: True)
    monkeypatch.setattr(COUNTERS, "interpreted_s", J.LOAD_BUDGET_S - 0.01)
    assert cached(1.0) == 3.0 and cached.signatures == []
    monkeypatch.setattr(COUNTERS, "interpreted_s", J.LOAD_BUDGET_S + 0.01)
    assert cached(1.0) == 3.0 and len(cached.signatures) == 1


def test_a_large_array_and_a_parallel_kernel_are_compiled(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(COUNTERS, "interpreted_s", 0.0)

    def total(a):
        s = 0.0
        for v in a:
            s += v
        return s

    small, large = (KernelDispatcher(py_func=total, locals={}, targetoptions=OPTIONS) for _ in range(2))
    assert small(np.ones(J.MAX_INTERPRETED_ELEMENTS)) == J.MAX_INTERPRETED_ELEMENTS and small.signatures == []
    assert large(np.ones(J.MAX_INTERPRETED_ELEMENTS + 1)) == J.MAX_INTERPRETED_ELEMENTS + 1
    assert len(large.signatures) == 1
    assert K.run_rows.interpretable is False
    with tier("interpreted"):
        assert J._interpret_now(K.run_rows, ()) is False


def test_a_call_that_raises_interpreted_is_run_again_compiled_on_its_arguments_as_they_were() -> None:
    """``1.0 / x`` raises in Python at ``x = 0``; numba's error model gives inf. The array the call
    had already changed is restored first, so the compiled call adds 1 once, not twice."""

    def bump_and_divide(a, x):
        a[0] += 1.0
        return 1.0 / x

    disp = KernelDispatcher(py_func=bump_and_divide, locals={}, targetoptions=OPTIONS)
    a = np.zeros(3)
    fallbacks = COUNTERS.fallbacks
    with tier("interpreted"):
        assert disp(a, 0.0) == math.inf
    assert COUNTERS.fallbacks == fallbacks + 1
    assert a.tolist() == [1.0, 0.0, 0.0]
    assert len(disp.signatures) == 1


def test_an_interpreted_kernel_returns_what_the_compiled_one_does() -> None:
    """Python scalars, not numpy's (a caller's ``json.dumps`` or ``isinstance(n, int)`` sees no
    difference)."""
    for mode in ("interpreted", "compiled"):
        with tier(mode):
            s = K.sign(np.float64(-2.0))
            flow = K.make_flow(np.float64(1.0e5), np.float64(1.0), np.float64(1000.0), 0.0, False)
        assert type(s) is int and s == -1
        assert all(type(v) is float for v in flow)


def test_the_tier_is_chosen_by_name_only(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ValueError, match=r"^tier: expected one of auto, compiled, interpreted, got 'fast'$"):
        with tier("fast"):
            pass
    monkeypatch.setenv("IMPSWITCH_TIER", "fast")
    assert main(["sliding", "example:paper_mass"]) == 2
    assert capsys.readouterr().err == ("impswitch: error: IMPSWITCH_TIER: expected one of auto, compiled, "
                                       "interpreted, got 'fast'\n")
    monkeypatch.setenv("IMPSWITCH_TIER", "interpreted")
    monkeypatch.setattr(J, "_ENV_TIER", None)  # read again, as by a new process
    assert J.tier_in_force() == "interpreted"
    with tier("compiled"):
        assert J.tier_in_force() == "compiled"


def test_the_compile_notice_is_given_once_before_a_compile_of_an_uncached_kernel(
        monkeypatch: pytest.MonkeyPatch) -> None:
    told = []
    _, outer = _pair()
    monkeypatch.setattr(J, "on_disk", lambda disp: False)
    set_compile_notice(told.append)
    try:
        with tier("interpreted"):
            outer(1.0)
        assert told == []  # nothing compiled
        with tier("compiled"):
            outer(1.0)
            outer(2.0)
        assert told == [outer]
    finally:
        set_compile_notice(None)


@pytest.mark.slow
def test_a_cold_sliding_compiles_nothing_and_prints_what_the_compiled_engine_does(tmp_path: Path) -> None:
    """End to end on an empty ``NUMBA_CACHE_DIR``: ``impswitch sliding`` says nothing on stderr,
    leaves no compiled kernel in the cache, and prints the compiled tier's output byte for byte."""
    cli = [sys.executable, "-m", "analysis.cli", "sliding", "example:paper_mass"]
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_CACHE_DIR": str(tmp_path)}
    env.pop("IMPSWITCH_TIER", None)
    cold = subprocess.run(cli, capture_output=True, text=True, check=False, cwd=ROOT, env=env, timeout=600)
    assert cold.returncode == 0 and cold.stderr == ""
    assert not list(tmp_path.rglob("*.nbi"))
    compiled = subprocess.run(cli, capture_output=True, text=True, check=False, cwd=ROOT, timeout=600,
                              env={**os.environ, "PYTHONPATH": str(ROOT), "IMPSWITCH_TIER": "compiled"})
    assert compiled.returncode == 0
    assert cold.stdout == compiled.stdout


# -- found by an adversarial review ------------------------------------------------------------------
def test_a_fork_while_another_thread_interprets_does_not_hang_the_child() -> None:
    """The count lock held by a thread of the parent at the fork is not held in the child (only the
    forking thread is there); kept, the child's first interpreted call waited forever."""
    import threading
    import time

    stop = threading.Event()

    def spin() -> None:
        with tier("interpreted"):
            while not stop.is_set():
                K.sign(1.0)

    worker = threading.Thread(target=spin, daemon=True)
    worker.start()
    try:
        for _ in range(60):
            pid = os.fork()
            if pid == 0:  # the child: one interpreted call, then out
                with tier("interpreted"):
                    os._exit(0 if K.sign(2.0) == 1 else 1)
            deadline = time.monotonic() + 20.0
            while True:
                done, status = os.waitpid(pid, os.WNOHANG)
                if done:
                    assert os.waitstatus_to_exitcode(status) == 0
                    break
                if time.monotonic() > deadline:
                    os.kill(pid, 9)
                    os.waitpid(pid, 0)
                    pytest.fail("a forked child hung on its first interpreted call")
                time.sleep(0.005)
    finally:
        stop.set()
        worker.join()


def test_a_long_interpreted_call_is_stopped_at_the_budget_and_run_compiled(monkeypatch: pytest.MonkeyPatch) -> None:
    """The budget is checked at every callee's call, not only before the call: a call that would
    run interpreted for long is stopped when the budget is spent, and run again compiled."""
    monkeypatch.setattr(J, "_ENV_TIER", "auto")
    monkeypatch.setattr(J, "COMPILE_BUDGET_S", 0.05)
    monkeypatch.setattr(COUNTERS, "interpreted_s", 0.0)
    monkeypatch.setattr(J, "on_disk", lambda disp: False)

    def step(x):
        return x + 1.0

    inner = KernelDispatcher(py_func=step, locals={}, targetoptions=OPTIONS)

    def count(n):
        s = 0.0
        for _ in range(n):
            s = inner(s)
        return s

    outer = KernelDispatcher(py_func=count, locals={}, targetoptions=OPTIONS)
    fallbacks = COUNTERS.fallbacks
    assert outer(3_000_000) == 3_000_000.0  # interpreted: several seconds; stopped at 0.05 s
    assert COUNTERS.fallbacks == fallbacks + 1 and len(outer.signatures) == 1
    assert COUNTERS.interpreted_s < 0.5


def test_a_nan_state_has_no_critical_point_and_does_not_hang() -> None:
    """crit_next looped forever on a NaN or infinite phase (found through AffineFlow's methods)."""
    code = ("from hybrid.flows import AffineFlow\n"
            "f = AffineFlow(1.0, 0.0, 0.0)\n"
            "print(list(f.critical_points_rel(1.0, 0.0, float('nan'), 0.0, 1.0)),"
            " f.first_root_rel(1.0, 0.0, 0.5, float('nan'), 1.0, 10.0))")
    for mode in ("compiled", "interpreted"):
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False, cwd=ROOT,
                              env={**os.environ, "PYTHONPATH": str(ROOT), "IMPSWITCH_TIER": mode}, timeout=300)
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.split()[0] == "[]"


def test_the_compiled_tier_calls_numba_directly_after_the_first_call() -> None:
    code = ("import hybrid.kernel as K, hybrid.jit as J\n"
            "K.sign(1.0); print(type(K.sign).__name__)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False, cwd=ROOT,
                          env={**os.environ, "PYTHONPATH": str(ROOT), "IMPSWITCH_TIER": "compiled"}, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "CompiledKernel"
