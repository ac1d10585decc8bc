"""Looking a source up by name, the same for every scenario."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Protocol, TypeVar


class Named(Protocol):
    name: str


S = TypeVar("S", bound=Named)


def find_source(sources: Iterable[S], name: str, scenario: str) -> S:
    """The source called ``name``; a clear error listing the known ones otherwise."""
    sources = list(sources)
    for s in sources:
        if s.name == name:
            return s
    raise ValueError(f"no source '{name}' in {scenario}; sources: "
                     f"{', '.join(s.name for s in sources)}")
