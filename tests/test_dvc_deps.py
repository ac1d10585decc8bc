"""Every stage's DVC deps cover the code it runs, so a code change never leaves a stage
"up to date" (its script's imports inside ``oodil``, followed transitively)."""

from __future__ import annotations

import ast
import importlib.util
import json
import py_compile
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]


def module_file(name: str) -> Path | None:
    """The file of an ``oodil`` module or package, or None if there is none."""
    path = REPO / Path(*name.split("."))
    if (path / "__init__.py").exists():
        return path / "__init__.py"
    if path.with_suffix(".py").exists():
        return path.with_suffix(".py")
    return None


def imported_modules(file: Path) -> set[str]:
    """Names of the ``oodil`` modules a file imports anywhere (lazy imports included); a
    package ``__init__`` that imports its modules by discovery (``pkgutil.iter_modules``, the
    scenario registry) imports every module beside it."""
    names: set[str] = set()
    text = file.read_text()
    if file.name == "__init__.py" and "pkgutil.iter_modules(__path__)" in text:
        package = ".".join(file.parent.relative_to(REPO).parts)
        names |= {f"{package}.{f.stem}" for f in file.parent.glob("*.py")
                  if f.name != "__init__.py"}
    for node in ast.walk(ast.parse(text, str(file))):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names if a.name.split(".")[0] == "oodil"}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0 \
                and node.module.split(".")[0] == "oodil":
            names.add(node.module)
            # `from oodil.pkg import mod` imports the submodule when there is one
            names |= {f"{node.module}.{a.name}" for a in node.names
                      if module_file(f"{node.module}.{a.name}") is not None}
    return names


def code_files(script: Path) -> set[Path]:
    """The script and every ``oodil`` file it runs: imports, transitively, with the
    ``__init__.py`` of every package on the way."""
    seen: set[Path] = set()
    todo = [script]
    while todo:
        file = todo.pop()
        if file in seen:
            continue
        seen.add(file)
        for name in imported_modules(file):
            parts = name.split(".")
            for i in range(1, len(parts) + 1):
                found = module_file(".".join(parts[:i]))
                if found is not None and found not in seen:
                    todo.append(found)
    return seen


def covered(file: Path, deps: list[str]) -> bool:
    rel = file.relative_to(REPO)
    return any(rel == Path(d) or Path(d) in rel.parents for d in deps)


def stages() -> dict[str, dict]:
    return yaml.safe_load((REPO / "dvc.yaml").read_text())["stages"]


def test_every_stage_depends_on_the_code_it_imports():
    missing = {}
    for name, stage in stages().items():
        stage = stage.get("do", stage)  # foreach stages keep theirs under `do`
        script = REPO / stage["cmd"].split()[1]
        deps = [d for d in stage["deps"] if isinstance(d, str)]
        gaps = sorted(str(f.relative_to(REPO)) for f in code_files(script)
                      if not covered(f, deps))
        if gaps:
            missing[name] = gaps
    assert not missing, f"dvc.yaml deps miss code the stage imports: {missing}"


def test_the_import_walk_follows_lazy_and_submodule_imports():
    script = REPO / "stages" / "cluster.py"
    files = {str(f.relative_to(REPO)) for f in code_files(script)}
    assert "oodil/clustering/model.py" in files  # via oodil.clustering's __init__
    demos = {str(f.relative_to(REPO)) for f in code_files(REPO / "stages" / "demos.py")}
    assert "oodil/scenarios/figures.py" in demos  # imported inside the plot_demos methods only
    assert "oodil/scenarios/gym.py" in demos  # found by the registry's module discovery
    assert "oodil/__init__.py" in files
    assert not covered(REPO / "oodil" / "plots.py", ["oodil/clustering", "stages/cluster.py"])
    assert covered(REPO / "oodil" / "clustering" / "model.py", ["oodil/clustering"])


def test_the_recorded_settings_are_among_the_params_dvc_tracks_for_that_stage():
    """A recorded block DVC did not track would make a later stage refuse forever."""
    import yaml

    from oodil.runtime.provenance import STAGE_BLOCKS

    dvc = yaml.safe_load((REPO / "dvc.yaml").read_text())["stages"]
    for stage, blocks in STAGE_BLOCKS.items():
        assert set(blocks) <= set(dvc[stage]["params"]), stage
        assert "${scenario}" in dvc[stage]["params"]


REPORT_FORMATTERS = ("oodil/reporting/tables.py", "oodil/reporting/document.py",
                     "oodil/reporting/text.py")


def test_no_stage_depends_on_the_report_formatters():
    """Changing how a table or page is formatted leaves every stage up to date (dvc status
    clean): no stage's script reaches the formatters, and no stage lists them."""
    for name, stage in stages().items():
        stage = stage.get("do", stage)
        script = REPO / stage["cmd"].split()[1]
        reached = {str(f.relative_to(REPO)) for f in code_files(script)}
        deps = [d for d in stage["deps"] if isinstance(d, str)]
        for formatter in REPORT_FORMATTERS:
            assert formatter not in reached, f"stage {name} imports {formatter}"
            assert not covered(REPO / formatter, deps), f"stage {name} depends on {formatter}"


@pytest.mark.slow
def test_dvc_lock_records_the_code_of_this_checkout():
    """dvc.lock's code hashes are this checkout's (run `dvc repro` after changing code), and
    Python's caches are not part of them (.dvcignore)."""
    source = REPO / "oodil" / "adversarial" / "gail.py"  # in a directory dep of four stages
    py_compile.compile(str(source), cfile=importlib.util.cache_from_source(str(source)))
    out = subprocess.run([sys.executable, "-m", "dvc", "--wait-for-lock", "status", "--json"],
                         cwd=REPO, capture_output=True, text=True, check=True).stdout
    stale = {stage: path for stage, changes in json.loads(out or "{}").items()
             for change in changes for path in change.get("changed deps", {})
             if path.startswith(("oodil/", "stages/"))}
    assert not stale, f"dvc.lock is stale for code (run `dvc repro`): {stale}"
