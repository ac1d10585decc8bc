"""Loading model files that others may have made, without running code from them.

An SB3 zip keeps its policy weights as tensors (read weights-only, as SB3 does) and its other
attributes in a JSON ``data`` file, some of them cloudpickled. None of those pickles is
opened: the Box spaces are rebuilt from the JSON's plain fields (or given by the caller and
checked against them), the policy class is the algorithm's ``MlpPolicy`` (the JSON must name
its module), pickled ``policy_kwargs`` are rebuilt from their plain JSON items with classes
named only from ``POLICY_CLASSES``, and every other pickled attribute (schedules, buffers, last
observations) is replaced by a neutral value. ``vecnormalize.pkl`` is read by an unpickler
that only builds VecNormalize, its running statistics, numpy arrays and Box spaces. Anything
else is refused with the file's name; so is a file that does not parse.
"""

from __future__ import annotations

import io
import json
import os
import pickle
import re
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import spaces

SERIALIZED = ":serialized:"
NEUTRAL = {"learning_rate": 0.0, "lr_schedule": None, "clip_range": 0.2, "clip_range_vf": None,
           "train_freq": (1, "step"), "target_kl": None}
# (module, name) pairs the VecNormalize unpickler may build; numpy moved _core in 2.0
VECNORMALIZE_GLOBALS = {
    ("stable_baselines3.common.vec_env.vec_normalize", "VecNormalize"),
    ("stable_baselines3.common.running_mean_std", "RunningMeanStd"),
    ("gymnasium.spaces.box", "Box"),
    ("numpy", "ndarray"), ("numpy", "dtype"),
    ("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"),
    ("numpy.random._pickle", "__generator_ctor"), ("numpy.random._pickle", "__bit_generator_ctor"),
    ("numpy.random._pickle", "__randomstate_ctor"),
    ("numpy.random._pcg64", "PCG64"), ("numpy.random._generator", "Generator"),
    ("numpy.random.bit_generator", "SeedSequence"),
    ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
    ("collections", "OrderedDict"),
}


# classes a policy's kwargs may name (by their str()), imported only when named
POLICY_CLASSES = {
    "<class 'oodil.adversarial.gail.StandardisedInput'>": ("oodil.adversarial.gail",
                                                          "StandardisedInput"),
    **{f"<class 'torch.nn.modules.activation.{n}'>": ("torch.nn", n)
       for n in ("Tanh", "ReLU", "ELU", "LeakyReLU", "SiLU", "GELU")},
}


class ModelFileError(ValueError):
    """A model file that cannot be loaded safely, or at all; the message names the file."""


def _zip_data(path: Path) -> dict:
    try:
        with zipfile.ZipFile(path) as zf:
            return json.loads(zf.read("data"))
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError, UnicodeDecodeError,
            OSError) as exc:
        raise ModelFileError(f"{path}: not a stable-baselines3 model file ({exc})") from exc


def _box(entry: Any, what: str, path: Path) -> spaces.Box:
    """A Box from the JSON's plain fields of a pickled space (shape, dtype, bounds)."""
    if not isinstance(entry, dict) or "gymnasium.spaces.box.Box" not in str(entry.get(":type:")):
        raise ModelFileError(f"{path}: its {what} is not a Box space; only Box models load")
    try:
        shape = tuple(int(n) for n in entry["_shape"])
        bounds = [np.array(str(entry[k]).strip("[]").split(), dtype=np.float64)
                  for k in ("low", "high")]
        if any(b.size != int(np.prod(shape)) for b in bounds):
            raise ValueError("abbreviated bounds")
        dtype = np.dtype(entry["dtype"])
        return spaces.Box(bounds[0].reshape(shape).astype(dtype),
                          bounds[1].reshape(shape).astype(dtype), shape, dtype)
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelFileError(f"{path}: cannot read its {what} ({exc}); pass the env's") from exc


