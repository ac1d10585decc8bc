"""Text from data files made safe to print: control and format characters shown as escapes.

A ``source`` name (or any string read from a file) may hold terminal control sequences (an OSC
title, clear-screen, a CR/LF that forges a table row) or bidirectional overrides; printed raw,
the terminal would act on them. Every such character is written as its Python escape
(``\\x1b``, ``\\r``, ``\\u202e``), and a backslash as ``\\\\`` so that an escape shown cannot be
forged either.
"""

from __future__ import annotations

import unicodedata

UNSAFE_CATEGORIES = {"Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"}


def escaped(text: object) -> str:
    """``str(text)`` with every control or format character (and backslash) escaped."""
    out = []
    for ch in str(text):
        if ch == "\\":
            out.append("\\\\")
        elif unicodedata.category(ch) in UNSAFE_CATEGORIES:
            out.append(ch.encode("unicode_escape").decode("ascii"))
        else:
            out.append(ch)
    return "".join(out)
