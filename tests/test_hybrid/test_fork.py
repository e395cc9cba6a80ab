"""A process forked while another thread of its parent runs a parallel kernel can run kernels itself."""

from __future__ import annotations

import multiprocessing
import threading

import numpy as np
from conftest import paper_scenario

from hybrid import simulate_grid
from hybrid.jit import PARALLEL_LOCK


def _child(queue: multiprocessing.Queue) -> None:
    res = simulate_grid(paper_scenario(), {"impedance.damping": np.array([10.0, 20.0])})
    queue.put(res.status)


def test_a_child_forked_while_a_kernel_runs_is_not_blocked() -> None:
    """The lock a thread of the parent holds at the fork is released in the child (it was held
    forever there: the child's first parallel kernel waited for a thread it does not have)."""
    simulate_grid(paper_scenario(), {"impedance.damping": np.array([10.0])})  # compiled before the fork
    held, done = threading.Event(), threading.Event()

    def kernel_running() -> None:  # what run_table does: the lock held while the work queue runs
        with PARALLEL_LOCK:
            held.set()
            done.wait(120)

    thread = threading.Thread(target=kernel_running)
    thread.start()
    held.wait(10)
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_child, args=(queue,))
    try:
        child.start()
        child.join(60)
        alive = child.is_alive()
        if alive:
            child.kill()
            child.join()
    finally:
        done.set()
        thread.join()
    assert not alive and child.exitcode == 0
    assert queue.get(timeout=10) == ("ok", "ok")
    assert not PARALLEL_LOCK.locked()
