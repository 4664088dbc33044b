"""Modal analysis of the drive (paper section 5, Tab. 3).

:func:`modal_analysis` solves the conservative model (17) and the damped gyroscopic model (23), pairs
each conservative mode with the damped root of the most similar shape (mass-weighted MAC, optimal
assignment; not by order), and characterizes every mode by its energy distribution and its dynamic
gearing deformation (Fig. 6).  The result is a frozen :class:`ModalResult`, one :class:`Mode` per row of
Tab. 3.  Eigenvalues are reported in Hz as the paper does: ``lambda / 2 pi = alpha +- i beta``; the
damping factor is ``D = -alpha / |lambda|``; real (overdamped) roots are flagged.

Used by the CLI (``locodrive modal``), exports and reports.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..assignment import optimal_assignment
from ..component import Array
from ..drive.build import MESH
from ..drive.system import DriveSystem
from ..system import LinearSystem
from .eigen import ConservativeModes, DampedModes, conservative_modes, damped_modes, mass_mac
from .energy import EnergyShares, characteristic_text, energy_shares

#: Weight of the frequency distance in the pairing cost (breaks ties between similar shapes).
_FREQUENCY_WEIGHT = 1e-2
#: Secondary real roots of an overdamped mode are reported when their MAC exceeds this.
_SECONDARY_MAC = 0.8


@dataclass(frozen=True, slots=True)
class Mode:
    """One row of Tab. 3.

    Attributes
    ----------
    index : int
        1-based, in order of conservative frequency.
    f_conservative_hz : float
        Natural frequency of model (17) [Hz].
    eigenvalue : complex
        Paired root lambda of model (23) [rad/s].
    mac : float
        Mass-weighted MAC between the conservative and the damped shape [-].
    overdamped : bool
        True when the paired root is real (including the rigid-body root 0).
    secondary_root_hz : float or None
        The other real root of an overdamped mode, lambda / 2 pi [Hz], if found.
    energy : EnergyShares
        Kinetic and strain energy shares of the conservative shape.
    characteristic : str
        The shares in words.
    gear_deformation : float or None
        Mesh deformation d_n = delta^T phi of the mass-normalized conservative shape [m / sqrt(kg)-units
        of phi]; None if the system has no gear mesh.
    gear_strain_share : float or None
        Share of the mode's strain energy stored in the mesh [-].
    stability : {"stable", "marginal", "unstable"}
        Of the paired root: its real part against its round-off tolerance
        (:func:`locodrive.analysis.eigen.root_tolerance`); free motions (root exactly 0) are marginal.
    real_part_tolerance_hz : float
        That tolerance / 2 pi [Hz].
    """

    index: int
    f_conservative_hz: float
    eigenvalue: complex
    mac: float
    overdamped: bool
    secondary_root_hz: float | None
    energy: EnergyShares
    characteristic: str
    gear_deformation: float | None
    gear_strain_share: float | None
    stability: str = "stable"
    real_part_tolerance_hz: float = 0.0

    @property
    def alpha_hz(self) -> float:
        """Real part of lambda / 2 pi [Hz]."""
        return self.eigenvalue.real / (2.0 * np.pi)

    @property
    def beta_hz(self) -> float:
        """Imaginary part of lambda / 2 pi [Hz] (>= 0)."""
        return self.eigenvalue.imag / (2.0 * np.pi)

    @property
    def damping_factor(self) -> float:
        """D = -alpha / |lambda| [-]; 0 for the rigid-body root lambda = 0."""
        mag = abs(self.eigenvalue)
        return 0.0 if mag == 0.0 else -self.eigenvalue.real / mag


@dataclass(frozen=True, slots=True)
class ModalResult:
    """Modal analysis of one operating point.

    Attributes
    ----------
    modes : tuple of Mode
        All modes, by conservative frequency.
    conservative : ConservativeModes
    damped : DampedModes
    system : LinearSystem
        The analysed system (damped form).
    """

    modes: tuple[Mode, ...]
    conservative: ConservativeModes
    damped: DampedModes
    system: LinearSystem
    free_motions: tuple[str, ...] = ()

    def first(self, count: int) -> tuple[Mode, ...]:
        """The first ``count`` modes."""
        return self.modes[:count]

    @property
    def max_real_part_hz(self) -> float:
        """Largest alpha over all roots except the exact free-motion roots 0 [Hz] (see :attr:`stable`)."""
        lam = self.damped.eigenvalues
        lam = lam[lam != 0.0]
        return float(np.max(lam.real) / (2.0 * np.pi)) if lam.size else -np.inf

    @property
    def unstable_roots(self) -> np.ndarray:
        """Roots lambda [rad/s] whose real part exceeds its round-off tolerance."""
        return self.damped.eigenvalues[self.damped.stability == "unstable"]

    @property
    def stable(self) -> bool:
        """True unless a root's real part exceeds its round-off tolerance (marginal is not unstable)."""
        return self.unstable_roots.size == 0

    @property
    def rigid_modes(self) -> int:
        """Number of free motions (modes at exactly 0 Hz that deform nothing)."""
        return self.conservative.rigid

    def plot(self, count: int = 10):  # matplotlib objects: imported only in plots/
        """Gearing deformation per mode (Fig. 6); see :func:`locodrive.plots.modal.plot_gear_deformation`."""
        from ..plots.modal import plot_gear_deformation

        return plot_gear_deformation(self, count)


