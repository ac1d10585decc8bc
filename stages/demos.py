"""DVC stage `demos`: generate the scenario's demonstration pool, or import the user's file."""

import json
from pathlib import Path

from tqdm import tqdm

from oodil import scenarios
from oodil.data import write_demos, write_json
from oodil.params import load_params
from oodil.stage import run_stage

OUT = Path("data/demos")


def expert_report(params: dict, info: dict) -> dict:
    """Every source's demonstrator on its own dynamics (experts stage), with the returns of the
    demonstrations actually kept (MuJoCo)."""
    report = {}
    for name in scenarios.source_names(params):
        path = scenarios.EXPERTS_DIR / name / "expert.json"
        if not path.exists():
            raise FileNotFoundError(f"no {path}: run `dvc repro experts@{name}` first")
        expert = json.loads(path.read_text())
        entry = {"kind": expert["kind"], **expert["evaluation"]}
        demo_return = info.get("sources", {}).get(name, {}).get("demo_return")
        if demo_return is not None:
            entry["demonstrations"] = demo_return
        report[name] = entry
    return {"scenario": params["scenario"], "experts": report}


def main() -> None:
    params = load_params()
    steps = 0 if params["demos"].get("path") else scenarios.total_steps(params)
    with tqdm(total=steps, unit="step", desc="demos", mininterval=1.0,
              disable=steps == 0) as bar:
        demos, info = scenarios.make_demos(params, on_steps=bar.update)
    experts = expert_report(params, info)
    write_demos(OUT / "demos.parquet", demos)
    write_json(OUT / "sources.json", info)
    write_json("data/metrics/experts.json", experts)
    scenarios.build(params).plot_demos(demos, Path("data/plots/demos.png"))
    print(f"demos: {info['trajectories']} trajectories, {info['steps']} steps "
          f"-> {OUT / 'demos.parquet'}")
    for name, e in experts["experts"].items():
        print(f"demos: expert {name}: return {e['return_mean']:.1f} ± {e['return_std']:.1f} "
              f"on its own dynamics")


if __name__ == "__main__":
    run_stage(main)
