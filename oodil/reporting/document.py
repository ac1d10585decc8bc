"""`oodil report --document FILE`: the generated blocks of a results document.

A block starts with a line ``<!-- oodil report PATH [PATH ...] -->`` (folders of run
summaries, relative to the working directory) and ends with ``<!-- end oodil report -->``.
Everything between the two is rebuilt from the runs under them: per (scenario, composition)
the table of ``oodil report``, each run's budget (env steps and wall-clock), the paper's claim
and a verdict on the proposed method against the baseline (and on the upper bound against the
baseline: what any weighting could win; the roles are the `Comparison` handed in), then an
interval figure written beside the document (``figures/<name>.png``).
``<!-- oodil summary PATH [PATH ...] -->`` (same end line) is one table, a line per
(scenario, composition) of all of them: the headline table a README quotes.
The prose outside the blocks is kept as written, so the same command rebuilds the document
byte for byte from the committed summaries; ``--check`` says whether it would change it.

The verdict rule: the headline score is success where the scenario has one, else return;
P(X > Y) with its 95 % bootstrap interval; "better" if the interval lies above 0.5, "worse" if
below, else "within noise"; with fewer than 3 runs on a side, no verdict (one run's bootstrap
has no spread, and two runs' has only three distinct resamples a side).
"""

from __future__ import annotations

import os
import re
from collections import Counter
from pathlib import Path

import numpy as np

from oodil.reporting.statistics import improvement_with_ci, iqm_with_ci
from oodil.reporting.tables import (
    SCORES,
    Comparison,
    Run,
    paper_claim,
    run_scores,
    runs_from_paths,
    table_rows,
    to_markdown,
)

BEGIN = re.compile(r"^<!-- oodil (?P<kind>report|summary) (?P<paths>\S+(?: \S+)*) -->$")
END = "<!-- end oodil report -->"
MIN_REPLICATES = 3  # runs per side below which no verdict is given


class DocumentError(ValueError):
    """A document whose blocks do not parse (a begin without an end, nested blocks)."""


def render_document(text: str, figures_dir: Path, comparison: Comparison,
                    link_prefix: str = "figures", reps: int = 50_000) -> str:
    """The document with every block rebuilt; figures are written into ``figures_dir``."""
    lines = text.split("\n")
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        match = BEGIN.match(line.strip())
        if not match:
            if line.strip() == END:
                raise DocumentError(f"line {i + 1}: '{END}' without its begin line")
            out.append(line)
            i += 1
            continue
        end = next((j for j in range(i + 1, len(lines)) if lines[j].strip() == END), None)
        if end is None:
            raise DocumentError(f"line {i + 1}: '{line.strip()}' has no '{END}' after it")
        nested = next((j for j in range(i + 1, end) if BEGIN.match(lines[j].strip())), None)
        if nested is not None:
            raise DocumentError(f"line {nested + 1}: a block begins inside the block of line "
                                f"{i + 1}")
        paths = match.group("paths").split()
        body = (render_block(paths, figures_dir, comparison, link_prefix, reps)
                if match.group("kind") == "report" else render_summary(paths, comparison, reps))
        out += [line, *body, END]
        i = end + 1
    return "\n".join(out)


def render_block(paths: list[str], figures_dir: Path, comparison: Comparison,
                 link_prefix: str, reps: int) -> list[str]:
    """The lines of one block: what the runs under ``paths`` show (the figure is named after
    the first)."""
    from oodil.reporting.plots import plot_report

    runs = runs_from_paths(paths)
    rows = table_rows(runs, comparison, reps=reps)
    name = Path(paths[0]).name
    where = ", ".join(f"`{p}/`" for p in paths)
    summaries = "run summary" if len(runs) == 1 else "run summaries"
    lines = [f"_Built by `oodil report --document` from {len(runs)} {summaries} under "
             f"{where}._", ""]
    for scenario, comp in dict.fromkeys((r["scenario"], r["composition"]) for r in rows):
        mine = [r for r in rows if (r["scenario"], r["composition"]) == (scenario, comp)]
        cell_runs = [run for run in runs if (run.scenario, run.composition) == (scenario, comp)]
        lines += to_markdown(mine, comparison.proposed, level=3).rstrip("\n").split("\n")
        lines += ["", *budget_lines(cell_runs, mine, comparison.proposed)]
        claim = paper_claim(scenario, comp)
        if claim:
            lines.append(f"- The paper: {claim}.")
        lines += verdict_lines(cell_runs, comparison, reps)
        lines.append("")
    figures_dir.mkdir(parents=True, exist_ok=True)
    plot_report(rows, figures_dir / f"{name}.png", comparison.proposed)
    lines += [f"![IQM and 95 % intervals per method, {name}]({link_prefix}/{name}.png)"]
    return lines