def load_sb3(cls: Any, path: str | os.PathLike, observation_space: spaces.Space | None = None,
             action_space: spaces.Space | None = None) -> Any:
    """An SB3 / sb3-contrib model of class ``cls`` with an ``MlpPolicy``, on the CPU, loaded
    without unpickling anything; given spaces must have the stored shapes."""
    path = Path(path)
    data = _zip_data(path)
    policy = cls.policy_aliases["MlpPolicy"]
    stored = data.get("policy_class", {})
    if not isinstance(stored, dict) or stored.get("__module__") != policy.__module__:
        found = stored.get("__module__") if isinstance(stored, dict) else stored
        raise ModelFileError(f"{path}: its policy class comes from {found!r}; only "
                             f"{cls.__name__}'s MlpPolicy ({policy.__module__}) is loaded")
    obs = _box(data.get("observation_space"), "observation space", path)
    act = _box(data.get("action_space"), "action space", path)
    for given, own, what in ((observation_space, obs, "observation"),
                             (action_space, act, "action")):
        if given is not None and given.shape != own.shape:
            raise ModelFileError(f"{path}: made for {what}s of shape {own.shape}, the env's "
                                 f"are {given.shape}")
    custom = {k: None for k, v in data.items() if isinstance(v, dict) and SERIALIZED in v}
    custom.update({k: v for k, v in NEUTRAL.items() if k in custom})
    if "policy_kwargs" in custom:
        custom["policy_kwargs"] = _policy_kwargs(data["policy_kwargs"], path)
    custom.update(policy_class=policy, observation_space=observation_space or obs,
                  action_space=action_space or act)
    try:
        return cls.load(path, device="cpu", custom_objects=custom)
    except (RuntimeError, ValueError, KeyError, TypeError, zipfile.BadZipFile,
            pickle.UnpicklingError) as exc:
        raise ModelFileError(f"{path}: cannot be loaded ({type(exc).__name__}: "
                             f"{str(exc).splitlines()[0] if str(exc) else ''})") from exc


def _policy_kwargs(entry: dict, path: Path) -> dict:
    """Pickled policy kwargs from their JSON items; a class must be one of POLICY_CLASSES."""
    import importlib

    kwargs = {}
    for key, value in entry.items():
        if key in (":type:", SERIALIZED):
            continue
        if isinstance(value, str) and value.startswith("<class "):
            if value not in POLICY_CLASSES:
                raise ModelFileError(f"{path}: its policy_kwargs.{key} is {value}, not a class "
                                     f"oodil loads")
            module, name = POLICY_CLASSES[value]
            value = getattr(importlib.import_module(module), name)
        kwargs[key] = value
    return kwargs


FIXED_DATE = (1980, 1, 1, 0, 0, 0)  # every entry's time in the zips we write
VOLATILE = {"start_time": 0, "ep_info_buffer": None, "ep_success_buffer": None}


def save_sb3(model: Any, path: str | os.PathLike) -> None:
    """``model.save`` made reproducible: the same model gives the same bytes (no wall-clock
    start time, episode-time buffers, entry dates, memory addresses, the spaces' unseeded
    random generators or the learning-rate schedule, which loading rebuilds from
    ``learning_rate``), written atomically."""
    from oodil.data.atomic import atomic_path

    buffer = io.BytesIO()
    spaces_rng = [(s, s._np_random) for s in (model.observation_space, model.action_space)]
    try:
        for space, _ in spaces_rng:
            space._np_random = None
        model.save(buffer, exclude=["lr_schedule"])
    finally:
        for space, rng in spaces_rng:
            space._np_random = rng
    with zipfile.ZipFile(buffer) as zin:
        entries = [(name, zin.read(name)) for name in zin.namelist()]
    with atomic_path(path) as tmp, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
        for name, blob in entries:
            if name == "data":
                data = json.loads(blob)
                data.update({k: v for k, v in VOLATILE.items() if k in data})
                blob = json.dumps(_without_addresses(data), indent=4).encode()
            zout.writestr(zipfile.ZipInfo(name, FIXED_DATE), blob)


ADDRESS = re.compile(r" at 0x[0-9a-f]+")  # in the str() SB3 keeps beside each pickle


def _without_addresses(value: Any) -> Any:
    """The JSON with the memory addresses of its descriptive strings removed."""
    if isinstance(value, dict):
        return {k: _without_addresses(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_without_addresses(v) for v in value]
    return ADDRESS.sub("", value) if isinstance(value, str) else value


class _VecNormalizeUnpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in VECNORMALIZE_GLOBALS:
            raise pickle.UnpicklingError(f"global '{module}.{name}' is not allowed")
        return super().find_class(module, name)


def load_vecnormalize(path: str | os.PathLike) -> Any:
    """A saved VecNormalize (its statistics; no env attached)."""
    path = Path(path)
    try:
        return _VecNormalizeUnpickler(io.BytesIO(path.read_bytes())).load()
    except (pickle.UnpicklingError, EOFError, AttributeError, ValueError, TypeError,
            IndexError, OSError) as exc:
        raise ModelFileError(f"{path}: not a VecNormalize file that loads safely "
                             f"({exc})") from exc


def load_tensors(path: str | os.PathLike) -> Any:
    """A ``torch.save`` file of tensors and plain containers (weights-only)."""
    try:
        return torch.load(path, weights_only=True)
    except (RuntimeError, pickle.UnpicklingError, EOFError, OSError, ValueError) as exc:
        raise ModelFileError(f"{path}: not a weights file that loads safely "
                             f"({str(exc).splitlines()[0]})") from exc
