"""Study: did the paper use the rotor speed in rpm as rad/s for the gyroscopic term (docs/validation.md)?

Run by hand:  .venv/bin/python benchmarks/tab3_spin_units.py [MODEL.toml]

The paper's Tab. 3 lists the conservative frequencies of model (17) and the damped roots of model (23).
Its lightly damped rows 3 and 7 drop by 8 % from one column to the other, which light damping cannot do;
the gyroscopic term omega_0 G can.  The hypothesis: the paper's spin was 60 / (2 pi) = 9.55 times the
true one (rpm used as rad/s).  For the model (default: the built-in 109E), with the paper's damping
(adhesion and motor only) and rows paired with Tab. 3 by description (calibration/tab3.py), this prints

- the damped root of each row with the true spin omega_0 and with 9.55 omega_0, next to the paper's, and
  the relative shift of the damped frequency from the conservative one (paper, 1x, 9.55x);
- the gyroscopic coupling |omega_0 phi_i^T G phi_j| [rad/s] of the mass-normalized conservative modes
  of rows 3 and 4 and the coupling c a two-mode model needs for the paper's shift of row 3: the lower
  root w_d of (w_3^2 - w^2)(w_4^2 - w^2) = c^2 w^2 is the paper's damped row 3 when
  c = sqrt((w_3^2 - w_d^2)(w_4^2 - w_d^2)) / w_d.
"""

from __future__ import annotations

import dataclasses
import sys
import warnings

import numpy as np

import locodrive as ld
from locodrive.analysis.eigen import damped_modes, mass_mac
from locodrive.calibration.tab3 import tab3_pairing
from locodrive.reference import TAB3

#: The hypothesis' factor: rpm taken for rad/s.
RPM_AS_RAD_S = 60.0 / (2.0 * np.pi)


def _roots(system, basis, shapes: np.ndarray, scale: float) -> np.ndarray:
    """Damped roots [Hz] (Im >= 0) best matching each conservative shape, with the spin scaled."""
    scaled = dataclasses.replace(system, spin_speed=system.spin_speed * scale)
    damped = damped_modes(scaled, basis)
    mac = mass_mac(shapes, damped.shapes, system.mass)
    return damped.eigenvalues[np.argmax(mac, axis=1)] / (2 * np.pi)


def _shift(f_damped: float, f: float) -> str:
    return f"{100 * (f_damped - f) / f:+6.2f}" if f > 0 else "     -"


def main(argv: list[str]) -> None:
    model = ld.load_model(argv[0]) if argv else ld.builtin_model()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = ld.modal_analysis(ld.drive_system(model, damping="paper"))
    system, basis = result.system, result.conservative
    index, _ = tab3_pairing(result)
    shapes = basis.shapes[:, index]
    roots = {scale: _roots(system, basis, shapes, scale) for scale in (1.0, RPM_AS_RAD_S)}
    print(f"spin omega_0 = {system.spin_speed:.2f} rad/s; hypothesis: {RPM_AS_RAD_S:.4f} omega_0")
    print(
        f"{'row':>3} {'f17 paper':>9} {'f17 model':>9}  {'paper lambda [Hz]':>20}  {'model, omega_0':>20}"
        f"  {'model, 9.55 omega_0':>20}   shift % paper / 1x / 9.55x"
    )
    for r, row in enumerate(TAB3):
        f = float(basis.frequencies_hz[index[r]])
        one, scaled = roots[1.0][r], roots[RPM_AS_RAD_S][r]
        paper = f"{row.alpha_hz:9.4g} ± i{row.beta_hz:7.2f}"
        print(
            f"{r + 1:3d} {row.f_conservative_hz:9.2f} {f:9.2f}  {paper:>20}"
            f"  {one.real:9.4g} ± i{abs(one.imag):7.2f}  {scaled.real:9.4g} ± i{abs(scaled.imag):7.2f}"
            f"   {_shift(row.beta_hz, row.f_conservative_hz)} {_shift(abs(one.imag), f)}"
            f" {_shift(abs(scaled.imag), f)}"
        )
    w = 2 * np.pi * basis.frequencies_hz[index]
    coupling = system.spin_speed * abs(shapes[:, 2] @ system.gyroscopic @ shapes[:, 3])
    row3 = TAB3[2]
    w_d = 2 * np.pi * row3.beta_hz
    needed = np.sqrt((w[2] ** 2 - w_d**2) * (w[3] ** 2 - w_d**2)) / w_d
    print(
        f"gyroscopic coupling of rows 3 and 4: {coupling:.3g} rad/s at omega_0, "
        f"{RPM_AS_RAD_S * coupling:.3g} rad/s at 9.55 omega_0; "
        f"a two-mode model needs {needed:.3g} rad/s for the paper's row 3 ({row3.beta_hz} Hz)"
    )


if __name__ == "__main__":
    main(sys.argv[1:])