def render_summary(paths: list[str], comparison: Comparison, reps: int) -> list[str]:
    """One line per (scenario, composition) over the runs under all of ``paths``: n
    (replicates of the proposed method; without it, of the role with most), the headline
    score's IQM [95 % CI] of the proposed method, the baseline and the upper bound, the
    verdict on the proposed method against the baseline, and the paper's result."""
    proposed, baseline, upper = comparison.proposed, comparison.baseline, comparison.upper_bound
    head = ["scenario, composition", "n", "score", f"`{proposed}`", f"`{baseline}`",
            f"`{upper}`", f"P({proposed} > {baseline})", "the paper"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    runs = runs_from_paths(paths)  # a cell's runs may lie in several grids (baselines apart)
    def cell_of(run: Run) -> tuple[str, str, int | None]:
        return run.scenario, run.composition, run.final_steps

    lines_of = dict.fromkeys(map(cell_of, runs))  # a line each, in the runs' order
    budgets = Counter((scenario, comp) for scenario, comp, _ in lines_of)
    for cell in lines_of:
        mine = [run for run in runs if cell_of(run) == cell]
        score = headline_score(mine)
        columns = [scores(mine, m, score) if m else None for m in (proposed, baseline, upper)]
        ours, naive = columns[0], columns[1]
        label = f"{cell[0]} {cell[1]}"
        if budgets[cell[:2]] > 1:  # one composition at two budgets: a line each, named
            label += f" ({final_budget_text(cell[2])} final)"
        counted = [values for values in columns if values is not None]
        n = len(ours) if ours is not None else max(map(len, counted), default=len(mine))
        cells = [label, str(n), score]  # replicates: one method's runs, not all the folders
        cells += ["–" if values is None else iqm_text(values, score, reps)
                  for values in columns]
        if ours is None or naive is None:
            cells.append("–")
        else:
            interval, word = improvement_text(ours, naive, reps)
            cells.append(f"{interval}: {word}")
        cells.append(paper_claim(*cell[:2]) or "–")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def final_budget_text(steps: int | None) -> str:
    """A final budget in millions of env steps, as the sweeps set it: 1003520 -> "1M"."""
    return "unknown" if steps is None else f"{steps / 1e6:.2g}M"


def headline_score(runs: list[Run]) -> str:
    """success where every method of every run has one, else return."""
    return "success" if all(m.get(SCORES["success"]) is not None for run in runs
                            for m in run.evaluate["methods"].values()) else "return"


def scores(runs: list[Run], method: str, score: str) -> np.ndarray | None:
    """(runs, 1) of one method's score over the runs that hold it, or None if none does."""
    holding = [run.evaluate["methods"][method] for run in runs
               if method in run.evaluate["methods"]]
    return run_scores(holding, SCORES[score]) if holding else None


def budget_lines(runs: list[Run], rows: list[dict], proposed: str) -> list[str]:
    """Env steps of each method's weights and final policy (``proposed`` first), and the
    wall-clock of the runs holding each set of methods."""
    parts = []
    for r in sorted(rows, key=lambda r: r["method"] != proposed):
        final = r.get("final_env_steps")
        weights = r.get("weight_env_steps")
        text = f"`{r['method']}` " + (f"{weights / 1e6:.2f}M (weights) + " if weights else "")
        parts.append(text + (f"{final / 1e6:.2f}M (final)" if final else "?"))
    lines = [f"- Env steps per run: {'; '.join(parts)}."]
    by_methods: dict[tuple[str, ...], list[float]] = {}
    for run in runs:  # runs that train other method sets (a baselines grid) are timed apart
        if run.seconds is not None:
            by_methods.setdefault(tuple(run.evaluate["methods"]), []).append(run.seconds)
    for methods, seconds in by_methods.items():
        names = ", ".join(f"`{m}`" for m in methods)
        lines.append(f"- Wall-clock per run ({names} in one run): median "
                     f"{np.median(seconds) / 60:.0f} min ({min(seconds) / 60:.0f}–"
                     f"{max(seconds) / 60:.0f}) over {len(seconds)} run{'s' * (len(seconds) > 1)}.")
    return lines


def verdict_lines(runs: list[Run], comparison: Comparison, reps: int) -> list[str]:
    """The proposed method against the baseline and the upper bound against the baseline, by
    the rule."""
    score = headline_score(runs)
    lines = []
    for x, y in ((comparison.proposed, comparison.baseline),
                 (comparison.upper_bound, comparison.baseline)):
        if x is None or y is None:
            continue
        xs, ys = scores(runs, x, score), scores(runs, y, score)
        if xs is None or ys is None:
            continue
        interval, word = improvement_text(xs, ys, reps)
        lines.append(f"- `{x}` against `{y}` ({score}): P({x} > {y}) = {interval}: **{word}**.")
    return lines


def iqm_text(values: np.ndarray, score: str, reps: int) -> str:
    """"IQM [low, high]" of one method's scores (returns whole, success to 2 places)."""
    mid, low, high = iqm_with_ci(values, reps=reps)
    fmt = ".0f" if score == "return" else ".2f"
    return f"{mid:{fmt}} [{low:{fmt}}, {high:{fmt}}]"


def improvement_text(xs: np.ndarray, ys: np.ndarray, reps: int) -> tuple[str, str]:
    """P(X > Y) as "p [low, high]", and the rule's word for it."""
    poi, low, high = improvement_with_ci(xs, ys, reps=reps)
    return f"{poi:.2f} [{low:.2f}, {high:.2f}]", verdict(low, high, min(len(xs), len(ys)))


def verdict(low: float, high: float, n: int = MIN_REPLICATES) -> str:
    """The rule of the module's docstring; below MIN_REPLICATES runs a side, no verdict."""
    if n < MIN_REPLICATES:
        return f"no verdict, n = {n} (fewer than {MIN_REPLICATES} runs a side)"
    if low > 0.5:
        return "better, beyond noise"
    if high < 0.5:
        return "worse, beyond noise"
    return "within noise"


def rebuild(document: str | os.PathLike, comparison: Comparison, check: bool = False,
            reps: int = 50_000) -> bool:
    """Rebuild the document's blocks and figures in place, or with ``check`` only compare;
    returns whether the document and its figures are (or would stay) unchanged."""
    import tempfile

    from oodil.data.atomic import atomic_path

    path = Path(document)
    if not path.is_file():
        raise FileNotFoundError(f"no document {path}")
    text = path.read_text()
    if not any(BEGIN.match(line.strip()) for line in text.split("\n")):
        raise DocumentError(f"{path} has no '<!-- oodil report PATH -->' or '<!-- oodil "
                            f"summary PATH ... -->' block")
    figures = path.parent / "figures"
    with tempfile.TemporaryDirectory() as tmp_dir:
        new = render_document(text, Path(tmp_dir), comparison, "figures", reps)
        made = sorted(Path(tmp_dir).iterdir())
        same = new == text and all(
            (figures / f.name).is_file() and (figures / f.name).read_bytes() == f.read_bytes()
            for f in made)
        if check or same:
            return same
        figures.mkdir(parents=True, exist_ok=True)
        for f in made:
            with atomic_path(figures / f.name) as out:
                out.write_bytes(f.read_bytes())
    with atomic_path(path) as tmp:
        tmp.write_text(new)
    return False


def one_run_verdict(run: Run, comparison: Comparison,
                    replicates: dict[str, list[Run]] | None = None, reps: int = 50_000
                    ) -> list[str]:
    """What a single run shows, for a newcomer: each compared method's headline score (success
    where the run has one, else return), the proposed method against the baseline, and that one
    run is one replicate, whose difference says nothing about spread; with ``replicates`` (per
    sweep, its runs of this run's setting) what they show, by the rule."""
    score = headline_score([run])
    key, fmt = SCORES[score], ".2f" if score == "success" else ".0f"
    methods = run.evaluate["methods"]
    roles = {comparison.proposed: "", comparison.baseline: " (plain GAIL on every demonstration)",
             comparison.upper_bound: " (weights = the true labels: the best any weighting gives)"}
    shown = [m for m in roles if m in methods] + [m for m in methods if m not in roles]
    lines = [f"verdict: one run of {run.scenario} (composition {run.composition}), "
             f"{score} on the target:"]
    lines += [f"  {m} {methods[m][key]:{fmt}}{roles.get(m, '')}" for m in shown]
    ours, base = methods.get(comparison.proposed), methods.get(comparison.baseline)
    if ours is not None and base is not None:
        gap = ours[key] - base[key]
        lines.append(f"  {comparison.proposed} is {abs(gap):{fmt}} "
                     f"{'above' if gap > 0 else 'below' if gap < 0 else 'level with'} "
                     f"{comparison.baseline} in this run.")
    lines.append("  One run is one replicate: it says nothing about spread. The replicated "
                 "comparison (n, IQM, 95 % CI, verdict) is in docs/results.md.")
    for where, runs in (replicates or {}).items():
        lines += replicated_lines(where, runs, shown, comparison, score, reps)
    return lines


def replicated_lines(where: str, runs: list[Run], methods: list[str], comparison: Comparison,
                     score: str, reps: int) -> list[str]:
    """The replicates of one sweep in two lines: IQM [95 % CI] per method, and the proposed
    method against the baseline by the rule."""
    parts = [f"{m} {iqm_text(values, score, reps)}" for m in methods
             if (values := scores(runs, m, score)) is not None]
    lines = [f"  These settings replicated ({where}, n = {len(runs)}, IQM [95 % CI]): "
             + ", ".join(parts) + "."]
    ours, naive = scores(runs, comparison.proposed, score), scores(runs, comparison.baseline,
                                                                   score)
    if ours is not None and naive is not None:
        interval, word = improvement_text(ours, naive, reps)
        lines.append(f"  P({comparison.proposed} > {comparison.baseline}) = {interval}: {word}.")
    return lines
