"""DVC stage `demos`: generate the scenario's demonstration pool, or import the user's file."""

from pathlib import Path

from tqdm import tqdm

from oodil import scenarios
from oodil.data import write_demos, write_json
from oodil.params import load_params, run_stage
from oodil.plots import plot_driving_demos

OUT = Path("data/demos")


def main() -> None:
    params = load_params()
    steps = 0 if params["demos"].get("path") else scenarios.total_steps(params)
    with tqdm(total=steps, unit="step", desc="demos", mininterval=1.0,
              disable=steps == 0) as bar:
        demos, info = scenarios.make_demos(params, on_steps=bar.update)
    write_demos(OUT / "demos.parquet", demos)
    write_json(OUT / "sources.json", info)
    if params["scenario"] == "driving":
        target = scenarios.build(params).target
        plot_driving_demos(demos, target, Path("data/plots/demos.png"))
    print(f"demos: {info['trajectories']} trajectories, {info['steps']} steps "
          f"-> {OUT / 'demos.parquet'}")


if __name__ == "__main__":
    run_stage(main)
