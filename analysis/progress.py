"""Live progress bars on stderr (tqdm) for the long commands: sweeps, the noise Monte Carlo and
``impswitch derive``. One place decides how they look and when they are silent (``--quiet``).
"""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["progress_bar"]

#: Seconds of work before a bar appears: short runs print nothing.
DELAY = 0.5


def progress_bar(total: int, desc: str, *, unit: str = "it", enabled: bool = True, stream: Any = None,
                 delay: float | None = None, every_step: bool = False) -> Any:
    """A ``tqdm`` bar of ``total`` steps on ``stream`` (stderr by default).

    Parameters
    ----------
    total
        Number of steps; advance with ``bar.update(n)``, finish with ``bar.close()`` (or use it
        as a context manager).
    desc
        The label before the bar (``"sweep"``, ``"Monte Carlo"``).
    unit
        What one step is (``"points"``, ``"samples"``).
    enabled
        ``False`` (``--quiet``) for a bar that prints nothing.
    delay
        Seconds before the bar is first drawn, so that quick runs stay silent (default
        :data:`DELAY`). Labels set on the bar must not refresh it (``refresh=False``), or they
        would draw it before then.
    every_step
        Redraw at every step (for steps that each take a good fraction of a second, e.g. one LMI
        search a point), instead of at most every 0.1 s.

    Returns
    -------
    tqdm.tqdm
        The bar; it leaves its final line on the stream when it was drawn.
    """
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, disable=not enabled, file=stream or sys.stderr,
                delay=DELAY if delay is None else delay,
                dynamic_ncols=True, mininterval=0.0 if every_step else 0.1, miniters=1 if every_step else None)
