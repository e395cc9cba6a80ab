"""The certificate of the arm's contact axis (P15 section 3): Panda and UR5 at 1 kHz, without and with a
0.5 kg payload the controller's model does not know (``examples/arm_{panda,ur5}_1khz[_payload].toml``).

For each: the status (certified, or refused with the reason), the intervals over the posture region
(plant inertia along the normal, normal gain), the certified rate of the noise-free decisions
(``rate_without_noise``: with the accelerometer noise of eq. (49) only the ultimate bound is claimed) and
the noise's ultimate bound, the tightness ratio (that rate against the decay the noise-free arm run
shows, the energy-like norm ``M v^2 + K (y - y*)^2`` fitted log-linearly, halved; with a payload the arm
does not converge, its weight not being compensated: the force range over the last second against the
rest forces of the two virtual masses, :func:`hybrid.arm.weight_effect`), and the time to
certify, with the 1-DOF point certificate of the same scenario (``robot_mass = lambda(q0)``) as the
baseline measured in the same run.

    python benchmarks/bench_arm_certify.py
"""

from __future__ import annotations

import dataclasses
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import seconds, summary, write_results  # noqa: E402

DECAY_RUN = 2.0  # [s] of the noise-free arm run the decay is fitted on: about 11 contact periods (M_d = 8 kg)
CASES = (("panda", ""), ("panda", "_payload"), ("ur5", ""), ("ur5", "_payload"))


def arm_decay(task) -> tuple[float | None, tuple[float, float]]:  # noqa: ANN001
    """The decay rate [1/s] of the noise-free sampled arm run over :data:`DECAY_RUN` s: ``M v^2 + K (y - y*)^2``
    at the samples in contact after the first contact period, fitted log-linearly (halved: the rate of
    ``|x|``), ``y*`` the run's own rest point (its mean over the last contact period); and the force's range
    over the last second (a run that does not converge keeps a wide one)."""
    from hybrid.arm import simulate_arm

    quiet = dataclasses.replace(task, scenario=dataclasses.replace(task.scenario, noise=None, duration=DECAY_RUN))
    run = simulate_arm(quiet)
    sc = quiet.scenario
    K = sc.impedance.stiffness + sc.environment.stiffness
    t = run.sample_times
    period = 2 * np.pi * np.sqrt(sc.mass_law.m_max / K) if sc.mass_law else 2 * np.pi * np.sqrt(
        sc.impedance.mass / K)
    # the rest point the run converges to: the payload's weight, not compensated, shifts it from (ff - K_d x_e)/K
    ystar = float(np.mean(run.positions[t > t[-1] - period]))
    E = run.masses * run.velocities ** 2 + K * (run.positions - ystar) ** 2
    late = (float(run.forces[t > t[-1] - 1.0].min()), float(run.forces[t > t[-1] - 1.0].max()))
    first = t[np.argmax(run.in_contact)] if run.in_contact.any() else None
    if first is None:
        return None, late
    keep = run.in_contact & (t > first + period) & (E > 1e-20 * E.max())
    if keep.sum() < 10:
        return None, late
    return -0.5 * float(np.polyfit(t[keep], np.log(E[keep]), 1)[0]), late


def main() -> None:
    from hybrid import example_path
    from hybrid.arm import weight_effect
    from proofs import certify, certify_arm
    from proofs.certificates.issuers.arm import read_arm_scenario

    warnings.simplefilter("ignore")
    rows, doc = {}, []
    for robot, suffix in CASES:
        name = f"arm_{robot}_1khz{suffix}"
        _, task = read_arm_scenario(example_path(name))
        start = time.perf_counter()
        cert = certify_arm(f"example:{name}")
        t_arm = time.perf_counter() - start
        start = time.perf_counter()
        point = certify(task.scenario)
        t_point = time.perf_counter() - start
        d = cert.document
        iv = d.get("intervals") or {}
        axis = d.get("axis") or {}
        rate = axis.get("rate_without_noise")
        point_rate = point.document.get("rate_without_noise")
        decay, late = arm_decay(task)
        effect = weight_effect(task)
        rest = None if effect is None else list(effect.rest_forces)
        nb = axis.get("noise_bound") or {}
        plant, gain = iv.get("plant_mass"), iv.get("gain")
        rows[name] = {
            "status": cert.status, "reason": None if cert.status == "certified" else cert.summary[:400],
            "plant_mass": plant, "gain": gain, "region": iv.get("region"),
            "plant_half_width": None if plant is None else (plant[1] - plant[0]) / (plant[1] + plant[0]),
            "rate_without_noise": rate, "point_rate_without_noise": point_rate,
            "interval_over_point_rate": None if not (rate and point_rate) else rate / point_rate,
            "arm_decay": decay, "late_force_range": late, "rest_forces": rest,
            "tightness": None if not (rate and decay) or rest is not None else rate / decay,
            "position_bound": nb.get("position_bound"), "arm_s": summary([t_arm]), "point_s": summary([t_point]),
            "arm_over_point": t_arm / t_point}
        r = rows[name]
        print(f"{name}: {cert.status}; plant {plant} gain {gain}; rate {rate} (point {point_rate}), arm decay "
              f"{decay}; {t_arm:.1f} s (point {t_point:.1f} s)", file=sys.stderr)
        label = f"{robot}, 1 kHz, payload {'0.5 kg' if suffix else 'none'}"
        if cert.status == "certified":
            doc += [(f"{label}: status; plant inertia along n [kg] (half-width); normal gain",
                     f"certified; [{plant[0]:.4g}, {plant[1]:.4g}] ({r['plant_half_width']:.2%}); "
                     f"[{gain[0]:.4g}, {gain[1]:.4g}]"),
                    (f"{label}: certified rate (noise-free decisions) / point certificate / arm's decay [1/s]",
                     f"{rate:.4g} / {point_rate:.4g} / {decay:.4g}" if decay else f"{rate:.4g} / {point_rate:.4g} / -"),
                    (f"{label}: tightness (certified over the arm's decay)" if rest is None else
                     f"{label}: the noise-free arm over its last second (the weight: rest forces of M_d = m_min, "
                     "m_max; not covered)",
                     f"{r['tightness']:.3g}" if rest is None else
                     f"{late[0]:.4g} to {late[1]:.4g} N; rest forces {rest[0]:.4g} and {rest[1]:.4g} N"),
                    (f"{label}: noise bound |y - y*| [mm] (ultimate, 3 sigma)",
                     f"{1e3 * r['position_bound']:.3g}" if r["position_bound"] else "-")]
        else:
            doc += [(f"{label}: status", f"{cert.status}: {cert.summary[:160]}")]
        doc += [(f"{label}: time to certify (arm, intervals included)", seconds(r["arm_s"])),
                (f"{label}: baseline, the 1-DOF point certificate of the same scenario (arm / point = "
                 f"{r['arm_over_point']:.3g}x)", seconds(r["point_s"]))]
    write_results("bench_arm_certify", rows, doc)


if __name__ == "__main__":
    main()
