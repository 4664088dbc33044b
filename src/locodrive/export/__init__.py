"""Getting results out: plain records for tables/CSV/JSON, matrix files, atomic writes.

- :mod:`.records`: operating point and modal table as JSON-ready dicts (keys are contracts: extend, never
  rename).
- :mod:`.matrices`: the assembled matrices as ``.npz`` or MATLAB ``.mat``.
- :mod:`.atomic`: write-to-temporary-then-rename, so that no half-written file is ever left behind.
"""

from .atomic import atomic_write
from .matrices import MATRIX_KEYS, matrix_arrays, write_matrices
from .records import modal_records, operating_point_record

__all__ = [
    "MATRIX_KEYS",
    "atomic_write",
    "matrix_arrays",
    "modal_records",
    "operating_point_record",
    "write_matrices",
]
