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
from gymnasium import spaces

from oodil.data.limits import check_limit, mlp_parameters, open_regular, read_regular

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


# classes a policy's kwargs may name (by their str()): torch's activations, imported only when
# named, and the classes the floors above register (``register_policy_class``)
TORCH_ACTIVATIONS = {f"<class 'torch.nn.modules.activation.{n}'>": ("torch.nn", n)
                     for n in ("Tanh", "ReLU", "ELU", "LeakyReLU", "SiLU", "GELU")}
REGISTERED_CLASSES: dict[str, type] = {}


def register_policy_class(cls: type) -> type:
    """Let a saved policy's kwargs name ``cls`` (use as a decorator where it is defined): the
    module above that defines a policy layer registers it, so this one imports nothing
    above it by name."""
    REGISTERED_CLASSES[str(cls)] = cls
    return cls


class ModelFileError(ValueError):
    """A model file that cannot be loaded safely, or at all; the message names the file."""


# the members an SB3 zip holds: its JSON, torch state dicts, and two text files
ZIP_MEMBER = re.compile(r"data|_stable_baselines3_version|system_info\.txt|[\w.]+\.pth")


def _zip_members(path: Path) -> dict[str, bytes]:
    """The members of an SB3 zip, each within the ``model_bytes`` limit before it is inflated."""
    try:
        with open_regular(path) as f, zipfile.ZipFile(f) as zf:
            infos = zf.infolist()
            for info in infos:
                if not ZIP_MEMBER.fullmatch(info.filename):
                    raise ModelFileError(f"{path}: holds {info.filename!r}, not a member of a "
                                         f"stable-baselines3 model file")
                check_limit("model_bytes", info.file_size, str(path),
                            f"its member {info.filename!r}")
            check_limit("model_bytes", sum(i.file_size for i in infos), str(path),
                        "its decompressed size")
            return {info.filename: zf.read(info) for info in infos}
    except (zipfile.BadZipFile, OSError, EOFError, RuntimeError) as exc:
        raise ModelFileError(f"{path}: not a stable-baselines3 model file ({exc})") from exc


def _zip_data(path: Path, members: dict[str, bytes]) -> dict:
    try:
        data = json.loads(members["data"])
    except (KeyError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"{path}: not a stable-baselines3 model file ({exc!r})") from exc
    if not isinstance(data, dict):
        raise ModelFileError(f"{path}: its data is not a JSON object")
    return data


def _is_plain(value: Any) -> bool:
    """A number, bool or None, or a list / dict of them: what a kept field may hold."""
    if value is None or isinstance(value, bool | int | float):
        return True
    if isinstance(value, list):
        return all(_is_plain(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, str) and _is_plain(v) for k, v in value.items())
    return False


def _kept_fields(data: dict) -> dict:
    """The fields SB3 may see: plain numeric ones, and placeholders for the pickled ones (which
    ``custom_objects`` replaces unopened); strings such as ``env`` and anything else dropped."""
    return {k: v for k, v in data.items()
            if _is_plain(v) or (isinstance(v, dict) and SERIALIZED in v)}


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


def zip_policy_module(path: str | os.PathLike) -> str | None:
    """The module of the policy class an SB3 zip names (which algorithm made it), read from
    its JSON without unpickling anything."""
    path = Path(path)
    stored = _zip_data(path, _zip_members(path)).get("policy_class", {})
    module = stored.get("__module__") if isinstance(stored, dict) else None
    return module if isinstance(module, str) else None


