"""Files from others, crafted as an attacker would: none runs code, none eats the machine.

Each case would leave a marker file or exhaust memory if its defence failed (the memory cases
run in a child whose address space is capped with ``resource.setrlimit`` a little above what
its imports took), and each refusal is one line naming the file or the setting, with nothing
written.
"""

from __future__ import annotations

import json
import pickle
import struct
import subprocess
import sys
import textwrap
import zlib
from collections import OrderedDict
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import REPO, make_table
from gymnasium.envs.registration import EnvSpec

from oodil.adversarial.discriminator import (
    TransitionDiscriminator,
    load_discriminator,
    save_discriminator,
)
from oodil.cli import main
from oodil.cli.sweep import Grid
from oodil.clustering import ClusterModel
from oodil.config.compose import compose
from oodil.config.settings import ClusterConfig, GAILConfig, ParamsError, load_params
from oodil.data import DataError, read_demos, write_demos
from oodil.data.demos import validate_table
from oodil.imitators.ppo_gail import PPOGAIL
from oodil.runtime.job_cache import JobCache
from oodil.runtime.model_files import ModelFileError, load_sb3, load_vecnormalize
from oodil.scenarios import target_env
from oodil.weighting.scoring import CLUSTER_STAGE_MODEL, Scorer, save_scorer_spec
from oodil.weighting.transfer import TransferJob, TransferResult

PPO_GAIL = PPOGAIL(GAILConfig())  # PPO-GAIL at the default settings


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err, err
    return err


# --- 1. Minari datasets: never an environment from the dataset's own spec ------------------

def test_a_minari_dataset_without_spaces_is_refused_not_built_from_its_env_spec(
        tmp_path, monkeypatch, capsys):
    from minari import create_dataset_from_buffers
    from test_minari import pendulum_episodes

    store = tmp_path / "store"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(store))
    with pytest.warns(UserWarning):
        create_dataset_from_buffers("lab/evil-v0", pendulum_episodes(2), env="Pendulum-v1",
                                    data_format="arrow")
    marker = tmp_path / "ran"
    meta_path = store / "lab" / "evil-v0" / "data" / "metadata.json"
    meta = json.loads(meta_path.read_text())
    del meta["observation_space"]  # minari would then gym.make the env_spec
    meta["env_spec"] = EnvSpec("Evil-v0", entry_point="os:system",
                               kwargs={"command": f"touch {marker}"}).to_json()
    meta_path.write_text(json.dumps(meta))
    out = tmp_path / "demos.parquet"
    for dataset in (str(store / "lab" / "evil-v0"), "lab/evil-v0"):  # by folder and by id
        assert main(["import", "minari", dataset, "-o", str(out)]) == 2
        err = one_line_error(capsys)
        assert "metadata.json" in err and "observation_space" in err and "env_spec" in err
    assert not marker.exists() and not out.exists()


# --- 2. SB3 zips: only plain numbers, the spaces and the policy reach SB3 -------------------

def sb3_zip(tmp_path: Path, edit=None, extra: dict[str, bytes] | None = None) -> Path:
    import gymnasium
    from stable_baselines3 import PPO

    path = tmp_path / "policy.zip"
    PPO("MlpPolicy", gymnasium.make("Pendulum-v1"), n_steps=64, device="cpu").save(path)
    import zipfile

    with zipfile.ZipFile(path) as zf:
        files = {n: zf.read(n) for n in zf.namelist()}
    data = json.loads(files["data"])
    if edit:
        edit(data)
    files["data"] = json.dumps(data).encode()
    files.update(extra or {})
    with zipfile.ZipFile(path, "w") as zf:
        for n, blob in files.items():
            zf.writestr(n, blob)
    return path


