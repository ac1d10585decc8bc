"""oodil: out-of-dynamics imitation learning from multimodal demonstrations (CoRL 2022)."""

__version__ = "0.1.0"
