"""The built-in 109E model against the paper's Tab. 3: the paper's values are the target.

Reference values: the paper's Tab. 3 (locodrive.reference.TAB3, shared/paper/wheelset-drive-paper.txt).
Rows are paired with model modes by description and frequency (calibration/tab3.py), the damped roots
use the paper's damping assumption (adhesion and motor characteristic only).  The tolerances are the
issue's acceptance limits: conservative frequencies within 1 %; the drive mode's real root within
0.05 Hz of -1.55 Hz; the wheelset-twist root within 3 % of -27.49 +- i40.51 Hz.  Each row's character is
checked as the paper names it (docs/validation.md).  A row the fit does not meet is a strict xfail
that states the figure, so that meeting it later is noticed.
"""

from __future__ import annotations

import pytest

import locodrive as ld
from locodrive.calibration.tab3 import tab3_pairing
from locodrive.reference import TAB3

FREQUENCY_PERCENT = 1.0
DRIVE_ROOT_HZ = 0.05
TWIST_ROOT_RELATIVE = 0.03

#: Rows (1-based) whose conservative frequency misses by more than 1 %, with the reason (none in this fit).
FREQUENCY_MISSES: dict[int, str] = {}
#: Rows whose paired mode lacks the character the paper names, with the figure (none in this fit).
CHARACTER_MISSES: dict[int, str] = {}


@pytest.fixture(scope="module")
def paired():
    result = ld.modal_analysis(ld.drive_system(ld.builtin_model(), damping="paper"))
    index, scores = tab3_pairing(result)
    return result, index, scores


def _mode(paired, row: int):
    result, index, _ = paired
    return result.modes[int(index[row - 1])]


def _marks(misses: dict[int, str], rows) -> list:
    return [
        pytest.param(r, marks=pytest.mark.xfail(strict=True, reason=misses[r])) if r in misses else r
        for r in rows
    ]


def test_rigid_mode_is_exactly_zero(paired):
    mode = _mode(paired, 1)
    assert mode.index == 1
    assert mode.f_conservative_hz == 0.0
    assert mode.eigenvalue == 0j


@pytest.mark.parametrize("row", _marks(FREQUENCY_MISSES, range(2, 11)))
def test_conservative_frequency_within_one_percent(paired, row):
    paper = TAB3[row - 1]
    model = _mode(paired, row).f_conservative_hz
    assert 100 * abs(model - paper.f_conservative_hz) / paper.f_conservative_hz <= FREQUENCY_PERCENT


def _motion(mode, subsystems: tuple[str, ...], motion: str) -> float:
    by_motion = mode.energy.kinetic_by_motion
    return sum(by_motion.get(s, {}).get(motion, 0.0) for s in subsystems)


def _largest_subsystem(mode) -> str:
    shares = mode.energy.kinetic_by_subsystem
    return max(shares, key=shares.get)


def _largest_motion(mode, subsystems: tuple[str, ...]) -> str:
    motions = {m for s in subsystems for m in mode.energy.kinetic_by_motion.get(s, {})}
    return max(motions, key=lambda m: _motion(mode, subsystems, m))


#: The character of each row as the paper names it, as a check of the paired mode's energy shares.
CHARACTER = {
    2: ("disc clutch carries most strain", lambda m: m.energy.strain_by_group.get("disc clutch", 0) > 0.5),
    3: (
        "stator lateral",
        lambda m: _largest_subsystem(m) == "stator" and _largest_motion(m, ("stator",)) == "lateral",
    ),
    4: (
        "stator roll",
        lambda m: _largest_subsystem(m) == "stator" and _largest_motion(m, ("stator",)) == "roll",
    ),
    5: ("wheelset twist", lambda m: m.energy.kinetic_by_subsystem.get("wheelset", 0) > 0.5),
    6: ("stator", lambda m: _largest_subsystem(m) == "stator"),
    7: ("longitudinal", lambda m: _largest_motion(m, ("rotor", "stator")) == "longitudinal"),
    8: ("yaw", lambda m: _largest_motion(m, ("rotor", "stator")) == "yaw"),
    9: ("rotor", lambda m: _largest_subsystem(m) == "rotor"),
    10: ("gear", lambda m: m.energy.kinetic_by_subsystem.get("gear", 0) >= 0.25),
}


@pytest.mark.parametrize("row", _marks(CHARACTER_MISSES, range(2, 11)))
def test_row_has_the_character_the_paper_names(paired, row):
    words, check = CHARACTER[row]
    mode = _mode(paired, row)
    assert check(mode), (row, words, mode.characteristic)


def test_rows_are_paired_with_distinct_modes(paired):
    _, index, _ = paired
    assert len(set(index.tolist())) == len(TAB3)


def test_drive_mode_is_overdamped_at_the_papers_root(paired):
    """Tab. 3 row 2: -1.55 +- i0 Hz, a real root (D = 1)."""
    mode = _mode(paired, 2)
    assert mode.overdamped
    assert abs(mode.alpha_hz - TAB3[1].alpha_hz) <= DRIVE_ROOT_HZ


def test_wheelset_twist_root_as_in_the_paper(paired):
    """Tab. 3 row 5: -27.49 +- i40.51 Hz (D = 0.56)."""
    mode, paper = _mode(paired, 5), TAB3[4]
    lam, lam_paper = complex(mode.alpha_hz, mode.beta_hz), complex(paper.alpha_hz, paper.beta_hz)
    assert abs(lam - lam_paper) <= TWIST_ROOT_RELATIVE * abs(lam_paper)
    assert mode.damping_factor == pytest.approx(paper.damping_factor, abs=0.02)


def test_calibrated_values_carry_their_provenance():
    model = ld.builtin_model()
    calibrated = {p: v for p, v in model.provenance.items() if v.tag == "T" and "calibrated" in v.note}
    assert "disc_clutch.stiffness" in calibrated
    assert len(calibrated) >= 10
    for path, prov in calibrated.items():
        assert prov.prior is not None, path
        assert prov.bounds is not None, path
        assert "Tab. 3" in prov.note, path