def test_a_plain_string_env_in_an_sb3_zip_is_dropped_not_imported(tmp_path, monkeypatch):
    from stable_baselines3 import PPO

    marker = tmp_path / "ran"
    (tmp_path / "evilmod.py").write_text(
        f"import pathlib\npathlib.Path({str(marker)!r}).touch()\n")
    monkeypatch.syspath_prepend(str(tmp_path))  # as a sweep's PYTHONPATH puts a checkout there
    path = sb3_zip(tmp_path, lambda d: d.update(env="evilmod:Evil-v0", device="cuda:7",
                                                tensorboard_log="/elsewhere"))
    model = load_sb3(PPO, path)
    assert not marker.exists() and model.env is None
    assert model.predict(np.zeros(3, np.float32), deterministic=True)[0].shape == (1,)
    with pytest.raises(Exception):  # noqa: B017 (what SB3's own load does: imports the module)
        PPO.load(path, device="cpu")
    assert marker.exists()


def test_a_zip_member_sb3_never_writes_is_refused(tmp_path):
    from stable_baselines3 import PPO

    path = sb3_zip(tmp_path, extra={"evil.py": b"import os"})
    with pytest.raises(ModelFileError, match=r"policy\.zip: holds 'evil\.py'"):
        load_sb3(PPO, path)


# --- 3. Size limits, checked before allocating (child processes with a capped address space)

CAPPED = textwrap.dedent("""
    import resource, sys
    {imports}
    vm = int(open("/proc/self/status").read().split("VmSize:")[1].split()[0]) * 1024
    resource.setrlimit(resource.RLIMIT_AS, (vm + {headroom}, vm + {headroom}))
    {attack}
""")


def capped(imports: str, attack: str, cwd: Path, headroom: int = 512 << 20
           ) -> subprocess.CompletedProcess:
    """Run ``attack`` in a child allowed ``headroom`` bytes of address space beyond its
    imports: a defence that fails shows as an allocation failure, not a swapping machine."""
    code = CAPPED.format(imports=imports, headroom=headroom, attack=attack)
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True,
                          text=True, timeout=300, env={"PATH": "/usr/bin:/bin",
                                                       "PYTHONPATH": str(REPO)})


# what the CLI prints of a user error
REFUSED = 'try:\n    {call}\nexcept Exception as exc:\n    sys.exit(f"error: {{exc}}")'


def refused_in_one_line(run: subprocess.CompletedProcess, *words: str) -> str:
    assert run.returncode != 0
    err = run.stderr.strip()
    assert "\n" not in err and "memory" not in err.lower(), err
    for w in words:
        assert w in err, err
    return err


def test_a_parquet_claiming_more_rows_than_the_limit_is_refused_before_reading(tmp_path):
    n = 1 << 20  # 30 row groups of constant rows: 400 kB on disk, 3.1e7 rows
    table = pa.table({"traj_id": pa.array(np.zeros(n, np.int64)),
                      "t": pa.array(np.zeros(n, np.int32)),
                      "obs": pa.FixedSizeListArray.from_arrays(
                          pa.array(np.zeros(3 * n, np.float32)), 3)})
    with pq.ParquetWriter(tmp_path / "rows.parquet", table.schema, compression="zstd") as w:
        for _ in range(30):
            w.write_table(table)
    run = capped("from oodil.cli import main",
                 "sys.exit(main(['inspect', 'demos', 'rows.parquet']))", tmp_path)
    err = refused_in_one_line(run, "rows.parquet", "row count", "OODIL_LIMIT_ROWS")
    assert "3.14573e+07" in err


def test_a_parquet_whose_dictionary_decodes_beyond_the_limit_is_refused_while_decoding(
        tmp_path):
    """One 100 kB source name, dictionary-encoded, repeated on 100,000 rows: a file under
    1 MB, within the footer's stated sizes, that decodes to 10 GB."""
    n = 100_000
    table = make_table(lengths=(n,), source=pa.DictionaryArray.from_arrays(
        pa.array(np.zeros(n, np.int32)), pa.array(["s" * 100_000])),
        obs=pa.FixedSizeListArray.from_arrays(pa.array(np.zeros(3 * n, np.float32)), 3))
    pq.write_table(table, tmp_path / "dict.parquet", compression="zstd")
    assert (tmp_path / "dict.parquet").stat().st_size < 1_000_000
    run = capped("from oodil.cli import main",
                 "sys.exit(main(['inspect', 'demos', 'dict.parquet']))", tmp_path)
    refused_in_one_line(run, "dict.parquet", "decoded size", "OODIL_LIMIT_BYTES")


