"""DVC stage `check`: every setting of params.yaml checked before any other stage runs.

Every stage depends on its output, so a bad setting (`dvc exp run -S cluster.n_clusters=0`)
stops `dvc repro` here, before DVC removes another stage's outputs. The output is the same
file whatever the settings, so a passing check reruns nothing after it.
"""

from oodil.config.settings import load_params
from oodil.runtime import paths
from oodil.runtime.stage import run_stage
from oodil.weighting.registry import check_params


def main() -> None:
    check_params(load_params())
    paths.CHECKED.parent.mkdir(parents=True, exist_ok=True)
    paths.CHECKED.write_text("params.yaml passed the settings check\n")
    print("check: every setting is valid")


if __name__ == "__main__":
    run_stage(main)
