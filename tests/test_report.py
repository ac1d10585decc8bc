"""`oodil report` builds the paper's layout from a fixture of metric files."""

import csv
import json

import numpy as np
import pytest
from scipy.stats import trim_mean

from oodil.cli import main
from oodil.reporting.tables import (
    Comparison,
    composition_label,
    runs_from_exp_show,
    runs_from_paths,
    table_rows,
)
from oodil.weighting.registry import comparison

ROLES = Comparison(**comparison())  # the registry's: ours, naive_gail, oracle
HOPPER = ["gravity_15", "gravity_9p8", "gravity_2", "gravity_1"]


def _evaluate(composition: list[int], returns: dict[str, list[float]]) -> dict:
    """evaluate.json as the evaluate stage writes it (summary over seeds, and per seed)."""
    from oodil.reporting.statistics import summarise_seeds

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


def test_a_cell_is_its_replicates_with_iqm_interval_and_improvement(tmp_path):
    """A run (replicate) scores its mean over final seeds; the cell's spread is over runs."""
    runs = tmp_path / "runs"
    ours = [3000, 3200, 2800, 3400, 100]  # one replicate failed
    naive = [1000, 1200, 3100, 900, 1100]
    for i, (o, g) in enumerate(zip(ours, naive, strict=True)):
        _write_run(runs / f"r{i}", _evaluate([10, 10, 250, 250], {"ours": [o - 50, o + 50],
                                                                  "naive_gail": [g]}),
                   {"ours": 0.9, "naive_gail": 0.5})
    _write_run(runs / "c" / "deeper", _evaluate([10, 10, 10, 10], {"ours": [2500, 2700]}),
               {"ours": 0.7})
    _write_run(runs / ".partial" / "r9" / "metrics", _evaluate([10, 10, 250, 250], {"ours": [0]}),
               {"ours": 0.1})  # an unfinished sweep run's work: not a replicate
    rows = table_rows(runs_from_paths([runs]), ROLES, reps=2000)
    by = {(r["composition"], r["method"]): r for r in rows}
    cell = by[("1:1:25:25", "ours")]
    assert cell["n"] == 5 and cell["final_seeds"] == 10
    assert cell["return_mean"] == 2500.0 and cell["return_std"] == pytest.approx(np.std(ours,
                                                                                      ddof=1))
    # IQM of 100, 2800, 3000, 3200, 3400: scipy trims int(0.25 * 5) = 1 run from each end
    assert cell["return_iqm"] == pytest.approx(trim_mean(ours, 0.25)) == 3000.0
    assert cell["return_ci_low"] <= 3000.0 <= cell["return_ci_high"]
    assert cell["return_poi"] is None  # ours is the reference
    naive_cell = by[("1:1:25:25", "naive_gail")]
    # ours > naive_gail in 18 of 25 pairs (3000 and 2800 beat 4 each, 100 none)
    assert naive_cell["return_poi"] == pytest.approx(0.72)
    assert naive_cell["return_poi_low"] <= 0.72 <= naive_cell["return_poi_high"]
    assert cell["roc_auc"] == 0.9 and cell["paper_mean"] == 3113
    single = by[("1:1:1:1", "ours")]
    assert single["n"] == 1 and single["return_std"] is None
    assert single["paper_mean"] == 3259
    assert [r["composition"] for r in rows if r["method"] == "ours"] == ["1:1:1:1", "1:1:25:25"]

    out = tmp_path / "report"
    assert main(["report", str(runs), "-o", str(out)]) == 0
    md = (out / "report.md").read_text()
    assert "## hopper, composition 1:1:25:25" in md
    assert "| `ours` | 5 | 3000 [" in md and "| 2500 ± 1360 |" in md and "3113 ± 413" in md
    assert "P(ours > method): return" in md and "| 0.72 [" in md
    assert "ROC-AUC" in md and "| 0.900 |" in md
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
    assert {r["composition"]: r["return_mean"] for r in table_rows(runs, ROLES)} == \
        {"1:1:1:1": 1.0, "1:1:2:2": 2.0}


def test_report_without_runs_is_refused(tmp_path, capsys):
    assert main(["report", str(tmp_path), "-o", str(tmp_path / "out")]) == 2
    assert "no evaluate.json" in capsys.readouterr().err


def _document_runs(root, ours, naive, seconds=600.0):
    """Sweep-style runs (<run>/metrics/evaluate.json beside <run>/run.json)."""
    for i, (o, g) in enumerate(zip(ours, naive, strict=True)):
        run = root / f"hopper_seed{i}"
        _write_run(run / "metrics", _evaluate([10, 10, 250, 250], {"ours": [o],
                                                                   "naive_gail": [g]}),
                   {"ours": 0.9, "naive_gail": 0.5})
        (run / "run.json").write_text(json.dumps({"seconds": seconds + i}))


