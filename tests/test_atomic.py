"""A killed or failing writer leaves no partial file at the output path."""

import subprocess
import sys
import textwrap

import pytest

from oodil.data import atomic_path, write_json


def test_failure_inside_the_writer_keeps_the_old_file(tmp_path):
    out = tmp_path / "a.json"
    write_json(out, {"v": 1})
    with pytest.raises(RuntimeError), atomic_path(out) as tmp:
        tmp.write_text('{"v": 2, "half')
        raise RuntimeError("killed mid-write")
    assert out.read_text().strip().startswith('{\n  "v": 1')
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_sigkilled_writer_leaves_no_output(tmp_path):
    out = tmp_path / "demos.parquet"
    code = textwrap.dedent(f"""
        import os, signal
        from oodil.data import atomic_path
        with atomic_path({str(out)!r}) as tmp:
            tmp.write_bytes(b"PAR1" + b"x" * 1000)
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    run = subprocess.run([sys.executable, "-c", code])
    assert run.returncode != 0
    assert not out.exists()
    assert len(list(tmp_path.glob(".demos.parquet.tmp-*"))) == 1  # the killed writer's
    write_json(out, {"v": 1})  # the next writer clears what the dead one left
    assert [p.name for p in tmp_path.iterdir()] == ["demos.parquet"]


def test_a_stage_stopped_with_sigterm_removes_its_temporary_output(tmp_path):
    out = tmp_path / "model"
    code = textwrap.dedent(f"""
        import os, signal
        from oodil.data import atomic_path
        from oodil.runtime.stage import run_stage

        def main():
            with atomic_path({str(out)!r}) as tmp:
                tmp.mkdir()
                (tmp / "half").write_text("x")
                os.kill(os.getpid(), signal.SIGTERM)

        run_stage(main)
    """)
    run = subprocess.run([sys.executable, "-c", code])
    assert run.returncode == 128 + 15
    assert list(tmp_path.iterdir()) == []


def test_directories_are_replaced_whole(tmp_path):
    out = tmp_path / "model"
    with atomic_path(out) as tmp:
        tmp.mkdir()
        (tmp / "a").write_text("1")
    with atomic_path(out) as tmp:
        tmp.mkdir()
        (tmp / "b").write_text("2")
    assert sorted(p.name for p in out.iterdir()) == ["b"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model"]