def zip_bomb(path: Path, members: dict[str, bytes], bomb: str, inflated: int) -> None:
    """A zip whose member ``bomb`` inflates to ``inflated`` zero bytes from ~1/1000 of that:
    one compressed 16 MiB block, repeated (each ends in a full flush, so they chain)."""
    chunk = 1 << 24
    block = zlib.compressobj(9, zlib.DEFLATED, -15)
    raw = block.compress(bytes(chunk)) + block.flush(zlib.Z_FULL_FLUSH)
    stream = raw * (inflated // chunk) + zlib.compressobj(9, zlib.DEFLATED, -15).flush()
    entries = [(n, b, 0, zlib.crc32(b), len(b)) for n, b in members.items()]
    entries.append((bomb, stream, 8, 0, inflated))
    local, central = b"", b""
    for name, blob, method, crc, size in entries:
        header = struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, method, 0, 0x21, crc,
                             len(blob), size, len(name), 0) + name.encode()
        central += struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, method, 0, 0x21,
                               crc, len(blob), size, len(name), 0, 0, 0, 0, 0,
                               len(local)) + name.encode()
        local += header + blob
    end = struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, len(entries), len(entries), len(central),
                      len(local), 0)
    path.write_bytes(local + central + end)


def test_a_zip_bomb_in_a_model_file_is_refused_before_inflating(tmp_path):
    import zipfile

    real = sb3_zip(tmp_path)
    with zipfile.ZipFile(real) as zf:
        members = {n: zf.read(n) for n in zf.namelist() if n != "data"}
    zip_bomb(tmp_path / "bomb.zip", members, "data", 2 << 30)  # 2 GiB of "JSON"
    run = capped("from stable_baselines3 import PPO\n"
                 "from oodil.runtime.model_files import load_sb3",
                 REFUSED.format(call="load_sb3(PPO, 'bomb.zip')"), tmp_path)
    refused_in_one_line(run, "bomb.zip", "'data'", "OODIL_LIMIT_MODEL_BYTES")


def test_a_weights_file_naming_a_huge_network_is_refused_before_building_it(tmp_path):
    import torch

    torch.save({"obs_dim": 3, "hidden": (1 << 30,), "absorbing": False, "state": {}},
               tmp_path / "discriminator.pt")  # a 25 GB first layer
    run = capped("from oodil.adversarial.discriminator import load_discriminator",
                 REFUSED.format(call="load_discriminator('discriminator.pt')"), tmp_path)
    refused_in_one_line(run, "discriminator.pt", "layer width", "OODIL_LIMIT_WIDTH")


def scorer_folder(root: Path, obs_dim: int = 3) -> Path:
    """A models folder as the pipeline leaves it: a k-means clustering model, one
    discriminator per cluster, scorer.json."""
    rng = np.random.default_rng(0)
    config = ClusterConfig(method="kmeans", n_clusters=2, sub_length=3)
    model = ClusterModel(config=config, obs_dim=obs_dim, mean=np.zeros(obs_dim, np.float32),
                         std=np.ones(obs_dim, np.float32),
                         centres=rng.normal(size=(2, obs_dim * 3)).astype(np.float32),
                         far_threshold=10.0)
    models = root / "models"
    model.save(models / "cluster")
    method_dir = models / "transfer" / "ours"
    for k in range(2):
        (method_dir / f"cluster_{k}").mkdir(parents=True)
        save_discriminator(str(method_dir / f"cluster_{k}" / "discriminator.pt"),
                           TransitionDiscriminator(obs_dim, (8,), np.zeros(obs_dim),
                                                   np.ones(obs_dim)))
    save_scorer_spec(method_dir, CLUSTER_STAGE_MODEL, "transition")
    write_demos(root / "new.parquet", read_table_demos(make_table(lengths=(6, 5, 7))))
    return models


