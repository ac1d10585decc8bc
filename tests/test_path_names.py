"""Names that become paths stay one plain component (oodil/data/names.py): a source name in
settings, a weighting method's or an imitator's name, a Minari dataset id; names read from
data never become paths; nothing is removed that the run did not make."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from conftest import make_table

from oodil.cli import main
from oodil.config.compose import compose
from oodil.config.settings import BaselineConfig, GAILConfig
from oodil.data.demos import validate_table
from oodil.data.minari_datasets import write_minari
from oodil.data.names import UnsafeNameError, check_path_name
from oodil.imitators import IMITATORS, Algorithm, register
from oodil.scenarios import build, target_env
from oodil.scenarios.figures import plot_source_returns
from oodil.weighting.methods.fmdp import fmdp_jobs, state_scale
from oodil.weighting.registry import WEIGHT_METHODS
from oodil.weighting.registry import register as register_method

UNSAFE = ["..", ".", "", ".hidden", "a/b", "../x", "a\\b", "a\x00b", "é", "a b", "x" * 101]


@pytest.mark.parametrize("name", UNSAFE)
def test_a_name_that_is_not_one_plain_path_component_is_refused(name):
    with pytest.raises(UnsafeNameError, match="becomes a folder name"):
        check_path_name(name, "source name")


@pytest.mark.parametrize("name", ["gravity_9p8", "obstacles_1p5_2_speed_1", "g-10.5", "A"])
def test_the_names_the_scenarios_use_pass(name):
    assert check_path_name(name, "source name") == name


def test_a_source_name_in_settings_that_leaves_its_folder_is_refused_before_writing(
        tmp_path, capsys):
    out = tmp_path / "params.yaml"
    victim = "../../victim"
    code = main(["params", "scenario=pendulum",
                 f"+gym.sources={{{victim}: {{kwargs: {{g: 3.0}}, transferable: false}}}}",
                 f"+gym.trajectories={{{victim}: 1}}", "-o", str(out)])
    assert code == 2 and not out.exists()
    assert "'../../victim' becomes a folder name" in capsys.readouterr().err
    params = compose(["scenario=pendulum"])
    params["gym"]["sources"]["a/b"] = params["gym"]["sources"].pop("g_2")
    params["gym"]["trajectories"]["a/b"] = params["gym"]["trajectories"].pop("g_2")
    with pytest.raises(UnsafeNameError):
        build(params)


def test_a_registered_name_must_be_a_path_name():
    """Weights files and saved models are named after the method and the imitator."""
    ppo = IMITATORS["ppo_gail"]
    with pytest.raises(UnsafeNameError):
        register(Algorithm("../ppo", ppo.build, ppo.sb3_class))
    assert "../ppo" not in IMITATORS
    ours = WEIGHT_METHODS["ours"]

    class Renamed:
        name, needs, role = "x/../y", (), None

        def __getattr__(self, attr):
            return getattr(ours, attr)

    with pytest.raises(UnsafeNameError):
        register_method(Renamed())
    assert "x/../y" not in WEIGHT_METHODS


def test_fmdp_folders_are_numbered_whatever_the_source_names_say(tmp_path):
    lengths = (6, 6, 6)
    names = ["x/../../elsewhere", "..", "x/../../elsewhere"]
    problems, demos = validate_table(make_table(
        lengths=lengths, source=pa.array(np.repeat(names, lengths))))
    assert not problems
    params = compose(["scenario=pendulum"])
    jobs = fmdp_jobs("fmdp_oracle", demos, demos.source.astype(str), state_scale(demos),
                     target_env(params), GAILConfig(), BaselineConfig(), 0, tmp_path / "fmdp")
    assert [Path(j.out_dir).name for j in jobs] == ["group_0", "group_1"]
    assert [j.group for j in jobs] == ["x/../../elsewhere", ".."]
    assert all(Path(j.out_dir).parent == tmp_path / "fmdp" for j in jobs)


def test_a_minari_id_that_climbs_out_is_refused_and_a_folder_it_did_not_make_survives(
        tmp_path, monkeypatch):
    store = tmp_path / "store"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(store))
    problems, demos = validate_table(make_table())
    assert not problems
    outside = tmp_path / "x-v0"
    outside.mkdir()
    (outside / "keep.txt").write_text("mine")
    with pytest.raises(UnsafeNameError, match="dataset id"):
        write_minari(demos, "../x-v0")
    unlisted = store / "lab" / "mine-v0"  # a folder minari does not list as a dataset
    unlisted.mkdir(parents=True)
    (unlisted / "keep.txt").write_text("mine")
    with pytest.raises(ValueError, match="exists already"):
        write_minari(demos, "lab/mine-v0")
    assert (outside / "keep.txt").read_text() == "mine"
    assert (unlisted / "keep.txt").read_text() == "mine"


def test_a_source_name_full_of_mathtext_is_drawn_as_written(tmp_path):
    lengths = (5, 5)
    problems, demos = validate_table(make_table(
        lengths=lengths, source=pa.array(np.repeat(["a$\\frac{$b", "x$^_$"], lengths)),
        reward=pa.array(np.ones(10, np.float32))))
    assert not problems
    plot_source_returns(demos, tmp_path / "demos.png")
    assert (tmp_path / "demos.png").stat().st_size > 0


def test_a_sweep_never_empties_a_scratch_folder_it_did_not_make(tmp_path):
    from oodil.cli.sweep import RunFailed, SweepRun, resume_or_start, scratch_folder

    run = SweepRun("driving_a_seed0", {"seed": 0}, str(tmp_path / "sweep" / "driving_a_seed0"))
    work = scratch_folder(run)
    work.mkdir(parents=True)
    (work / "thesis.tex").write_text("mine")
    with pytest.raises(RunFailed, match="no sweep made it"):
        resume_or_start(run, work, {"params": "seed: 0\n"})
    assert [p.name for p in work.iterdir()] == ["thesis.tex"]
    (work / "owner").write_text("elsewhere 1\n")  # a sweep's, stamped otherwise: started anew
    assert resume_or_start(run, work, {"params": "seed: 0\n"}) == {}
    assert not (work / "thesis.tex").exists() and (work / "params.yaml").is_file()