def test_a_document_block_is_rebuilt_from_its_runs_and_checked(tmp_path, capsys):
    import pytest

    from oodil.reporting.document import DocumentError, render_document

    _document_runs(tmp_path / "sweep", [3000, 3200, 2800, 3400], [1000, 1200, 900, 1100])
    doc = tmp_path / "docs" / "results.md"
    doc.parent.mkdir()
    prose = "# Results\n\nWritten by hand.\n\n"
    doc.write_text(prose + f"<!-- oodil report {tmp_path / 'sweep'} -->\nstale\n"
                   "<!-- end oodil report -->\n\nAfter.\n")
    assert main(["report", "--document", str(doc), "--check"]) == 1
    assert "differ from what their blocks" in capsys.readouterr().err
    assert main(["report", "--document", str(doc)]) == 0
    text = doc.read_text()
    assert text.startswith(prose) and text.endswith("<!-- end oodil report -->\n\nAfter.\n")
    assert "stale" not in text and "### hopper, composition 1:1:25:25" in text
    assert "`ours` 3113 ± 413, GAIL 1083 ± 244" in text  # the paper's Table 2 cell
    # ours beats naive_gail in all 16 pairs: the interval lies above 0.5
    assert "P(ours > naive_gail) = 1.00 [1.00, 1.00]: **better, beyond noise**" in text
    assert "median 10 min (10–10) over 4 runs" in text
    assert (doc.parent / "figures" / "sweep.png").stat().st_size > 5_000
    assert main(["report", "--document", str(doc), "--check"]) == 0  # byte for byte
    figure = doc.parent / "figures" / "sweep.png"
    figure.write_bytes(b"edited")
    assert main(["report", "--document", str(doc), "--check"]) == 1  # figures are checked too
    summary = render_document(f"<!-- oodil summary {tmp_path / 'sweep'} -->\n"
                              "<!-- end oodil report -->", tmp_path / "unused", ROLES)
    assert ("| hopper 1:1:25:25 | 4 | return | 3100 [2800, 3400] | 1050 [900, 1200] | – | "
            "1.00 [1.00, 1.00]: better, beyond noise | `ours` 3113 ± 413, GAIL 1083 ± 244"
            in summary)
    with pytest.raises(DocumentError, match="no '<!-- end oodil report -->'"):
        render_document("<!-- oodil report x -->\n", tmp_path, ROLES)
    with pytest.raises(DocumentError, match="without its begin"):
        render_document("<!-- end oodil report -->\n", tmp_path, ROLES)


def test_a_block_counts_its_summaries_in_words(tmp_path):
    from oodil.reporting.document import render_block

    _document_runs(tmp_path / "one", [3000], [1000])
    _document_runs(tmp_path / "four", [3000, 3200, 2800, 3400], [1000, 1200, 900, 1100])
    one = render_block([str(tmp_path / "one")], tmp_path / "figures", ROLES, "", reps=200)
    four = render_block([str(tmp_path / "four")], tmp_path / "figures", ROLES, "", reps=200)
    assert one[0].startswith("_Built by `oodil report --document` from 1 run summary under")
    assert four[0].startswith("_Built by `oodil report --document` from 4 run summaries under")


def test_a_curve_plot_without_curves_is_drawn_without_a_warning(tmp_path):
    import warnings

    from oodil.reporting.plots import plot_learning_curves

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plot_learning_curves({"ours": [], "naive_gail": []}, tmp_path / "curves.png")
    assert (tmp_path / "curves.png").stat().st_size > 1_000


def test_the_sampling_column_shows_where_the_batches_went_over_the_runs(tmp_path):
    """ESS share, second-half mass and mass on `transferable` are each the runs' mean; a run
    written before the transferable mass was recorded leaves that figure out, not a zero."""
    from oodil.reporting.tables import to_markdown

    def sampling(ess: float, half: float, transferable: float | None) -> dict:
        out = {"ess_trajectories": ess * 100, "trajectories": 100, "mass_second_half": half}
        return out if transferable is None else {**out, "mass_transferable": transferable}

    for name, batches in {"new": [(0.10, 0.50, 0.40), (0.20, 0.40, 0.60)],
                          "old": [(0.10, 0.50, None), (0.20, 0.40, 0.60)]}.items():
        for i, (ess, half, mass) in enumerate(batches):
            folder = tmp_path / name / f"r{i}"
            folder.mkdir(parents=True)
            (folder / "evaluate.json").write_text(json.dumps(_evaluate(
                [10, 10, 250, 250], {"ours": [1000.0 + i]})))
            (folder / "transfer.json").write_text(json.dumps(
                {"ours": {"roc_auc": 0.9, "sampling": sampling(ess, half, mass)}}))
    new = to_markdown(table_rows(runs_from_paths([tmp_path / "new"]), ROLES, reps=200), "ours")
    assert "mass on 2nd halves, mass on `transferable` |" in new
    assert "| 0.15, 0.45, 0.50 |" in new
    old = to_markdown(table_rows(runs_from_paths([tmp_path / "old"]), ROLES, reps=200), "ours")
    assert "mass on `transferable`" not in old and "| 0.15, 0.45 |" in old


