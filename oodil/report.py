"""`oodil report`: experiments' metrics in the paper's layout (methods x compositions).

A run is one pipeline result: its ``evaluate.json`` (returns per method and seed, the scenario
and the composition of the demonstration pool) and the ``transfer.json`` beside it (ROC-AUC of
each method's weights). Runs come from folders (``data/metrics`` of a workspace, or any tree of
copied metrics) or from ``dvc exp show --json``. Runs with the same scenario, composition and
method are pooled: mean ± std over all their seeds.
"""

from __future__ import annotations

import csv
import io
import json
import subprocess
from dataclasses import dataclass
from functools import reduce
from math import gcd
from pathlib import Path

import numpy as np

from oodil.paper_results import paper_cell

EVALUATE, TRANSFER = "evaluate.json", "transfer.json"
FIELDS = ["scenario", "composition", "method", "return_mean", "return_std", "success_rate",
          "success_std", "roc_auc", "seeds", "runs", "paper_mean", "paper_std"]


@dataclass(frozen=True)
class Run:
    name: str
    evaluate: dict
    transfer: dict

    @property
    def scenario(self) -> str:
        return str(self.evaluate.get("scenario", "unknown"))

    @property
    def composition(self) -> str:
        return composition_label(self.evaluate.get("composition"))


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
        files = [p] if p.is_file() else sorted(p.rglob(EVALUATE))
        for f in files:
            transfer = f.with_name(TRANSFER)
            runs.append(Run(str(f.parent), json.loads(f.read_text()),
                            json.loads(transfer.read_text()) if transfer.exists() else {}))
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


def table_rows(runs: list[Run]) -> list[dict]:
    """One row per (scenario, composition, method): pooled seeds, ROC-AUC, the paper's cell."""
    groups: dict[tuple[str, str, str], list[tuple[Run, dict]]] = {}
    for run in runs:
        for method, result in run.evaluate["methods"].items():
            groups.setdefault((run.scenario, run.composition, method), []).append((run, result))
    rows = []
    for (scenario, comp, method), members in groups.items():
        results = [r for _, r in members]
        ret_mean, ret_std, seeds = pool_seeds(results, "return_mean", "return_std")
        succ = pool_seeds(results, "success_rate", "success_std")
        aucs = [run.transfer.get(method, {}).get("roc_auc") for run, _ in members]
        aucs = [a for a in aucs if a is not None]
        paper = paper_cell(scenario, comp, method)
        rows.append({
            "scenario": scenario, "composition": comp, "method": method,
            "return_mean": round(ret_mean, 1), "return_std": round(ret_std, 1),
            "success_rate": None if succ[0] is None else round(succ[0], 3),
            "success_std": None if succ[1] is None else round(succ[1], 3),
            "roc_auc": round(float(np.mean(aucs)), 3) if aucs else None,
            "seeds": seeds, "runs": len(members),
            "paper_mean": None if paper is None else paper[0],
            "paper_std": None if paper is None else paper[1]})
    return sorted(rows, key=lambda r: (r["scenario"], _comp_key(r["composition"]), r["method"]))


def pool_seeds(results: list[dict], mean_key: str, std_key: str
               ) -> tuple[float | None, float | None, int]:
    """Mean and std over all seeds of several runs, from each run's summary (mean, std over
    its ``seeds``): the same as pooling the seeds themselves. Summaries, not per-seed lists,
    because ``dvc exp show`` drops lists from metrics."""
    n = np.array([int(r.get("seeds", 1)) for r in results], dtype=float)
    if any(r.get(mean_key) is None for r in results):
        return None, None, int(n.sum())
    mu = np.array([float(r[mean_key]) for r in results])
    sd = np.array([float(r.get(std_key) or 0.0) for r in results])
    mean = float((n * mu).sum() / n.sum())
    var = float((n * (sd ** 2 + (mu - mean) ** 2)).sum() / n.sum())
    return mean, float(np.sqrt(var)), int(n.sum())


def _comp_key(label: str) -> tuple:
    try:
        return tuple(int(x) for x in label.split(":"))
    except ValueError:
        return (float("inf"),)


def to_markdown(rows: list[dict]) -> str:
    """Per scenario: compositions x methods (mean ± std over seeds, the paper's beside), then
    ROC-AUC of each method's weights against ``transferable``."""
    out = io.StringIO()
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        mine = [r for r in rows if r["scenario"] == scenario]
        methods = list(dict.fromkeys(r["method"] for r in mine))
        comps = list(dict.fromkeys(r["composition"] for r in mine))
        cell = {(r["composition"], r["method"]): r for r in mine}
        out.write(f"## {scenario}: return on the target (mean ± std over seeds)\n\n")
        out.write("| composition | " + " | ".join(methods) + " |\n")
        out.write("|---|" + "---|" * len(methods) + "\n")
        for comp in comps:
            cells = []
            for m in methods:
                r = cell.get((comp, m))
                if r is None:
                    cells.append("")
                    continue
                text = f"{r['return_mean']:.0f} ± {r['return_std']:.0f} (n={r['seeds']})"
                if r["success_rate"] is not None:
                    text += f", success {r['success_rate']:.2f}"
                if r["paper_mean"] is not None:
                    text += f" [paper {r['paper_mean']:.0f} ± {r['paper_std']:.0f}]"
                cells.append(text)
            out.write(f"| {comp} | " + " | ".join(cells) + " |\n")
        out.write(f"\n### {scenario}: ROC-AUC of trajectory weights vs `transferable`\n\n")
        out.write("| composition | " + " | ".join(methods) + " |\n")
        out.write("|---|" + "---|" * len(methods) + "\n")
        for comp in comps:
            aucs = [cell.get((comp, m), {}).get("roc_auc") for m in methods]
            out.write(f"| {comp} | " + " | ".join("" if a is None else f"{a:.3f}"
                                                   for a in aucs) + " |\n")
        out.write("\n")
    return out.getvalue()


def write_csv(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS)
        writer.writeheader()
        writer.writerows(rows)


def write_report(rows: list[dict], out_dir: Path) -> list[Path]:
    """report.md, report.csv and report.png in ``out_dir`` (each written atomically)."""
    from oodil.data.atomic import atomic_path

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / "report.md", out_dir / "report.csv", out_dir / "report.png"]
    with atomic_path(paths[0]) as tmp:
        tmp.write_text(to_markdown(rows))
    with atomic_path(paths[1]) as tmp:
        write_csv(rows, tmp)
    from oodil.plots import plot_report

    plot_report(rows, paths[2])
    return paths
