"""Monte Carlo over uncertain model parameters: distributions of natural frequencies and gear forces.

What it does.  The values of the 109E model are partly estimates (tag ``E`` in the model file).
:func:`monte_carlo` draws every uncertain parameter (:class:`Distribution` on a dotted model path,
:mod:`locodrive.studies.paths`) from a seeded ``numpy.random.default_rng`` in a fixed order, so the samples
are reproducible and independent of how the evaluation is distributed; evaluates each sample at one
operating point with the reduced model (:mod:`locodrive.studies.engine`, local processes or a Dask
cluster); and returns an :class:`xarray.Dataset` with dimension ``sample``: the damped frequencies and
damping of each reported mode, the gear-force amplitudes of each harmonic, the drawn parameter values, and
the probability that a harmonic lies within +-``band`` (default 5 %) of a damped natural frequency, per
harmonic (any mode) and per harmonic and mode.

Distributions (SI values): ``normal(mean, std)``, ``uniform(low, high)``, ``lognormal(median, sigma)``
(sigma of ln x).  :func:`parse_distribution` reads ``PATH=kind(a, b)``; ``nominal`` stands for the model's
value, optionally scaled (``0.9*nominal``).

Used by the ``locodrive montecarlo`` command.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from ..drive.model import DriveModel, OperatingPoint
from ..errors import ModelError
from ..export import strict_json
from .engine import StudyPoint, default_settings, run_points
from .paths import model_value
from .reduced import LIMIT_HZ
from .sweep import settings_attrs, study_dataset, study_variables

KINDS = ("normal", "uniform", "lognormal")
_SPEC = re.compile(r"^\s*([^=\s]+)\s*=\s*(normal|uniform|lognormal)\s*\(\s*([^,]+?)\s*,\s*([^)]+?)\s*\)\s*$")


@dataclass(frozen=True, slots=True)
class Distribution:
    """An uncertain parameter: dotted model path, kind and two parameters (SI).

    ``normal``: mean, standard deviation; ``uniform``: low, high; ``lognormal``: median, sigma of ln x.

    Raises
    ------
    ModelError
        For an unknown kind or parameters out of range (std < 0, high <= low, median <= 0, sigma < 0).
    """

    path: str
    kind: str
    a: float
    b: float

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ModelError(self.path, self.kind, "a distribution: " + ", ".join(KINDS))
        if not (np.isfinite(self.a) and np.isfinite(self.b)):
            raise ModelError(self.path, (self.a, self.b), "finite distribution parameters")
        checks = {
            "normal": (self.b >= 0, "a standard deviation >= 0"),
            "uniform": (self.b > self.a, "uniform(low, high) with high > low"),
            "lognormal": (self.a > 0 and self.b >= 0, "lognormal(median > 0, sigma >= 0)"),
        }
        ok, expected = checks[self.kind]
        if not ok:
            raise ModelError(self.path, f"{self.kind}({self.a:g}, {self.b:g})", expected)

    def sample(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """``count`` draws from ``rng``."""
        if self.kind == "normal":
            return rng.normal(self.a, self.b, count)
        if self.kind == "uniform":
            return rng.uniform(self.a, self.b, count)
        return self.a * np.exp(self.b * rng.standard_normal(count))


def _number(text: str, nominal: float, spec: str) -> float:
    text = text.strip()
    match = re.fullmatch(r"(?:([-+0-9.eE]+)\s*\*\s*)?nominal", text)
    try:
        if match:
            return (float(match.group(1)) if match.group(1) else 1.0) * nominal
        return float(text)
    except ValueError:
        raise ModelError("--param", spec, "numbers, 'nominal' or 'FACTOR*nominal' as parameters") from None


def parse_distribution(text: str, model: DriveModel) -> Distribution:
    """Read ``PATH=kind(a, b)``, e.g. ``disc_clutch.stiffness=lognormal(nominal, 0.2)``.

    Raises
    ------
    ModelError
        If the text has another form or the path does not name a number of the model.
    """
    match = _SPEC.match(text)
    if match is None:
        raise ModelError(
            "--param", text, "PATH=normal(MEAN,STD), PATH=uniform(LOW,HIGH) or PATH=lognormal(MEDIAN,SIGMA)"
        )
    path, kind, a, b = match.groups()
    nominal = model_value(model, path)
    return Distribution(path, kind, _number(a, nominal, text), _number(b, nominal, text))


def draw_samples(distributions: Sequence[Distribution], count: int, seed: int) -> np.ndarray:
    """Parameter values (count, parameters), drawn in the order of ``distributions`` from ``seed``."""
    rng = np.random.default_rng(seed)
    return (
        np.column_stack([d.sample(rng, count) for d in distributions])
        if distributions
        else np.empty((count, 0))
    )


def in_band(beta_hz: np.ndarray, harmonics_hz: np.ndarray, band: float) -> np.ndarray:
    """(samples, harmonics, modes) booleans: |beta - f_h| <= band f_h for damped (beta > 0) roots.

    ``harmonics_hz`` is (harmonics,) or per sample (samples, harmonics): a sampled gear ratio or wheel
    radius moves the harmonics of an inverter source.
    """
    harmonics_hz = np.asarray(harmonics_hz, dtype=float)
    f = (harmonics_hz[None, :] if harmonics_hz.ndim == 1 else harmonics_hz)[:, :, None]
    beta = beta_hz[:, None, :]
    return (beta > 0) & (np.abs(beta - f) <= band * f)


def monte_carlo(
    model: DriveModel,
    distributions: Sequence[Distribution],
    samples: int,
    *,
    seed: int = 0,
    point: OperatingPoint | None = None,
    rail: str = "model",
    band: float = 0.05,
    limit_hz: float = LIMIT_HZ,
    scheduler: Any = None,
    workers: int | None = None,
    store: str | None = None,
    progress: bool = True,
) -> xr.Dataset:
    """Sample uncertain parameters and evaluate the drive for each sample at one operating point.

    Parameters
    ----------
    model : DriveModel
        Nominal model.
    distributions : sequence of Distribution
    samples : int
        Number of samples (>= 1).
    seed : int
        Seed of ``numpy.random.default_rng``.
    point : OperatingPoint, optional
        Operating point (default: the model's).
    rail : {"model", "dry", "wet"}
    band : float
        Relative half-width of the resonance band (0.05 = +-5 %).
    limit_hz : float
        Report limit of the reduced model [Hz].
    scheduler, workers, store, progress
        See :func:`locodrive.studies.engine.run_points`.

    Returns
    -------
    xarray.Dataset
        Dimensions ``sample``, ``mode``, ``harmonic``, ``parameter``; variables as in a sweep plus
        ``parameter_value``, ``in_band``, ``harmonic_in_band_probability``, ``mode_in_band_probability``.

    Raises
    ------
    ModelError
        If ``samples`` < 1, ``band`` is not in (0, 1) or a path is unknown.
    """
    if samples < 1:
        raise ModelError("--samples", samples, "a number of samples >= 1")
    if not 0 < band < 1:
        raise ModelError("--band", band, "a relative band in (0, 1)")
    for d in distributions:
        model_value(model, d.path)
    values = draw_samples(distributions, samples, seed)
    base = model.operating_point if point is None else point
    points = [
        StudyPoint(
            changes=tuple((d.path, float(x)) for d, x in zip(distributions, row, strict=True)),
            creepage=base.creepage,
            speed=base.speed,
            wheel_load=base.wheel_load,
            rail=rail,
        )
        for row in values
    ]
    settings = default_settings(model, limit_hz, method="dense")  # every point its own model variant
    flat = run_points(
        model, points, settings, scheduler=scheduler, workers=workers, store=store, progress=progress
    )
    attrs = {
        "title": "locodrive Monte Carlo",
        "distributions": strict_json.dumps(
            [{"path": d.path, "kind": d.kind, "a": d.a, "b": d.b} for d in distributions]
        ),
        "seed": int(seed),
        "samples": int(samples),
        "band": float(band),
        "operating_point": strict_json.dumps(
            {
                "creepage": base.creepage,
                "speed_m_s": base.speed,
                "wheel_load_n": base.wheel_load,
                "rail": rail,
            }
        ),
        **settings_attrs(settings),
    }
    coords = {"sample": ("sample", np.arange(samples, dtype=np.int32))}
    ds = study_dataset(model, study_variables(flat, (samples,)), ["sample"], coords, attrs)
    return _with_band(ds, distributions, values, band)


def _with_band(
    ds: xr.Dataset, distributions: Sequence[Distribution], values: np.ndarray, band: float
) -> xr.Dataset:
    hits = in_band(ds["beta_hz"].values, ds["harmonic_frequency_hz"].values, band)
    paths = np.array([d.path for d in distributions], dtype=str)
    return ds.assign(
        parameter_value=(
            ("sample", "parameter"),
            values,
            {"units": "SI", "long_name": "drawn parameter value"},
        ),
        in_band=(
            ("sample", "harmonic"),
            hits.any(axis=2).astype(np.int8),
            {"long_name": f"harmonic within +-{band:g} of a mode"},
        ),
        harmonic_in_band_probability=(("harmonic",), hits.any(axis=2).mean(axis=0), {"units": "1"}),
        mode_in_band_probability=(("harmonic", "mode"), hits.mean(axis=0), {"units": "1"}),
    ).assign_coords(parameter=("parameter", paths))
