"""Polach's creep-force law with friction falling as the slip velocity rises (longitudinal creep only).

Source: O. Polach, "Creep forces in simulations of traction vehicles running on adhesion limit",
Wear 258 (2005) 992-1000, doi:10.1016/j.wear.2004.03.046; the basic method (kA = kS = 1, constant friction)
is O. Polach, Vehicle System Dynamics Suppl. 33 (1999) 728-739.  Formulas and the exact derivative as
in ``shared/research/parameters.md`` section 3.1; reference values in
``shared/research/benchmarks.md`` section 9.
The dry and wet parameter sets are Polach's (2005) recommended values, corroborated by the independent
implementation in Open Rails (``Axle.cs``, class ``PolachCalculator``), whose linear parameter laws pass
exactly through both sets.

With wheel load Q (= N0), vehicle speed v and creepage s (spin and lateral creep are not modelled)::

    w       = |s| v                                       slip velocity [m/s]
    f(w)    = mu0 [(1 - A) exp(-B w) + A]                 friction coefficient, A = mu_inf / mu0
    eps     = (pi / 4) G a b c11 s / (Q f)                gradient of tangential stress (C = 3 G c11 / (8 a))
    mu(s,v) = (2 f / pi) [kA eps / (1 + (kA eps)^2) + arctan(kS eps)]

The initial slope is ``(kA + kS) / 2 * G a b c11 / Q`` (Kalker's linear theory for kA = kS = 1).

Used by the drive's operating point and the linearized adhesion damping (:func:`locodrive.creep.
adhesion_damping`), through the :class:`locodrive.creep.CreepLaw` interface.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ModelError
from .law import _check_creepage, _check_positive

_Arr = NDArray[np.float64]

__all__ = [
    "POLACH_DRY",
    "POLACH_WET",
    "ContactPatch",
    "PolachLaw",
    "polach_dry",
    "polach_wet",
]

_SOURCE: Final = (
    "O. Polach, Creep forces in simulations of traction vehicles running on adhesion limit, "
    "Wear 258 (2005) 992-1000, doi:10.1016/j.wear.2004.03.046 (recommended parameter sets); "
    "corroborated by Open Rails Axle.cs PolachCalculator (A = 0.4, B = 1.6 mu0 - 0.28, "
    "kA = 2.8 mu0 - 0.54, kS = 1.2 mu0 - 0.26), see shared/research/benchmarks.md section 9"
)

#: Polach (2005) dry-rail parameter set: a read-only mapping whose keys are :class:`PolachLaw`
#: field names (B in s/m), plus ``source``.
POLACH_DRY: Final[Mapping[str, float | str]] = MappingProxyType(
    {
        "k_adhesion": 1.00,
        "k_slip": 0.40,
        "static_friction": 0.55,
        "ratio_limit_friction": 0.40,
        "friction_decay": 0.60,
        "source": _SOURCE,
    }
)

#: Polach (2005) wet-rail parameter set: a read-only mapping whose keys are :class:`PolachLaw`
#: field names (B in s/m), plus ``source``.
POLACH_WET: Final[Mapping[str, float | str]] = MappingProxyType(
    {
        "k_adhesion": 0.30,
        "k_slip": 0.10,
        "static_friction": 0.30,
        "ratio_limit_friction": 0.40,
        "friction_decay": 0.20,
        "source": _SOURCE,
    }
)


def _finite(field: str, value: object, expected: str) -> float:
    """Return ``value`` as a float or raise :class:`ModelError` if it is not a finite real number."""
    if isinstance(value, bool):
        raise ModelError(field, value, expected)
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ModelError(field, value, expected) from None
    if not math.isfinite(x):
        raise ModelError(field, value, expected)
    return x


def _result(x: NDArray[np.float64]) -> float | NDArray[np.float64]:
    """Python float for a 0-d array, the array itself otherwise."""
    return float(x) if x.ndim == 0 else x


@dataclass(frozen=True, slots=True, kw_only=True)
class ContactPatch:
    """Elliptic wheel-rail contact patch, given at a reference load and scaled to other loads by Hertz.

    For Hertz contact the semi-axes grow with the cube root of the normal load and the ratio b / a stays the
    same, so Kalker's coefficient (a function of b / a and Poisson's ratio) is load-independent.

    Parameters
    ----------
    semi_axis_longitudinal : float
        Semi-axis a along the rolling direction [m] at ``reference_load``, > 0.
    semi_axis_lateral : float
        Semi-axis b across the rail [m] at ``reference_load``, > 0.
    reference_load : float
        Normal load [N] at which a and b hold, > 0.
    shear_modulus : float
        Combined shear modulus G of wheel and rail [Pa], > 0.
    kalker_c11 : float
        Kalker's longitudinal creepage coefficient c11 for the patch's b / a [-], > 0.

    Raises
    ------
    ModelError
        If a field is not a finite number > 0 (the message names the field).
    """

    semi_axis_longitudinal: float
    semi_axis_lateral: float
    reference_load: float
    shear_modulus: float
    kalker_c11: float

    def __post_init__(self) -> None:
        units = {
            "semi_axis_longitudinal": "m",
            "semi_axis_lateral": "m",
            "reference_load": "N",
            "shear_modulus": "Pa",
            "kalker_c11": "-",
        }
        for field, unit in units.items():
            _check_positive(field, getattr(self, field), unit)

    def semi_axes(self, wheel_load: float) -> tuple[float, float]:
        """Semi-axes (a, b) [m] at ``wheel_load``: ``(a_ref, b_ref) * (N0 / N_ref)**(1/3)`` (Hertz).

        Parameters
        ----------
        wheel_load : float
            Normal load N0 [N], > 0.

        Returns
        -------
        tuple of float
            Longitudinal semi-axis a [m] and lateral semi-axis b [m].

        Raises
        ------
        ModelError
            If ``wheel_load`` is not finite and > 0.
        """
        q = _check_positive("wheel_load", wheel_load, "N")
        scale = (q / self.reference_load) ** (1.0 / 3.0)
        return self.semi_axis_longitudinal * scale, self.semi_axis_lateral * scale

    def kalker_coefficient(self, wheel_load: float) -> float:
        """Kalker's linear longitudinal creep coefficient G a b c11 [N] (force per unit creepage) at a load.

        Parameters
        ----------
        wheel_load : float
            Normal load N0 [N], > 0.

        Returns
        -------
        float
            G a b c11 [N]; it scales with ``(N0 / N_ref)**(2/3)``.

        Raises
        ------
        ModelError
            If ``wheel_load`` is not finite and > 0.
        """
        a, b = self.semi_axes(wheel_load)
        return self.shear_modulus * a * b * self.kalker_c11


@dataclass(frozen=True, slots=True, kw_only=True)
class PolachLaw:
    """Polach (2005) adhesion characteristic, longitudinal creep only; implements :class:`CreepLaw`.

    Parameters
    ----------
    static_friction : float
        mu0, friction coefficient at zero slip velocity [-], > 0.
    ratio_limit_friction : float
        A = mu_inf / mu0 [-], 0 < A <= 1.
    friction_decay : float
        B, exponential decay of friction with slip velocity [s/m], >= 0.
    k_adhesion : float
        kA, reduction factor in the area of adhesion [-], 0 < kA <= 1.
    k_slip : float
        kS, reduction factor in the area of slip [-], 0 < kS <= kA (Polach's condition kS <= kA <= 1).
    contact : ContactPatch
        The contact patch (with its Hertz load scaling).
    name : str, optional
        A label for reports, default ``"Polach"``.

    Raises
    ------
    ModelError
        If a parameter lies outside its range (the message names the field), in particular if
        ``k_slip > k_adhesion``.
    """

    static_friction: float
    ratio_limit_friction: float
    friction_decay: float
    k_adhesion: float
    k_slip: float
    contact: ContactPatch
    name: str = "Polach"

    def __post_init__(self) -> None:
        _check_positive("static_friction", self.static_friction, "-")
        a = _finite("ratio_limit_friction", self.ratio_limit_friction, "0 < A <= 1 [-]")
        if not 0.0 < a <= 1.0:
            raise ModelError("ratio_limit_friction", self.ratio_limit_friction, "0 < A <= 1 [-]")
        b = _finite("friction_decay", self.friction_decay, "a finite number >= 0 [s/m]")
        if b < 0.0:
            raise ModelError("friction_decay", self.friction_decay, "a finite number >= 0 [s/m]")
        ka = _finite("k_adhesion", self.k_adhesion, "0 < kA <= 1 [-]")
        if not 0.0 < ka <= 1.0:
            raise ModelError("k_adhesion", self.k_adhesion, "0 < kA <= 1 [-]")
        ks = _finite("k_slip", self.k_slip, "0 < kS <= k_adhesion [-]")
        if ks <= 0.0:
            raise ModelError("k_slip", self.k_slip, "0 < kS <= k_adhesion [-]")
        if ks > ka:
            raise ModelError(
                "k_slip", self.k_slip, f"kS <= k_adhesion = {self.k_adhesion!r} (Polach: kS <= kA)"
            )
        if not isinstance(self.contact, ContactPatch):
            raise ModelError("contact", self.contact, "a ContactPatch")
        if not isinstance(self.name, str):
            raise ModelError("name", self.name, "a string")

    # -- building blocks ------------------------------------------------------------------------------

    def _state(
        self, creepage: ArrayLike, speed: float, wheel_load: float
    ) -> tuple[_Arr, _Arr, _Arr, _Arr, _Arr, float]:
        """Creepage s, |s|, exp(-B v |s|), f, signed eps and kappa = (pi/4) G a b c11 / Q."""
        s = _check_creepage(creepage)
        v = _check_positive("speed", speed, "m/s")
        q = _check_positive("wheel_load", wheel_load, "N")
        x = np.abs(s)
        kappa = 0.25 * math.pi * self.contact.kalker_coefficient(q) / q
        decay = np.exp(-self.friction_decay * v * x)
        a = self.ratio_limit_friction
        f = self.static_friction * ((1.0 - a) * decay + a)
        eps = kappa * s / f
        return s, x, decay, f, eps, kappa

    def _g(self, eps: NDArray[np.float64]) -> NDArray[np.float64]:
        """g(eps) = kA eps / (1 + (kA eps)^2) + arctan(kS eps), odd in eps."""
        t = self.k_adhesion * eps
        return t / (1.0 + t * t) + np.arctan(self.k_slip * eps)

    def _dg(self, eps: NDArray[np.float64]) -> NDArray[np.float64]:
        """g'(eps) = kA (1 - (kA eps)^2) / (1 + (kA eps)^2)^2 + kS / (1 + (kS eps)^2), even in eps."""
        t2 = (self.k_adhesion * eps) ** 2
        u2 = (self.k_slip * eps) ** 2
        return self.k_adhesion * (1.0 - t2) / (1.0 + t2) ** 2 + self.k_slip / (1.0 + u2)

    # -- public interface -----------------------------------------------------------------------------

    def friction(self, creepage: ArrayLike, speed: float) -> float | NDArray[np.float64]:
        """Friction coefficient f(w) = mu0 [(1 - A) exp(-B w) + A] at slip velocity w = |s| v.

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage s [-], signed.
        speed : float
            Vehicle speed v [m/s], > 0.

        Returns
        -------
        float or ndarray
            f [-], between mu0 A and mu0; same shape as ``creepage``.

        Raises
        ------
        ModelError
            If ``speed`` is not finite and > 0 or ``creepage`` is not finite.
        """
        s = _check_creepage(creepage)
        v = _check_positive("speed", speed, "m/s")
        a = self.ratio_limit_friction
        f = self.static_friction * ((1.0 - a) * np.exp(-self.friction_decay * v * np.abs(s)) + a)
        return _result(f)

    def epsilon(self, creepage: ArrayLike, speed: float, wheel_load: float) -> float | NDArray[np.float64]:
        """Gradient of the tangential stress, eps = (pi/4) G a b c11 s / (Q f(|s| v)), signed like s.

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage s [-], signed.
        speed : float
            Vehicle speed v [m/s], > 0.
        wheel_load : float
            Wheel load Q = N0 [N], > 0 (a and b follow the contact's Hertz scaling).

        Returns
        -------
        float or ndarray
            eps [-]; same shape as ``creepage``.

        Raises
        ------
        ModelError
            If ``speed`` or ``wheel_load`` is not finite and > 0 or ``creepage`` is not finite.
        """
        return _result(self._state(creepage, speed, wheel_load)[4])

    def coefficient(
        self, creepage: ArrayLike, speed: float, wheel_load: float
    ) -> float | NDArray[np.float64]:
        """Adhesion coefficient mu = F / Q = (2 f / pi) [kA eps / (1 + (kA eps)^2) + arctan(kS eps)].

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage s [-], signed (the result is odd in s).
        speed : float
            Vehicle speed v [m/s], > 0.
        wheel_load : float
            Wheel load Q = N0 [N], > 0.

        Returns
        -------
        float or ndarray
            mu [-], |mu| < f(|s| v); same shape as ``creepage``.

        Raises
        ------
        ModelError
            If ``speed`` or ``wheel_load`` is not finite and > 0 or ``creepage`` is not finite.
        """
        _, _, _, f, eps, _ = self._state(creepage, speed, wheel_load)
        return _result((2.0 / math.pi) * f * self._g(eps))

    def slope(self, creepage: ArrayLike, speed: float, wheel_load: float) -> float | NDArray[np.float64]:
        """Analytic slope d mu / d s, including the fall of friction with slip velocity.

        With x = |s| (mu is odd, so its slope is even and equals d|mu|/dx)::

            df/dx   = -mu0 (1 - A) B v exp(-B v x)
            deps/dx = (kappa / f) (1 - x (df/dx) / f),     kappa = (pi/4) G a b c11 / Q
            dmu/ds  = (2 / pi) [ (df/dx) g(|eps|) + f g'(eps) deps/dx ]

        which is regular at s = 0, where it equals ``(kA + kS) / 2 * G a b c11 / Q``.

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage s [-], signed.
        speed : float
            Vehicle speed v [m/s], > 0.
        wheel_load : float
            Wheel load Q = N0 [N], > 0.

        Returns
        -------
        float or ndarray
            d mu / d s [-]; same shape as ``creepage``.  Negative beyond the adhesion maximum.

        Raises
        ------
        ModelError
            If ``speed`` or ``wheel_load`` is not finite and > 0 or ``creepage`` is not finite.
        """
        _, x, decay, f, eps, kappa = self._state(creepage, speed, wheel_load)
        v = float(speed)
        dfdx = -self.static_friction * (1.0 - self.ratio_limit_friction) * self.friction_decay * v * decay
        depsdx = (kappa / f) * (1.0 - x * dfdx / f)
        dmu = (2.0 / math.pi) * (dfdx * self._g(np.abs(eps)) + f * self._dg(eps) * depsdx)
        return _result(dmu)

    def initial_slope(self, wheel_load: float) -> float:
        """Slope d mu / d s at s = 0: ``(kA + kS) / 2 * G a b c11 / Q`` [-] (independent of speed).

        Parameters
        ----------
        wheel_load : float
            Wheel load Q = N0 [N], > 0.

        Returns
        -------
        float
            d mu / d s at zero creepage [-].

        Raises
        ------
        ModelError
            If ``wheel_load`` is not finite and > 0.
        """
        q = _check_positive("wheel_load", wheel_load, "N")
        return 0.5 * (self.k_adhesion + self.k_slip) * self.contact.kalker_coefficient(q) / q


def _from_set(params: Mapping[str, float | str], contact: ContactPatch, name: str) -> PolachLaw:
    return PolachLaw(
        static_friction=float(params["static_friction"]),
        ratio_limit_friction=float(params["ratio_limit_friction"]),
        friction_decay=float(params["friction_decay"]),
        k_adhesion=float(params["k_adhesion"]),
        k_slip=float(params["k_slip"]),
        contact=contact,
        name=name,
    )


def polach_dry(contact: ContactPatch, name: str = "Polach 2005 dry") -> PolachLaw:
    """Polach law with the dry-rail set: kA 1.00, kS 0.40, mu0 0.55, A 0.40, B 0.60 s/m (:data:`POLACH_DRY`).

    Parameters
    ----------
    contact : ContactPatch
        The contact patch.
    name : str, optional
        Label of the law.

    Returns
    -------
    PolachLaw
        The dry-rail characteristic.
    """
    return _from_set(POLACH_DRY, contact, name)


def polach_wet(contact: ContactPatch, name: str = "Polach 2005 wet") -> PolachLaw:
    """Polach law with the wet-rail set: kA 0.30, kS 0.10, mu0 0.30, A 0.40, B 0.20 s/m (:data:`POLACH_WET`).

    Parameters
    ----------
    contact : ContactPatch
        The contact patch.
    name : str, optional
        Label of the law.

    Returns
    -------
    PolachLaw
        The wet-rail characteristic.
    """
    return _from_set(POLACH_WET, contact, name)
