"""Input and output helpers: strict problem tables (:mod:`.tables`), per-kind problem schemas and
physical checks (:mod:`.schemas`), and safe output files (:mod:`.output`)."""

from .output import atomic_path, check_destination, check_directory
from .tables import check_table, read_table
from .schemas import SCHEMAS, validate_problem

__all__ = ["check_table", "read_table", "SCHEMAS", "validate_problem", "atomic_path",
           "check_destination", "check_directory"]
