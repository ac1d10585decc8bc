"""`oodil report` builds the paper's layout from a fixture of metric files."""

import csv
import json

from oodil.cli import main
from oodil.report import composition_label, runs_from_exp_show, runs_from_paths, table_rows

HOPPER = ["gravity_15", "gravity_9p8", "gravity_2", "gravity_1"]


def _evaluate(composition: list[int], returns: dict[str, list[float]]) -> dict:
    """evaluate.json as the evaluate stage writes it (summary over seeds, and per seed)."""
    from oodil.reporting import summarise_seeds

    return {"scenario": "hopper", "composition": dict(zip(HOPPER, composition, strict=True)),
            "methods": {m: summarise_seeds([{"seed": i, "return_mean": r, "return_std": 0.0,
                                             "success_rate": None}
                                            for i, r in enumerate(rs)])
                        for m, rs in returns.items()}}


def _write_run(folder, evaluate: dict, auc: dict[str, float]) -> None:
    folder.mkdir(parents=True)
    (folder / "evaluate.json").write_text(json.dumps(evaluate))
    (folder / "transfer.json").write_text(json.dumps({m: {"roc_auc": a}
                                                      for m, a in auc.items()}))


def test_composition_labels_are_smallest_whole_ratios():
    assert composition_label({"a": 10, "b": 10, "c": 250, "d": 250}) == "1:1:25:25"
    assert composition_label({"a": 5e5, "b": 2.5e6, "c": 2.5e6}) == "1:5:5"
    assert composition_label(None) == "imported"


def test_report_pools_seeds_and_places_the_paper_beside_ours(tmp_path):
    runs = tmp_path / "runs"
    _write_run(runs / "a", _evaluate([10, 10, 250, 250], {"ours": [3000, 3200],
                                                          "naive_gail": [1000, 1200]}),
               {"ours": 0.9, "naive_gail": 0.5})
    _write_run(runs / "b", _evaluate([10, 10, 250, 250], {"ours": [3100]}), {"ours": 0.8})
    _write_run(runs / "c" / "deeper", _evaluate([10, 10, 10, 10], {"ours": [2500, 2700]}),
               {"ours": 0.7})
    rows = table_rows(runs_from_paths([runs]))
    by = {(r["composition"], r["method"]): r for r in rows}
    ours = by[("1:1:25:25", "ours")]
    assert ours["seeds"] == 3 and ours["runs"] == 2 and ours["return_mean"] == 3100.0
    assert ours["roc_auc"] == 0.85 and ours["paper_mean"] == 3113
    assert by[("1:1:1:1", "ours")]["paper_mean"] == 3259
    assert [r["composition"] for r in rows if r["method"] == "ours"] == ["1:1:1:1", "1:1:25:25"]

    out = tmp_path / "report"
    assert main(["report", str(runs), "-o", str(out)]) == 0
    md = (out / "report.md").read_text()
    assert "| 1:1:25:25 |" in md and "3100 ± 82 (n=3) [paper 3113 ± 413]" in md
    assert "ROC-AUC" in md
    with open(out / "report.csv") as f:
        assert len(list(csv.DictReader(f))) == len(rows)
    assert (out / "report.png").stat().st_size > 5_000


def test_dvc_experiments_are_read_once_each():
    evaluate = _evaluate([1, 1, 1, 1], {"ours": [1.0]})
    other = _evaluate([1, 1, 2, 2], {"ours": [2.0]})

    def node(name, ev):
        return {"rev": name, "name": name, "data": {"metrics": {
            "data/metrics/evaluate.json": {"data": ev},
            "data/metrics/transfer.json": {"data": {"ours": {"roc_auc": 0.6}}}}}}

    shown = [{**node("workspace", evaluate), "experiments": None},
             {**node("abc123", evaluate),
              "experiments": [{"revs": [node("exp-1", other)]},
                              {"revs": [node("exp-2", evaluate)]},
                              {"revs": [node("exp-2-again", evaluate)]}]}]
    runs = runs_from_exp_show(shown)  # experiments only; identical metrics once
    assert [r.name for r in runs] == ["exp-1", "exp-2"]
    assert [r.composition for r in runs] == ["1:1:2:2", "1:1:1:1"]
    assert runs[0].transfer["ours"]["roc_auc"] == 0.6
    for run in runs:  # dvc exp show drops lists from metrics: the summaries must suffice
        for result in run.evaluate["methods"].values():
            del result["per_seed"]
    assert {r["composition"]: r["return_mean"] for r in table_rows(runs)} == \
        {"1:1:1:1": 1.0, "1:1:2:2": 2.0}


def test_report_without_runs_is_refused(tmp_path, capsys):
    assert main(["report", str(tmp_path), "-o", str(tmp_path / "out")]) == 2
    assert "no evaluate.json" in capsys.readouterr().err
