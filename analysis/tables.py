"""Plain-text tables for the terminal."""

from __future__ import annotations

from hybrid import EventKind, Mode, Trajectory

__all__ = ["sliding_table", "summary"]


def _label(mode: object) -> str:
    return mode.label if isinstance(mode, Mode) else "sliding on v=0"


def _verdict(value: bool | None) -> str:
    return "-" if value is None else ("SLIDING" if value else "crossing")


def sliding_table(traj: Trajectory) -> str:
    """One row per switching instant: the analytic prediction beside the Filippov verdict.

    See Also
    --------
    hybrid.switch_verdict : The two verdicts of one row.
    hybrid.simulate : The run it tabulates.

    Examples
    --------
    >>> from analysis import sliding_table
    >>> from hybrid import load_scenario, simulate
    >>> rows = sliding_table(simulate(load_scenario("example:fig10_allow"))).splitlines()
    >>> rows[0].split()[:4]
    ['t', '[s]', 'surface', 'dir']
    >>> "SLIDING (63)" in rows[-1]  # the last switch is caught on xdot = 0
    True
    """
    head = (f"{'t [s]':>13}  {'surface':7}  {'dir':3}  {'mode before':28}  {'mode after':28}  "
            f"{'force [N]':>10}  {'analytic':19}  {'Filippov':9}  action")
    rows = [head, "-" * len(head)]
    for e in traj.events:
        if e.kind is not EventKind.SWITCH:
            continue
        direction = "+-" if e.direction < 0 else "-+" if e.direction > 0 else "0"
        analytic = _verdict(e.predicted_sliding) + (f" {e.predicted_by}" if e.predicted_by else "")
        rows.append(f"{e.t:13.9f}  {e.surface.value:7}  {direction:3}  {_label(e.mode_before):28}  "
                    f"{_label(e.mode_after):28}  {e.force:10.3f}  {analytic:19}  "
                    f"{_verdict(e.filippov_sliding):9}  {e.action or ''}")
    if len(rows) == 2:
        rows.append("(no switching instant)")
    return "\n".join(rows)


def summary(traj: Trajectory) -> str:
    """A few lines: events, first peak, sliding regime, final state."""
    kinds: dict[str, int] = {}
    for e in traj.events:
        kinds[e.kind.value] = kinds.get(e.kind.value, 0) + 1
    counts = ", ".join(f"{n} {kind}" for kind, n in kinds.items())
    lines = [f"events: {len(traj.events)}" + (f" ({counts})" if counts else "")]
    if traj.peaks:
        p = traj.peaks[0]
        lines.append(f"first force peak: {p.force:.6g} N at t = {p.t:.9g} s ({len(traj.peaks)} peaks)")
    else:
        lines.append("no force peak")
    if traj.sliding is not None:
        s = traj.sliding
        lines.append(f"sliding regime on v=0 from t = {s.t:.9g} s at x = {s.position:.9g} m, "
                     f"force {s.force:.6g} N")
    else:
        lines.append("no sliding regime")
    f = traj.final
    lines.append(f"final (t = {f.t:g} s): x = {f.position:.9g} m, xdot = {f.velocity:.6g} m/s, "
                 f"force = {f.force:.6g} N")
    return "\n".join(lines)