def _pair(cons: ConservativeModes, damped: DampedModes, mass: Array) -> tuple[np.ndarray, Array]:
    mac = mass_mac(cons.shapes, damped.shapes, mass)
    w_c = 2.0 * np.pi * np.abs(cons.frequencies_hz)[:, None]
    w_d = np.abs(damped.eigenvalues)[None, :]
    distance = np.abs(w_d - w_c) / (w_c + w_d + 2.0 * np.pi)
    rows, cols = optimal_assignment(1.0 - mac + _FREQUENCY_WEIGHT * distance)
    paired = np.full(cons.frequencies_hz.size, -1)
    paired[rows] = cols
    return paired, mac


def _secondary(j: int, col: int, mac: Array, damped: DampedModes, used: set[int]) -> float | None:
    if not damped.is_real[col]:
        return None
    candidates = [k for k in np.flatnonzero(damped.is_real) if k not in used and mac[j, k] > _SECONDARY_MAC]
    if not candidates:
        return None
    best = max(candidates, key=lambda k: mac[j, k])
    return float(damped.eigenvalues[best].real / (2.0 * np.pi))


def modal_analysis(system: LinearSystem | DriveSystem) -> ModalResult:
    """Conservative and damped modal analysis with pairing and mode characteristics.

    Parameters
    ----------
    system : LinearSystem or DriveSystem
        The linearized model at an operating point.

    Returns
    -------
    ModalResult
    """
    lin = system.system if isinstance(system, DriveSystem) else system
    cons = conservative_modes(lin)
    damped = damped_modes(lin, cons)
    paired, mac = _pair(cons, damped, lin.mass)
    shares = energy_shares(lin, cons.shapes)
    try:
        delta = lin.deformation_vector(MESH)[0]
        k_mesh = float(lin.component(MESH).spring[0, 0])  # type: ignore[index]
    except KeyError:
        delta, k_mesh = None, 0.0
    used = {int(c) for c in paired if c >= 0}
    verdicts, tolerance = damped.stability, damped.tolerance
    modes = []
    for j, col in enumerate(paired):
        w2 = cons.eigenvalues[j]
        rigid = j < cons.rigid
        d_n = None if delta is None else float(delta @ cons.shapes[:, j])
        share = None if d_n is None or rigid else k_mesh * d_n**2 / w2
        modes.append(
            Mode(
                index=j + 1,
                f_conservative_hz=float(cons.frequencies_hz[j]),
                eigenvalue=complex(damped.eigenvalues[col]),
                mac=float(mac[j, col]),
                overdamped=bool(damped.is_real[col]),
                secondary_root_hz=_secondary(j, col, mac, damped, used),
                energy=shares[j],
                characteristic=characteristic_text(shares[j], rigid=bool(rigid)),
                gear_deformation=d_n,
                gear_strain_share=share,
                stability=str(verdicts[col]),
                real_part_tolerance_hz=0.0 if tolerance is None else float(tolerance[col] / (2.0 * np.pi)),
            )
        )
    return ModalResult(
        modes=tuple(modes),
        conservative=cons,
        damped=damped,
        system=lin,
        free_motions=free_motion_words(lin, cons),
    )


def free_motion_words(system: LinearSystem, cons: ConservativeModes) -> tuple[str, ...]:
    """What each free motion moves, in words (subsystems and motions of its kinetic energy).

    With more than one free motion the basis inside their space is arbitrary, so the words describe the
    span: the (subsystem, motion) pairs with at least 5 % of the summed kinetic energy, largest first.
    """
    if cons.rigid == 0:
        return ()
    shapes = cons.shapes[:, : cons.rigid]
    kinetic = (shapes * (system.mass @ shapes)).sum(axis=1)
    kinetic = kinetic / kinetic.sum()
    shares: dict[str, float] = {}
    for dof in system.dofs:
        key = f"{dof.subsystem.replace('_', ' ')} {dof.direction}"
        shares[key] = shares.get(key, 0.0) + float(kinetic[dof.index])
    ranked = sorted(((k, v) for k, v in shares.items() if v >= 0.05), key=lambda kv: -kv[1])
    return tuple(f"{k} {100 * v:.0f} %" for k, v in ranked)