def read_table_demos(table: pa.Table):
    problems, demos = validate_table(table)
    assert not problems
    return demos


def edit_json(path: Path, **changes) -> None:
    meta = json.loads(path.read_text())
    node = meta
    for key, value in changes.items():
        *parents, leaf = key.split("__")
        node = meta
        for p in parents:
            node = node[p]
        node[leaf] = value
    path.write_text(json.dumps(meta))


def test_a_models_folder_config_with_a_huge_sub_length_is_refused_by_oodil_score(tmp_path):
    models = scorer_folder(tmp_path)
    assert Scorer.load(models).score(read_demos(tmp_path / "new.parquet")).far.shape == (3,)
    edit_json(models / "cluster" / "config.json", config__sub_length=1e9)
    run = capped("from oodil.cli import main; import oodil.weighting.scoring, sklearn.metrics",
                 "sys.exit(main(['score', 'new.parquet', '--models', 'models', '--pool', '',"
                 " '-o', 'out.parquet']))", tmp_path)
    refused_in_one_line(run, "config.json", "sub_length", "OODIL_LIMIT_SUB_LENGTH")
    assert not (tmp_path / "out.parquet").exists()


# --- 4. Non-finite or absurd values are refused, never turned into numbers ------------------

def test_nan_in_sim_state_is_refused_and_survives_a_write_as_nan(tmp_path, capsys):
    demos = read_table_demos(make_table())
    demos.sim_state = np.zeros((demos.obs.shape[0], 2))
    demos.sim_state[4, 1] = np.nan
    write_demos(tmp_path / "d.parquet", demos)
    stored = pq.read_table(tmp_path / "d.parquet")["sim_state"].to_pylist()
    assert np.isnan(stored[4][1])  # kept as NaN, not 0.0
    assert main(["validate", str(tmp_path / "d.parquet")]) == 1
    assert "column 'sim_state': 1 rows hold NaN or inf" in capsys.readouterr().out
    with pytest.raises(DataError, match="sim_state"):
        read_demos(tmp_path / "d.parquet")


def test_observations_beyond_the_bound_are_refused(tmp_path, capsys):
    obs = np.zeros((15, 3), np.float32)
    obs[7, 2] = 3e38
    table = make_table(obs=pa.FixedSizeListArray.from_arrays(pa.array(obs.reshape(-1)), 3))
    pq.write_table(table, tmp_path / "d.parquet")
    assert main(["validate", str(tmp_path / "d.parquet")]) == 1
    out = capsys.readouterr().out
    assert "column 'obs': 1 rows hold values beyond ±1e+08" in out
    assert "OODIL_LIMIT_ABS_VALUE" in out


# --- 5. Text from data files is shown escaped ------------------------------------------------

def test_control_sequences_in_source_names_are_refused_and_printed_escaped(tmp_path, capsys):
    evil = "\x1b]0;pwned\x07\x1b[2J\r\nforged | 999"
    lengths = (5, 4, 6)
    table = make_table(lengths=lengths, source=pa.array(
        np.repeat(["ok", evil, "ok"], lengths).tolist()))
    pq.write_table(table, tmp_path / "d.parquet")
    assert main(["inspect", "demos", str(tmp_path / "d.parquet")]) == 1
    out, err = capsys.readouterr()
    for text in (out, err):
        assert "\x1b" not in text and "\x07" not in text and "\r" not in text
    assert "\\x1b]0;pwned\\x07\\x1b[2J\\r\\nforged | 999" in out + err
    assert "control character" in out + err


# --- 6. The job cache: a digest on every entry, a bad entry is a miss -----------------------