def test_a_baselines_grid_is_timed_apart_and_merged_into_its_cells(tmp_path):
    from oodil.reporting.document import render_document

    _document_runs(tmp_path / "sweep", [3000, 3200, 2800], [1000, 1200, 900], seconds=600.0)
    for i, (f, o) in enumerate([(2000, 3300), (2100, 3500), (1900, 3400)]):
        run = tmp_path / "baselines" / f"hopper_seed{i}"
        _write_run(run / "metrics", _evaluate([10, 10, 250, 250], {"fmdp": [f], "oracle": [o]}),
                   {"fmdp": 0.7, "oracle": 1.0})
        (run / "run.json").write_text(json.dumps({"seconds": 1800.0}))
    text = render_document(f"<!-- oodil report {tmp_path / 'sweep'} {tmp_path / 'baselines'} "
                           "-->\n<!-- end oodil report -->\n", tmp_path / "docs", ROLES)
    assert "(`ours`, `naive_gail` in one run): median 10 min (10–10) over 3 runs" in text
    assert "(`fmdp`, `oracle` in one run): median 30 min (30–30) over 3 runs" in text
    assert "| `fmdp` | 3 |" in text and "| `oracle` | 3 |" in text
    summary = render_document(f"<!-- oodil summary {tmp_path / 'sweep'} "
                              f"{tmp_path / 'baselines'} -->\n<!-- end oodil report -->\n",
                              tmp_path / "docs", ROLES)
    rows = [line for line in summary.splitlines() if line.startswith("| hopper")]
    assert len(rows) == 1 and "3400 [3300, 3500]" in rows[0]  # oracle beside ours, one row


def test_a_summary_line_without_the_proposed_method_counts_replicates_not_folders(tmp_path):
    """Split runs (one method per folder): n is the number of runs of a role, not of folders."""
    from oodil.reporting.document import render_document

    for i, (g, o) in enumerate([(1000, 3300), (1200, 3500), (900, 3400)]):
        for method, value in (("naive_gail", g), ("oracle", o)):
            _write_run(tmp_path / "split" / f"hopper_{method}_seed{i}" / "metrics",
                       _evaluate([10, 10, 250, 250], {method: [value]}), {method: 0.5})
    summary = render_document(f"<!-- oodil summary {tmp_path / 'split'} -->\n"
                              "<!-- end oodil report -->\n", tmp_path / "docs", ROLES)
    row = next(line for line in summary.splitlines() if line.startswith("| hopper"))
    assert row.startswith("| hopper 1:1:25:25 | 3 | return | – | 1033 [900, 1200] | 3400 [")


def test_mixed_results_are_called_within_noise():
    from oodil.reporting.document import verdict

    assert verdict(0.55, 0.9) == "better, beyond noise"
    assert verdict(0.1, 0.45) == "worse, beyond noise"
    assert verdict(0.3, 0.8) == "within noise"
    assert verdict(1.0, 1.0, n=1).startswith("no verdict, n = 1")  # one run each: no spread
    assert verdict(0.75, 1.0, n=2) == "no verdict, n = 2 (fewer than 3 runs a side)"


def test_the_committed_results_page_is_what_its_summaries_give(monkeypatch):
    """docs/results.md and the README's summary, byte for byte, from results/sweeps/."""
    from pathlib import Path

    monkeypatch.chdir(Path(__file__).resolve().parents[1])
    assert main(["report", "--document", "docs/results.md", "README.md", "--check"]) == 0


