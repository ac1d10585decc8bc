"""Size limits on files from others, checked before anything is allocated.

Each limit has a default no real pool or model meets (the largest pool we ship has ~1e6
states) and an environment variable that raises it, ``OODIL_LIMIT_<NAME>`` (for example
``OODIL_LIMIT_ROWS=5e7``). A file over a limit is refused in one line naming the file, the
limit and that variable.

Every file from others is opened through ``open_regular``: only a regular file (or a symlink
to one) is opened, so a device, FIFO or socket can neither block the open nor be read without
end, and what is read of it stops at its limit.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, BinaryIO

try:
    import resource
except ImportError:  # not on Windows: no address-space cap there
    resource = None  # type: ignore[assignment]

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


class FileKindError(ValueError):
    """A path where a regular file is expected that is something else (a FIFO, a device, a
    socket, a directory); the message names the path and what it is."""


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


def _address_space() -> int | None:
    """Bytes of address space this process maps now (Linux's VmSize), None where unknown."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


@contextmanager
def address_space_cap(extra_bytes: float, where: str, what: str) -> Iterator[None]:
    """Inside, the process may map at most ``extra_bytes`` more than it maps on entry
    (``RLIMIT_AS``, put back on exit); an allocation past that raises ``MemoryError``, which
    leaves as ``LimitError`` naming ``where`` and ``what`` was done. Where the platform has
    no such limit the block runs uncapped."""
    now = _address_space()
    if resource is None or now is None:
        yield
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = now + int(extra_bytes)
    for bound in (soft, hard):
        if bound != resource.RLIM_INFINITY:
            cap = min(cap, bound)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    except MemoryError as exc:
        raise LimitError(f"{where}: {what} needed more than {extra_bytes:g} bytes, above "
                         "what the bytes limit allows (twice it and some; raise it with "
                         "OODIL_LIMIT_BYTES=<n> if the file is yours)") from exc
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def mlp_parameters(sizes: list[int]) -> int:
    """Weights and biases of a fully connected network with these layer sizes."""
    return sum(a * b + b for a, b in itertools.pairwise(sizes))


KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
         (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
         (stat.S_ISSOCK, "a socket"))
CHUNK = 1 << 20  # bytes read at a time past a file's stated size


def _check_regular(path: str | os.PathLike, mode: int, via: str = "") -> None:
    if not stat.S_ISREG(mode):
        kind = next((name for test, name in KINDS if test(mode)), "not a plain file")
        raise FileKindError(f"{path}: is {via}{kind}, not a regular file")


def regular_file(path: str | os.PathLike) -> os.stat_result:
    """The status of ``path``, refused (``FileKindError``) unless it is a regular file or a
    symlink to one; a missing path raises ``FileNotFoundError``."""
    info = os.lstat(path)
    if stat.S_ISLNK(info.st_mode):
        info = os.stat(path)
        _check_regular(path, info.st_mode, "a symlink to ")
    _check_regular(path, info.st_mode)
    return info


def open_regular(path: str | os.PathLike, cap: str | None = None) -> BinaryIO:
    """``path`` opened to read bytes, if ``regular_file`` allows it and, with ``cap``, its size
    is within that limit. The open cannot block (``O_NONBLOCK``) and the opened descriptor
    is checked again, so a FIFO or device swapped in after the check is refused too."""
    regular_file(path)
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    try:
        info = os.fstat(fd)
        _check_regular(path, info.st_mode)
        if cap is not None:
            check_limit(cap, info.st_size, str(path), "its size in bytes")
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_regular(path: str | os.PathLike, cap: str = "model_bytes") -> bytes:
    """The bytes of ``path`` (``open_regular``), never more than the limit ``cap``: a file
    that grows past it while it is read is refused as one over it."""
    with open_regular(path, cap) as f:
        most = int(limit(cap))
        parts = [f.read(min(os.fstat(f.fileno()).st_size, most) + 1)]
        got = len(parts[0])
        while parts[-1] and got <= most:
            parts.append(f.read(min(CHUNK, most + 1 - got)))
            got += len(parts[-1])
    check_limit(cap, got, str(path), "its size in bytes")
    return b"".join(parts)


def read_json_file(path: str | os.PathLike) -> Any:
    """A small JSON file of a models folder or dataset (``config.json``, ``scorer.json``,
    ``metadata.json``), read by ``read_regular`` within the ``model_bytes`` limit; one line
    naming it if it does not parse."""
    blob = read_regular(path)
    try:
        return json.loads(blob.decode("utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc


def read_yaml_file(path: str | os.PathLike) -> Any:
    """A YAML settings file (params.yaml, a sweep file), read by ``read_regular`` within the
    ``model_bytes`` limit, without aliases (``*name``: a few hundred bytes of them expand to
    gigabytes); ``yaml.YAMLError`` if it does not parse or holds one."""
    import yaml

    class NoAliases(yaml.SafeLoader):
        def compose_node(self, parent: Any, index: Any) -> Any:
            if self.check_event(yaml.AliasEvent):
                mark = self.peek_event().start_mark
                raise yaml.YAMLError(f"line {mark.line + 1}: a YAML alias (*name); write the "
                                     f"value out instead")
            return super().compose_node(parent, index)

    return yaml.load(read_regular(path).decode("utf-8", errors="replace"), Loader=NoAliases)

