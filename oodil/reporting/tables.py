"""Tables people read: `oodil report` (experiments' metrics in the paper's layout, methods x
compositions, with the paper's published returns beside ours), and the per-source tables of
demonstrations that `oodil inspect` and the benchmarks print.

A run is one replicate: the whole pipeline under one seed, its ``evaluate.json`` (returns per
method, the scenario and the composition of the demonstration pool) and the ``transfer.json``
beside it (ROC-AUC of each method's weights). Runs come from folders (``data/metrics`` of a
workspace, or any tree of copied metrics) or from ``dvc exp show --json``. Runs with the same
scenario, composition and method are one cell; the run's score is its mean over its final
seeds and evaluation episodes. Every cell gives n (runs), mean ± std over runs (ddof 1), the
interquartile mean with a 95 % stratified-bootstrap interval, and the probability that the
proposed method improves on the method (``oodil.reporting.statistics``), for return and success
rate. Which method is proposed, which is the baseline and which column of the paper's tables
each method's figures sit in is the `Comparison` the caller hands in (the method registry's).
"""

from __future__ import annotations

import csv
import io
import json
import subprocess
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import reduce
from math import gcd
from pathlib import Path

import numpy as np

from oodil.reporting.statistics import improvement_with_ci, iqm_with_ci
from oodil.reporting.text import escaped

EVALUATE, TRANSFER, RUN = "evaluate.json", "transfer.json", "run.json"
PARTIAL = ".partial"  # a sweep's <out>/.partial/<run>/: an unfinished run's work (oodil sweep)
SCORES = {"return": "return_mean", "success": "success_rate"}
SCORE_PARTS = ("mean", "std", "iqm", "ci_low", "ci_high", "poi", "poi_low", "poi_high")
FIELDS = ["scenario", "composition", "method", "n",
          *(f"{name}_{part}" for name in SCORES for part in SCORE_PARTS),
          "roc_auc", "weight_env_steps", "final_env_steps", "final_seeds", "run_seconds",
          "ess_share", "second_half", "transferable_mass", "paper_mean", "paper_std"]


@dataclass(frozen=True)
class Comparison:
    """Whom a report compares: the proposed method (whose probability of improvement over each
    other is reported, listed first), the baseline it must beat, the upper bound any weighting
    could reach, and each method's column in the paper's tables (``PAPER``)."""

    proposed: str
    baseline: str | None = None
    upper_bound: str | None = None
    paper_names: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Run:
    name: str
    evaluate: dict
    transfer: dict
    seconds: float | None = None  # the whole run's wall-clock (a sweep's run.json)

    @property
    def scenario(self) -> str:
        return str(self.evaluate.get("scenario", "unknown"))

    @property
    def composition(self) -> str:
        return composition_label(self.evaluate.get("composition"))

    @property
    def final_steps(self) -> int | None:
        """Env steps of each method's final policy (one budget per run), if recorded."""
        return max((m["env_steps_imitate_per_seed"] for m in self.evaluate["methods"].values()
                    if "env_steps_imitate_per_seed" in m), default=None)


def composition_label(amounts: dict | None) -> str:
    """Amounts per source as the smallest whole ratio, e.g. 10/10/250/250 -> "1:1:25:25"."""
    if not amounts:
        return "imported"
    values = [max(0, round(float(v))) for v in amounts.values()]
    g = reduce(gcd, values) or 1
    return ":".join(str(v // g) for v in values)


def runs_from_paths(paths: list[str | Path]) -> list[Run]:
    """Every evaluate.json under the given folders (or the files themselves)."""
    runs = []
    for p in map(Path, paths):
        if not p.exists():
            raise FileNotFoundError(f"{p} does not exist")
        files = [p] if p.is_file() else sorted(  # not an unfinished sweep run's work
            f for f in p.rglob(EVALUATE) if PARTIAL not in f.relative_to(p).parts)
        for f in files:
            transfer = f.with_name(TRANSFER)
            sweep_run = f.parent.parent / RUN  # a sweep's <run>/metrics/evaluate.json
            runs.append(Run(str(f.parent), json.loads(f.read_text()),
                            json.loads(transfer.read_text()) if transfer.exists() else {},
                            json.loads(sweep_run.read_text()).get("seconds")
                            if sweep_run.is_file() else None))
    if not runs:
        raise FileNotFoundError(f"no {EVALUATE} under {', '.join(map(str, paths))}")
    return runs


def runs_from_dvc_exps(repo: str | Path = ".") -> list[Run]:
    """The repository's DVC experiments (``dvc exp show --json``), not the workspace or its
    commit (whose committed metrics may come from other settings: pass ``data/metrics`` as a
    path to include them); the same metrics seen twice count once."""
    out = subprocess.run(["dvc", "exp", "show", "--json"], cwd=repo, capture_output=True,
                         text=True)
    if out.returncode != 0:
        raise ValueError(f"dvc exp show failed: {out.stderr.strip()}")
    return runs_from_exp_show(json.loads(out.stdout))


def runs_from_exp_show(entries: list) -> list[Run]:
    runs, seen = [], set()

    def walk(node: object, is_experiment: bool) -> None:
        if isinstance(node, list):
            for item in node:
                walk(item, is_experiment)
            return
        if not isinstance(node, dict):
            return
        metrics = (node.get("data") or {}).get("metrics") or {}
        evaluate = next((v.get("data") for k, v in metrics.items()
                         if k.endswith(EVALUATE) and isinstance(v, dict)), None)
        if is_experiment and evaluate and "methods" in evaluate:
            key = json.dumps(evaluate, sort_keys=True)
            if key not in seen:
                seen.add(key)
                transfer = next((v.get("data") or {} for k, v in metrics.items()
                                 if k.endswith(TRANSFER) and isinstance(v, dict)), {})
                runs.append(Run(str(node.get("name") or node.get("rev")), evaluate, transfer))
        walk(node.get("experiments"), True)
        walk(node.get("revs"), is_experiment)

    walk(entries, False)
    return runs


def table_rows(runs: list[Run], comparison: Comparison, reps: int = 50_000) -> list[dict]:
    """One row per (scenario, composition, method) over its runs (see the module's rule)."""
    groups: dict[tuple[str, str, str], list[tuple[Run, dict]]] = {}
    for run in runs:
        for method, result in run.evaluate["methods"].items():
            groups.setdefault((run.scenario, run.composition, method), []).append((run, result))
    rows = []
    for (scenario, comp, method), members in groups.items():
        results = [r for _, r in members]
        reference = groups.get((scenario, comp, comparison.proposed))
        row: dict = {"scenario": scenario, "composition": comp, "method": method,
                     "n": len(members)}
        for name, key in SCORES.items():
            row.update(score_cells(name, run_scores(results, key), None if (
                reference is None or method == comparison.proposed) else
                run_scores([r for _, r in reference], key), reps))
        aucs = [a for a in (run.transfer.get(method, {}).get("roc_auc") for run, _ in members)
                if a is not None]
        steps = [r["env_steps_transfer"] for r in results if "env_steps_transfer" in r]
        final = [r["env_steps_imitate_per_seed"] for r in results
                 if "env_steps_imitate_per_seed" in r]
        if len(set(final)) > 1:
            raise ValueError(f"the runs of {scenario} {comp} `{method}` had different final "
                             f"budgets ({', '.join(f'{f:,}' for f in sorted(set(final)))} env "
                             f"steps): report them apart, one budget per table")
        seconds = [run.seconds for run, _ in members if run.seconds is not None]
        sampling = [s for s in (run.transfer.get(method, {}).get("sampling")
                                for run, _ in members) if s is not None]
        paper = paper_cell(scenario, comp, comparison.paper_names.get(method))
        rows.append({**row,
                     "roc_auc": round(float(np.mean(aucs)), 3) if aucs else None,
                     "weight_env_steps": int(np.mean(steps)) if steps else None,
                     "final_env_steps": int(np.mean(final)) if final else None,
                     "final_seeds": int(sum(int(r.get("seeds", 1)) for r in results)),
                     "run_seconds": round(float(np.median(seconds)), 1) if seconds else None,
                     "ess_share": round(float(np.mean([s["ess_trajectories"] / s["trajectories"]
                                                        for s in sampling])), 3)
                     if sampling else None,
                     "second_half": round(float(np.mean([s["mass_second_half"]
                                                         for s in sampling])), 3)
                     if sampling else None,
                     "transferable_mass": round(float(np.mean(
                         [s["mass_transferable"] for s in sampling])), 3)
                     if sampling and all("mass_transferable" in s for s in sampling) else None,
                     "paper_mean": None if paper is None else paper[0],
                     "paper_std": None if paper is None else paper[1]})
    return sorted(rows, key=lambda r: (r["scenario"], _comp_key(r["composition"]), r["method"]))


def run_scores(results: list[dict], key: str) -> np.ndarray | None:
    """(runs, 1) scores of one cell, or None where a run lacks the score (no success flag)."""
    values = [r.get(key) for r in results]
    if any(v is None for v in values):
        return None
    return np.asarray(values, dtype=float)[:, None]


def score_cells(name: str, scores: np.ndarray | None, reference: np.ndarray | None,
                reps: int) -> dict:
    """mean, std (ddof 1; None for one run), IQM and its interval, P(reference > this), unrounded:
    each table rounds once, as it prints them (``csv_row``, ``score_texts``)."""
    out: dict = dict.fromkeys(f"{name}_{part}" for part in SCORE_PARTS)
    if scores is None:
        return out
    iqm, low, high = iqm_with_ci(scores, reps=reps)
    out.update({f"{name}_mean": float(scores.mean()),
                f"{name}_std": float(scores.std(ddof=1)) if len(scores) > 1 else None,
                f"{name}_iqm": float(iqm), f"{name}_ci_low": float(low),
                f"{name}_ci_high": float(high)})
    if reference is not None:
        poi, low, high = improvement_with_ci(reference, scores, reps=reps)
        out.update({f"{name}_poi": float(poi), f"{name}_poi_low": float(low),
                    f"{name}_poi_high": float(high)})
    return out


def _comp_key(label: str) -> tuple:
    try:
        return tuple(int(x) for x in label.split(":"))
    except ValueError:
        return (float("inf"),)


def to_markdown(rows: list[dict], proposed: str, level: int = 2) -> str:
    """One table per (scenario, composition), a row per method (``proposed`` first): n, return
    and success (IQM [95 % CI] and mean ± std over replicates), the probability that it
    improves on the method, the weights' ROC-AUC against ``transferable`` at the env steps
    they cost, where the runs carry them the sampling diagnostics (effective sample size as a
    share of the trajectories, mass on trajectories' second halves and, from the labels, on
    the `transferable` ones: the share of demonstration batches that the target can follow),
    and the paper's return."""
    out = io.StringIO()
    for scenario, comp in dict.fromkeys((r["scenario"], r["composition"]) for r in rows):
        mine = sorted((r for r in rows if (r["scenario"], r["composition"]) == (scenario, comp)),
                      key=lambda r: r["method"] != proposed)
        success = any(r["success_iqm"] is not None for r in mine)
        paper = any(r["paper_mean"] is not None for r in mine)
        sampling = any(r.get("ess_share") is not None for r in mine)
        head = ["method", "n", "return: IQM [95 % CI]", "return: mean ± std"]
        if success:
            head += ["success: IQM [95 % CI]", "success: mean ± std"]
        head += [f"P({proposed} > method): return"]
        if success:
            head += [f"P({proposed} > method): success"]
        head += ["ROC-AUC @ env steps of the weights"]
        transferable = any(r.get("transferable_mass") is not None for r in mine)
        head += ["ESS / trajectories, mass on 2nd halves"
                 + (", mass on `transferable`" if transferable else "")] if sampling else []
        head += ["paper"] if paper else []
        out.write(f"{'#' * level} {scenario}, composition {comp}\n\n| " + " | ".join(head) + " |\n|"
                  + "---|" * len(head) + "\n")
        for r in mine:
            cells = [f"`{r['method']}`", str(r["n"]), *score_texts(r, "return")]
            if success:
                cells += score_texts(r, "success")
            cells.append(poi_text(r, "return"))
            if success:
                cells.append(poi_text(r, "success"))
            cells.append(weights_text(r))
            if sampling:
                cells.append(sampling_text(r))
            if paper:
                cells.append("" if r["paper_mean"] is None
                             else f"{r['paper_mean']:.0f} ± {r['paper_std']:.0f}")
            out.write("| " + " | ".join(cells) + " |\n")
        out.write("\n")
    return out.getvalue()


def score_texts(r: dict, name: str) -> list[str]:
    """[IQM [low, high], mean ± std] of one score, or two empty cells."""
    if r[f"{name}_iqm"] is None:
        return ["", ""]
    fmt = ".0f" if name == "return" else ".3f"
    iqm = (f"{r[f'{name}_iqm']:{fmt}} [{r[f'{name}_ci_low']:{fmt}}, "
           f"{r[f'{name}_ci_high']:{fmt}}]")
    spread = f"{r[f'{name}_mean']:{fmt}}"
    if r[f"{name}_std"] is not None:
        spread += f" ± {r[f'{name}_std']:{fmt}}"
    return [iqm, spread]


def poi_text(r: dict, name: str) -> str:
    if r[f"{name}_poi"] is None:
        return ""
    return f"{r[f'{name}_poi']:.2f} [{r[f'{name}_poi_low']:.2f}, {r[f'{name}_poi_high']:.2f}]"


def sampling_text(r: dict) -> str:
    """"ESS share, second-half mass[, mass on transferable]" of a row, or empty."""
    if r.get("ess_share") is None:
        return ""
    parts = [r["ess_share"], r["second_half"]]
    parts += [] if r.get("transferable_mass") is None else [r["transferable_mass"]]
    return ", ".join(f"{x:.2f}" for x in parts)


def weights_text(r: dict) -> str:
    if r["roc_auc"] is None:
        return ""
    steps = r["weight_env_steps"]
    return f"{r['roc_auc']:.3f}" + ("" if not steps else f" @ {steps / 1e6:.2f}M")


def csv_row(row: dict) -> dict:
    """A row as report.csv holds it: returns to 1 decimal, success and P(·) to 3."""
    def rounded(key: str, value: object) -> object:
        name, _, part = key.partition("_")
        if name not in SCORES or part not in SCORE_PARTS or value is None:
            return value
        return round(float(value), 3 if name == "success" or part.startswith("poi") else 1)

    return {key: rounded(key, value) for key, value in row.items()}


def write_csv(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS)
        writer.writeheader()
        writer.writerows(map(csv_row, rows))


def write_report(rows: list[dict], out_dir: Path, proposed: str) -> list[Path]:
    """report.md, report.csv and report.png in ``out_dir`` (each written atomically)."""
    from oodil.data.atomic import atomic_path

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / "report.md", out_dir / "report.csv", out_dir / "report.png"]
    with atomic_path(paths[0]) as tmp:
        tmp.write_text(to_markdown(rows, proposed))
    with atomic_path(paths[1]) as tmp:
        write_csv(rows, tmp)
    from oodil.reporting.plots import plot_report

    plot_report(rows, paths[2], proposed)
    return paths


# The paper's published returns (Appendix C, Tables 2-4). Composition = trajectories from
# sources (i):(ii):(iii):(iv) in the order of the scenario's conf file; each cell is (mean,
# std) of the return on the target.
_COLUMNS = ("GAIL", "f-MDP", "ID-Random", "ID-GAIL", "Ours")


def _table(rows: dict[str, tuple[tuple[float, float], ...]]) -> dict[str, dict]:
    return {comp: dict(zip(_COLUMNS, cells, strict=True)) for comp, cells in rows.items()}


PAPER = {
    "hopper": _table({  # Table 2
        "1:1:1:1": ((2926, 468), (2947, 412), (1547, 362), (2287, 315), (3259, 198)),
        "1:1:2:2": ((2845, 360), (2662, 699), (1335, 787), (2022, 253), (3261, 206)),
        "1:1:5:5": ((2761, 358), (2361, 537), (1176, 154), (1042, 730), (3104, 340)),
        "1:1:10:10": ((2137, 685), (2791, 468), (836, 218), (1314, 412), (3049, 331)),
        "1:1:25:25": ((1083, 244), (1040, 760), (908, 191), (714, 82), (3113, 413)),
        "1:1:50:50": ((739, 184), (1276, 458), (764, 260), (671, 126), (2890, 556)),
    }),
    "walker2d": _table({  # Table 3
        "1:2:2:2": ((318, 290), (283, 190), (1688, 218), (1703, 175), (2077, 216)),
        "1:2:5:5": ((288, 72), (249, 37), (345, 92), (328, 39), (1731, 73)),
        "1:2:10:10": ((327, 65), (213, 48), (311, 29), (349, 30), (1664, 166)),
        "1:2:20:20": ((287, 74), (339, 131), (345, 73), (320, 64), (1629, 87)),
    }),
    "halfcheetah": _table({  # Table 4
        "2:2:1:1": ((2389, 897), (404, 246), (2031, 312), (2210, 86), (3008, 117)),
        "2:2:2:2": ((2882, 84), (247, 308), (2126, 110), (2067, 86), (2997, 209)),
        "2:2:5:5": ((2201, 502), (1613, 409), (-327, 119), (1273, 546), (3246, 134)),
        "2:2:10:10": ((2367, 897), (389, 232), (1808, 146), (1315, 414), (2981, 71)),
    }),
}


def paper_cell(scenario: str, composition: str, column: str | None
               ) -> tuple[float, float] | None:
    """(mean, std) of the paper's column in a cell, or None."""
    return PAPER.get(scenario, {}).get(composition, {}).get(column or "")


# Where the paper gives curves, not a table: its claim in words, for its own composition.
PAPER_CURVES = {
    ("driving", "1:5:5"): "a figure: `ours` above every baseline; GAIL, f-MDP lower",
    ("panda", "10:1:10"): "a figure: `ours` above every baseline by far; GAIL low",
}


def paper_claim(scenario: str, composition: str) -> str | None:
    """The paper's result for a cell in words: its table's Ours and GAIL, or its figure."""
    cells = PAPER.get(scenario, {}).get(composition)
    if cells:
        ours, gail = cells["Ours"], cells["GAIL"]
        return (f"`ours` {ours[0]:.0f} ± {ours[1]:.0f}, GAIL {gail[0]:.0f} ± {gail[1]:.0f} "
                f"(return over its seeds)")
    return PAPER_CURVES.get((scenario, composition))


def format_table(rows: Sequence[dict], columns: Sequence[str] | None = None) -> str:
    """A plain aligned text table (numbers right-aligned; text escaped by
    ``oodil.reporting.text``)."""
    if not rows:
        return "(empty)"
    columns = list(columns or rows[0].keys())
    cells = [[_fmt(r.get(c, "")) for c in columns] for r in rows]
    headers = [escaped(c) for c in columns]  # a cluster x source table's columns are sources
    widths = [max(len(h), *(len(row[i]) for row in cells)) for i, h in enumerate(headers)]
    numeric = [all(isinstance(r.get(c), int | float | np.number) for r in rows) for c in columns]

    def line(values: Sequence[str]) -> str:
        return "  ".join(v.rjust(w) if num else v.ljust(w)
                         for v, w, num in zip(values, widths, numeric, strict=True)).rstrip()

    out = [line(headers), line(["-" * w for w in widths])]
    out.extend(line(row) for row in cells)
    return "\n".join(out)


def _fmt(v: object) -> str:
    if isinstance(v, float | np.floating):
        return f"{v:.4g}" if abs(v) < 1e5 else f"{v:.3e}"
    return escaped(v)  # cells may hold text from data files
