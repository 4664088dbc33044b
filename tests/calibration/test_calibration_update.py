"""Model updating recovers known parameters from frequencies that the model itself synthesizes.

Reference values: a perturbed copy of the built-in document (known factors) gives the target frequencies
and, from where each mode's kinetic energy sits, the target descriptions.  With regularization 0 and more
frequencies than parameters the exact truth is the unique zero-residual fit inside the bounds, so the
fitted values must match the perturbation factors to the solver's tolerance (1e-4 relative asked; the
least-squares tolerances of ``calibrate`` are 1e-10 and more).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from calibration_cases import (
    builtin_document,
    kinetic_shares,
    mode_block,
    modes_of,
    parameter_block,
    perturbed,
    synthetic_modes,
    target_text,
)

from locodrive.analysis.eigen import mass_mac
from locodrive.calibration import calibrate, target_from_toml
from locodrive.calibration.paths import get_value, with_value

#: Elastic modes used as targets (0-based; mode 0 is the rigid-body torsion).
ELASTIC = range(1, 13)
RECOVERY = 1e-4  # relative accuracy of the recovered parameters (asked by the test list)
RESIDUAL_PERCENT = 1e-4


def _fit(doc: dict, factors: dict[str, float], extra_blocks: list[str] = (), search: str = "local"):
    truth = perturbed(doc, factors)
    blocks = [*extra_blocks, *synthetic_modes(truth, ELASTIC)]
    for path, factor in factors.items():
        value = get_value(doc, path)
        lower, upper = sorted([value * factor / 1.6, value * factor * 1.6])
        lower, upper = min(lower, value / 1.01), max(upper, value * 1.01)  # prior inside, truth inside
        blocks.append(parameter_block(path, lower, upper))
    target = target_from_toml(target_text(blocks, regularization=0.0), doc)
    before = copy.deepcopy(doc)
    result = calibrate(doc, target, max_evaluations=30, search=search, generations=15)
    assert doc == before, "calibrate modified its input document"
    return truth, result


def _assert_recovered(doc: dict, factors: dict[str, float], result) -> None:
    assert result.success, result.message
    for fit, (path, factor) in zip(result.parameters, factors.items(), strict=True):
        assert fit.path == path
        assert fit.prior == pytest.approx(get_value(doc, path), rel=1e-12)
        assert fit.fitted == pytest.approx(get_value(doc, path) * factor, rel=RECOVERY), path
        assert fit.lower < fit.fitted < fit.upper
        assert not fit.at_bound
        assert get_value(result.data, path) == pytest.approx(fit.fitted, rel=1e-11)
    fitted = [m for m in result.modes if m.target_hz > 0]
    assert len(fitted) == len(ELASTIC)
    assert max(abs(m.residual_percent) for m in fitted) < RESIDUAL_PERCENT
    assert result.max_residual_percent < RESIDUAL_PERCENT


def test_recovers_three_perturbed_parameters():
    """The description pairing at the prior swaps the 103 and 117 Hz targets (rotor axial and gear
    torsion, since the gear inertia follows the gearbox and the traction flank is loaded): a local fit
    from there ends at a false minimum (cost 0.011); the global, character-aware search finds the truth."""
    # A [*] parameter scales all its entries by one factor: start from the built-in model with the three
    # silent blocks' vertical stiffnesses made equal (to block A's), so that they stay equal.
    star = "stator.silent_blocks[*].stiffness[2]"
    doc = builtin_document()
    first = get_value(doc, star)
    for i in range(3):
        doc = with_value(doc, f"stator.silent_blocks[{i}].stiffness[2]", first)
    factors = {"disc_clutch.stiffness": 1.5, star: 0.8, "bearings[0].stiffness[0]": 1.3}
    rigid = mode_block("rigid", 0.0, ["rotor", "gear", "hollow_shaft", "wheelset"], ["torsion"])
    truth, result = _fit(doc, factors, [rigid], search="global")
    assert result.search is not None
    assert result.search.evaluations <= (15 + 1) * 10 * len(factors)
    _assert_recovered(doc, factors, result)
    # every target is paired with the truth's own mode (the descriptions came from it)
    _, truth_modes = modes_of(truth)
    elastic = [m for m in result.modes if m.target_hz > 0]
    assert [m.model_mode for m in elastic] == [i + 1 for i in ELASTIC]
    assert [m.target_hz for m in elastic] == pytest.approx(truth_modes.frequencies_hz[list(ELASTIC)])
    # the 0 Hz target is checked, not fitted: the rigid-body mode stays at exactly zero
    assert result.modes[0].target_hz == 0.0
    assert result.modes[0].fitted_hz == 0.0
    assert result.modes[0].model_mode == 1
    # [*] moved all three blocks together
    for block in range(3):
        assert get_value(result.data, f"stator.silent_blocks[{block}].stiffness[2]") == pytest.approx(
            get_value(truth, "stator.silent_blocks[0].stiffness[2]"), rel=RECOVERY
        )
    # three well-determined directions: three clearly non-zero singular values
    assert result.sensitivity.shape == (len(ELASTIC), 3)
    assert result.singular_values.min() > 1e-3 * result.singular_values.max()
    assert all(p.verdict == "determined" for p in result.parameters)


def _dominant_mode(system, modes, subsystem: str, motion: str, indices) -> int:
    shares = [kinetic_shares(system, modes.shapes[:, i]).get((subsystem, motion), 0.0) for i in indices]
    return int(indices[int(np.argmax(shares))])


@pytest.mark.xfail(
    strict=True,
    reason="precondition of the built-in model no longer holds: the Tab. 3 fit (issue 10) puts the stator "
    "yaw at 97.1 Hz, far above the stator roll mode at 35.1 Hz; the swapped-order case needs a new pair "
    "of close modes",
)
def test_recovers_parameters_when_two_modes_swap_order():
    """The stator yaw mode is just below the stator roll mode in the built-in model (50.7 and 52.2 Hz
    before its calibration); less yaw inertia (x0.9 ... x0.6) moves yaw above roll.  The fit starts
    from the prior, where the order is the other way round, and must follow the shapes, not the order."""
    doc = builtin_document()
    prior_system, prior_modes = modes_of(doc)
    yaw = _dominant_mode(prior_system, prior_modes, "stator", "yaw", ELASTIC)
    roll = _dominant_mode(prior_system, prior_modes, "stator", "roll", ELASTIC)
    f0 = prior_modes.frequencies_hz
    assert yaw != roll
    assert f0[yaw] < f0[roll], "precondition: yaw below roll in the prior model"
    assert f0[roll] < 1.25 * f0[yaw], "precondition: two close modes"
    # the smallest reduction of the yaw inertia (in 10 % steps) that lifts yaw 2 % above roll
    for factor in (0.9, 0.8, 0.7, 0.6):
        factors = {"stator.inertia[2][2]": factor, "disc_clutch.stiffness": 1.5}
        truth = perturbed(doc, factors)
        truth_system, truth_modes = modes_of(truth)
        # track both modes into the truth model by mass-weighted MAC
        mac = mass_mac(
            prior_modes.shapes[:, [yaw, roll]], truth_modes.shapes.astype(complex), truth_system.mass
        )
        yaw_t, roll_t = (int(i) for i in np.argmax(mac, axis=1))
        ft = truth_modes.frequencies_hz
        if ft[yaw_t] > 1.02 * ft[roll_t]:
            break
    assert mac[0, yaw_t] > 0.8
    assert mac[1, roll_t] > 0.8
    assert ft[yaw_t] > ft[roll_t], "precondition: the perturbation swaps the order"
    assert yaw_t > roll_t
    assert yaw_t in ELASTIC
    assert roll_t in ELASTIC

    _, result = _fit(doc, factors)
    _assert_recovered(doc, factors, result)
    by_label = {m.label: m for m in result.modes}
    yaw_fit, roll_fit = by_label[f"mode {yaw_t + 1}"], by_label[f"mode {roll_t + 1}"]
    # each target started from its own shape in the prior (not from the mode of the same order) ...
    assert yaw_fit.initial_hz == pytest.approx(f0[yaw], rel=1e-9)
    assert roll_fit.initial_hz == pytest.approx(f0[roll], rel=1e-9)
    # ... and ended on the truth's mode of that shape
    assert yaw_fit.model_mode == yaw_t + 1
    assert roll_fit.model_mode == roll_t + 1
    assert yaw_fit.description_score > 0.5


def test_star_parameter_over_differing_entries_starts_from_the_input_model():
    doc = builtin_document()
    heights = [get_value(doc, f"stator.silent_blocks[{i}].position[2]") for i in range(3)]
    assert len(set(heights)) > 1, "precondition: the blocks sit at different heights"
    system, modes = modes_of(doc)
    yaw = _dominant_mode(system, modes, "stator", "yaw", ELASTIC)
    text = target_text(
        [
            mode_block("yaw", modes.frequencies_hz[yaw], ["stator"], ["stator:yaw"]),
            parameter_block("stator.silent_blocks[*].position[2]", 0.1, 0.5),
        ],
        regularization=0.0,
    )
    try:
        target = target_from_toml(text, doc)
    except ValueError:
        return  # rejecting a [*] over differing values is an acceptable fix too
    result = calibrate(doc, target, max_evaluations=2)
    assert result.modes[0].initial_hz == pytest.approx(modes.frequencies_hz[yaw], rel=1e-9)


def test_local_character_rows_and_their_jacobian():
    """``local_character_weight`` c: one row w sqrt(c) (1 - s) per target between the data and the priors,
    with a forward-difference Jacobian that agrees with central differences of the same rows."""
    from locodrive.calibration.update import CHARACTER_STEP, _Problem

    doc = builtin_document()
    factors = {"stator.silent_blocks[*].stiffness[1]": 1.3, "disc_clutch.stiffness": 1.2}
    truth = perturbed(doc, factors)
    blocks = synthetic_modes(truth, range(1, 7))
    for path in factors:
        value = get_value(doc, path)
        blocks.append(parameter_block(path, value / 2, value * 2))
    text = target_text(blocks, regularization=1e-4)
    plain = target_from_toml(text, doc)
    weighted = target_from_toml(text.replace("[target]", "[target]\nlocal_character_weight = 0.01"), doc)
    assert weighted.local_character_weight == 0.01
    x = np.array([0.1, -0.05])
    a, b = _Problem(doc, plain), _Problem(doc, weighted)
    ra, rb = a.residuals(x), b.residuals(x)
    rows = len(weighted.modes)
    assert len(rb) == len(ra) + rows
    np.testing.assert_array_equal(rb[: len(ra) - 2], ra[: len(ra) - 2])  # the data rows
    np.testing.assert_array_equal(rb[-2:], ra[-2:])  # the prior rows
    character = rb[len(ra) - 2 : len(ra) - 2 + rows]
    np.testing.assert_allclose(character, np.sqrt(0.01) * (1.0 - b.scores(x)), rtol=1e-12)
    assert np.all((character >= 0) & (character <= 0.1))
    jac = b.jacobian(x)
    assert jac.shape == (len(rb), 2)
    reference = b.shapes
    for k in range(2):
        h = np.zeros(2)
        h[k] = 10 * CHARACTER_STEP
        central = (b._character(b.scores(x + h, reference)) - b._character(b.scores(x - h, reference))) / (
            2 * h[k]
        )
        np.testing.assert_allclose(
            jac[len(ra) - 2 : len(ra) - 2 + rows, k], central, atol=2e-3 * np.abs(central).max() + 1e-9
        )
