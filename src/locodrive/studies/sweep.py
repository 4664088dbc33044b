"""Parameter sweeps over a grid: operating conditions and model parameters to a labelled xarray Dataset.

What it does.  :func:`sweep` evaluates the drive at every point of the Cartesian product of its axes
(:class:`Axis`), with the fast reduced model of :mod:`locodrive.studies.reduced`, in parallel and
resumably (:mod:`locodrive.studies.engine`), and returns an N-dimensional :class:`xarray.Dataset`:

- axes: ``creepage`` [-], ``speed`` [m/s], ``wheel_load`` [N], ``rail`` (``"dry"``/``"wet"``),
  ``wheel_radius`` [m], and any model parameter by its TOML path (``disc_clutch.stiffness``, see
  :mod:`locodrive.studies.paths`); axes not swept take the model's operating point;
- per point and reported mode (``mode`` = 1-based index of the conservative mode, paired by shape):
  ``alpha_hz``, ``beta_hz`` (``lambda / 2 pi = alpha + i beta``), ``damping_factor``, ``mac``,
  ``f_conservative_hz``;
- per point and harmonic: ``gear_force_amplitude_n``, ``gear_force_phase_rad`` and the harmonic's
  frequency ``harmonic_frequency_hz`` (it follows speed, wheel radius and gear ratio,
  :mod:`locodrive.drive.excitation`); per point ``carrier_hz`` and ``supply_hz`` (f_c, f_1); the
  coordinate ``harmonic_hz`` holds the harmonics at the model's own operating point, ``harmonic_label``
  their orders (``"f_c - f_1"``);
- per point: ``max_real_part_hz``, ``real_part_tolerance_hz`` (its round-off bound), ``unstable`` (1 where
  the real part exceeds the bound, :func:`locodrive.studies.roots.is_unstable`), ``unstable_mode``,
  ``rotor_speed_rad_s``,
  ``adhesion_coefficient``, ``adhesion_damping_n_m_s_per_rad``, ``nominal_torque_n_m``.

The attributes record the model (name, SHA-256 and text of its file), the grid, the fixed operating point,
the reduced model's settings and the locodrive version, so that a result file explains itself.
:func:`write_netcdf` saves it (NetCDF 3 by the scipy engine, atomically); :func:`read_netcdf` loads it.

Used by the ``locodrive sweep`` command, the stability map and the benchmarks.
"""

from __future__ import annotations

import io
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from threadpoolctl import threadpool_limits

from .. import __version__
from ..drive.excitation import harmonics_at
from ..drive.model import DriveModel, OperatingPoint
from ..drive.operating import operating_state
from ..drive.system import damping_label
from ..errors import ModelError
from ..export import strict_json
from ..export.atomic import atomic_write, check_file_target
from ..modelfile import text_hash
from .conditions import RAIL_CONDITIONS, operating_model
from .engine import Settings, StudyPoint, default_settings, reduced_for, run_points
from .lowrank import MIN_LINE
from .paths import model_value
from .reduced import LIMIT_HZ, evaluate
from .roots import is_unstable

if TYPE_CHECKING:  # xarray is imported where a dataset is built or read (start-up time)
    import xarray as xr

#: Operating axes and their units; any other axis name is a model parameter path.
OPERATING_AXES = {"creepage": "1", "speed": "m/s", "wheel_load": "N", "rail": "", "wheel_radius": "m"}