def load_sb3(cls: Any, path: str | os.PathLike, observation_space: spaces.Space | None = None,
             action_space: spaces.Space | None = None) -> Any:
    """An SB3 / sb3-contrib model of class ``cls`` with an ``MlpPolicy``, on the CPU, loaded
    without unpickling anything; given spaces must have the stored shapes."""
    path = Path(path)
    members = _zip_members(path)
    data = _zip_data(path, members)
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
    kept = _kept_fields(data)
    custom = {k: None for k, v in kept.items() if isinstance(v, dict) and SERIALIZED in v}
    custom.update({k: v for k, v in NEUTRAL.items() if k in custom})
    if isinstance(data.get("policy_kwargs"), dict):
        custom["policy_kwargs"] = _policy_kwargs(data["policy_kwargs"], path)
        _check_policy_size(custom["policy_kwargs"], int(np.prod(obs.shape)),
                           int(np.prod(act.shape)), path)
    custom.update(policy_class=policy, observation_space=observation_space or obs,
                  action_space=action_space or act)
    members["data"] = json.dumps(kept).encode()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        for name, blob in members.items():
            zf.writestr(name, blob)
    buffer.seek(0)
    try:
        return cls.load(buffer, device="cpu", custom_objects=custom)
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
        if isinstance(value, str):
            if value in REGISTERED_CLASSES:
                value = REGISTERED_CLASSES[value]
            elif value in TORCH_ACTIVATIONS:
                module, name = TORCH_ACTIVATIONS[value]
                value = getattr(importlib.import_module(module), name)
            else:
                raise ModelFileError(f"{path}: its policy_kwargs.{key} is {value!r}, not a "
                                     f"class oodil loads")
        elif not _is_plain(value):
            raise ModelFileError(f"{path}: its policy_kwargs.{key} is not a plain value")
        kwargs[key] = value
    return kwargs


def _check_policy_size(kwargs: dict, obs_dim: int, act_dim: int, path: Path) -> None:
    """The networks ``net_arch`` builds (actor and critic): each head within the layer and
    width limits (``check_network``), all their weights within the ``parameters`` limit."""
    arch = kwargs.get("net_arch") or [64, 64]
    heads = list(arch.values()) if isinstance(arch, dict) else [arch, arch]
    heads = [h if isinstance(h, list) else [h] for h in heads]
    for widths in heads:
        check_network(obs_dim, widths, path, lambda d, w: mlp_parameters([d, *w, act_dim]))
    count = sum(mlp_parameters([obs_dim, *widths, act_dim]) for widths in heads)
    check_limit("parameters", count, str(path), "its policy's number of weights")


FIXED_DATE = (1980, 1, 1, 0, 0, 0)  # every entry's time in the zips we write
VOLATILE = {"start_time": 0, "ep_info_buffer": None, "ep_success_buffer": None}


def save_sb3(model: Any, path: str | os.PathLike) -> None:
    """``model.save`` made reproducible: the same model gives the same bytes on any machine
    (no wall-clock start time, episode-time buffers, entry dates, memory addresses, the spaces'
    unseeded random generators, the learning-rate schedule, which loading rebuilds from
    ``learning_rate``, or the machine's OS and Python lines of ``system_info.txt``), written
    atomically."""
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
            elif name == "system_info.txt":
                blob = b"".join(line for line in blob.splitlines(keepends=True)
                                if not line.startswith(MACHINE_LINES))
            zout.writestr(zipfile.ZipInfo(name, FIXED_DATE), blob)


MACHINE_LINES = (b"- OS:", b"- Python:")  # system_info.txt's lines that name the machine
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
    from stable_baselines3.common.vec_env import VecNormalize

    path = Path(path)
    blob = read_regular(path)
    try:
        norm = _VecNormalizeUnpickler(io.BytesIO(blob)).load()
    except (pickle.UnpicklingError, EOFError, AttributeError, ValueError, TypeError,
            IndexError, OSError) as exc:
        raise ModelFileError(f"{path}: not a VecNormalize file that loads safely "
                             f"({exc})") from exc
    if not isinstance(norm, VecNormalize) or not hasattr(norm, "obs_rms"):
        raise ModelFileError(f"{path}: holds a {type(norm).__name__}, not a VecNormalize")
    return norm


