"""The program as the operator sees it: numbered lines, the line being executed highlighted,
the check's findings at their lines. Produced as HTML for viser's HTML element, with every
piece of program text escaped (a program may come from an upload).

Nothing here imports viser.
"""

from __future__ import annotations

import html
from collections import defaultdict
from collections.abc import Iterable

from ..findings import Finding
from ..language import Program
from ..language.text import split_ending

__all__ = ["render_listing", "render_findings_summary"]

_ROW = (
    "font-family:ui-monospace,Menlo,Consolas,monospace;font-size:12px;line-height:1.45;"
    "white-space:pre;padding:0 4px;"
)
_WRAP = "white-space:pre-wrap;overflow-wrap:anywhere;padding-left:calc(4px + 6ch);text-indent:-6ch;"


def render_listing(
    program: Program,
    findings: Iterable[Finding] = (),
    current_line: int | None = None,
    *,
    state: str = "idle",
    window: int = 12,
) -> str:
    """HTML of the program text with line numbers, `current_line` highlighted and findings
    under their lines (errors red, warnings amber). While a line is current, a program longer
    than `window` lines shows the `window` lines around it (so it is always in sight);
    otherwise the whole text, scrollable."""
    by_line: dict[int, list[Finding]] = defaultdict(list)
    for f in findings:
        by_line[f.line or 1].append(f)
    # the parser's lines (LF, CRLF, CR only), so that findings sit at their line numbers
    lines = [split_ending(line)[0] for line in program.lines] or [""]
    n = len(lines)
    first, last = 1, n
    if current_line is not None and n > window:
        first = max(1, current_line - 3)  # the current line near the top, always in sight
        last = min(n, first + window - 1)
    marker = {
        "running": "▶",
        "stepping": "▶",
        "paused": "‖",
        "error": "✖",
        "stopped": "■",
        "done": "✔",
    }.get(state, "▶")
    rows = []
    if first > 1:
        rows.append(f'<div style="{_ROW}color:#888">   ⋮ lines 1–{first - 1}</div>')
    for k in range(first, last + 1):
        text = html.escape(lines[k - 1]) or " "
        here = k == current_line
        style = _ROW + ("background:#ffe066;font-weight:600;" if here else "")
        worst = _worst(by_line.get(k, ()))
        if worst == "error" and not here:
            style += "background:#ffe3e3;"
        elif worst == "warning" and not here:
            style += "background:#fff4d6;"
        mark = marker if here else " "
        rows.append(
            # a long line wraps under its text, not under its number (hanging indent)
            f'<div data-line="{k}" style="{style}{_WRAP}">'
            f'<span style="color:#999">{k:>3}</span> {mark} {text}</div>'
        )
        for f in by_line.get(k, ()):
            color = "#c92a2a" if f.severity == "error" else "#b35c00"
            icon = "✖" if f.severity == "error" else "⚠"
            rows.append(
                f'<div style="{_ROW}white-space:pre-wrap;color:{color};padding-left:4.2em">'
                f"{icon} {html.escape(f.code)}: {html.escape(f.message)}</div>"
            )
    if last < n:
        rows.append(f'<div style="{_ROW}color:#888">   ⋮ lines {last + 1}–{n}</div>')
    return (
        '<div style="border:1px solid #ddd;border-radius:4px;max-height:420px;'
        'overflow:auto;background:#fcfcfc;margin:0 0.5em">' + "".join(rows) + "</div>"
    )


def _worst(findings) -> str | None:
    sev = {f.severity for f in findings}
    return "error" if "error" in sev else "warning" if "warning" in sev else None


def render_findings_summary(findings: Iterable[Finding]) -> tuple[int, int]:
    """(errors, warnings) counts."""
    findings = list(findings)
    return (
        sum(f.severity == "error" for f in findings),
        sum(f.severity == "warning" for f in findings),
    )
