"""Scenario switching: conf/ composes params.yaml for every scenario, as `dvc exp run -S` does."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import REPO

from oodil import scenarios
from oodil.config.compose import compose, dump

OODIL = str(Path(sys.executable).with_name("oodil"))


def test_committed_params_yaml_is_the_default_composition():
    assert (REPO / "params.yaml").read_text() == dump(compose([])), \
        "params.yaml is stale: run `oodil params` after editing conf/"


CONFS = sorted(f.stem for f in (REPO / "conf" / "scenario").glob("*.yaml"))


def test_every_registered_scenario_has_a_conf_file():
    assert {compose([f"scenario={c}"])["scenario"] for c in CONFS} == set(scenarios.REGISTRY)


@pytest.mark.parametrize("conf", CONFS)
def test_every_scenario_composes_with_its_sources_named(conf):
    p = compose([f"scenario={conf}"])
    name = p["scenario"]
    assert name in scenarios.REGISTRY
    assert p["source_names"] == scenarios.source_names(p) == list(p[name]["sources"])
    assert not any("." in n for n in p["source_names"])  # DVC params keys: '.' is a level
    built = scenarios.build(p)
    assert built.name == name
    assert list(scenarios.composition(p)) == p["source_names"]
    assert built.total_steps() > 0
    env = scenarios.target_env(p)
    assert env.max_episode_steps == p[name]["max_episode_steps"]
    assert scenarios.target_env(p, max_episode_steps=7).max_episode_steps == 7
    assert scenarios.obs_dim(p) == env.make(1).single_observation_space.shape[0]


def test_paper_settings_of_the_mujoco_scenarios():
    hopper = compose(["scenario=hopper"])
    counts = hopper["hopper"]["trajectories"]
    assert counts == {"gravity_15": 10, "gravity_9p8": 10, "gravity_2": 250, "gravity_1": 250}
    assert hopper["cluster"]["n_clusters"] == 5 and hopper["cluster"]["sub_length"] == 20
    assert hopper["transfer"]["steps"] == 1_000_000 and hopper["imitate"]["steps"] == 3_000_000
    # transferable = the two sources nearest the target's dynamics
    for name, expected in (("hopper", {"gravity_15", "gravity_9p8"}),
                           ("walker2d", {"foot_friction_24p8", "foot_friction_9p9"}),
                           ("halfcheetah", {"leg_force_1_0p9", "leg_force_0p9_1"})):
        built = scenarios.build(compose([f"scenario={name}"]))
        assert {s.name for s in built.sources if s.transferable} == expected


def test_command_line_overrides_win_over_the_scenario_file():
    p = compose(["scenario=hopper", "transfer.steps=5", "hopper.include_x=true"])
    assert p["transfer"]["steps"] == 5
    assert scenarios.obs_dim(p) == 12


@pytest.mark.slow
def test_oodil_params_writes_a_composition_and_refuses_bad_overrides(tmp_path):
    out = tmp_path / "params.yaml"
    run = subprocess.run([OODIL, "params", "--conf", str(REPO / "conf"), "-o", str(out),
                          "scenario=walker2d"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert yaml.safe_load(out.read_text())["scenario"] == "walker2d"
    bad = subprocess.run([OODIL, "params", "--conf", str(REPO / "conf"), "-o", str(out),
                          "scenario=pong"], capture_output=True, text=True)
    assert bad.returncode == 2 and "cannot compose" in bad.stderr
    assert yaml.safe_load(out.read_text())["scenario"] == "walker2d"  # left as it was


@pytest.mark.parametrize("override, named", [
    ("transfer.steps=-5", "transfer.steps"), ("+transfer.stpes=100", "transfer.stpes"),
    ("cluster.sub_length=1", "cluster.sub_length"), ("cluster.n_clusters=0", "n_clusters"),
    ("methods=[bogus]", "bogus"), ("demos.fraction=2", "demos.fraction"),
    ("n_workers=0", "n_workers"), ("+driving.bogus=1", "driving.bogus")])
def test_oodil_params_refuses_a_bad_setting_and_keeps_params_yaml(tmp_path, capsys, override,
                                                                 named):
    from oodil.cli import main

    out = tmp_path / "params.yaml"
    out.write_text("kept: true\n")
    assert main(["params", "--conf", str(REPO / "conf"), "-o", str(out), override]) == 2
    assert named in capsys.readouterr().err
    assert out.read_text() == "kept: true\n"


def test_oodil_params_waits_for_no_dvc_command_it_refuses_under_a_running_one(tmp_path,
                                                                             monkeypatch):
    from oodil.cli import main

    (tmp_path / ".dvc" / "tmp").mkdir(parents=True)
    monkeypatch.chdir(tmp_path)
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from dvc.lock import Lock; lock = Lock('.dvc/tmp/lock'); "
        "lock.lock(); print('held', flush=True); time.sleep(60)")],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        assert main(["params", "--conf", str(REPO / "conf")]) == 2
        assert not (tmp_path / "params.yaml").exists()
    finally:
        holder.kill()
        holder.wait()
    assert main(["params", "--conf", str(REPO / "conf")]) == 0  # the lock is free again
    assert (tmp_path / "params.yaml").exists()


def test_transfer_gail_overrides_the_gail_block_for_the_per_cluster_gails_only():
    from oodil.config.settings import GAILConfig, ParamsError

    p = compose(["transfer.gail.n_envs=7", "gail.gamma=0.9"])
    transfer, final = GAILConfig.for_transfer(p), GAILConfig.from_params(p["gail"])
    assert (transfer.n_envs, transfer.gamma) == (7, 0.9)  # the rest comes from gail
    assert final.n_envs == p["gail"]["n_envs"] != 7 and final.gamma == 0.9
    p["transfer"]["gail"] = {"n_env": 3}
    with pytest.raises(ParamsError, match=r"unknown transfer\.gail settings: transfer\.gail"
                                          r"\.n_env;"):
        GAILConfig.for_transfer(p)
    p["transfer"]["gail"] = [1]
    with pytest.raises(ParamsError, match=r"'transfer\.gail' must be a mapping"):
        GAILConfig.for_transfer(p)
