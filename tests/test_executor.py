"""The executors: local and Ray give the same weights; failures are reported per job."""

import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import run_stage, tiny_params

from oodil.config.settings import Executor, ExecutorError
from oodil.runtime.jobs import DeclaresFiles
from oodil.runtime.parallel import land_outputs, run_jobs, run_jobs_settled


@dataclass(frozen=True)
class FileJob(DeclaresFiles):
    OUTPUT = ("out_dir", "folder")
    value: int
    out_dir: str


def write_square(job: FileJob) -> int:
    if job.value < 0:
        raise ValueError(f"negative {job.value}")
    Path(job.out_dir).mkdir(parents=True, exist_ok=True)
    (Path(job.out_dir) / "square.txt").write_text(str(job.value ** 2))
    return job.value ** 2


def test_executor_settings_are_checked():
    assert Executor.from_params({"n_workers": 2}).kind == "local"
    ex = Executor.from_params({"n_workers": 2, "executor": {"kind": "ray", "cpus_per_job": 1}})
    assert (ex.kind, ex.n_workers, ex.address) == ("ray", 2, None)
    with pytest.raises(ValueError, match=r"executor\.kind"):
        Executor(kind="slurm")
    with pytest.raises(ValueError, match="unknown executor"):
        Executor.from_params({"n_workers": 1, "executor": {"kind": "ray", "cpu": 1}})
    with pytest.raises(ValueError, match="a local Ray with 1 CPU cannot start a job"):
        Executor(kind="ray", n_workers=1, cpus_per_job=2)  # it would wait for ever
    with pytest.raises(ValueError,
                       match=r"reserves 2\.5 CPUs: set n_workers \(--workers\) to at least 3 "):
        Executor(kind="ray", n_workers=2, cpus_per_job=2.5)  # Ray's CPUs are whole workers
    assert Executor(kind="ray", n_workers=1, address="auto", cpus_per_job=2).cpus_per_job == 2


def test_a_sweep_whose_jobs_cannot_start_is_refused_before_anything_is_written(tmp_path,
                                                                             capsys):
    from oodil.cli.commands import main

    grid = tmp_path / "grid.yaml"
    grid.write_text("scenario: gym\ncompositions: {\"1:1\": []}\nmethods: [naive_gail]\n"
                    "seeds: [1]\n")
    out = tmp_path / "runs"
    assert main(["sweep", str(grid), "-o", str(out), "--workers", "1",
                 "--cpus-per-job", "2"]) != 0
    assert "cannot start a job that reserves 2" in capsys.readouterr().err
    assert not out.exists()


def test_auto_workers_run_a_short_last_round_beside_the_others(monkeypatch):
    """n_workers auto on 2 cores: 3 jobs start at once (no core idles in a last round of one),
    5 jobs run 2 at a time; a number the user set is kept as it is."""
    import oodil.config.settings as settings

    monkeypatch.setattr(settings, "default_workers", lambda: 2)
    auto = Executor.from_params({"n_workers": "auto"})
    assert (auto.n_workers, auto.share_cores) == (2, True)
    assert [auto.processes(n) for n in (1, 2, 3, 4, 5, 10)] == [1, 2, 3, 2, 2, 2]
    two = Executor.from_params({"n_workers": 2})
    assert [two.processes(n) for n in (1, 3, 5)] == [1, 2, 2]


def test_settled_reports_a_failing_job_and_runs_the_rest(tmp_path):
    jobs = [FileJob(v, str(tmp_path / str(v))) for v in (2, -1, 3)]
    outcomes = {job.value: out for job, out in run_jobs_settled(write_square, jobs, 1)}
    assert outcomes[2] == 4 and outcomes[3] == 9
    assert isinstance(outcomes[-1], ValueError)
    with pytest.raises(ValueError, match="negative"):
        list(run_jobs(write_square, jobs, 1))


def test_returned_files_land_where_the_job_would_have_written_them(tmp_path):
    job = FileJob(3, str(tmp_path / "out" / "job"))
    land_outputs(job, {"square.txt": b"9", "sub/more.txt": b"x"})
    assert (tmp_path / "out/job/square.txt").read_text() == "9"
    assert (tmp_path / "out/job/sub/more.txt").read_text() == "x"


@pytest.mark.parametrize("name", ["../escaped.txt", "/tmp/abs.txt", "sub/../../x", "a//b",
                                  "sub/.hidden"])
def test_a_returned_file_named_outside_its_folder_lands_nothing(tmp_path, name):
    job = FileJob(3, str(tmp_path / "out" / "job"))
    with pytest.raises((ExecutorError, ValueError), match="output"):
        land_outputs(job, {"square.txt": b"9", name: b"x"})
    assert not (tmp_path / "out").exists() and not (tmp_path / "escaped.txt").exists()


