"""Section 3.2.2.2 and sampled-data control: the Fig. 8 Monte Carlo over noise seeds, the
noise levels of eq. (49), the stability of the sampled loop, and convergence to the ideal model.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hybrid import MassSwitching, simulate
from hybrid.noise import AccelerometerNoise, noise_rms
from hybrid.sampled import Sampling, noise_monte_carlo, sampled_stability

from . import figures as F
from .progress import progress_bar
from .report import Claim, Report
from .studies import paper_case

__all__ = ["noise_study"]


def _first_peak(t: np.ndarray, f: np.ndarray, window: float = 0.06) -> float:
    return float(np.max(f[t <= window]))


def noise_study(rep: Report, quick: bool) -> None:
    """Fig. 8 (1 MHz bandwidth, m 10/20 kg) as a Monte Carlo, and the sampled-data tables."""
    seeds = list(range(3 if quick else 20))
    duration = 0.15 if quick else 0.5
    base = paper_case(MassSwitching(10.0, 20.0), duration=duration)
    noisy = replace(base, sampling=Sampling(1.0e6, 10.0), noise=AccelerometerNoise("z", 1.0e6, 0))
    with progress_bar(1, "Monte Carlo", unit="samples", enabled=rep.live_progress) as bar:
        def advance(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        mc = noise_monte_carlo(noisy, seeds, record_every=20, progress=advance)
    t = mc.t
    ideal = simulate(base).sample(t)["force"]
    unswitched = simulate(paper_case(duration=duration)).sample(t)["force"]
    mean, lo, hi = mc.force.mean(axis=0), mc.force.min(axis=0), mc.force.max(axis=0)
    rep.figures.append(F.noise_figure(rep.out, t, ideal, mean, lo, hi, unswitched, len(seeds), 1.0e6))

    first_ideal = _first_peak(t, ideal)
    firsts = np.array([_first_peak(t, f) for f in mc.force])
    late = t >= 0.6 * duration
    amp = {name: float(np.ptp(f[late]) / 2) for name, f in (("ideal", ideal), ("none", unswitched))}
    amp_noisy = np.array([np.ptp(f[late]) / 2 for f in mc.force])
    energy_end = mc.energy[:, -1]
    rep.claims.append(Claim(
        "Noise hardly changes the first, most dangerous peaks; its effect accumulates; still much better than "
        "no switching", "3.2.2.2, Fig. 8", "the noise makes almost no difference for the initial peaks; the "
        "difference increases with each switching; better than without switching",
        f"{len(seeds)} seeds at 1 MHz (0.4427 g r.m.s.): first peak {first_ideal:.1f} N ideal vs "
        f"{firsts.mean():.1f} +- {firsts.std():.1f} N noisy ({100 * (firsts.mean() / first_ideal - 1):+.2f} %); "
        f"late amplitude {amp['ideal']:.1f} N ideal, {amp_noisy.mean():.1f} +- {amp_noisy.std():.1f} N noisy, "
        f"{amp['none']:.1f} N without switching; final energy spread over seeds "
        f"{energy_end.min():.3g}..{energy_end.max():.3g}",
        "confirmed" if abs(firsts.mean() / first_ideal - 1) < 0.02 and amp_noisy.mean() < amp["none"]
        else "refined"))

    rows = [[f"{b:g}", f"{noise_rms('z', b):.5f}", f"{noise_rms('x', b):.5f}"] for b in (1.0e4, 1.0e5, 1.0e6)]
    rep.tables["ADXL330 noise, eq. (49): r.m.s. [g]"] = (["bandwidth [Hz]", "z axis (350 ug/sqrt(Hz))",
                                                          "x, y axes (280 ug/sqrt(Hz))"], rows)

    stab_rows = []
    for rate in (1.0e3, 1.0e4, 1.0e5):
        sc = replace(base, sampling=Sampling(rate, 10.0))
        for m in sampled_stability(sc):
            stab_rows.append([f"{rate:g}", f"{m.mass:g}", f"{m.figure:.3g}", f"{m.spectral_radius:.6f}",
                              f"{m.per_period:.4f}", m.status.value,
                              "-" if m.stable_rate is None else f"{m.stable_rate:.4g}"])
    rep.tables["Sampled-data loop in contact (robot mass 10 kg): exact one-sample map"] = (
        ["sample rate [Hz]", "controller M_d [kg]", "K_e T_s^2 / M_d", "spectral radius", "per contact period",
         "verdict", "stable from [Hz]"], stab_rows)
    light = replace(paper_case(MassSwitching(1.0, 10.0), duration=duration), sampling=Sampling(1.0e3, 10.0))
    worst = max(sampled_stability(light), key=lambda m: m.spectral_radius)
    from_rate = f", stable only from {worst.stable_rate:.4g} Hz" if worst.stable_rate else ""
    rep.claims.append(Claim(
        "The switching needs just a few sampling periods to be effective", "1, 5",
        "a few sampling periods (robot control at 1-10 kHz)",
        "the paper's set (m 10/20 kg, robot inertia 10 kg) is stable at 1, 10 and 100 kHz (table); but a mass "
        f"below the robot's inertia needs a fast loop: Fig. 5c (m_min = 1 kg) at 1 kHz has rho = "
        f"{worst.spectral_radius:.4f} per sample ({worst.status.value}){from_rate}",
        "refined"))

    conv_rows = []
    exact = simulate(replace(base, duration=min(duration, 0.2)))
    tt = np.linspace(0.0, min(duration, 0.2), 4001)
    f_exact = exact.sample(tt)["force"]
    for rate in ((1.0e4, 1.0e5) if quick else (1.0e4, 1.0e5, 1.0e6)):
        traj = simulate(replace(base, duration=min(duration, 0.2), sampling=Sampling(rate, 10.0)))
        err = float(np.max(np.abs(traj.sample(tt)["force"] - f_exact)))
        conv_rows.append([f"{rate:g}", f"{err:.4g}", f"{100 * err / np.max(f_exact):.3f}"])
    rep.tables["Sampled-data control converges to the ideal model (max force error over 0.2 s)"] = (
        ["sample rate [Hz]", "max |f - f_ideal| [N]", "% of the first peak"], conv_rows)
