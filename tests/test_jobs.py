"""Jobs declare their files; methods declare their jobs (the executor and the transfer stage
branch on neither)."""

from dataclasses import dataclass
from pathlib import Path

from oodil.policy.imitation import ImitateJob
from oodil.runtime.jobs import DeclaresFiles, input_paths, output_root, relocated
from oodil.weighting.registry import WEIGHT_METHODS, with_needs


@dataclass(frozen=True)
class Reads(DeclaresFiles):
    INPUTS = ("model",)
    OUTPUT = ("out_path", "file")
    model: str | None
    out_path: str


def test_a_job_is_shipped_by_the_fields_its_class_declares(tmp_path):
    job = Reads(str(tmp_path / "m.zip"), str(tmp_path / "out" / "policy.zip"))
    assert input_paths(job) == {"model": str(tmp_path / "m.zip")}
    assert input_paths(Reads(None, "x/p.zip")) == {}
    assert output_root(job) == tmp_path / "out"
    moved = relocated(job, {"model": "/scratch/in/m.zip"}, Path("/scratch/out"))
    assert (moved.model, moved.out_path) == ("/scratch/in/m.zip", "/scratch/out/policy.zip")
    assert output_root(object()) is None and relocated(object(), {}, Path("/x")) is not None
    assert ImitateJob.INPUTS == ("init_policy", "init_discriminator")
    assert ImitateJob.OUTPUT == ("out_path", "file")


def test_the_registry_finds_every_method_module_and_needed_methods_run_first():
    assert set(WEIGHT_METHODS) == {"ours", "ours_no_cluster", "kmeans", "naive_gail", "oracle",
                                   "fmdp", "fmdp_oracle", "id_random", "id_gail"}
    assert all(m.description for m in WEIGHT_METHODS.values())
    assert with_needs(["id_gail"]) == ["ours_no_cluster", "id_gail"]
    assert with_needs(["ours_no_cluster", "id_gail", "ours"]) == ["ours_no_cluster", "id_gail",
                                                                  "ours"]