def test_ray_missing_is_a_clear_error(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "ray", None)  # what an import of a missing package sees
    with pytest.raises(ExecutorError, match=r"pip install 'oodil\[ray\]'"):
        list(run_jobs(write_square, [FileJob(1, "unused")], Executor(kind="ray")))


ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def local_ray():
    # the workers import this module's job function: put tests/ on their path
    ray.init(num_cpus=2, include_dashboard=False,
             runtime_env={"env_vars": {"PYTHONPATH": str(Path(__file__).parent)}})
    yield
    ray.shutdown()


@pytest.mark.slow
def test_ray_jobs_return_their_files_and_failures(local_ray, tmp_path):
    jobs = [FileJob(v, str(tmp_path / str(v))) for v in (2, -1, 3)]
    outcomes = {job.value: out for job, out in
                run_jobs_settled(write_square, jobs, Executor(kind="ray", n_workers=2))}
    assert outcomes[2] == 4 and outcomes[3] == 9
    assert isinstance(outcomes[-1], Exception) and "negative" in str(outcomes[-1])
    assert (tmp_path / "3" / "square.txt").read_text() == "9"
    assert not (tmp_path / "-1").exists()


@pytest.mark.slow
def test_transfer_with_ray_gives_the_weights_of_local(local_ray, tmp_path):
    params = tiny_params(**{"transfer.steps": 2048, "n_workers": 2,
                            "methods": ["ours", "naive_gail", "fmdp"],
                            "baselines.fmdp_steps": 2048})
    base = tmp_path / "local"
    base.mkdir()
    for stage in ("demos", "cluster", "transfer"):
        run = run_stage(base, stage, params)
        assert run.returncode == 0, run.stderr
    other = tmp_path / "ray"
    other.mkdir()
    shutil.copytree(base / "data/demos", other / "data/demos")
    shutil.copytree(base / "data/clusters", other / "data/clusters")
    params["executor"] = {"kind": "ray", "address": None, "cpus_per_job": 1}
    run = run_stage(other, "transfer", params)
    assert run.returncode == 0, run.stderr
    assert "Ray" in run.stdout
    for method in ("ours", "fmdp"):
        a = pq.read_table(base / f"data/weights/{method}.parquet").to_pandas()
        b = pq.read_table(other / f"data/weights/{method}.parquet").to_pandas()
        assert a[["traj_id", "t", "cluster"]].equals(b[["traj_id", "t", "cluster"]])
        np.testing.assert_array_equal(a.weight.to_numpy(), b.weight.to_numpy())
    models = sorted(str(p.relative_to(base / "data/models/transfer"))
                    for p in (base / "data/models/transfer").rglob("*") if p.is_file())
    assert models == sorted(str(p.relative_to(other / "data/models/transfer"))
                            for p in (other / "data/models/transfer").rglob("*")
                            if p.is_file())
    assert not any(name.startswith(".") for name in os.listdir(other / "data/models"))


SLEEPING_STAGE = """
import signal, sys, time
from oodil.runtime.parallel import run_jobs
signal.signal(signal.SIGTERM, lambda *_: sys.exit(3))  # as run_stage does
list(run_jobs(time.sleep, [60, 60, 60], 2))
"""


def _workers_of(pid: int) -> list[int]:
    """Pool workers (spawned children) of process ``pid``, read from /proc."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmd = (entry / "cmdline").read_bytes()
        except (OSError, ValueError, IndexError):
            continue
        if ppid == pid and b"spawn_main" in cmd:
            found.append(int(entry.name))
    return found


def _threads(pid: int) -> int:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return 0
    return int(next(line.split()[1] for line in status.splitlines()
                    if line.startswith("Threads:")))


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_stopped_stage_leaves_no_worker_training(sig):
    stage = subprocess.Popen([sys.executable, "-c", SLEEPING_STAGE])
    deadline = time.monotonic() + 120
    workers: list[int] = []
    while len(workers) < 2 or min(map(_threads, workers)) < 2:  # started, watchdog running
        assert time.monotonic() < deadline and stage.poll() is None, "the pool never started"
        time.sleep(0.2)
        workers = _workers_of(stage.pid)
    time.sleep(0.5)
    stage.send_signal(sig)
    assert stage.wait(timeout=30) == (3 if sig == signal.SIGTERM else -signal.SIGKILL)
    deadline = time.monotonic() + 15  # the jobs would sleep for 60 s
    while any(map(_alive, workers)):
        assert time.monotonic() < deadline, "a worker outlived its stopped stage"
        time.sleep(0.2)


@pytest.mark.slow
def test_a_local_ray_listens_on_the_loopback_address_only():
    """Ray binds its GCS and raylet to the host's address unless told this node is alone."""
    import subprocess
    import sys

    code = ("from oodil.runtime.parallel import start_ray\n"
            "from oodil.config.settings import Executor\n"
            "ray = start_ray(Executor(kind='ray', n_workers=1))\n"
            "print(ray._private.worker.global_worker.node.node_ip_address)\n"
            "print(ray.get_runtime_context().gcs_address)\n"
            "ray.shutdown()\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, cwd=Path(__file__).parents[1])
    assert run.returncode == 0, run.stderr
    node, gcs = run.stdout.split()[-2:]
    assert node == "127.0.0.1" and gcs.startswith("127.0.0.1:")
