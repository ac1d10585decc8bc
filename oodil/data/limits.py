"""Size limits on files from others, checked before anything is allocated.

Each limit has a default no real pool or model meets (the largest pool we ship has ~1e6
states) and an environment variable that raises it, ``OODIL_LIMIT_<NAME>`` (for example
``OODIL_LIMIT_ROWS=5e7``). A file over a limit is refused in one line naming the file, the
limit and that variable.
"""

from __future__ import annotations

import itertools
import json
import math
import os
from pathlib import Path
from typing import Any

DEFAULTS: dict[str, float] = {
    "rows": 2e7,  # rows (states) of a Parquet file, or steps of a Minari dataset
    "bytes": 2**33,  # decompressed bytes of a Parquet file
    "model_bytes": 2**30,  # bytes of a model file, of each member of its zip, of a JSON file
    "obs_dim": 4096,  # values per observation, state or action row
    "width": 8192,  # units of a network layer named by a model file
    "layers": 64,  # layers of a network named by a model file
    "parameters": 1e8,  # weights of a network named by a model file (400 MB in float32)
    "sub_length": 10_000,  # a clustering model's sub-trajectory length
    "abs_value": 1e8,  # the largest |value| an observation or simulator state may hold
}


class LimitError(ValueError):
    """A file (or setting) over one of the size limits; the message names both."""


def limit(name: str) -> float:
    """The limit ``name``: its default, or the value of ``OODIL_LIMIT_<NAME>``."""
    variable = f"OODIL_LIMIT_{name.upper()}"
    text = os.environ.get(variable)
    if text is None:
        return DEFAULTS[name]
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not value > 0 or not math.isfinite(value):
        raise LimitError(f"{variable}={text!r}: a limit is a positive number")
    return value


def check_limit(name: str, value: float, where: str, what: str) -> None:
    """Refuse ``value`` (``what`` of ``where``) above the limit ``name``."""
    cap = limit(name)
    if not value <= cap:  # NaN is refused too
        raise LimitError(f"{where}: {what} is {value:g}, above the limit of {cap:g} "
                         f"(raise it with OODIL_LIMIT_{name.upper()}=<n> if the file is yours)")


def mlp_parameters(sizes: list[int]) -> int:
    """Weights and biases of a fully connected network with these layer sizes."""
    return sum(a * b + b for a, b in itertools.pairwise(sizes))


def check_file_size(path: str | os.PathLike) -> None:
    """Refuse a model or metadata file larger than the ``model_bytes`` limit."""
    check_limit("model_bytes", Path(path).stat().st_size, str(path), "its size in bytes")


def read_json_file(path: str | os.PathLike) -> Any:
    """A small JSON file of a models folder or dataset (``config.json``, ``scorer.json``,
    ``metadata.json``), within the ``model_bytes`` limit; one line naming it if it does not
    parse."""
    check_file_size(path)
    try:
        return json.loads(Path(path).read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc
