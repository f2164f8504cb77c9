"""Plain-text and Markdown tables of scenario summaries."""

from __future__ import annotations

from typing import Any

__all__ = ["planner_table", "format_params", "paired_lines", "common_solved_table", "pp_ci",
           "length_table"]


def _fmt(x: float | None, spec: str = ".2f") -> str:
    return "-" if x is None else format(x, spec)


def format_params(params: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {v}" for k, v in params.items()) or "(no sweep)"


def planner_table(summary: dict[str, Any], markdown: bool = False) -> str:
    """One row per planner: n, success % [95% Wilson CI], steps, planning time, replans, failures."""
    head = ["planner", "n", "success % [95% CI]", "steps mean +- std", "plan ms mean +- std",
            "replans", "failures"]
    rows = []
    for label, s in summary["planners"].items():
        rate = "-" if s["success_rate"] is None else (
            f"{100 * s['success_rate']:.1f} [{100 * s['ci_low']:.1f}, {100 * s['ci_high']:.1f}]")
        steps = f"{_fmt(s['steps_mean'], '.1f')} +- {_fmt(s['steps_std'], '.1f')}"
        ms = f"{_fmt(s['plan_time_ms_mean'], '.3f')} +- {_fmt(s['plan_time_ms_std'], '.3f')}"
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
        rows.append([label, str(s["n"]), rate, steps, ms, _fmt(s["replans_mean"]), fails])
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        return "\n".join(lines)
    widths = [max(len(x) for x in col) for col in zip(head, *rows)]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    return "\n".join([fmt.format(*head), fmt.format(*("-" * w for w in widths))]
                     + [fmt.format(*r) for r in rows])


def pp_ci(diff: float | None, ci, digits: int = 1) -> str:
    """A difference of rates in percentage points with its interval, e.g. "+3.0 [+1.1, +5.0]"."""
    if diff is None:
        return "-"
    f = f"+.{digits}f"

    def pp(x: float) -> str:
        return f"{round(100 * x, digits) + 0.0:{f}}"  # + 0.0: no "-0.0"

    return f"{pp(diff)} [{pp(ci[0])}, {pp(ci[1])}]"


def paired_lines(summary: dict[str, Any], unit: str) -> str:
    """Every paired comparison of a point, one line each: the discordant pairs, the paired
    difference in success with Newcombe's 95% interval, the exact McNemar p (pooled over
    replication streams), and with several streams the spread of the difference; then the
    means over the trials every planner solved, lengths in ``unit`` ("m" or "cells")."""
    lines = []
    for p in summary["paired"]:
        streams = p.get("streams", 1)
        pooled = f" pooled over {streams} streams" if streams > 1 else ""
        lines.append(
            f"  {p['a']} vs {p['b']}: only {p['a']} {p['a_only']}, only {p['b']} {p['b_only']}; "
            f"success {p['a']} - {p['b']} {pp_ci(p['diff'], p['diff_ci'])} pp (Newcombe 95%), "
            f"exact McNemar p = {p['p_value']:.3g}{pooled}")
        sp = p.get("spread")
        if sp:
            lines.append(
                f"    over streams: mean {100 * sp['mean']:+.2f} pp, sd {100 * sp['sd']:.2f}, "
                f"min {100 * sp['min']:+.2f}, max {100 * sp['max']:+.2f}; "
                f"{sp['agree']} of {sp['streams']} agree in sign, {sp['significant']} with p < 0.05")
    if "common_solved" in summary and len(summary["planners"]) > 1:
        lines.append(common_solved_table(summary, unit=unit))
    return "\n".join(lines)


def common_solved_table(summary: dict[str, Any], markdown: bool = False, *,
                        unit: str) -> str:
    """Steps, path cost J (a length, in ``unit``: "m" or "cells") and risk exposure per
    planner over the trials that every planner solved (the same trials for all), beside
    each planner's mean over its own successes."""
    c = summary["common_solved"]
    head = ["planner", "steps (own successes)", f"steps (all solved, n = {c['n']})",
            f"cost J (own, {unit})", f"cost J (all solved, {unit})", "risk exposure (own)",
            "risk exposure (all solved)"]
    rows = []
    for label, s in summary["planners"].items():
        m = c["means"].get(label, {})
        rows.append([label, _fmt(s["steps_mean"], ".1f"), _fmt(m.get("steps"), ".1f"),
                     _fmt(s["cost_mean"], ".2f"), _fmt(m.get("cost"), ".2f"),
                     _fmt(s["risk_exposure_mean"], ".2f"), _fmt(m.get("risk_exposure"), ".2f")])
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])
    widths = [max(len(x) for x in col) for col in zip(head, *rows)]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    title = ("  means over the trials every planner solved (the same trials for all; "
             "'own' = each planner's own successes, a selection):")
    return "\n".join([title, "  " + fmt.format(*head)] + ["  " + fmt.format(*r) for r in rows])


def length_table(summary: dict[str, Any], unit: str, markdown: bool = False) -> str:
    """Lengths per planner over its own successes, in ``unit`` ("m" or "cells"): distance
    travelled, J = integral of (1 + phi) ds, the integral of phi, the least clearance."""
    head = ["planner", f"distance ({unit})", f"cost J ({unit})", f"risk integral ({unit})",
            f"least clearance ({unit})"]
    rows = [[label, _fmt(s["distance_mean"]), _fmt(s["cost_mean"]),
             _fmt(s["risk_integral_mean"]), _fmt(s["min_clearance_mean"], ".3f")]
            for label, s in summary["planners"].items()]
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])
    widths = [max(len(x) for x in col) for col in zip(head, *rows)]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    return "\n".join([fmt.format(*head)] + [fmt.format(*r) for r in rows])
