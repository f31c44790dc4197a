"""Export to C99: a scenario's tuned coupling (with its safety layer) or a MATLAB
``.fis`` system, as a header and a source file that reproduce the Python kernels'
doubles (:func:`export_c`, ``fuzzycoupling export c``)."""

from fuzzycoupling.export.c import CExport, export_c, export_fis, export_scenario
from fuzzycoupling.export.fis_c import ExportError

__all__ = ["CExport", "ExportError", "export_c", "export_fis", "export_scenario"]
