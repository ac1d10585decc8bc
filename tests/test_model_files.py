"""Model files from others are loaded without running their code: a crafted SB3 zip, expert
folder or VecNormalize pickle never executes, and a corrupt file gets one line naming it."""

import base64
import json
import os
import pickle
import zipfile

import gymnasium
import numpy as np
import pytest
from sb3_contrib import TRPO
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from oodil.data.limits import LimitError
from oodil.runtime.model_files import ModelFileError, load_sb3, load_tensors, load_vecnormalize
from oodil.scenarios.experts import Expert


class Payload:
    """Unpickling this runs a shell command that leaves a marker file."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


def crafted(tmp_path, cls=PPO, name="policy.zip"):
    """A real model zip whose pickled attributes are replaced by the payload."""
    marker = tmp_path / f"ran-{name}"
    path = tmp_path / name
    cls("MlpPolicy", gymnasium.make("Pendulum-v1"), device="cpu").save(path)
    with zipfile.ZipFile(path) as zf:
        files = {n: zf.read(n) for n in zf.namelist()}
    data = json.loads(files["data"])
    evil = base64.b64encode(pickle.dumps(Payload(marker))).decode()
    for key in ("policy_class", "lr_schedule", "observation_space", "action_space"):
        data[key][":serialized:"] = evil  # the JSON's plain fields stay plausible
    data["ep_info_buffer"] = {":type:": "<class 'collections.deque'>", ":serialized:": evil}
    files["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(path, "w") as zf:
        for n, blob in files.items():
            zf.writestr(n, blob)
    return path, marker


def test_a_crafted_sb3_zip_loads_without_running_its_pickles(tmp_path):
    path, marker = crafted(tmp_path)
    model = load_sb3(PPO, path)
    assert not marker.exists()
    assert model.predict(np.zeros(3, np.float32), deterministic=True)[0].shape == (1,)
    with pytest.raises(Exception):  # noqa: B017 (what a plain PPO.load does with the file:
        PPO.load(path, device="cpu")  # it runs the payload, then fails on what it returned)
    assert marker.exists()


def test_a_trained_model_loads_the_same_as_sb3_loads_it(tmp_path):
    env = gymnasium.make("Pendulum-v1")
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=32, seed=0, device="cpu")
    model.learn(128)
    model.save(tmp_path / "m.zip")
    mine, theirs = load_sb3(PPO, tmp_path / "m.zip"), PPO.load(tmp_path / "m.zip", device="cpu")
    obs = np.random.default_rng(0).normal(size=(8, 3)).astype(np.float32)
    np.testing.assert_array_equal(mine.predict(obs, deterministic=True)[0],
                                  theirs.predict(obs, deterministic=True)[0])
    with pytest.raises(ModelFileError, match="shape"):
        load_sb3(PPO, tmp_path / "m.zip", observation_space=gymnasium.spaces.Box(-1, 1, (4,)))


def test_a_saved_model_has_the_same_bytes_on_another_machine(tmp_path, monkeypatch):
    """The machine's kernel and Python release are left out of the zip; the pinned library
    versions stay, and the model still loads the same."""
    import platform

    from oodil.runtime.model_files import save_sb3

    model = PPO("MlpPolicy", gymnasium.make("Pendulum-v1"), n_steps=64, seed=0, device="cpu")
    save_sb3(model, tmp_path / "here.zip")
    monkeypatch.setattr(platform, "platform", lambda *a, **k: "Linux-9.9-other-kernel")
    monkeypatch.setattr(platform, "version", lambda: "#2 SMP PREEMPT_DYNAMIC Tue Dec 1")
    monkeypatch.setattr(platform, "python_version", lambda: "3.11.99")
    save_sb3(model, tmp_path / "there.zip")
    assert (tmp_path / "here.zip").read_bytes() == (tmp_path / "there.zip").read_bytes()
    with zipfile.ZipFile(tmp_path / "there.zip") as zf:
        info = zf.read("system_info.txt").decode()
    assert "Stable-Baselines3:" in info and "OS:" not in info and "Python:" not in info
    obs = np.zeros((2, 3), np.float32)
    loaded = load_sb3(PPO, tmp_path / "there.zip")
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0],
                                  model.predict(obs, deterministic=True)[0])


def test_a_crafted_expert_folder_is_refused_and_never_runs(tmp_path):
    folder = tmp_path / "expert"
    folder.mkdir()
    _, marker = crafted(folder, TRPO)
    norm = VecNormalize(DummyVecEnv([lambda: gymnasium.make("Pendulum-v1")]))
    norm.save(str(folder / "vecnormalize.pkl"))
    Expert(folder)  # a genuine VecNormalize and a crafted zip: loads, runs nothing
    assert not marker.exists()
    pkl_marker = tmp_path / "ran-pkl"
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload(pkl_marker)))
    with pytest.raises(ModelFileError, match=r"vecnormalize\.pkl.*posix\.system|system"):
        Expert(folder)
    assert not pkl_marker.exists()
    with pytest.raises(ModelFileError, match=r"vecnormalize\.pkl"):
        load_vecnormalize(folder / "vecnormalize.pkl")


def test_corrupt_files_get_one_line_naming_them(tmp_path):
    bad_zip, bad_pt = tmp_path / "policy.zip", tmp_path / "discriminator.pt"
    bad_zip.write_bytes(b"not a zip")
    bad_pt.write_bytes(b"\x80\x02 not torch")
    with pytest.raises(ModelFileError, match=r"policy\.zip: not a stable-baselines3 model"):
        load_sb3(PPO, bad_zip)
    with pytest.raises(ModelFileError, match=r"discriminator\.pt: not a weights file"):
        load_tensors(bad_pt)
    other = tmp_path / "other.zip"
    SAC("MlpPolicy", gymnasium.make("Pendulum-v1"), device="cpu").save(other)
    with pytest.raises(ModelFileError, match=r"other\.zip: its policy class comes from "
                                             r"'stable_baselines3\.sac\.policies'"):
        load_sb3(PPO, other)


def test_pickled_policy_kwargs_are_rebuilt_from_json_and_unknown_classes_refused(tmp_path):
    from oodil.adversarial.gail import StandardisedInput

    path = tmp_path / "normalised.zip"
    PPO("MlpPolicy", gymnasium.make("Pendulum-v1"), device="cpu", seed=0, policy_kwargs={
        "features_extractor_class": StandardisedInput, "net_arch": [8],
        "features_extractor_kwargs": {"mean": [0.5] * 3, "std": [2.0] * 3}}).save(path)
    mine, theirs = load_sb3(PPO, path), PPO.load(path, device="cpu")
    assert isinstance(mine.policy.features_extractor, StandardisedInput)
    obs = np.random.default_rng(0).normal(size=(4, 3)).astype(np.float32)
    np.testing.assert_array_equal(mine.predict(obs, deterministic=True)[0],
                                  theirs.predict(obs, deterministic=True)[0])
    with zipfile.ZipFile(path) as zf:
        files = {n: zf.read(n) for n in zf.namelist()}
    data = json.loads(files["data"])
    data["policy_kwargs"]["features_extractor_class"] = "<class 'subprocess.Popen'>"
    files["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(path, "w") as zf:
        for n, blob in files.items():
            zf.writestr(n, blob)
    with pytest.raises(ModelFileError, match=r"policy_kwargs\.features_extractor_class"):
        load_sb3(PPO, path)


def test_a_tensor_whose_strides_declare_more_than_its_file_holds_is_refused(tmp_path):
    """A 4-byte storage viewed with stride 0 as a 10^6 x 10^6 (or a 1000 x 1000) tensor:
    weights-only loading accepts the view; using it would allocate what the file never held."""
    import torch

    path = tmp_path / "discriminator.pt"
    torch.save({"net": {"weight": torch.zeros(1).expand(10**6, 10**6)}}, path)
    with pytest.raises(LimitError, match=r"discriminator\.pt.*'/net/weight'"):
        load_tensors(path)
    torch.save({"net": [torch.zeros(1).expand(1000, 1000)]}, path)
    with pytest.raises(ModelFileError, match=r"'/net/0' of shape \(1000, 1000\) is a view"):
        load_tensors(path)
    torch.save({"net": {"weight": torch.ones(3, 4)}}, path)
    assert load_tensors(path)["net"]["weight"].sum() == 12
