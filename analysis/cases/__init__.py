"""The measurement-case format of docs/cases.md: reading, validating, writing.

Each kind's schema (:class:`KindSpec`) is registered by its domain (:func:`register_kind`,
found through the ``skisnow.case_kinds`` entry points); :data:`KINDS` lists them."""
from .case import Case, load_case
from .schema import KINDS, REQUIRED, KindSpec, TableSpec, register_kind, unregister_kind
from .tables import CaseError, Table, read_table
from .write import write_case, write_table

__all__ = ["KINDS", "REQUIRED", "Case", "CaseError", "KindSpec", "Table", "TableSpec",
           "load_case", "read_table", "register_kind", "unregister_kind", "write_case", "write_table"]
