"""The data contract: demonstrations and weights as Parquet, validated on every read."""

from oodil.data.atomic import atomic_path, save_figure, write_json
from oodil.data.demos import (
    DataError,
    Demonstrations,
    Problem,
    read_demos,
    validate_file,
    validate_table,
    write_demos,
)
from oodil.data.weights import Weights, read_weights, write_weights

__all__ = [
    "DataError", "Demonstrations", "Problem", "Weights", "atomic_path", "read_demos",
    "read_weights", "save_figure", "validate_file", "validate_table", "write_demos",
    "write_json", "write_weights",
]
