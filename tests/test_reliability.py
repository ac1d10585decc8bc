"""A bad day: a stage killed halfway resumes with the jobs it had finished, and ends with the
outputs an uninterrupted run gives."""

import dataclasses
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import REPO, run_stage, tiny_params

from oodil.config.settings import GAILConfig
from oodil.imitators.ppo_gail import PPOGAIL
from oodil.runtime.job_cache import job_key
from oodil.scenarios import target_env
from oodil.weighting.transfer import TransferJob

PPO_GAIL = PPOGAIL(GAILConfig())  # PPO-GAIL at the default settings

pytestmark = pytest.mark.slow

PARAMS = tiny_params(**{
    "transfer.steps": 8192, "gail.n_envs": 8, "gail.n_steps": 64, "gail.batch_size": 256,
    "gail.n_epochs": 1, "n_workers": 1, "methods": ["ours", "naive_gail"],
    "cluster.n_clusters": 4})


def outputs(work):
    return {p.relative_to(work): p.read_bytes()
            for folder in ("data/weights", "data/models/transfer")
            for p in sorted((work / folder).rglob("*")) if p.is_file()}


def test_a_killed_transfer_redoes_only_its_unfinished_jobs(tmp_path):
    base = tmp_path / "base"
    base.mkdir()
    for stage in ("demos", "cluster"):
        assert run_stage(base, stage, PARAMS).returncode == 0
    killed = tmp_path / "killed"
    shutil.copytree(base, killed)
    run = run_stage(base, "transfer")
    assert run.returncode == 0, run.stderr
    jobs = len(list((base / "data/models/transfer/ours").glob("cluster_*")))
    assert jobs >= 2 and not (base / ".oodil/jobs/transfer").exists()  # cleared at the end

    proc = subprocess.Popen([sys.executable, str(REPO / "stages/transfer.py")], cwd=killed,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    cache = killed / ".oodil/jobs/transfer"
    deadline = time.monotonic() + 300
    while not (cache.exists() and any(p.name[0] != "." for p in cache.iterdir())):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    kept = len([p for p in cache.iterdir() if p.name[0] != "."])
    assert 1 <= kept < jobs and not (killed / "data/weights").exists()

    rerun = run_stage(killed, "transfer")
    assert rerun.returncode == 0, rerun.stderr
    assert f"transfer: {kept} finished jobs restored" in rerun.stdout
    assert outputs(killed) == outputs(base)  # as if it had never been killed

    # params.yaml edited after transfer ran: imitate refuses weights made with other settings
    edited = {**PARAMS, "transfer": {**PARAMS["transfer"], "steps": 16384}}
    refused = run_stage(killed, "imitate", edited)
    assert refused.returncode == 2 and "transfer.steps = 8192 there, 16384" in refused.stderr
    assert not (killed / "data/models/policy").exists()


def test_a_job_is_kept_by_what_it_depends_on_not_by_where_it_writes():
    s = np.zeros((4, 6), np.float32)
    job = TransferJob("ours", 0, s, s + 1, target_env(PARAMS), PPO_GAIL, 100, 0, "a")
    assert job_key(job) == job_key(dataclasses.replace(job, out_dir="elsewhere"))
    assert job_key(job) != job_key(dataclasses.replace(job, steps=200))
    assert job_key(job) != job_key(dataclasses.replace(job, s_next=s + 2))
    other = PPOGAIL(GAILConfig(disc_lr=0.01))
    assert job_key(job) != job_key(dataclasses.replace(job, imitator=other))
