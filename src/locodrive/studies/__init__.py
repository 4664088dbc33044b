"""Operating-range studies of a drive (issue 5): sweeps, Campbell diagram, stability map, Monte Carlo.

- :mod:`.reduced`: the fast operating-point evaluator on a reduced modal basis (error bound checked by
  :mod:`.check`);
- :mod:`.engine`: chunks on local processes or a Dask cluster, progress bar, resumable store;
- :mod:`.sweep`: grids of operating and model parameters (:mod:`.paths`) to xarray / NetCDF;
- :mod:`.campbell` with :mod:`.excitation`: damped frequencies over speed tracked by shape, crossings;
- :mod:`.stability`: largest real part over s0 x v and the creepage where stability is lost;
- :mod:`.montecarlo`: seeded Monte Carlo over uncertain parameters.

Data come from a :class:`~locodrive.drive.model.DriveModel` (the built-in 109E or a model file); the
``locodrive sweep | campbell | stability | montecarlo`` commands and the benchmarks use them.
"""

from .campbell import CampbellResult, campbell_diagram, track_by_shape
from .check import ReductionCheck, reduction_error
from .excitation import FrequencyLaw, excitation_lines, parse_frequency_law
from .montecarlo import Distribution, monte_carlo, parse_distribution
from .reduced import ReducedDrive, evaluate, reduced_drive, reduced_modes
from .stability import StabilityMap, creepage_boundary, stability_map
from .sweep import Axis, read_netcdf, sweep, write_netcdf

__all__ = [
    "Axis",
    "CampbellResult",
    "Distribution",
    "FrequencyLaw",
    "ReducedDrive",
    "ReductionCheck",
    "StabilityMap",
    "campbell_diagram",
    "creepage_boundary",
    "evaluate",
    "excitation_lines",
    "monte_carlo",
    "parse_distribution",
    "parse_frequency_law",
    "read_netcdf",
    "reduced_drive",
    "reduced_modes",
    "reduction_error",
    "stability_map",
    "sweep",
    "track_by_shape",
    "write_netcdf",
]
