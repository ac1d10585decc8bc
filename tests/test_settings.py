"""params.yaml as one checked `Settings`: unknown keys and bad values are refused by their dotted
names, by every stage, before it writes anything."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from oodil import scenarios
from oodil.config.compose import compose
from oodil.config.settings import ParamsError, Settings

REPO = Path(__file__).resolve().parents[1]
BLOCKS = ["demos", "experts", "cluster", "gail", "transfer", "baselines", "imitate", "evaluate",
          "finetune"]


CONFS = sorted(f.stem for f in (REPO / "conf" / "scenario").glob("*.yaml"))


@pytest.mark.parametrize("conf", CONFS)
def test_every_scenario_conf_gives_settings(conf):
    p = compose([f"scenario={conf}"])
    s = Settings.from_params(p)
    assert s.scenario in scenarios.REGISTRY and s.imitate.seeds == tuple(p["imitate"]["seeds"])
    assert s.transfer_gail.n_envs == (p["transfer"]["gail"] or {}).get("n_envs", s.gail.n_envs)


@pytest.mark.parametrize("block", BLOCKS)
def test_an_unknown_key_is_refused_with_its_dotted_name_and_the_allowed_keys(block):
    p = compose([])
    p[block] = {**p[block], "bogus": 1}
    with pytest.raises(ParamsError, match=rf"{block}\.bogus; {block} takes: \w+"):
        Settings.from_params(p)


def test_an_unknown_top_level_key_and_a_missing_block_are_refused():
    p = compose([])
    with pytest.raises(ParamsError, match=r"unknown setting.* trasnfer at the top"):
        Settings.from_params({**p, "trasnfer": {"steps": 5}})
    del p["imitate"]
    with pytest.raises(ParamsError, match="lacks the setting 'imitate'"):
        Settings.from_params(p)


@pytest.mark.parametrize("override, message", [
    ("transfer.steps=-5", "transfer.steps must be >= 1"),
    ("imitate.steps='1e6'", "imitate.steps must be int, got '1e6'"),
    ("imitate.steps=1.5", "imitate.steps must be int, got 1.5"),
    ("imitate.seeds=[]", "imitate.seeds lists no seed"),
    ("demos.fraction=2", r"demos.fraction must be in \(0, 1\]"),
    ("transfer.score=mean", "transfer.score must be one of transition, trajectory"),
    ("gail.learning_rate=fast", "gail.learning_rate must be float"),
    ("evaluate.episodes=0", "evaluate.episodes must be >= 1"),
    ("methods=[]", "lists no method"),
    ("methods=[ours,ours]", "names a method twice"),
    ("cluster.n_clusters=0", "cluster.n_clusters must be >= 1"),
    ("n_workers=0", "n_workers must be >= 1"),
])
def test_bad_values_are_refused_by_name(override, message):
    with pytest.raises(ValueError, match=message):
        Settings.from_params(compose([override]))


def _first_source(p: dict) -> str:
    return next(iter(p[p["scenario"]]["sources"]))


@pytest.mark.parametrize("conf, key, value, message", [
    ("hopper", "trajectories", 0, r"hopper\.trajectories\.gravity_15 is 0: a source needs at "
                                  r"least 1 \(remove it"),
    ("hopper", "trajectories", 2.5, r"hopper\.trajectories\.gravity_15 must be a whole number"),
    ("walker2d", "trajectories", "ten", r"walker2d\.trajectories\.\w+ must be a finite number"),
    ("hopper", "trajectories", float("inf"), r"hopper\.trajectories\.gravity_15 must be a finite"),
    ("driving", "steps", 0, r"driving\.sources\.\w+\.steps is 0: a source needs at least 1"),
    ("panda", "steps", -5, r"panda\.sources\.joint_1\.steps is -5: a source needs"),
])
def test_a_demonstration_amount_below_one_is_refused_not_rounded_up(conf, key, value, message):
    """0 trajectories of a source would otherwise be scaled and rounded up to 1, a pool the
    user did not ask for."""
    p = compose([f"scenario={conf}", "demos.fraction=1"])
    block, source = p[p["scenario"]], _first_source(p)
    if key == "trajectories":
        block["trajectories"][source] = value
    else:
        block["sources"][source]["steps"] = value
    with pytest.raises(ValueError, match=message):
        scenarios.build(p)


def test_a_small_amount_scaled_by_the_fraction_still_keeps_one_demonstration():
    p = compose(["scenario=hopper"])
    p["hopper"]["trajectories"] = {**p["hopper"]["trajectories"], "gravity_15": 1}
    counts = {s.name: s.demos for s in scenarios.build(p, fraction=0.04).sources}
    assert counts == {"gravity_15": 1, "gravity_9p8": 1, "gravity_2": 10, "gravity_1": 10}


def test_the_settings_check_refuses_a_method_the_registry_does_not_know():
    from oodil.weighting.registry import check_params

    with pytest.raises(ValueError, match=r"unknown methods \['bogus'\]; known: ours, "):
        check_params(compose(["methods=[ours,bogus]"]))
    assert check_params(compose(["methods=[ours,oracle]"])).methods == ("ours", "oracle")


def test_ints_are_taken_where_floats_are_asked_and_lists_become_tuples():
    s = Settings.from_params(compose(["gail.learning_rate=1", "gail.policy_hidden=[8,8]",
                                      "transfer.steps=2e5"]))
    assert s.gail.learning_rate == 1.0 and isinstance(s.gail.learning_rate, float)
    assert s.transfer.steps == 200_000 and isinstance(s.transfer.steps, int)
    assert s.gail.policy_hidden == (8, 8)


@pytest.mark.slow
def test_every_stage_refuses_an_unknown_key_before_writing(tmp_path):
    p = compose([])
    p["gail"]["bogus"] = 1
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(p))
    stages = {"experts.py": [p["source_names"][0]], "demos.py": [], "cluster.py": [],
              "transfer.py": [], "imitate.py": [], "evaluate.py": [], "finetune.py": []}
    for script, args in stages.items():
        run = subprocess.run([sys.executable, str(REPO / "stages" / script), *args],
                             cwd=tmp_path, capture_output=True, text=True, timeout=120)
        assert run.returncode == 2, (script, run.stderr)
        assert "gail.bogus" in run.stderr, (script, run.stderr)
        assert sorted(x.name for x in tmp_path.iterdir()) == ["params.yaml"], script


@pytest.mark.parametrize("conf", CONFS)
def test_an_unknown_key_in_the_scenario_block_is_refused_by_name(conf):
    p = compose([f"scenario={conf}"])
    name = p["scenario"]
    p[name] = {**p[name], "bogus": 1}
    with pytest.raises(ValueError, match=rf"unknown {name} settings: {name}\.bogus; {name} takes"):
        scenarios.build(p)


def test_conf_and_the_settings_objects_hold_the_same_defaults():
    """One set of defaults: every common setting of conf/config.yaml (resolved, before any
    scenario file) equals the default of the settings object that reads it, and every field
    of those objects is in conf/ (a user reads conf/; code that builds a settings object
    without params.yaml gets the same values)."""
    import dataclasses

    import yaml
    from omegaconf import OmegaConf

    from oodil.config import settings as s

    raw = yaml.safe_load((REPO / "conf" / "config.yaml").read_text())
    raw.pop("defaults")
    conf = OmegaConf.to_container(OmegaConf.create(raw), resolve=True)
    blocks = {"demos": s.DemosSettings, "experts": s.ExpertConfig, "cluster": s.ClusterConfig,
              "gail": s.GAILConfig, "transfer": s.TransferSettings, "baselines": s.BaselineConfig,
              "imitate": s.ImitateSettings, "evaluate": s.EvaluateSettings,
              "finetune": s.FinetuneSettings, "executor": s.Executor}
    differ = []
    for block, cls in blocks.items():
        for f in dataclasses.fields(cls):
            if (block, f.name) in (("executor", "n_workers"), ("executor", "share_cores")):
                continue  # both from the top-level n_workers (auto = the cores, shared)
            default = cls().__getattribute__(f.name)
            default = list(default) if isinstance(default, tuple) else default
            value = conf[block].get(f.name, "<missing from conf>")
            if value != default:
                differ.append(f"{block}.{f.name}: conf {value!r}, {cls.__name__} {default!r}")
        assert set(conf[block]) <= {f.name for f in dataclasses.fields(cls)}, block
    assert not differ, differ
