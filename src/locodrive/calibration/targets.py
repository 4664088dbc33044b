"""Calibration target files: measured (or published) modes and the uncertain parameters.

Format (TOML)::

    [target]
    name = "Paper Tab. 3, conservative model (17)"
    regularization = 1.0            # weight of the priors relative to the frequency residuals
    character_weight = 0.02         # global search: weight of a row's character mismatch (optional)
    local_character_weight = 0.0    # the same weight in the refinement and the local fit (optional)
    damping = "structural"          # damping of the damped targets: "structural" (the model's) or "paper"
    lowest = false                  # true: the rows are the model's lowest modes (no other mode among them)

    [[modes]]
    label = "Tab. 3 mode 2"
    frequency = "4.07 Hz"
    subsystems = ["rotor", "gear", "wheelset"]   # where the kinetic energy sits
    motions = ["torsion", "pitch"]                # which motions (any of the words of locodrive.dofs)
    strain = ["disc clutch"]                      # couplings that carry the strain energy (optional)
    weight = 1.0                                  # optional, default 1
    damped = { alpha = "-1.55 Hz", beta = "0 Hz" } # optional damped root of model (23)

    [[parameters]]
    path = "disc_clutch.stiffness"                # TOML path in the model file ([*] for all entries)
    prior = "9.2e4 N m/rad"                       # default: the model's value
    bounds = ["3e4 N m/rad", "1e6 N m/rad"]
    sigma = 1.0                                   # prior standard deviation of ln(p)

Every error names the TOML path, the value and what was expected.  Used by
:mod:`locodrive.calibration.update` and the ``locodrive calibrate`` command.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

from ..drive.model import Provenance
from ..errors import ModelError
from ..modelfile.load import model_from_data, parse_toml
from ..modelfile.ranges import check_plausible
from ..modelfile.reader import Reader, read_text
from ..units import DIMENSIONS, any_to_si, to_si
from .paths import get_value

_DIMENSIONS = (
    "dimensionless",
    "length",
    "mass",
    "inertia",
    "stiffness",
    "torsional_stiffness",
    "pressure",
    "density",
    "angle",
    "damping",
    "torsional_damping",
    "torque",
    "force",
    "speed",
)


@dataclass(frozen=True, slots=True)
class TargetMode:
    """One target mode: frequency [Hz], its description and weight; optionally a damped root [Hz]."""

    label: str
    frequency_hz: float
    subsystems: tuple[str, ...]
    motions: tuple[str, ...]
    strain: tuple[str, ...]
    weight: float = 1.0
    damped_hz: complex | None = None


@dataclass(frozen=True, slots=True)
class UncertainParameter:
    """A parameter to fit: TOML path, prior [SI], bounds [SI] and prior spread of ln(p)."""

    path: str
    prior: float
    lower: float
    upper: float
    sigma: float

    @property
    def log_bounds(self) -> tuple[float, float]:
        """Bounds of ``x = ln(p / prior)`` (ordered; a negative parameter, such as a coordinate of a
        position, keeps its sign: ``p / prior > 0`` inside its bounds)."""
        a, b = math.log(self.lower / self.prior), math.log(self.upper / self.prior)
        return (min(a, b), max(a, b))


@dataclass(frozen=True, slots=True)
class CalibrationTarget:
    """A whole target file."""

    name: str
    modes: tuple[TargetMode, ...]
    parameters: tuple[UncertainParameter, ...]
    regularization: float
    character_weight: float = 0.02
    damping: str = "structural"
    lowest: bool = False
    local_character_weight: float = 0.0


def _any_si(value: object, unit: str | None, path: str, dimension: str | None = None) -> float:
    """A number or quantity string in SI, of the parameter's ``dimension`` when it is known.

    With the dimension (from the model file's reader) a unit of another dimension is refused (``"3e4
    kg"`` for a torsional stiffness) and the value must lie in the plausible range of that dimension
    (:mod:`locodrive.modelfile.ranges`), so that no bound leads the fit into a model the loader refuses.
    """
    if dimension is not None and dimension in DIMENSIONS:
        if unit is not None:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ModelError(path, value, f"a number (the unit {unit!r} is given separately)")
            value = f"{value!r} {unit}"
        x = to_si(value, dimension, path)
        if not math.isfinite(x):
            raise ModelError(path, value, "a finite value")
        check_plausible(path, value, x, dimension)
        return x
    try:
        x = any_to_si(value, unit)
    except (ValueError, KeyError):
        raise ModelError(path, value, "a number or '<number> <unit>' with a known unit") from None
    if not math.isfinite(x):
        raise ModelError(path, value, "a finite value")
    return x


def parameter_dimensions(model_data: dict) -> dict[str, str]:
    """The physical dimension of every quantity of a parsed model document, by TOML path."""
    dimensions: dict[str, str] = {}
    model_from_data(model_data, check_mass=False, dimensions=dimensions)
    return dimensions


def _dimension(dimensions: dict[str, str], path: str) -> str | None:
    first = path.replace("[*]", "[0]")
    return dimensions.get(first, dimensions.get(first + "[0]"))


#: Words a target mode may use (locodrive.dofs, drive.build component groups).
SUBSYSTEMS = ("rotor", "gear", "stator", "hollow_shaft", "wheelset")
MOTIONS = ("axial", "lateral", "longitudinal", "vertical", "torsion", "roll", "pitch", "yaw")
STRAIN_GROUPS = (
    "rotor shaft",
    "copper bars",
    "silent blocks",
    "bearings",
    "gear mesh",
    "disc clutch",
    "hollow shaft",
    "wheelset",
    "gear clutch",
)


def _words(r: Reader, key: str, allowed: tuple[str, ...], prefixed: bool = False) -> tuple[str, ...]:
    value, _ = r.raw(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ModelError(r._at(key), value, "a list of strings")
    for k, word in enumerate(value):
        sub, _, motion = word.rpartition(":") if prefixed else ("", "", word)
        if motion not in allowed or (sub and sub not in SUBSYSTEMS):
            expected = ", ".join(allowed) + (" (optionally 'subsystem:motion')" if prefixed else "")
            raise ModelError(f"{r._at(key)}[{k}]", word, f"one of {expected}")
    return tuple(value)


def _mode(r: Reader) -> TargetMode:
    damped = None
    if r.has("damped"):
        d = r.sub("damped")
        damped = complex(d.quantity("alpha", "frequency"), d.quantity("beta", "frequency", minimum=0.0))
        d.finish()
    mode = TargetMode(
        label=r.string("label"),
        frequency_hz=r.quantity("frequency", "frequency", minimum=0.0),
        subsystems=_words(r, "subsystems", SUBSYSTEMS),
        motions=_words(r, "motions", MOTIONS, prefixed=True),
        strain=_words(r, "strain", STRAIN_GROUPS),
        weight=r.quantity("weight", "dimensionless", default=1.0, minimum=0.0),
        damped_hz=damped,
    )
    r.finish()
    return mode


def _parameter(r: Reader, model_data: dict, dimensions: dict[str, str]) -> UncertainParameter:
    path = r.string("path")
    try:
        current = get_value(model_data, path)
    except ModelError as exc:
        raise ModelError(r._at("path"), path, f"a parameter of the model ({exc.expected})") from None
    if current == 0.0:
        raise ModelError(r._at("path"), path, "a parameter with a non-zero value (it is fitted in ln p)")
    dimension = _dimension(dimensions, path)
    prior = current
    if r.has("prior"):
        raw, unit = r.raw("prior")
        prior = _any_si(raw, unit, r._at("prior"), dimension)
    bounds_raw, unit = r.raw("bounds")
    if not isinstance(bounds_raw, list) or len(bounds_raw) != 2:
        raise ModelError(r._at("bounds"), bounds_raw, "[lower, upper]")
    lower, upper = (_any_si(b, unit, f"{r._at('bounds')}[{i}]", dimension) for i, b in enumerate(bounds_raw))
    sigma = r.quantity("sigma", "dimensionless", default=1.0, positive=True)
    r.finish()
    if not (0 < lower < upper or lower < upper < 0):
        raise ModelError(
            r._at("bounds"),
            bounds_raw,
            "0 < lower < upper or lower < upper < 0 (parameters are fitted in ln p)",
        )
    if not (lower <= prior <= upper):
        raise ModelError(r._at("prior"), prior, f"a prior inside the bounds [{lower:g}, {upper:g}]")
    return UncertainParameter(path=path, prior=prior, lower=lower, upper=upper, sigma=sigma)


def load_target(path: str | Path, model_data: dict) -> CalibrationTarget:
    """Read and validate a target file against the (parsed) model it calibrates.

    Warns (``UserWarning``) when there are more parameters than target values: the fit is then carried
    by the priors' regularization alone for some directions.
    """
    text = read_text(path, "TARGET", "target file")
    return target_from_toml(text, model_data, str(path))


def modes_from_toml(text: str, origin: str = "target file") -> tuple[TargetMode, ...]:
    """Only the ``[[modes]]`` of a target file (for comparisons that fit nothing)."""
    root = Reader(parse_toml(text, origin), "", {})
    return tuple(_mode(m) for m in root.items("modes"))


def target_from_toml(text: str, model_data: dict, origin: str = "target file") -> CalibrationTarget:
    """Parse a target file's text (see the module docstring)."""
    provenance: dict[str, Provenance] = {}
    root = Reader(parse_toml(text, origin), "", provenance)
    head = root.sub("target")
    name = head.string("name")
    regularization = head.quantity("regularization", "dimensionless", default=1.0, minimum=0.0)
    character_weight = head.quantity("character_weight", "dimensionless", default=0.02, minimum=0.0)
    local_character_weight = head.quantity(
        "local_character_weight", "dimensionless", default=0.0, minimum=0.0
    )
    damping = head.string("damping", choices=("structural", "paper"), default="structural")
    lowest, _ = head.raw("lowest", False)
    if not isinstance(lowest, bool):
        raise ModelError(head._at("lowest"), lowest, "true or false")
    head.finish()
    modes = tuple(_mode(m) for m in root.items("modes"))
    dimensions = parameter_dimensions(model_data)
    parameters = tuple(_parameter(p, model_data, dimensions) for p in root.items("parameters"))
    root.finish()
    paths = [p.path for p in parameters]
    if len(set(paths)) != len(paths):
        raise ModelError("parameters", paths, "each parameter path once")
    data_count = sum(1 for m in modes if m.frequency_hz > 0) + sum(
        2 for m in modes if m.damped_hz is not None
    )
    if len(parameters) > data_count:
        warnings.warn(
            f"{len(parameters)} parameters but only {data_count} target values: the data cannot determine "
            "all parameters; the priors (regularization) carry the rest",
            UserWarning,
            stacklevel=2,
        )
        if regularization == 0.0:
            raise ModelError(
                "target.regularization",
                0.0,
                f"> 0 with more parameters ({len(parameters)}) than data ({data_count})",
            )
    if not math.isfinite(regularization):
        raise ModelError("target.regularization", regularization, "a finite weight")
    return CalibrationTarget(
        name=name,
        modes=modes,
        parameters=parameters,
        regularization=regularization,
        character_weight=character_weight,
        damping=damping,
        lowest=lowest,
        local_character_weight=local_character_weight,
    )