@pytest.fixture
def cached_job(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    s = np.zeros((4, 3), np.float32)
    params = compose(["scenario=driving"])
    job = TransferJob("ours", 0, s, s + 1, target_env(params), PPO_GAIL, 100, 0,
                      str(tmp_path / "out" / "cluster_0"))
    Path(job.out_dir).mkdir(parents=True)
    (Path(job.out_dir) / "discriminator.pt").write_bytes(b"weights")
    cache = JobCache("transfer")
    cache.store(job, TransferResult("ours", 0, np.full(4, -3.0, np.float32), 100, 1.0))
    import shutil

    shutil.rmtree(tmp_path / "out")
    entry = next((tmp_path / ".oodil" / "jobs" / "transfer").iterdir())
    return job, cache, entry


def test_an_intact_cache_entry_is_restored(cached_job):
    job, cache, _ = cached_job
    result = cache.restore(job)
    assert result.logits.tolist() == [-3.0] * 4
    assert (Path(job.out_dir) / "discriminator.pt").read_bytes() == b"weights"


def tampered(entry: Path, how: str, tmp_path: Path) -> None:
    if how == "all-ones weights":
        np.savez(entry / "arrays.npz", logits=np.full(4, 30.0, np.float32))
    elif how == "malformed result":
        (entry / "result.json").write_text("{not json")
    elif how == "symlink":
        (tmp_path / "secret").write_text("someone else's file")
        (entry / "files" / "cluster_0" / "discriminator.pt").unlink()
        (entry / "files" / "cluster_0" / "discriminator.pt").symlink_to(tmp_path / "secret")
    elif how == "no digest":
        (entry / "digest").unlink()


@pytest.mark.parametrize("how", ["all-ones weights", "malformed result", "symlink",
                                 "no digest"])
def test_a_tampered_cache_entry_is_a_miss_never_published(cached_job, tmp_path, capsys, how):
    job, cache, entry = cached_job
    tampered(entry, how, tmp_path)
    assert cache.restore(job) is None
    err = capsys.readouterr().err
    assert "the job cache entry" in err and "damaged" in err and "the job runs again" in err
    assert not entry.exists() and not Path(job.out_dir).exists()


# --- 7. Environment variables do not leak through overrides ---------------------------------

def test_overrides_reading_environment_variables_are_refused_unless_allowed(tmp_path,
                                                                           monkeypatch):
    monkeypatch.setenv("OODIL_SECRET", "hunter2")
    with pytest.raises(ParamsError, match=r"override 'demos.path=\$\{oc.env:OODIL_SECRET\}'"):
        compose(["demos.path=${oc.env:OODIL_SECRET}"])
    assert compose(["demos.path=${oc.env:OODIL_SECRET}"],
                   allow_env=True)["demos"]["path"] == "hunter2"
    grid = tmp_path / "grid.yaml"
    grid.write_text("scenario: driving\nseeds: [0]\noverrides: ['demos.path=${oc.env:HOME}']\n")
    with pytest.raises(ParamsError, match=r"grid\.yaml: override"):
        Grid.load(grid)
    grid.write_text("scenario: driving\nseeds: [0]\nallow_env: true\n"
                    "compositions: {a: ['demos.path=${oc.env:POOL}']}\n")
    write_demos(tmp_path / "pool.parquet", read_table_demos(make_table()))
    monkeypatch.setenv("POOL", str(tmp_path / "pool.parquet"))
    run, = Grid.load(grid).runs(tmp_path / "out")
    assert run.params["demos"]["path"] == str(tmp_path / "pool.parquet")


def test_the_environment_rule_holds_for_resolved_values_and_hydra_is_not_overridden(
        tmp_path, monkeypatch):
    """A config file that reads the environment (a scenario someone sent, a search path) is
    refused as an override is; Hydra's own settings (its search path, the environment it
    sets) are never overridden."""
    import shutil

    monkeypatch.setenv("OODIL_SECRET", "hunter2")
    conf = tmp_path / "conf"
    shutil.copytree(REPO / "conf", conf)
    with (conf / "scenario" / "pendulum.yaml").open("a") as f:
        f.write("\nnotes: ${oc.env:OODIL_SECRET,none}\n")
    with pytest.raises(ParamsError, match="read the environment variable 'OODIL_SECRET'"):
        compose(["scenario=pendulum"], conf_dir=conf)
    assert compose(["scenario=pendulum"], conf_dir=conf, allow_env=True)["notes"] == "hunter2"
    assert compose(["demos.path=${oc.env:OODIL_SECRET}"],  # the resolver is back after
                   allow_env=True)["demos"]["path"] == "hunter2"  # a refusal
    for override in ("hydra.searchpath=[file:///tmp]", "+hydra.job.env_set.X=1",
                     "hydra/job_logging=disabled", "~hydra"):
        with pytest.raises(ParamsError, match="sets Hydra's own"):
            compose([override], allow_env=True)
    grid = tmp_path / "grid.yaml"
    grid.write_text("scenario: pendulum\nseeds: [0]\noverrides: ['hydra.searchpath=[x]']\n")
    with pytest.raises(ParamsError, match="sets Hydra's own"):
        Grid.load(grid).runs(tmp_path / "out")


def test_dvc_exp_run_composes_under_the_environment_rule(tmp_path):
    """``dvc exp run -S`` composes params.yaml in DVC's own process, loading the Hydra
    plugins that .dvc/config names: there ``${oc.env:...}`` refuses, and nothing is written,
    unless OODIL_ALLOW_ENV=1."""
    import configparser

    dvc_config = configparser.ConfigParser()
    dvc_config.read(REPO / ".dvc" / "config")
    plugins = REPO / dvc_config["hydra"]["plugins_path"]
    out = tmp_path / "params.yaml"
    script = ("import sys; from dvc.utils.hydra import compose_and_dump; "
              "compose_and_dump(sys.argv[1], sys.argv[2], None, 'config', sys.argv[3], "
              "['seed=${oc.env:OODIL_SECRET}'])")
    command = [sys.executable, "-c", script, str(out), str(REPO / "conf"), str(plugins)]
    env = {"PATH": "/usr/bin:/bin", "OODIL_SECRET": "7"}
    refused = subprocess.run(command, capture_output=True, text=True, env=env)
    assert refused.returncode != 0
    assert "read the environment variable 'OODIL_SECRET'" in refused.stderr
    assert not out.exists()
    allowed = subprocess.run(command, capture_output=True, text=True,
                             env={**env, "OODIL_ALLOW_ENV": "1"})
    assert allowed.returncode == 0, allowed.stderr
    assert "seed: '7'" in out.read_text()


def test_a_sweep_file_of_aliases_is_refused_before_it_expands(tmp_path):
    """Nine levels of ten aliases each: 500 bytes that safe_load would expand to 10^9
    strings."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
    grid = tmp_path / "laughs.yaml"
    grid.write_text("\n".join(["scenario: driving", "seeds: [0]", *lines]) + "\n")
    with pytest.raises(ParamsError, match=r"laughs\.yaml is not valid YAML.*line 4: a YAML "
                                          r"alias"):
        Grid.load(grid)
    (tmp_path / "params.yaml").write_text("seed: &s 0\nother: *s\n")
    with pytest.raises(ParamsError, match="alias"):
        load_params(tmp_path / "params.yaml")


def test_a_setting_that_does_not_parse_is_named(capsys):
    assert main(["params", "--allow-env", "seed=${oc.env:HOME}", "-o", "-"]) == 2
    assert "seed must be int" in one_line_error(capsys)
    assert main(["params", "seed=${oc.env:HOME}", "-o", "-"]) == 2
    assert "seed=${oc.env:HOME}" in one_line_error(capsys)


# --- 8. The smaller ones ----------------------------------------------------------------------

def test_a_uint64_traj_id_beyond_int64_is_refused(tmp_path, capsys):
    table = make_table(lengths=(3, 3))
    ids = np.repeat(np.array([2**63 + 5, 7], np.uint64), 3)
    table = table.set_column(0, "traj_id", pa.array(ids, pa.uint64()))
    pq.write_table(table, tmp_path / "d.parquet")
    assert main(["validate", str(tmp_path / "d.parquet")]) == 1
    assert "do not fit int64" in capsys.readouterr().out


@pytest.mark.parametrize("change, words", [
    ({"clustering": "/etc"}, "lies outside"),
    ({"clustering": "../../../.."}, "lies outside"),
    ({"score": None}, "'score'"),
    ("{not json", "not valid JSON"),
])
def test_a_bad_scorer_json_is_refused_in_one_line_naming_it(tmp_path, capsys, change, words):
    models = scorer_folder(tmp_path)
    spec = models / "transfer" / "ours" / "scorer.json"
    if isinstance(change, str):
        spec.write_text(change)
    else:
        meta = json.loads(spec.read_text())
        meta.update({k: v for k, v in change.items() if v is not None})
        for k in [k for k, v in change.items() if v is None]:
            del meta[k]
        spec.write_text(json.dumps(meta))
    out = tmp_path / "out.parquet"
    assert main(["score", str(tmp_path / "new.parquet"), "--models", str(models), "--pool", "",
                 "-o", str(out)]) == 2
    err = one_line_error(capsys)
    assert "scorer.json" in err and words in err
    assert not out.exists()


def test_a_nan_far_threshold_is_refused_not_switched_off(tmp_path):
    models = scorer_folder(tmp_path)
    edit_json(models / "cluster" / "config.json", far_threshold=float("nan"))
    with pytest.raises(ModelFileError, match=r"config\.json: its far_threshold is nan"):
        Scorer.load(models)


@pytest.mark.parametrize("blob, words", [
    ({"obs_dim": 3, "hidden": (8,), "state": {"net.0.weight": np.zeros((2, 2))}},
     "do not fit"),
    ({"hidden": (8,), "state": {}}, "has no 'obs_dim'"),
    ([1, 2, 3], "has no 'obs_dim'"),
])
def test_weights_files_of_the_wrong_shape_are_refused_naming_them(tmp_path, blob, words):
    import torch

    if isinstance(blob, dict) and "state" in blob:
        blob["state"] = {k: torch.as_tensor(v) for k, v in blob["state"].items()}
    torch.save(blob, tmp_path / "discriminator.pt")
    with pytest.raises(ModelFileError, match=f"discriminator.pt: .*{words}"):
        load_discriminator(str(tmp_path / "discriminator.pt"))


def test_a_pickle_that_is_not_a_vecnormalize_is_refused(tmp_path):
    (tmp_path / "vecnormalize.pkl").write_bytes(pickle.dumps(OrderedDict(a=np.zeros(2))))
    with pytest.raises(ModelFileError, match="holds a OrderedDict, not a VecNormalize"):
        load_vecnormalize(tmp_path / "vecnormalize.pkl")


def test_a_permission_error_is_one_line_naming_the_file(tmp_path, monkeypatch, capsys):
    from contextlib import nullcontext

    import oodil.config.settings
    import oodil.data.atomic

    monkeypatch.setattr(oodil.config.settings, "dvc_lock", nullcontext)  # held by other tests

    def denied(path):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(oodil.data.atomic, "atomic_path", denied)
    assert main(["params", "-o", str(tmp_path / "params.yaml")]) == 2
    assert one_line_error(capsys) == f"error: {tmp_path / 'params.yaml'}: Permission denied"


def footer_lying_about_values(path: Path, values: int) -> None:
    """Rewrite ``path``'s footer so its one column chunk declares 1 value where its pages hold
    ``values``: the count's varint (thrift compact, field 5, i64) becomes a 1 of the same
    width, so no other offset moves."""
    raw = path.read_bytes()
    size = struct.unpack("<i", raw[-8:-4])[0]
    footer = raw[-8 - size:-8]
    count, z = bytearray(), 2 * values  # zigzag
    while True:
        count.append((z & 0x7F) | (0x80 if z >> 7 else 0))
        z >>= 7
        if not z:
            break
    field = bytes([0x16]) + bytes(count)
    assert footer.count(field) == 1
    one = bytes([0x82]) + b"\x80" * (len(count) - 2) + b"\x00"  # 1, zigzagged, padded
    path.write_bytes(raw[:-8 - size] + footer.replace(field, bytes([0x16]) + one) + raw[-8:])


def test_a_parquet_whose_pages_hold_more_values_than_its_footer_says_is_refused_as_it_decodes(
        tmp_path):
    """One row of 10^7 floats, dictionary- and run-length encoded, its footer declaring one
    value: 600 bytes that pass every declared figure and decode to 40 MB in one batch. The
    decode runs under the memory cap (here 2 MB and 4 MiB), so it stops there, not after."""
    n = 10_000_000
    table = pa.table({"obs": pa.ListArray.from_arrays(pa.array([0, n], pa.int32()),
                                                      pa.array(np.zeros(n, np.float32)))})
    path = tmp_path / "liar.parquet"
    pq.write_table(table, path, compression="zstd", data_page_size=1 << 30)
    footer_lying_about_values(path, n)
    assert path.stat().st_size < 1000 and pq.ParquetFile(path).metadata.row_group(0).column(
        0).num_values == 1
    run = capped("import os\nos.environ['OODIL_LIMIT_BYTES'] = '1e6'\n"
                 "import oodil.data.demos as demos\ndemos.DECODE_HEADROOM = 1 << 22",
                 REFUSED.format(call="demos.read_parquet_within_limits("
                                     "demos.Path('liar.parquet'))"), tmp_path)
    refused_in_one_line(run, "liar.parquet", "decoding it needed more than 6.1943e+06 bytes",
                        "OODIL_LIMIT_BYTES")


def test_parquet_decodes_on_the_system_allocator_under_a_cap_that_is_put_back(tmp_path,
                                                                             monkeypatch):
    """mimalloc maps its arenas ahead, so allocations inside them pass an address-space cap
    unseen; the decode runs on the system allocator and the process's limit is restored."""
    import resource

    from oodil.data.demos import read_parquet_within_limits

    pq.write_table(make_table(), tmp_path / "demos.parquet")
    seen, decode = [], pq.ParquetFile.iter_batches

    def watched(self, *args, **kwargs):
        seen.append((pa.default_memory_pool().backend_name,
                     resource.getrlimit(resource.RLIMIT_AS)[0]))
        return decode(self, *args, **kwargs)

    monkeypatch.setattr(pq.ParquetFile, "iter_batches", watched)
    before = resource.getrlimit(resource.RLIMIT_AS)
    read_parquet_within_limits(tmp_path / "demos.parquet")
    assert seen[0][0] == "system" and seen[0][1] != resource.RLIM_INFINITY
    assert resource.getrlimit(resource.RLIMIT_AS) == before
    assert pa.default_memory_pool().backend_name != "system"


def test_a_parquet_row_whose_list_declares_more_values_than_the_limit_is_refused_unread(
        tmp_path, monkeypatch):
    """One row holding 10^6 doubles, run-length encoded: a file of a few hundred bytes whose
    single batch would decode to 8 MB; refused from the footer's value counts, before any
    batch is decoded."""
    from oodil.data.demos import read_parquet_within_limits
    from oodil.data.limits import LimitError

    n = 1_000_000
    table = pa.table({"obs": pa.ListArray.from_arrays(pa.array([0, n], pa.int32()),
                                                      pa.array(np.zeros(n)))})
    pq.write_table(table, tmp_path / "row.parquet", compression="zstd")
    assert (tmp_path / "row.parquet").stat().st_size < 2000
    monkeypatch.setenv("OODIL_LIMIT_BYTES", "1000000")

    def no_decoding(*args, **kwargs):
        raise AssertionError("a batch was decoded")

    monkeypatch.setattr(pq.ParquetFile, "iter_batches", no_decoding)
    with pytest.raises(LimitError, match="the decoded size its values declare is 8e"):
        read_parquet_within_limits(tmp_path / "row.parquet")