_VARIABLES = {
    "alpha_hz": ("Hz", "real part of lambda / 2 pi of the paired damped root"),
    "beta_hz": ("Hz", "imaginary part of lambda / 2 pi (damped natural frequency)"),
    "damping_factor": ("1", "D = -alpha / |lambda|"),
    "mac": ("1", "MAC between the conservative mode and its damped root"),
    "f_conservative_hz": ("Hz", "natural frequency of the conservative model (17)"),
    "gear_force_amplitude_n": ("N", "amplitude of the gear-mesh force k_G d_n per harmonic"),
    "gear_force_phase_rad": ("rad", "phase of the gear-mesh force relative to the harmonic torque"),
    "max_real_part_hz": ("Hz", "largest alpha over all roots except the rigid-body root 0"),
    "real_part_tolerance_hz": ("Hz", "round-off bound of the real parts (eigen-solution backward error)"),
    "unstable": ("1", "1 where max_real_part_hz exceeds real_part_tolerance_hz (unstable), else 0"),
    "unstable_mode": ("1", "mode owning the root with the largest real part"),
    "rotor_speed_rad_s": ("rad/s", "rotor spin speed omega_0 = i (1 + s0) v / r"),
    "adhesion_coefficient": ("1", "mu(s0, v, N0) of the creep law"),
    "adhesion_damping_n_m_s_per_rad": ("N m s/rad", "linearized adhesion damping b per wheel"),
    "nominal_torque_n_m": ("N m", "nominal torque M0 scaling the harmonic amplitudes"),
    "harmonic_frequency_hz": ("Hz", "frequency of the pulsation harmonic at the point, |m f_c + n f_1|"),
    "carrier_hz": ("Hz", "inverter carrier f_c at the point (NaN: fixed spectrum)"),
    "supply_hz": ("Hz", "supply frequency f_1 at the point (NaN: fixed spectrum)"),
}


_HARMONIC_VARS = ("gear_force_amplitude_n", "gear_force_phase_rad", "harmonic_frequency_hz")
_MODE_VARS = ("alpha_hz", "beta_hz", "damping_factor", "mac", "f_conservative_hz")


@dataclass(frozen=True, slots=True)
class Axis:
    """One axis of a sweep: a name (operating axis or model parameter path) and its values (SI).

    Raises
    ------
    ModelError
        If the axis has no values, repeated values, non-finite numbers or unknown rail conditions.
    """

    name: str
    values: tuple

    def __post_init__(self) -> None:
        values = tuple(self.values)
        if not values:
            raise ModelError(self.name, values, "at least one value")
        if len(set(values)) != len(values):
            raise ModelError(self.name, values, "distinct values")
        if self.name == "rail":
            bad = [v for v in values if v not in RAIL_CONDITIONS]
            if bad:
                raise ModelError("rail", bad[0], "one of " + ", ".join(RAIL_CONDITIONS))
        else:
            try:
                values = tuple(float(v) for v in values)
            except (TypeError, ValueError):
                raise ModelError(self.name, values, "numbers") from None
            if not all(np.isfinite(values)):
                raise ModelError(self.name, values, "finite numbers")
        object.__setattr__(self, "values", values)

    @property
    def is_model_parameter(self) -> bool:
        """True for a model parameter path, False for an operating axis."""
        return self.name not in OPERATING_AXES


def _point(model: DriveModel, base: OperatingPoint, rail: str, names: Sequence[str], combo) -> StudyPoint:
    values = dict(zip(names, combo, strict=True))
    changes = tuple((n, float(values[n])) for n in names if n not in OPERATING_AXES)
    radius = values.get("wheel_radius")
    return StudyPoint(
        changes=changes,
        creepage=float(values.get("creepage", base.creepage)),
        speed=float(values.get("speed", base.speed)),
        wheel_load=float(values.get("wheel_load", base.wheel_load)),
        rail=str(values.get("rail", rail)),
        wheel_radius=None if radius is None else float(radius),
    )


def grid_points(
    model: DriveModel, axes: Sequence[Axis], point: OperatingPoint | None = None, rail: str = "model"
) -> list[StudyPoint]:
    """The Cartesian product of the axes (C order: the last axis varies fastest) as study points.

    Raises
    ------
    ModelError
        If two axes share a name or a model parameter path does not exist.
    """
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise ModelError("axes", names, "distinct axis names")
    for axis in axes:
        if axis.is_model_parameter:
            model_value(model, axis.name)
    base = model.operating_point if point is None else point
    return [_point(model, base, rail, names, c) for c in itertools.product(*(a.values for a in axes))]


