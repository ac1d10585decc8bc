"""DVC stage `demos`: generate the scenario's demonstration pool, or import the user's file."""

import json

from tqdm import tqdm

from oodil import scenarios
from oodil.config.settings import Settings, load_settings
from oodil.data import write_demos, write_json
from oodil.runtime import paths
from oodil.runtime.stage import run_stage


def expert_report(settings: Settings, info: dict) -> dict:
    """Every source's demonstrator on its own dynamics (experts stage), with the returns of the
    demonstrations actually kept (MuJoCo); none when the pool is the user's file."""
    if settings.demos.path:
        return {"scenario": settings.scenario, "experts": {}, "demos_path": settings.demos.path}
    report = {}
    for name in scenarios.source_names(settings.params):
        path = paths.EXPERTS / name / "expert.json"
        if not path.exists():
            raise FileNotFoundError(f"no {path}: run `dvc repro experts@{name}` first")
        expert = json.loads(path.read_text())
        entry = {"kind": expert["kind"], **expert["evaluation"]}
        demo_return = info.get("sources", {}).get(name, {}).get("demo_return")
        if demo_return is not None:
            entry["demonstrations"] = demo_return
        report[name] = entry
    return {"scenario": settings.scenario, "experts": report}


def main() -> None:
    settings = load_settings()
    params = settings.params
    steps = 0 if settings.demos.path else scenarios.total_steps(params)
    with tqdm(total=steps, unit="step", desc="demos", mininterval=1.0,
              disable=steps == 0) as bar:
        demos, info = scenarios.make_demos(params, on_steps=bar.update)
    experts = expert_report(settings, info)
    scenarios.build(params).plot_demos(demos, paths.PLOTS / "demos.png")
    write_demos(paths.DEMOS, demos)
    write_json(paths.SOURCES, info)
    write_json(paths.METRICS / "experts.json", experts)
    print(f"demos: {info['trajectories']} trajectories, {info['steps']} steps "
          f"-> {paths.DEMOS}")
    for name, e in experts["experts"].items():
        print(f"demos: expert {name}: return {e['return_mean']:.1f} ± {e['return_std']:.1f} "
              f"on its own dynamics")


if __name__ == "__main__":
    run_stage(main)
