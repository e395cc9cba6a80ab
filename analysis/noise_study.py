"""Section 3.2.2.2 and sampled-data control: the Fig. 8 Monte Carlo over noise seeds, the
noise levels of eq. (49), the stability of the sampled loop, and convergence to the ideal model.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hybrid import MassSwitching, simulate
from hybrid.noise import AccelerometerNoise, noise_rms
from hybrid.sampled import Sampling, Stability, noise_monte_carlo, sampled_stability

from . import figures as F
from .progress import progress_bar
from .report import Claim, Report, increasing, trend
from .studies import paper_case

__all__ = ["noise_study", "noise_verdict", "sampling_verdict", "peak_deviation"]


def _first_peak(t: np.ndarray, f: np.ndarray, window: float = 0.06) -> float:
    return float(np.max(f[t <= window]))


FIRST_PEAK_TOLERANCE = 0.02
""""Almost no difference for the initial peaks": the noisy mean first peak within 2 % of the ideal one."""


def peak_deviation(t: np.ndarray, forces: np.ndarray, peak_t: np.ndarray, peak_f: np.ndarray,
                   final: float) -> np.ndarray:
    """The noise's effect at each force peak of the ideal run: the mean over seeds of |f_noisy - f_ideal| at
    the peak's time, as a share of the peak's height above the final force ``final`` (the oscillation
    decays, so the absolute difference shrinks with it; the share is what accumulates or not)."""
    at_peaks = np.array([np.interp(peak_t, t, f) for f in forces])
    return np.mean(np.abs(at_peaks - peak_f), axis=0) / np.abs(peak_f - final)


def noise_verdict(first_change: float, deviation: list[float], amp_noisy: float, amp_none: float) -> str:
    """Fig. 8: "the noise makes almost no difference for the initial peaks; the difference increases with
    each switching; better than without switching".

    ``confirmed`` iff the mean first peak changes by less than :data:`FIRST_PEAK_TOLERANCE` (relative,
    ``first_change``), the deviation share of :func:`peak_deviation` strictly grows from peak to peak (two
    peaks at least), and the late amplitude with noise is below the one without switching; ``contradicted``
    otherwise.
    """
    hardly = abs(first_change) < FIRST_PEAK_TOLERANCE
    accumulates = len(deviation) >= 2 and increasing(list(deviation))
    return "confirmed" if hardly and accumulates and amp_noisy < amp_none else "contradicted"


def sampling_verdict(paper_set: dict[float, bool], light_stable: bool) -> str:
    """"The switching needs just a few sampling periods" (robot control at 1-10 kHz).

    ``paper_set`` maps each sample rate of the table to whether every mode of the paper's set is stable
    there; ``light_stable`` is the same for Fig. 5c (m_min = 1 kg, below the robot's 10 kg) at 1 kHz.
    ``contradicted`` if the paper's set is unstable at a rate; ``refined`` if it is stable at every rate but
    Fig. 5c is not (true only with m_min near the robot's inertia, or a faster loop); ``confirmed`` if both
    are stable.
    """
    if not all(paper_set.values()):
        return "contradicted"
    return "confirmed" if light_stable else "refined"


def _khz(rates: list[float]) -> str:
    names = [f"{r / 1e3:g}" for r in rates]
    return (", ".join(names[:-1]) + " and " + names[-1] if len(names) > 1 else names[0]) + " kHz"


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
    ideal_run = simulate(base)  # the ideal, continuous model
    ideal = ideal_run.sample(t)["force"]
    unswitched = simulate(paper_case(duration=duration)).sample(t)["force"]
    mean, lo, hi = mc.force.mean(axis=0), mc.force.min(axis=0), mc.force.max(axis=0)
    rep.figures.append(F.noise_figure(rep.out, t, ideal, mean, lo, hi, unswitched, len(seeds), 1.0e6))

    first_ideal = _first_peak(t, ideal)
    firsts = np.array([_first_peak(t, f) for f in mc.force])
    first_change = float(firsts.mean() / first_ideal - 1)
    late = t >= 0.6 * duration
    amp = {name: float(np.ptp(f[late]) / 2) for name, f in (("ideal", ideal), ("none", unswitched))}
    amp_noisy = np.array([np.ptp(f[late]) / 2 for f in mc.force])
    energy_end = mc.energy[:, -1]
    peak_t = np.array([p.t for p in ideal_run.peaks if p.t <= t[-1]])
    peak_f = np.array([p.force for p in ideal_run.peaks if p.t <= t[-1]])
    deviation = [float(d) for d in peak_deviation(t, mc.force, peak_t, peak_f, ideal_run.final.force)]
    verdict = noise_verdict(first_change, deviation, float(amp_noisy.mean()), amp["none"])
    better = "below" if amp_noisy.mean() < amp["none"] else "not below"
    rep.claims.append(Claim(
        "Noise hardly changes the first, most dangerous peaks; its effect accumulates; still much better than "
        "no switching", "3.2.2.2, Fig. 8", "the noise makes almost no difference for the initial peaks; the "
        "difference increases with each switching; better than without switching",
        f"{len(seeds)} seeds at {noisy.noise.bandwidth / 1e6:g} MHz ({noisy.noise.rms_g:.4g} g r.m.s., eq. (49)): "
        f"first peak {first_ideal:.1f} N ideal vs {firsts.mean():.1f} +- {firsts.std():.1f} N noisy "
        f"({100 * first_change:+.2f} %, limit {100 * FIRST_PEAK_TOLERANCE:g} %); mean |noisy - ideal| at the ideal "
        "peaks, as % of the peak's height above the final force: "
        + " / ".join(f"{100 * d:.2f}" for d in deviation) + f" ({trend(deviation)}); late amplitude "
        f"{amp['ideal']:.1f} N ideal, {amp_noisy.mean():.1f} +- {amp_noisy.std():.1f} N noisy, {better} the "
        f"{amp['none']:.1f} N without switching; final energy spread over seeds "
        f"{energy_end.min():.3g}..{energy_end.max():.3g}",
        verdict))

    rows = [[f"{b:g}", f"{noise_rms('z', b):.5f}", f"{noise_rms('x', b):.5f}"] for b in (1.0e4, 1.0e5, 1.0e6)]
    rep.tables["ADXL330 noise, eq. (49): r.m.s. [g]"] = (["bandwidth [Hz]", "z axis (350 ug/sqrt(Hz))",
                                                          "x, y axes (280 ug/sqrt(Hz))"], rows)

    stab_rows, paper_set = [], {}
    for rate in (1.0e3, 1.0e4, 1.0e5):
        sc = replace(base, sampling=Sampling(rate, 10.0))
        modes = sampled_stability(sc)
        paper_set[rate] = all(m.status is Stability.STABLE for m in modes)
        for m in modes:
            stab_rows.append([f"{rate:g}", f"{m.mass:g}", f"{m.figure:.3g}", f"{m.spectral_radius:.6f}",
                              f"{m.per_period:.4f}", m.status.value,
                              "-" if m.stable_rate is None else f"{m.stable_rate:.4g}"])
    rep.tables["Sampled-data loop in contact (robot mass 10 kg): exact one-sample map"] = (
        ["sample rate [Hz]", "controller M_d [kg]", "K_e T_s^2 / M_d", "spectral radius", "per contact period",
         "verdict", "stable from [Hz]"], stab_rows)
    light = replace(paper_case(MassSwitching(1.0, 10.0), duration=duration), sampling=Sampling(1.0e3, 10.0))
    light_modes = sampled_stability(light)
    worst = max(light_modes, key=lambda m: m.spectral_radius)
    light_stable = all(m.status is Stability.STABLE for m in light_modes)
    verdict = sampling_verdict(paper_set, light_stable)
    stable = [r for r, ok in paper_set.items() if ok]
    unstable = [r for r, ok in paper_set.items() if not ok]
    paper_text = ("the paper's set (m 10/20 kg, robot inertia 10 kg) is "
                  + (f"stable at {_khz(stable)}" if stable else "stable at no rate of the table")
                  + (f", not at {_khz(unstable)}" if unstable else "") + " (table)")
    from_rate = f", stable only from {worst.stable_rate:.4g} Hz" if worst.stable_rate else ""
    light_text = (f"Fig. 5c (m_min = 1 kg) at 1 kHz has rho = {worst.spectral_radius:.4f} per sample "
                  f"({worst.status.value}){from_rate}")
    joint = {"refined": "; but a mass below the robot's inertia needs a fast loop: ",
             "confirmed": "; a mass below the robot's inertia too: ", "contradicted": "; "}[verdict]
    rep.claims.append(Claim(
        "The switching needs just a few sampling periods to be effective", "1, 5",
        "a few sampling periods (robot control at 1-10 kHz)", paper_text + joint + light_text, verdict))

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
