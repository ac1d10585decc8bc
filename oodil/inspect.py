"""Summaries that people read: per-source tables of demonstrations, as dicts and as text."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from oodil.data.demos import Demonstrations


def demo_summary(demos: Demonstrations) -> list[dict]:
    """Per source: trajectories, steps (transitions), mean length and share transferable."""
    rows = []
    lengths = demos.lengths
    for name in dict.fromkeys(demos.source.tolist()):  # first-seen order
        mask = demos.source == name
        row = {"source": str(name), "trajectories": int(mask.sum()),
               "steps": int((lengths[mask] - 1).sum()),
               "mean_length": round(float((lengths[mask] - 1).mean()), 1)}
        if demos.transferable is not None:
            row["share_transferable"] = round(float(demos.transferable[mask].mean()), 4)
        rows.append(row)
    return rows


def format_table(rows: Sequence[dict], columns: Sequence[str] | None = None) -> str:
    """A plain aligned text table (numbers right-aligned)."""
    if not rows:
        return "(empty)"
    columns = list(columns or rows[0].keys())
    cells = [[_fmt(r.get(c, "")) for c in columns] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(columns)]
    numeric = [all(isinstance(r.get(c), int | float | np.number) for r in rows) for c in columns]

    def line(values: Sequence[str]) -> str:
        return "  ".join(v.rjust(w) if num else v.ljust(w)
                         for v, w, num in zip(values, widths, numeric, strict=True)).rstrip()

    out = [line(columns), line(["-" * w for w in widths])]
    out.extend(line(row) for row in cells)
    return "\n".join(out)


def _fmt(v: object) -> str:
    if isinstance(v, float | np.floating):
        return f"{v:.4g}" if abs(v) < 1e5 else f"{v:.3e}"
    return str(v)
