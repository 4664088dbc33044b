"""Published reference values: the paper's Tab. 2 and Tab. 3 (Skoda 109E drive).

Source: Zeman, Hlavac, Byrtus, "Modelling of vibration and modal properties of electric locomotive
drive" (shared/paper/wheelset-drive-paper.txt), Tab. 3 at s0 = 0.002, v = 200 km/h, N0 = 1e5 N;
eigenvalues lambda / 2 pi in Hz (NOTES erratum 6: the column headed "Model (24)" is model (23)).
Used by the validation section of reports, docs/validation.md and the tests that hold the accuracy of
the built-in model.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class PaperMode:
    """One row of the paper's Tab. 3."""

    index: int
    f_conservative_hz: float
    alpha_hz: float
    beta_hz: float
    damping_factor: float
    characteristic: str


#: The paper's Tab. 3, as printed (mode 6's alpha "-12.7e-04" and mode 8's "-34.3e-02" as printed).
TAB3: tuple[PaperMode, ...] = (
    PaperMode(1, 0.0, 0.0, 0.0, 0.0, "torsion with no deformation"),
    PaperMode(2, 4.07, -1.55, 0.0, 1.0, "torsion drive with large deformation of disc clutch"),
    PaperMode(3, 27.16, -2.0e-03, 24.92, 8.19e-05, "yaw and lateral deformations RM and S"),
    PaperMode(4, 35.07, -4.8e-03, 35.91, 1.36e-04, "roll RM and S and vertical deformations end copper bars"),
    PaperMode(5, 48.97, -27.49, 40.51, 5.6e-01, "torsion DC and twisting of W"),
    PaperMode(6, 55.15, -12.7e-04, 55.10, 2.32e-05, "transverse vibrations RM and S"),
    PaperMode(7, 71.27, -1.93e-02, 65.63, 2.9e-04, "longitudinal vibrations RM and S"),
    PaperMode(8, 97.32, -34.3e-02, 97.67, 3.5e-03, "yaw of RM and P, pitch G"),
    PaperMode(9, 117.30, -3.36e-02, 115.1, 2.92e-04, "lateral of RM"),
    PaperMode(10, 123.60, -3.2e-01, 120.46, 2.69e-03, "roll of P and pitch G"),
)

#: The paper's Tab. 2: pulsation harmonics [Hz] and relative amplitudes eta_k.
TAB2_FREQUENCIES_HZ: tuple[float, ...] = (663.0, 939.0, 1602.0, 2265.0, 2541.0)
TAB2_AMPLITUDES: tuple[float, ...] = (0.15, 0.1, 0.276, 0.008, 0.075)