def test_the_verdict_of_one_run_names_each_role_and_says_it_is_one_replicate(tmp_path, capsys):
    evaluate = {"scenario": "driving", "composition": {"a": 5, "b": 1, "c": 2},
                "methods": {m: {"return_mean": r, "success_rate": s} for m, r, s in (
                    ("naive_gail", 10.0, 0.36), ("oracle", 50.0, 0.8), ("ours", 30.0, 0.52))}}
    _write_run(tmp_path / "metrics", evaluate, {})
    assert main(["verdict", "--metrics", str(tmp_path / "metrics")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "verdict: one run of driving (composition 5:1:2), success on the target:"
    assert out[1:4] == ["  ours 0.52", "  naive_gail 0.36 (plain GAIL on every demonstration)",
                        "  oracle 0.80 (weights = the true labels: the best any weighting "
                        "gives)"]
    assert "ours is 0.16 above naive_gail in this run." in out[4]
    assert "one replicate" in out[5] and "docs/results.md" in out[5]
    assert main(["verdict", "--metrics", str(tmp_path / "none")]) == 2


def test_the_verdict_finds_the_replicates_of_its_own_settings_only(tmp_path, capsys):
    """Sweep runs whose params.yaml equal the run's but for the seed are its replicates; a run
    of another budget, or without one of the run's methods, is not."""
    import yaml

    params = {"seed": 0, "methods": ["ours", "naive_gail"], "n_workers": "auto",
              "transfer": {"steps": 300000}, "imitate": {"steps": 393216, "seeds": [0]}}
    ours = {"seed": 0, "methods": {"ours": 0.5, "naive_gail": 0.4}}

    def write(folder, seed, ours_success, changes=None, methods=("ours", "naive_gail")):
        run = {**params, "seed": seed, "methods": list(methods), "n_workers": 1,
               "imitate": {"steps": 393216, "seeds": [seed]}, **(changes or {})}
        evaluate = {"scenario": "driving", "composition": {"a": 5, "b": 1},
                    "methods": {m: {"return_mean": 0.0,
                                    "success_rate": ours_success if m == "ours" else 0.2}
                                for m in methods}}
        _write_run(folder / "metrics", evaluate, {})
        (folder / "params.yaml").write_text(yaml.safe_dump(run))

    for seed, success in ((301, 0.9), (302, 0.8), (303, 0.7)):
        write(tmp_path / "sweeps" / "quick" / f"run{seed}", seed, success)
    write(tmp_path / "sweeps" / "full" / "run201", 201, 0.0, {"transfer": {"steps": 600000}})
    write(tmp_path / "sweeps" / "alone" / "run1", 1, 0.0, methods=("ours",))
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(params))
    evaluate = {"scenario": "driving", "composition": {"a": 5, "b": 1},
                "methods": {m: {"return_mean": 0.0, "success_rate": s}
                            for m, s in ours["methods"].items()}}
    _write_run(tmp_path / "metrics", evaluate, {})
    assert main(["verdict", "--metrics", str(tmp_path / "metrics"), "--params",
                 str(tmp_path / "params.yaml"), "--sweeps", str(tmp_path / "sweeps")]) == 0
    out = capsys.readouterr().out.splitlines()
    replicated = [line for line in out if "These settings replicated" in line]
    assert replicated == [f"  These settings replicated ({tmp_path / 'sweeps' / 'quick'}, n = 3, "
                          f"IQM [95 % CI]): ours 0.80 [0.70, 0.90], naive_gail 0.20 [0.20, "
                          f"0.20]."]
    assert out[-1].startswith("  P(ours > naive_gail) = 1.00 [1.00, 1.00]: better, beyond noise")


def test_runs_of_one_composition_at_two_final_budgets_are_never_one_row(tmp_path, capsys):
    """A row is one budget: runs of the same composition at 1M and 3M final steps would
    otherwise be averaged into one IQM (a report refuses them, the summary splits them)."""
    runs = tmp_path / "runs"
    for i, steps in enumerate([1_000_000, 3_000_000]):
        evaluate = _evaluate([10, 10, 250, 250], {"ours": [1000.0]})
        evaluate["methods"]["ours"]["env_steps_imitate_per_seed"] = steps
        _write_run(runs / f"r{i}", evaluate, {"ours": 0.9})
    with pytest.raises(ValueError, match=r"different final budgets \(1,000,000, 3,000,000"):
        table_rows(runs_from_paths([runs]), ROLES, reps=100)
    assert main(["report", str(runs), "-o", str(tmp_path / "report")]) == 2
    assert "report them apart" in capsys.readouterr().err
    from oodil.reporting.document import render_document

    summary = render_document(f"<!-- oodil summary {runs} -->\n<!-- end oodil report -->\n",
                              tmp_path / "docs", ROLES)  # the summary: a line per budget
    rows = [line.split(" | ")[:2] for line in summary.splitlines() if line.startswith("| hop")]
    assert rows == [["| hopper 1:1:25:25 (1M final)", "1"], ["| hopper 1:1:25:25 (3M final)", "1"]]


def test_a_score_is_rounded_once_so_the_section_and_the_summary_print_the_same_figure():
    """IQM 1277.48 prints as 1277 in a section's table and in the summary (rounding it to
    1277.5 first gave 1278); report.csv keeps one decimal."""
    import numpy as np

    from oodil.reporting.document import iqm_text
    from oodil.reporting.tables import csv_row, score_cells, score_texts

    scores = np.array([[728.44], [1868.38], [1235.63]])
    row = score_cells("return", scores, None, reps=200)
    assert score_texts(row, "return")[0].split(" [")[0] == "1277"
    assert iqm_text(scores, "return", reps=200).split(" [")[0] == "1277"
    assert csv_row(row)["return_iqm"] == 1277.5
