"""oodil: out-of-dynamics imitation learning from multimodal demonstrations (CoRL 2022)."""

from oodil.runtime.machine import pin_math

pin_math()  # before any torch math: the same bytes on every CPU the pins reach

__version__ = "0.1.0"
