"""The noise of the acceleration measurement: the ADXL330 accelerometer of section 3.2.2.2.

The datasheet gives the r.m.s. noise of an axis filtered to the bandwidth ``B`` as eq. (49)::

    N = N0 sqrt(1.6 B)

with the noise density ``N0`` = 280 ug/sqrt(Hz) on the x and y axes and 350 ug/sqrt(Hz) on
the z axis. For the z axis at B = 10 kHz this is eq. (50):
``350e-6 sqrt(16000) = 0.044272 g`` (the paper prints 0.04272, a dropped digit); at 100 kHz
it is 0.14 g and at 1 MHz 0.44272 g, the values the paper quotes.

The sampled loop (:mod:`hybrid.sampled`) adds to each sampled acceleration one draw of a
Gaussian of standard deviation ``N`` (in m/s^2), drawn in sample order from
``numpy.random.default_rng(seed)``: the stream of :meth:`AccelerometerNoise.samples`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import rules
from . import validate as check

__all__ = ["ADXL330_DENSITY", "STANDARD_GRAVITY", "AXES", "AccelerometerNoise", "noise_rms"]

STANDARD_GRAVITY = 9.80665  # m/s^2 per g
AXES = ("x", "y", "z")
ADXL330_DENSITY = {"x": 280.0, "y": 280.0, "z": 350.0}  # N0 [ug/sqrt(Hz)], section 3.2.2.2


def noise_rms(axis: str, bandwidth: float, density: float | None = None) -> float:
    """The root-mean-square noise of equation (49), ``N = N0 sqrt(1.6 B)``, in units of ``g``.

    Parameters
    ----------
    axis
        ``"x"``, ``"y"`` or ``"z"``: selects the ADXL330 density N0 (280, 280, 350 ug/sqrt(Hz)).
    bandwidth
        B > 0 [Hz], the cut-off of the accelerometer's output filter.
    density
        N0 [ug/sqrt(Hz)] > 0 overriding the ADXL330 value of the axis.

    Returns
    -------
    float
        N [g]. ``noise_rms("z", 1e4)`` is eq. (50), 0.044272 g.

    See Also
    --------
    hybrid.AccelerometerNoise : The noise it sets.
    hybrid.noise_monte_carlo : Runs with that noise.

    Examples
    --------
    >>> from hybrid import noise_rms
    >>> round(noise_rms("z", 1.0e6), 4)  # [g] at a bandwidth of 1 MHz
    0.4427
    >>> round(noise_rms("z", 4.0e6) / noise_rms("z", 1.0e6), 12)  # grows as the root of the bandwidth
    2.0
    """
    check.choice("noise.axis", axis, AXES)
    bandwidth = rules.number("noise.bandwidth", bandwidth)
    n0 = ADXL330_DENSITY[axis] if density is None else rules.number("noise.density", density)
    return n0 * 1.0e-6 * math.sqrt(1.6 * bandwidth)  # (49), ug -> g


@dataclass(frozen=True)
class AccelerometerNoise:
    """Gaussian noise of the measured acceleration, with the root-mean-square value of equation (49).

    Parameters
    ----------
    axis
        ``"x"``, ``"y"`` or ``"z"`` (the ADXL330 axis along the contact normal).
    bandwidth
        B > 0 [Hz] of eq. (49).
    seed
        Integer >= 0 of ``numpy.random.default_rng``.
    density
        N0 > 0 [ug/sqrt(Hz)] overriding the ADXL330 value of the axis; ``None`` for the
        datasheet value.

    Notes
    -----
    The draws are independent from sample to sample (white noise of the filtered r.m.s.),
    which is what the paper simulates with the bandwidth equal to the sample rate.

    See Also
    --------
    hybrid.noise_rms : The level of equation (49).
    hybrid.noise_monte_carlo : Runs with the noise.

    Examples
    --------
    >>> from hybrid import AccelerometerNoise, noise_rms
    >>> noise = AccelerometerNoise(axis="z", bandwidth=1.0e6, seed=0)
    >>> noise.axis, noise.bandwidth
    ('z', 1000000.0)
    """

    axis: str
    bandwidth: float
    seed: int
    density: float | None = None

    def __post_init__(self) -> None:
        check.choice("noise.axis", self.axis, AXES)
        rules.apply(self, "AccelerometerNoise")  # bandwidth, seed, density

    @property
    def rms_g(self) -> float:
        """N of eq. (49) [g]."""
        return noise_rms(self.axis, self.bandwidth, self.density)

    @property
    def rms(self) -> float:
        """N of eq. (49) [m/s^2] (g = 9.80665 m/s^2)."""
        return self.rms_g * STANDARD_GRAVITY

    def generator(self) -> np.random.Generator:
        """A fresh ``numpy.random.default_rng(seed)``."""
        return np.random.default_rng(self.seed)

    def samples(self, n: int) -> np.ndarray:
        """The first ``n`` draws of the stream [m/s^2]: ``rms * default_rng(seed).standard_normal(n)``.

        Drawing the stream in consecutive blocks gives the same numbers (numpy's generators
        fill arrays draw by draw), which the vectorised Monte Carlo relies on.
        """
        return self.rms * self.generator().standard_normal(n)

    def to_dict(self) -> dict[str, Any]:
        """The ``[noise]`` table of the scenario (``density`` only when given)."""
        out: dict[str, Any] = {"axis": self.axis, "bandwidth": self.bandwidth, "seed": self.seed}
        if self.density is not None:
            out["density"] = self.density
        return out
