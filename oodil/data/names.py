"""Names that become paths: a source's expert folder, a method's or an imitator's files, a
Minari dataset id's folders. Every such name is one path component of ASCII letters, digits,
``_``, ``-`` and ``.`` (not first, so never ``.`` or ``..``), at most ``MAX_LENGTH`` long;
anything else is refused before a path is built from it. Names read from data (a
demonstration's ``source``) never become paths: folders made per source are numbered.
"""

from __future__ import annotations

import re

MAX_LENGTH = 100
PATH_NAME = re.compile(rf"[A-Za-z0-9][A-Za-z0-9_.-]{{0,{MAX_LENGTH - 1}}}")
RULE = "ASCII letters, digits, '_', '-' and '.' (not first)"


class UnsafeNameError(ValueError):
    """A name that would not stay one plain component of a path."""


def check_path_name(name: object, what: str) -> str:
    """``name`` if it is one safe path component, else a refusal naming ``what``."""
    if not isinstance(name, str) or not PATH_NAME.fullmatch(name):
        raise UnsafeNameError(f"{what} {name!a} becomes a folder name: use {RULE}, at most "
                              f"{MAX_LENGTH} characters")
    return name


def check_path_names(names: object, what: str) -> list[str]:
    """Each of ``names`` checked by `check_path_name`."""
    return [check_path_name(n, what) for n in names]  # type: ignore[union-attr]
