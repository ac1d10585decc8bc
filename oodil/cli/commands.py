"""The `oodil` command: check and inspect the pipeline's files from a shell."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from oodil.data.demos import demo_summary, validate_file
from oodil.data.limits import read_yaml_file
from oodil.reporting.tables import format_table
from oodil.reporting.text import escaped


def _validate(args: argparse.Namespace) -> int:
    problems, demos = validate_file(args.path, obs_dim=args.obs_dim, min_length=args.min_length)
    if problems:
        for p in problems:
            print(f"INVALID {args.path}: {p}")
        return 1
    assert demos is not None
    print(f"OK {args.path}: {demos.n_trajectories} trajectories, {demos.obs.shape[0]} states, "
          f"{demos.n_transitions} transitions, obs_dim {demos.obs_dim}")
    return 0


def _import_minari(args: argparse.Namespace) -> int:
    from oodil.data import write_demos
    from oodil.data.minari_datasets import read_minari

    demos = read_minari(args.dataset, source=args.source, min_length=args.min_length)
    write_demos(args.output, demos)
    flags = "with" if demos.transferable is not None else "without"
    print(f"imported {demos.n_trajectories} trajectories ({demos.n_transitions} transitions, "
          f"obs_dim {demos.obs_dim}, sources "
          f"{', '.join(escaped(s) for s in dict.fromkeys(demos.source))}, "
          f"{flags} transferable) -> {args.output}")
    return 0


def _export_minari(args: argparse.Namespace) -> int:
    from oodil.data import read_demos
    from oodil.data.minari_datasets import write_minari

    demos = read_demos(args.path)
    where = write_minari(demos, args.dataset_id, description=args.description)
    print(f"exported {demos.n_trajectories} trajectories of {args.path} as Minari dataset "
          f"{args.dataset_id} -> {where}")
    return 0


def _inspect_demos(args: argparse.Namespace) -> int:
    problems, demos = validate_file(args.path)
    if problems:
        for p in problems:
            print(f"INVALID {args.path}: {p}", file=sys.stderr)
        return 1
    assert demos is not None
    print(format_table(demo_summary(demos)))
    return 0


def _inspect_clusters(args: argparse.Namespace) -> int:
    from oodil.clustering.report import cluster_source_table
    from oodil.data.assignments import read_assignments

    a = read_assignments(args.path)
    print(format_table(cluster_source_table(a.cluster, a.source)))
    if a.far.any():
        print(f"{int(a.far.sum())} trajectories lie far from every centre (column 'far')")
    return 0


def _inspect_weights(args: argparse.Namespace) -> int:
    import numpy as np

    from oodil.data.weights import read_weights

    w = read_weights(args.path)
    view = w.trajectory_view().to_pydict()
    traj_w = np.asarray(view["mean_weight"], dtype=float)
    rows = []
    if "source" in view:
        src = np.asarray(view["source"], dtype=object)
        for name in dict.fromkeys(src.tolist()):
            m = src == name
            rows.append({"source": name, "trajectories": int(m.sum()),
                         "mean_weight": float(traj_w[m].mean()),
                         "share_of_sampling": float((w.weight[w.source == name]).sum()
                                                    / w.weight.sum())})
        print(format_table(rows))
        print()
    cl = np.asarray(view["cluster"])
    print(format_table([{"cluster": int(k), "trajectories": int((cl == k).sum()),
                         "mean_weight": float(traj_w[cl == k].mean())} for k in np.unique(cl)]))
    return 0


def _params(args: argparse.Namespace) -> int:
    from oodil.config.compose import compose, dump
    from oodil.config.settings import dvc_lock
    from oodil.data.atomic import atomic_path
    from oodil.weighting.registry import check_params

    params = compose(args.overrides, conf_dir=args.conf, allow_env=args.allow_env)
    check_params(params)  # a bad setting is refused here, before DVC removes any output
    text = dump(params)
    if args.output == "-":
        print(text, end="")
        return 0
    with dvc_lock(), atomic_path(args.output) as tmp:
        tmp.write_text(text)
    print(f"wrote {args.output} ({' '.join(args.overrides) or 'defaults'})")
    return 0


def _score(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    from oodil.data import read_demos
    from oodil.reporting.statistics import roc_auc
    from oodil.weighting.scoring import Scorer

    settings = None
    if args.adapt:  # checked before anything is trained or written
        from oodil.config.settings import load_settings

        settings = load_settings(args.params)
    scorer = Scorer.load(args.models, args.method)
    demos = read_demos(args.path, obs_dim=scorer.obs_dim)
    if args.pool:
        if not Path(args.pool).exists():
            raise FileNotFoundError(f"--pool {args.pool}: no such file (the pool the pipeline "
                                    f"was trained on, for the novelty score; --pool '' skips "
                                    f"it)")
        from oodil.weighting.novelty import NoveltyModel

        scorer.novelty = NoveltyModel.fit(read_demos(args.pool, obs_dim=scorer.obs_dim))
    start = time.perf_counter()
    scored = scorer.score(demos)
    seconds = time.perf_counter() - start
    known = demos.transferable is not None and 0 < demos.transferable.mean() < 1

    def auc() -> str:
        return f"{roc_auc(scored.trajectory_weights, demos.transferable):.3f}" if known else "-"

    print(format_table(scored.source_summary(demos)))
    print(f"scored {demos.n_trajectories} trajectories ({demos.n_transitions} transitions) in "
          f"{seconds:.2f} s; {int(scored.far.sum())} far (novel transitions or far from "
          f"every centre); ROC-AUC of trajectory weights vs transferable: {auc()}")
    if settings is not None:
        from oodil.scenarios import target_env
        from oodil.weighting.adaptation import adapt
        from oodil.weighting.method import WeightSettings

        out_dir = Path(args.output).with_name(Path(args.output).stem + "_adapted")
        scored, info = adapt(scorer, demos, scored, target_env(settings.params),
                             WeightSettings.from_settings(settings), out_dir, settings.executor,
                             args.new_clusters)
        print(f"adapted: the {info.flagged} far trajectories in new clusters "
              f"{info.new_clusters}, {info.env_steps} env steps ({info.seconds:.0f} s of GAIL, "
              f"models in {out_dir}); ROC-AUC after adapting: {auc()}")
    traj_out = scored.write(args.output)
    print(f"-> {args.output}, {traj_out}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from pathlib import Path

    from oodil.reporting.tables import (
        Comparison,
        runs_from_dvc_exps,
        runs_from_paths,
        table_rows,
        to_markdown,
        write_report,
    )
    from oodil.weighting.registry import comparison

    roles = Comparison(**comparison())

    if args.document:
        from oodil.reporting.document import rebuild

        if args.paths or args.dvc_exps:
            raise ValueError("--document takes its run folders from the document's blocks; "
                             "drop the paths and --dvc-exps")
        stale = []
        for document in args.document:
            unchanged = rebuild(document, roles, check=args.check)
            if args.check and not unchanged:
                stale.append(document)
            print(f"{document}: " + ("up to date" if unchanged else
                                     "out of date" if args.check else "rebuilt"))
        if stale:
            print(f"error: {', '.join(stale)} differ from what their blocks' run summaries "
                  f"give; run oodil report --document {' '.join(stale)}", file=sys.stderr)
            return 1
        return 0
    if args.check:
        raise ValueError("--check goes with --document")
    runs = runs_from_dvc_exps(args.repo) if args.dvc_exps else []
    if args.paths or not args.dvc_exps:
        runs += runs_from_paths(args.paths or ["data/metrics"])
    if not runs:
        raise FileNotFoundError("no runs with an evaluate.json were found")
    rows = table_rows(runs, roles)
    paths = write_report(rows, Path(args.output), roles.proposed)
    print(to_markdown(rows, roles.proposed), end="")
    print(f"{len(runs)} runs -> {', '.join(map(str, paths))}")
    return 0


def _verdict(args: argparse.Namespace) -> int:
    from pathlib import Path

    from oodil.reporting.document import one_run_verdict
    from oodil.reporting.replicates import replicate_folders
    from oodil.reporting.tables import Comparison, runs_from_paths
    from oodil.weighting.registry import comparison

    evaluate = Path(args.metrics) / "evaluate.json"
    if not evaluate.is_file():
        raise FileNotFoundError(f"no {evaluate}: run `dvc repro` first")
    (run,) = runs_from_paths([evaluate])
    replicates = {}
    params = Path(args.params)
    if args.sweeps and params.is_file():
        found = replicate_folders(read_yaml_file(params), Path(args.sweeps))
        replicates = {str(where): runs_from_paths(runs) for where, runs in found.items()}
    print("\n".join(one_run_verdict(run, Comparison(**comparison()), replicates)))
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from oodil.cli.sweep import Grid, sweep
    from oodil.config.settings import Executor, resolve_workers

    grid = Grid.load(args.grid)
    executor = Executor(kind=args.executor, n_workers=resolve_workers(args.workers),
                        address=args.address, cpus_per_job=args.cpus_per_job)
    _, failures = sweep(grid, args.output, executor, redo=args.redo)
    if failures:
        print(f"error: {len(failures)} run(s) failed ({', '.join(failures)}); see "
              f"{args.output}/failed.json and each run's logs/. Run the same command again to "
              f"redo only the unfinished runs.", file=sys.stderr)
        return 1
    print(f"sweep: all runs finished; tables: oodil report {args.output}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="oodil", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    v = sub.add_parser("validate", help="check a demonstrations Parquet file against the contract")
    v.add_argument("path")
    v.add_argument("--obs-dim", type=int, default=None, help="required observation size")
    v.add_argument("--min-length", type=int, default=2,
                   help="fewest states per trajectory (default 2: one transition)")
    v.set_defaults(func=_validate)

    p = sub.add_parser("params", help="compose params.yaml from conf/ (what `dvc exp run -S` "
                                      "does), for a plain `dvc repro`")
    p.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. scenario=hopper seed=1")
    p.add_argument("-o", "--output", default="params.yaml", help="file to write (- = stdout)")
    p.add_argument("--conf", default="conf", help="the Hydra config folder")
    p.add_argument("--allow-env", action="store_true",
                   help="let overrides read environment variables (${oc.env:NAME}); their "
                        "values are written into params.yaml")
    p.set_defaults(func=_params)

    sc = sub.add_parser("score", help="weigh new demonstrations with a trained pipeline's "
                                      "clusters and discriminators (no retraining)")
    sc.add_argument("path", help="a demonstrations Parquet file (traj_id, t, obs at least)")
    sc.add_argument("--models", default="data/models",
                    help="the pipeline's models folder (cluster/ and transfer/<method>/)")
    sc.add_argument("--method", default="ours", help="whose discriminators (default ours)")
    sc.add_argument("-o", "--output", default="weights.parquet",
                    help="per-transition weights; <name>_trajectories.parquet goes beside it")
    sc.add_argument("--pool", default="data/demos/demos.parquet",
                    help="the pool the pipeline trained on: the novelty score's reference "
                         "('' = none: far then means far from every centre only)")
    sc.add_argument("--adapt", action="store_true",
                    help="give the far trajectories new clusters and a GAIL each in the target "
                         "(transfer's settings from --params)")
    sc.add_argument("--new-clusters", type=int, default=2, help="--adapt: at most this many")
    sc.add_argument("--params", default="params.yaml", help="--adapt: the pipeline's params")
    sc.set_defaults(func=_score)

    imp = sub.add_parser("import", help="convert others' datasets to a demonstrations file")
    imp_what = imp.add_subparsers(dest="format", required=True)
    im = imp_what.add_parser("minari", help="a Minari dataset (flat Box observations)")
    im.add_argument("dataset", help="a dataset id in the local Minari store "
                                    "(MINARI_DATASETS_PATH) or a dataset folder")
    im.add_argument("-o", "--output", default="demos.parquet", help="the Parquet file to write")
    im.add_argument("--source", default=None, help="every trajectory's source (default: each "
                    "episode's own, as oodil export wrote it, else the dataset id)")
    im.add_argument("--min-length", type=int, default=2,
                    help="fewest states per trajectory (default 2: one transition)")
    im.set_defaults(func=_import_minari)

    exp = sub.add_parser("export", help="write a demonstrations file in others' formats")
    exp_what = exp.add_subparsers(dest="format", required=True)
    em = exp_what.add_parser("minari", help="a Minari dataset in the local store, with source "
                                            "and transferable per episode")
    em.add_argument("path", help="a demonstrations Parquet file")
    em.add_argument("--dataset-id", required=True, help="NAMESPACE/NAME-v0 (must be new)")
    em.add_argument("--description", default=None, help="the dataset's description")
    em.set_defaults(func=_export_minari)

    v = sub.add_parser("verdict", help="what the last run shows, in a few lines: each "
                                       "method's score and that one run is one replicate")
    v.add_argument("--metrics", default="data/metrics", help="the run's metrics folder")
    v.add_argument("--params", default="params.yaml", help="the run's settings: sweeps' runs "
                   "of the same settings (but the seed) are its replicates")
    v.add_argument("--sweeps", default="results/sweeps", help="where the committed sweeps "
                   "are ('' for none)")
    v.set_defaults(func=_verdict)

    r = sub.add_parser("report", help="tables of methods x compositions (mean ± std over "
                                      "seeds, ROC-AUC), beside the paper's Tables 2-4")
    r.add_argument("paths", nargs="*", help="folders holding evaluate.json (+ transfer.json) "
                                            "at any depth (default: data/metrics)")
    r.add_argument("--dvc-exps", action="store_true",
                   help="read the repository's DVC experiments (dvc exp show); name data/metrics "
                        "too to include the workspace's run")
    r.add_argument("--repo", default=".", help="the DVC repository for --dvc-exps")
    r.add_argument("-o", "--output", default="data/report",
                   help="folder for report.md, report.csv, report.png")
    r.add_argument("--document", nargs="+", default=None, metavar="FILE",
                   help="rebuild the '<!-- oodil report PATH -->' and '<!-- oodil summary "
                        "PATH ... -->' blocks of Markdown files (docs/results.md, README.md) "
                        "and their figures/ from the runs under each PATH")
    r.add_argument("--check", action="store_true",
                   help="with --document: exit 1 if rebuilding would change the file")
    r.set_defaults(func=_report)

    sw = sub.add_parser("sweep", help="run a grid (compositions x methods x seeds) as Ray jobs, "
                        "resumable; results in the layout oodil report reads")
    sw.add_argument("grid", help="a sweep YAML file (scenario, compositions, methods, seeds, "
                    "overrides; see the README)")
    sw.add_argument("-o", "--output", default="data/sweep", help="where runs land")
    sw.add_argument("--executor", choices=["ray", "local"], default="ray",
                    help="ray (default): Ray tasks; local: a process pool on this machine")
    sw.add_argument("--address", default=None,
                    help="a Ray cluster to join (auto, ray://head:10001); default: a local Ray")
    sw.add_argument("--workers", type=int, default=None,
                    help="runs at once on this machine (local Ray or pool; default: cores)")
    sw.add_argument("--cpus-per-job", type=float, default=1.0, help="CPUs each run reserves")
    sw.add_argument("--redo", action="store_true", help="run finished runs again too")
    sw.set_defaults(func=_sweep)

    inspect = sub.add_parser("inspect", help="print a summary table of a pipeline file")
    what = inspect.add_subparsers(dest="what", required=True)
    d = what.add_parser("demos", help="per source: trajectories, steps, share transferable")
    d.add_argument("path", nargs="?", default="data/demos/demos.parquet")
    d.set_defaults(func=_inspect_demos)
    c = what.add_parser("clusters", help="cluster x source count table")
    c.add_argument("path", nargs="?", default="data/clusters/assignments.parquet")
    c.set_defaults(func=_inspect_clusters)
    w = what.add_parser("weights", help="mean transferability by source and by cluster")
    w.add_argument("path", nargs="?", default="data/weights/ours.parquet")
    w.set_defaults(func=_inspect_weights)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from oodil.runtime.stage import run_reporting_errors

    return run_reporting_errors(lambda: args.func(args))