def _polar_parts(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    alpha, beta = values.real / (2 * np.pi), values.imag / (2 * np.pi)
    magnitude = np.abs(values)
    damping = np.divide(-values.real, magnitude, out=np.zeros_like(alpha), where=magnitude > 0)
    return alpha, beta, damping


def study_variables(flat: dict[str, np.ndarray], shape: tuple[int, ...]) -> dict[str, np.ndarray]:
    """Flat engine rows to the named study variables, reshaped to ``shape`` + trailing dimensions."""
    alpha, beta, damping = _polar_parts(flat["eigenvalue"])
    force = flat["gear_force"]
    out = {
        "alpha_hz": alpha,
        "beta_hz": beta,
        "damping_factor": damping,
        "mac": flat["mac"],
        "f_conservative_hz": flat["f_conservative_hz"],
        "gear_force_amplitude_n": np.abs(force),
        "gear_force_phase_rad": np.angle(force),
        "unstable_mode": flat["unstable_mode"].astype(np.int32),
    }
    for key in ("max_real_part_hz", "rotor_speed_rad_s", "adhesion_coefficient"):
        out[key] = flat[key]
    out["real_part_tolerance_hz"] = flat["real_part_tolerance_hz"]
    out["unstable"] = is_unstable(flat["max_real_part_hz"], flat["real_part_tolerance_hz"]).astype(np.int8)
    out["adhesion_damping_n_m_s_per_rad"] = flat["adhesion_damping_n_m_s_per_rad"]
    out["nominal_torque_n_m"] = flat["nominal_torque_n_m"]
    out["harmonic_frequency_hz"] = flat["harmonic_hz"]
    for key in ("carrier_hz", "supply_hz"):
        out[key] = flat[key]
    return {k: v.reshape(shape + v.shape[1:]) for k, v in out.items()}


def prepare_dataset() -> None:
    """Import what building and writing a dataset needs (xarray, the duck-array modules it looks up on
    first use, its NetCDF writer).

    The engine calls it while its worker processes compute, so that the import does not add to the wall
    time.
    """
    import xarray as xr

    xr.Dataset({"x": ("x", np.zeros(1))}).to_netcdf(engine="scipy")  # also the NetCDF writer's imports


def study_dataset(
    model: DriveModel,
    variables: dict[str, np.ndarray],
    dims: Sequence[str],
    coords: dict[str, Any],
    attrs: dict[str, Any],
) -> xr.Dataset:
    """A labelled dataset of study variables with units, the mode and harmonic axes and the model attrs."""
    import xarray as xr

    data = {}
    for name, values in variables.items():
        extra = ("harmonic",) if name in _HARMONIC_VARS else ("mode",) if name in _MODE_VARS else ()
        unit, text = _VARIABLES[name]
        data[name] = xr.Variable(tuple(dims) + extra, values, attrs={"units": unit, "long_name": text})
    report = variables["alpha_hz"].shape[-1]
    own = harmonics_at(model, operating_state(model))
    harmonics = own.frequencies_hz
    all_coords = {
        **coords,
        "mode": ("mode", np.arange(1, report + 1, dtype=np.int32), {"long_name": "conservative mode index"}),
        "harmonic": ("harmonic", np.arange(1, harmonics.size + 1, dtype=np.int32)),
        "harmonic_hz": (
            "harmonic",
            harmonics,
            {"units": "Hz", "long_name": f"harmonic at the model's operating point ({own.evaluated_at()})"},
        ),
        "harmonic_label": ("harmonic", np.array(own.labels(), dtype=str)),
    }
    return xr.Dataset(data, coords=all_coords, attrs={**model_attrs(model), **attrs})


def model_attrs(model: DriveModel) -> dict[str, Any]:
    """Attributes that identify the model and the software."""
    return {
        "model_name": model.name,
        "model_sha256": text_hash(model.source_text),
        "model_file": model.source_text,
        "locodrive_version": __version__,
        "conventions": "SI (speed in m/s); eigenvalues lambda / 2 pi = alpha + i beta [Hz]",
        "damping": damping_label(model),
    }


def settings_attrs(settings: Settings, reduced_note: str = "") -> dict[str, Any]:
    """Attributes of the reduced model's settings."""
    path = {
        "lowrank": "; lines of creepage tracked from one eigen-decomposition per line "
        "(exact low-rank path, locodrive.studies.lowrank)",
        "dense": "; one dense eigen-solution per point",
    }[settings.method]
    return {
        "limit_hz": settings.limit_hz,
        "basis_hz": -1.0 if settings.basis_hz is None else settings.basis_hz,
        "reported_modes": settings.report,
        "method": "reduced modal basis (locodrive.studies.reduced)" + path + reduced_note,
        "evaluation": settings.method,
    }


def error_attrs(
    model: DriveModel, points: Sequence[StudyPoint], flat: dict[str, np.ndarray], settings: Settings
) -> dict[str, Any]:
    """Measured errors of a study's numbers, for its dataset's attributes.

    - ``lowrank_vs_dense_*``: the low-rank path against the dense eigen-solution of the same reduced
      model, at every line's checkpoint (its largest creepage) and at the sample points below;
      ``lowrank_checked_lines`` and ``lowrank_fallback_points`` count the lines checked and the points the
      safeguards solved densely (0 and 0 for ``method="dense"``);
    - ``reduced_vs_full_*``: the reduced model against the full model (eigen-solution of size 254 and
      direct harmonic solve, :func:`locodrive.studies.check.reduction_error`) at the sample points: the
      first and last point and those with the largest real part and the largest gear force.
    """
    from .check import reduction_error

    check = flat.get("lowrank_check_error", np.array([np.nan]))
    checked = check[np.isfinite(check)]
    amplitude = np.abs(flat["gear_force"]).max(axis=1, initial=0.0)
    picks = (0, len(points) - 1, int(np.argmax(flat["max_real_part_hz"])), int(np.argmax(amplitude)))
    sample = sorted(set(picks))
    root_err = force_err = 0.0
    full = {"frequency_error": 0.0, "eigenvalue_error": 0.0, "gear_force_error": 0.0}
    groups: dict[tuple, list[StudyPoint]] = {}
    for i in sample:
        point = points[i]
        variant, reduced = reduced_for(model, point.changes, settings)
        conditions = operating_model(variant, point.rail, point.wheel_radius)
        with threadpool_limits(limits=1):  # the arithmetic of the workers
            dense = evaluate(reduced, conditions, point.operating_point)
        scale = np.maximum(np.abs(dense.eigenvalues), 1.0)
        root_err = max(root_err, float(np.max(np.abs(flat["eigenvalue"][i] - dense.eigenvalues) / scale)))
        force = np.abs(flat["gear_force"][i] - dense.gear_force) / np.abs(dense.gear_force)
        force_err = max(force_err, float(np.max(force, initial=0.0)))
        groups.setdefault((point.changes, point.rail, point.wheel_radius), []).append(point)
    for (changes, rail, radius), members in groups.items():  # one full model per variant
        variant, reduced = reduced_for(model, changes, settings)
        measured = reduction_error(
            reduced, operating_model(variant, rail, radius), [p.operating_point for p in members]
        )
        for key in full:
            full[key] = max(full[key], float(getattr(measured, key)))
    return {
        "lowrank_vs_dense_root_error": max(root_err, float(checked.max(initial=0.0))),
        "lowrank_vs_dense_gear_force_error": force_err,
        "lowrank_checked_lines": int(checked.size),
        "lowrank_fallback_points": int(np.sum(flat.get("lowrank_fallbacks", 0))),
        **{f"reduced_vs_full_{key}": value for key, value in full.items()},
        "error_sample_points": strict_json.dumps([_point_json(points[i]) for i in sample]),
        "error_note": "relative errors measured in this run (locodrive.studies.sweep.error_attrs)",
    }


def _point_json(point: StudyPoint) -> dict[str, Any]:
    return {
        "creepage": point.creepage,
        "speed_m_s": point.speed,
        "wheel_load_n": point.wheel_load,
        "rail": point.rail,
        "wheel_radius_m": point.wheel_radius,
        "changes": dict(point.changes),
    }


def line_major(axes: Sequence[Axis]) -> list[int]:
    """Axis order with the creepage last, so that consecutive points form lines of creepage."""
    names = [a.name for a in axes]
    if "creepage" not in names:
        return list(range(len(axes)))
    c = names.index("creepage")
    return [i for i in range(len(axes)) if i != c] + [c]


def _reorder(
    flat: dict[str, np.ndarray], shape: tuple[int, ...], order: Sequence[int]
) -> dict[str, np.ndarray]:
    """Rows computed in axis order ``order`` back to the C order of the original axes."""
    inverse = np.argsort(order)
    out = {}
    for key, values in flat.items():
        grid = values.reshape(tuple(shape[i] for i in order) + values.shape[1:])
        axes = tuple(inverse) + tuple(range(len(order), values.ndim + len(order) - 1))
        out[key] = np.transpose(grid, axes).reshape(values.shape)
    return out


def dim_name(name: str) -> str:
    """A NetCDF-safe dimension name for an axis: ``wheelset.stiffnesses[2]`` -> ``wheelset.stiffnesses_2``."""
    return name.replace("[", "_").replace("]", "")


def _axis_coord(axis: Axis) -> tuple:
    unit = OPERATING_AXES.get(axis.name, "SI")
    values = np.array(axis.values, dtype=str if axis.name == "rail" else float)
    attrs = {"units": unit} if unit else {}
    if axis.is_model_parameter:
        attrs["parameter_path"] = axis.name
    return (dim_name(axis.name), values, attrs)


def sweep(
    model: DriveModel,
    axes: Sequence[Axis],
    *,
    point: OperatingPoint | None = None,
    rail: str = "model",
    limit_hz: float = LIMIT_HZ,
    basis_hz: float | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    method: str = "lowrank",
) -> xr.Dataset:
    """Evaluate the drive over the grid of ``axes``: damped modes and gear forces at every point.

    Parameters
    ----------
    model : DriveModel
        The nominal model.
    axes : sequence of Axis
        Grid axes (operating axes in SI, model parameters by TOML path).
    point : OperatingPoint, optional
        Fixed values of operating axes that are not swept (default: the model's operating point).
    rail : {"model", "dry", "wet"}
        Rail condition when ``rail`` is not an axis.
    limit_hz, basis_hz : float
        Report limit and basis cutoff of the reduced model [Hz].
    scheduler, workers, store, progress
        See :func:`locodrive.studies.engine.run_points` (local workers are spawned processes: a script
        calling this needs the usual ``if __name__ == "__main__":`` guard).
    method : {"lowrank", "dense"}
        Exact low-rank tracking along the creepage (default) or one dense eigen-solution per point; see
        :class:`locodrive.studies.engine.Settings`.  The dataset's attributes give the errors measured
        in the run (:func:`error_attrs`).

    Returns
    -------
    xarray.Dataset
        Dimensions: the axes in order, then ``mode`` or ``harmonic``.
    """
    order = line_major(axes)  # lines of creepage stay together in the chunks of the engine
    points = grid_points(model, [axes[i] for i in order], point, rail)
    settings = default_settings(model, limit_hz, basis_hz, method)
    names = [a.name for a in axes]
    line = len(axes[names.index("creepage")].values) if "creepage" in names else 1
    line = line if method == "lowrank" and line >= MIN_LINE else 1  # chunks of whole trackable lines
    flat = run_points(
        model,
        points,
        settings,
        scheduler=scheduler,
        workers=workers,
        store=store,
        progress=progress,
        line=line,
        meanwhile=prepare_dataset,
    )
    errors = error_attrs(model, points, flat, settings)
    shape = tuple(len(a.values) for a in axes)
    flat = _reorder(flat, shape, order)
    base = model.operating_point if point is None else point
    attrs = {
        "title": "locodrive sweep",
        "grid": strict_json.dumps([{"name": a.name, "values": list(a.values)} for a in axes]),
        "fixed_operating_point": strict_json.dumps(
            {
                "creepage": base.creepage,
                "speed_m_s": base.speed,
                "wheel_load_n": base.wheel_load,
                "rail": rail,
            }
        ),
        **settings_attrs(settings),
        **errors,
    }
    coords = {dim_name(a.name): _axis_coord(a) for a in axes}
    dims = [dim_name(a.name) for a in axes]
    return study_dataset(model, study_variables(flat, shape), dims, coords, attrs)


def write_netcdf(dataset: xr.Dataset, path: str | Path) -> Path:
    """Write ``dataset`` as NetCDF (scipy engine, NetCDF 3) atomically; returns the path.

    Raises
    ------
    ModelError
        If the folder does not exist.
    """
    path = check_file_target(path, "--netcdf")
    payload = dataset.to_netcdf(engine="scipy")
    with atomic_write(path, field="--netcdf") as handle:
        handle.write(bytes(payload) if not isinstance(payload, bytes) else payload)
    return path


def read_netcdf(path: str | Path) -> xr.Dataset:
    """Load a study dataset written by :func:`write_netcdf` (fully into memory)."""
    import xarray as xr

    with open(path, "rb") as handle:
        data = handle.read()
    with xr.open_dataset(io.BytesIO(data), engine="scipy") as ds:
        return ds.load()