def load_tensors(path: str | os.PathLike) -> Any:
    """A ``torch.save`` file of tensors and plain containers (weights-only), its size and
    (for the zip format) every member's decompressed size within the ``model_bytes`` limit."""
    path = Path(path)
    with open_regular(path, "model_bytes") as f:
        if zipfile.is_zipfile(f):
            try:
                with zipfile.ZipFile(f) as zf:
                    infos = zf.infolist()
            except (zipfile.BadZipFile, OSError) as exc:
                raise ModelFileError(f"{path}: not a weights file ({exc})") from exc
            check_limit("model_bytes", sum(i.file_size for i in infos), str(path),
                        "its decompressed size")
        import torch  # lazily: a stage that loads no model starts ~1.6 s sooner

        f.seek(0)
        try:
            blob = torch.load(f, weights_only=True)
        except (RuntimeError, pickle.UnpicklingError, EOFError, OSError, ValueError) as exc:
            raise ModelFileError(f"{path}: not a weights file that loads safely "
                                 f"({str(exc).splitlines()[0]})") from exc
    _check_tensors(blob, path, torch.Tensor)
    return blob


def _check_tensors(blob: Any, path: Path, tensor_type: type, at: str = "") -> None:
    """Every tensor in ``blob`` holds its elements in its own bytes (contiguous, its storage
    as large as its shape says: a shape and strides cannot declare a tensor its file does not
    hold) and has at most the ``parameters`` limit of them."""
    if isinstance(blob, dict):
        for key, value in blob.items():
            _check_tensors(value, path, tensor_type, f"{at}/{key}")
    elif isinstance(blob, list | tuple):
        for i, value in enumerate(blob):
            _check_tensors(value, path, tensor_type, f"{at}/{i}")
    elif isinstance(blob, tensor_type):
        check_limit("parameters", blob.numel(), str(path), f"the size of its tensor {at!r}")
        held = blob.untyped_storage().nbytes() - blob.storage_offset() * blob.element_size()
        if not blob.is_contiguous() or held < blob.numel() * blob.element_size():
            raise ModelFileError(f"{path}: its tensor {at!r} of shape {tuple(blob.shape)} is "
                                 f"a view its file does not hold ({held} bytes)")


def model_field(blob: Any, key: str, kind: Any, path: str | os.PathLike) -> Any:
    """``blob[key]`` of a loaded model file, of type ``kind``; else a refusal naming the
    file."""
    if not isinstance(blob, dict) or key not in blob:
        raise ModelFileError(f"{path}: has no {key!r}; not a file oodil wrote")
    value = blob[key]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        raise ModelFileError(f"{path}: its {key!r} is a {type(value).__name__}")
    return value


def check_network(obs_dim: Any, hidden: Any, path: str | os.PathLike,
                  parameters: Any = None) -> None:
    """A network a model file names, within the ``obs_dim``, ``layers``, ``width`` and
    ``parameters`` limits, before it is built: ``parameters(obs_dim, widths)`` counts its
    weights (default: a fully connected network from obs_dim through the widths to 1)."""
    if not isinstance(obs_dim, int) or isinstance(obs_dim, bool) or obs_dim < 1:
        raise ModelFileError(f"{path}: its obs_dim {obs_dim!r} is not a positive integer")
    check_limit("obs_dim", obs_dim, str(path), "its obs_dim")
    widths = list(hidden) if isinstance(hidden, list | tuple) else [hidden]
    check_limit("layers", len(widths), str(path), "its number of layers")
    for width in widths:
        if not isinstance(width, int) or isinstance(width, bool) or width < 1:
            raise ModelFileError(f"{path}: a layer width {width!r} is not a positive integer")
        check_limit("width", width, str(path), "a layer width")
    count = (parameters or (lambda d, w: mlp_parameters([d, *w, 1])))(obs_dim, widths)
    check_limit("parameters", count, str(path), "its network's number of weights")

