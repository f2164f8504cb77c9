"""Plain-text and Markdown tables of scenario summaries."""

from __future__ import annotations

from typing import Any

__all__ = ["planner_table", "format_params"]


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
