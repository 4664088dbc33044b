"""Which natural modes are to blame: modal contributions to the gear force and the resonance report.

Every root of the damped model belongs to one mode of the modal table (Tab. 3): a complex-conjugate pair,
or the two real roots of an overdamped mode.  Roots are assigned to modes by shape (mass-weighted MAC,
optimal two-to-one assignment).  The gear force of harmonic k is the sum of the contributions of all
roots (:meth:`~locodrive.analysis.state_space.ModalStateSpace.contributions`), so each mode's share of it
is exact, not an estimate: ``share = |c_j| / |F|`` and the projected share ``Re(c_j conj F) / |F|^2``,
which sums to 1 over all modes.

:func:`resonance_report` lists, for each harmonic, the modes whose damped natural frequency lies within a
band (default +-5 %) with their distance and share, the largest contributors anyway, and a plain-language
verdict (the question the paper's conclusions answer for its modes 17-19, 33 and 37).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..assignment import optimal_assignment
from ..drive.build import MESH
from ..errors import AnalysisError
from .eigen import mass_mac
from .modal import ModalResult
from .response import HarmonicResponse
from .state_space import Complex


@dataclass(frozen=True, slots=True)
class ModeContribution:
    """One mode's part of a harmonic's gear force.

    Attributes
    ----------
    mode : int
        Tab. 3 index (1-based).
    f_conservative_hz, f_damped_hz : float
        Natural frequency of model (17) and damped natural frequency beta of model (23) [Hz].
    damping_factor : float
        D = -alpha / |lambda| of the mode in model (23) [-].
    distance_percent : float
        ``100 (f_damped - f_harmonic) / f_harmonic``.
    contribution : complex
        Complex gear-force contribution [N].
    share : float
        ``|contribution| / |gear force|`` [-].
    projected_share : float
        ``Re(contribution conj(F)) / |F|^2`` [-]; sums to 1 over all modes.
    """

    mode: int
    f_conservative_hz: float
    f_damped_hz: float
    damping_factor: float
    distance_percent: float
    contribution: complex
    share: float
    projected_share: float


#: Verdict classes of a harmonic, from harmless to critical.
CATEGORIES = ("clear", "near", "resonant")


@dataclass(frozen=True, slots=True)
class HarmonicResonance:
    """Resonance assessment of one harmonic.

    Attributes
    ----------
    f_hz : float
        Harmonic frequency [Hz].
    gear_force : complex
        Gear-mesh force [N].
    in_band : tuple of ModeContribution
        Oscillating modes whose damped frequency lies within ``band`` of the harmonic.
    largest : tuple of ModeContribution
        The largest contributors, in or out of the band.
    nearest : ModeContribution or None
        The oscillating mode closest in damped frequency (None if every mode is overdamped).
    category : {"clear", "near", "resonant"}
        No mode in the band; modes in the band but none dominating the force; an in-band mode carries at
        least :data:`DOMINANT_SHARE` of the force.
    band : float
        Relative half-width of the band used [-].
    verdict : str
        The assessment in words.
    """

    f_hz: float
    gear_force: complex
    in_band: tuple[ModeContribution, ...]
    largest: tuple[ModeContribution, ...]
    nearest: ModeContribution | None
    category: str
    band: float
    verdict: str


def root_modes(response: HarmonicResponse, modal: ModalResult) -> np.ndarray:
    """Tab. 3 mode index (0-based) of every root of the response's modal decomposition.

    Each mode owns the root the modal table paired with it and its complex conjugate; the second real
    root of an overdamped mode is assigned among the overdamped modes by shape (MAC).
    """
    if response.modal is None:
        raise AnalysisError("no modal decomposition (defective system): contributions are undefined")
    lam = response.modal.eigenvalues
    owner = np.full(lam.size, -1)
    for j, mode in enumerate(modal.modes):
        targets = [mode.eigenvalue] if mode.overdamped else [mode.eigenvalue, mode.eigenvalue.conjugate()]
        for target in targets:
            gap = np.where(owner < 0, np.abs(lam - target), np.inf)
            owner[int(np.argmin(gap))] = j
    rest = np.flatnonzero(owner < 0)
    slots = [j for j, mode in enumerate(modal.modes) if mode.overdamped]
    if rest.size:
        if not slots:
            raise AnalysisError("unpaired real roots but no overdamped mode to own them")
        mac = mass_mac(
            modal.conservative.shapes[:, slots], response.modal.shapes[:, rest], response.system.mass
        )
        rows, cols = optimal_assignment(1.0 - mac.T) if rest.size <= len(slots) else (None, None)
        if rows is None:
            owner[rest] = np.asarray(slots)[np.argmax(mac, axis=0)]
        else:
            owner[rest[rows]] = np.asarray(slots)[cols]
    return owner


def mode_contributions(response: HarmonicResponse, modal: ModalResult) -> Complex:
    """Gear-force contribution of every mode (n_modes, K) [N]; columns sum to the gear force."""
    owner = root_modes(response, modal)
    mesh = response.system.component(MESH)
    k_mesh = float(mesh.spring[0, 0])  # type: ignore[index]
    c_mesh = 0.0 if mesh.dashpot is None else float(mesh.dashpot[0, 0])
    delta = response.system.deformation_vector(MESH)[0]
    out = np.zeros((len(modal.modes), response.frequencies_hz.size), dtype=complex)
    for k, w in enumerate(response.omegas):
        row = (k_mesh + 1j * w * c_mesh) * delta  # the mesh force (k + i omega c) d_n, as gear_force()
        per_root = response.modal.contributions(row, response.excitation.forces[:, k], w)  # type: ignore[union-attr]
        np.add.at(out[:, k], owner, per_root)
    return out


def _entry(modal: ModalResult, j: int, f_hz: float, c: complex, total: complex) -> ModeContribution:
    mode = modal.modes[j]
    mag = abs(total)
    return ModeContribution(
        mode=mode.index,
        f_conservative_hz=mode.f_conservative_hz,
        f_damped_hz=mode.beta_hz,
        damping_factor=mode.damping_factor,
        distance_percent=100.0 * (mode.beta_hz - f_hz) / f_hz,
        contribution=complex(c),
        share=abs(c) / mag if mag > 0 else 0.0,
        projected_share=float((c * np.conj(total)).real / mag**2) if mag > 0 else 0.0,
    )


#: In-band modes carrying at least this share of the amplitude make the harmonic "resonant".
DOMINANT_SHARE = 0.5


def _category(in_band: tuple[ModeContribution, ...]) -> str:
    if not in_band:
        return "clear"
    return "resonant" if max(m.share for m in in_band) >= DOMINANT_SHARE else "near"


def _verdict(
    f_hz: float, in_band: tuple[ModeContribution, ...], largest: tuple[ModeContribution, ...], band: float
) -> str:
    lead = f"{f_hz:g} Hz: "
    others = ", ".join(f"mode {m.mode} ({100 * m.share:.0f} %)" for m in largest)
    if not in_band:
        return f"{lead}no mode within +-{100 * band:.0f} %; the gear force comes from {others}"
    names = ", ".join(f"mode {m.mode} ({m.f_damped_hz:.0f} Hz, {m.distance_percent:+.1f} %)" for m in in_band)
    driver = max(in_band, key=lambda m: m.share)
    if _category(in_band) == "resonant":
        return (
            f"{lead}RESONANT with {names}; mode {driver.mode} carries {100 * driver.share:.0f} % of the "
            "gear-force amplitude"
        )
    return (
        f"{lead}near {names}, but mode {driver.mode} carries only {100 * driver.share:.0f} % of the "
        f"gear-force amplitude; the force comes from {others}"
    )


def resonance_report(
    response: HarmonicResponse, modal: ModalResult, band: float = 0.05, largest: int = 3
) -> tuple[HarmonicResonance, ...]:
    """For each harmonic: modes within ``band``, the ``largest`` contributors, and a verdict.

    Parameters
    ----------
    response : HarmonicResponse
        Response of the drive (its modal decomposition gives the contributions).
    modal : ModalResult
        Modal table of the same system (mode numbering).
    band : float
        Relative half-width of the resonance band [-], default 0.05 (+-5 %).
    largest : int
        How many of the largest contributors to list.
    """
    contributions = mode_contributions(response, modal)
    forces = response.gear_force()
    out = []
    for k, f_hz in enumerate(response.frequencies_hz):
        total = forces[k]
        entries = [_entry(modal, j, f_hz, contributions[j, k], total) for j in range(len(modal.modes))]
        in_band = tuple(
            e
            for e in entries
            if not modal.modes[e.mode - 1].overdamped and abs(e.f_damped_hz - f_hz) <= band * f_hz
        )
        ranked = tuple(sorted(entries, key=lambda e: -e.share)[:largest])
        oscillating = [e for e in entries if not modal.modes[e.mode - 1].overdamped]
        nearest = min(oscillating, key=lambda e: abs(e.distance_percent)) if oscillating else None
        out.append(
            HarmonicResonance(
                f_hz=float(f_hz),
                gear_force=complex(total),
                in_band=in_band,
                largest=ranked,
                nearest=nearest,
                category=_category(in_band),
                band=band,
                verdict=_verdict(float(f_hz), in_band, ranked, band),
            )
        )
    return tuple(out)
