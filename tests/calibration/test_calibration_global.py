"""The exact fast re-assembly and the global, character-aware search of a calibration (issue 10).

References: the fast matrices are compared with a full re-assembly of the changed model document (two
independent routes to the same matrices); the search is checked on frequencies that the model itself
synthesizes from a perturbed copy of its document (the truth is known), and for reproducibility (the
same seed gives the same point).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from calibration_cases import builtin_document, parameter_block, perturbed, synthetic_modes, target_text

from locodrive.calibration import target_from_toml
from locodrive.calibration.fast import fast_model
from locodrive.calibration.paths import get_value, with_value, with_values
from locodrive.calibration.search import (
    CharacterObjective,
    distinct_members,
    global_search,
    refine_weights,
)
from locodrive.calibration.sensitivity import drive_from_data

AFFINE = (
    "stator.silent_blocks[1].stiffness[1]",
    "stator.mass",
    "stator.inertia[2][2]",
    "disc_clutch.stiffness",
    "motor.characteristic_slope",
    "bearings[0].stiffness[0]",
)
GEOMETRY = "stator.silent_blocks[0].position[2]"
SHARING = "stator.silent_blocks[0].stiffness[2]"  # same component as the geometry parameter


@pytest.fixture(scope="module")
def fast():
    return fast_model(builtin_document(), (*AFFINE, GEOMETRY, SHARING), ("silent blocks", "disc clutch"))


def test_parts_are_classified_by_what_they_touch(fast):
    parts = {p.path: p for p in fast.parts}
    for path in AFFINE:
        assert parts[path].affine, path
        assert not parts[path].rebuilt, path
    assert not parts[GEOMETRY].affine
    assert parts[GEOMETRY].rebuilt
    assert parts[SHARING].affine
    assert parts[SHARING].rebuilt
    assert parts["stator.silent_blocks[1].stiffness[1]"].components == ("silent block B",)
    assert parts["motor.characteristic_slope"].components[0].startswith("motor characteristic")
    assert not fast.all_affine


@pytest.mark.parametrize("geometry", [False, True])
def test_fast_matrices_equal_a_full_reassembly(fast, geometry):
    rng = np.random.default_rng(7)
    factors = np.exp(rng.uniform(-0.5, 0.5, len(fast.parts)))
    if not geometry:
        factors[-2:] = 1.0
    values = fast.values * factors
    fast_m = fast.matrices(values)
    full = drive_from_data(fast.document(values)).system
    for mine, ref in (
        (fast_m.mass, full.mass),
        (fast_m.stiffness, full.stiffness),
        (fast_m.velocity, full.velocity_matrix),
    ):
        assert np.abs(mine - ref).max() <= 1e-11 * np.abs(ref).max()
    blocks = sum(np.asarray(c.stiffness) for c in full.components if c.group == "silent blocks")
    blocks_ref = np.zeros_like(full.stiffness)
    for c in full.components:
        if c.group == "silent blocks":
            idx = np.asarray(c.dofs)
            np.add.at(blocks_ref, (idx[:, None], idx[None, :]), c.stiffness)
    assert np.abs(fast_m.groups["silent blocks"] - blocks_ref).max() <= 1e-11 * np.abs(blocks_ref).max()
    assert blocks.shape == (6, 6)


def test_geometry_rebuilds_only_its_components_and_equals_a_full_reassembly():
    """Helix angle, block and node positions: only the touched components are rebuilt (exactly).

    The pinion node's position (1.26 m, the next node at 1.16 m) cannot take the affinity check's
    -12.5 % step: the check falls back to a small one.
    """
    paths = (
        "gear_mesh.helix_angle",
        "stator.silent_blocks[0].position[0]",
        "rotor.node_x[15]",
        "gear_mesh.stiffness",
    )
    fast = fast_model(builtin_document(), (*paths, "disc_clutch.stiffness"), ("gear mesh", "silent blocks"))
    assert fast.rebuild is not None
    assert set(fast.rebuild.names) == {"gear mesh", "silent block A", "rotor element 15"}
    assert [p.rebuilt for p in fast.parts] == [True, True, True, True, False]
    # beta 15 -> 10 deg, block A 0.45 -> 0.315 m, pinion overhang 0.2 -> 0.162 m
    values = fast.values * np.array([10 / 15, 0.7, 0.97, 1.1, 1.3])
    mine = fast.matrices(values)
    full = drive_from_data(fast.document(values)).system
    for a, b in (
        (mine.mass, full.mass),
        (mine.stiffness, full.stiffness),
        (mine.velocity, full.velocity_matrix),
    ):
        assert np.abs(a - b).max() <= 1e-11 * np.abs(b).max()
    mesh = full.component("gear mesh")
    idx = np.asarray(mesh.dofs)
    ref = np.zeros_like(full.stiffness)
    np.add.at(ref, (idx[:, None], idx[None, :]), mesh.stiffness)
    assert np.abs(mine.groups["gear mesh"] - ref).max() <= 1e-11 * np.abs(ref).max()


def test_with_values_sets_each_path_once_and_leaves_the_input_alone():
    doc = builtin_document()
    before = copy.deepcopy(doc)
    changes = {"gear_mesh.helix_angle": 0.2, "stator.silent_blocks[1].position[0]": 0.3, "stator.mass": 2e3}
    out = with_values(doc, changes)
    chained = doc
    for path, value in changes.items():
        chained = with_value(chained, path, value)
    assert out == chained
    assert doc == before
    assert out["rotor"] is doc["rotor"]  # untouched tables are shared, not copied
    assert out["stator"] is not doc["stator"]  # the tables on a changed path are copies ...
    assert out["stator"]["silent_blocks"][1] is not doc["stator"]["silent_blocks"][1]
    assert out["stator"]["silent_blocks"][0] is doc["stator"]["silent_blocks"][0]  # ... the rest shared
    assert out["stator"]["inertia"] is doc["stator"]["inertia"]
    every = with_values(doc, {"stator.silent_blocks[*].stiffness[1]": 1e8})
    blocks = zip(every["stator"]["silent_blocks"], doc["stator"]["silent_blocks"], strict=True)
    assert all(a is not b for a, b in blocks)
    assert doc == before
    assert get_value(out, "stator.silent_blocks[1].position[0]") == pytest.approx(0.3, rel=1e-12)


# A synthetic calibration whose truth is known: the suspended block made stiffer longitudinally and
# softer laterally, the clutch stiffer; the target rows are the truth's first ten modes with their
# characters.  (test_calibration_update.py checks that the global search then the local fit recover a
# truth that the local fit alone misses.)
TRUTH = {
    "stator.silent_blocks[*].stiffness[1]": 2.2,
    "stator.silent_blocks[*].stiffness[0]": 0.6,
    "disc_clutch.stiffness": 1.7,
}
GENERATIONS, POPULATION = 3, 6


@pytest.fixture(scope="module")
def synthetic():
    doc = builtin_document()
    for i in (1, 2):  # make the [*] entries equal, so that one factor moves all three alike
        for axis in (0, 1):
            path, first = (f"stator.silent_blocks[{k}].stiffness[{axis}]" for k in (i, 0))
            doc = perturbed(doc, {path: get_value(doc, first) / get_value(doc, path)})
    truth = perturbed(doc, TRUTH)
    blocks = synthetic_modes(truth, range(1, 11))
    for path in TRUTH:
        value = get_value(doc, path)
        blocks.append(parameter_block(path, value / 4, value * 4))
    return doc, target_from_toml(target_text(blocks, regularization=0.0), doc)


def _search(doc, target, seed):
    fast = fast_model(doc, tuple(p.path for p in target.parameters))
    objective = CharacterObjective(fast, target)
    return global_search(objective, seed=seed, generations=GENERATIONS, population=POPULATION)


def test_global_search_is_reproducible_and_bounded(synthetic):
    doc, target = synthetic
    a, b = (_search(doc, target, seed=3) for _ in range(2))
    assert np.array_equal(a.x, b.x)
    assert a.objective == b.objective
    assert a.evaluations == b.evaluations <= (GENERATIONS + 1) * POPULATION * len(target.parameters)
    lower = np.log([p.lower / p.prior for p in target.parameters])
    upper = np.log([p.upper / p.prior for p in target.parameters])
    assert np.all((lower <= a.x) & (a.x <= upper))
    c = _search(doc, target, seed=4)
    assert not np.array_equal(a.x, c.x)


def test_lowest_rows_penalize_a_mode_left_out_among_them():
    """``lowest = true``: a model mode below the highest target that no row takes costs ln(f_top / f)^2."""
    doc = builtin_document()
    blocks = synthetic_modes(doc, [1, 3, 4])  # the model's own modes 2, 4 and 5: mode 3 is left out
    blocks.append(parameter_block("disc_clutch.stiffness", 1e4, 1e7))
    text = target_text(blocks, regularization=0.0)
    plain = target_from_toml(text, doc)
    lowest = target_from_toml(
        text.replace("regularization = 0.0", "regularization = 0.0\nlowest = true"), doc
    )
    assert lowest.lowest
    assert not plain.lowest
    fast = fast_model(doc, ("disc_clutch.stiffness",))
    x = np.zeros(1)
    j_plain, f_paired, _, paired = CharacterObjective(fast, plain).terms(x)
    j_lowest = CharacterObjective(fast, lowest)(x)
    f_all = CharacterObjective(fast, plain).modes(x)[0]
    assert sorted(paired.tolist()) == [1, 3, 4]
    assert j_lowest - j_plain == pytest.approx(np.log(f_paired.max() / f_all[2]) ** 2, rel=1e-9)


def test_search_stops_early_when_the_best_objective_stalls(synthetic):
    """``stall = n``: once the best J has fallen by <= STALL_TOLERANCE over n generations, stop."""
    doc, target = synthetic
    objective = CharacterObjective(fast_model(doc, tuple(p.path for p in target.parameters)), target)
    full = global_search(objective, seed=3, generations=12, population=POPULATION)
    early = global_search(objective, seed=3, generations=12, population=POPULATION, stall=1)
    assert not full.stalled
    assert full.generations == 12
    assert early.stalled
    assert 2 <= early.generations < full.generations
    # same seed, same generations until the stop: the stopped run cannot be better than the full one
    assert early.objective >= full.objective


def test_the_number_of_workers_does_not_change_the_result(synthetic):
    """Deferred updating: one generation is evaluated as a whole, in one process or in two."""
    doc, target = synthetic
    objective = CharacterObjective(fast_model(doc, tuple(p.path for p in target.parameters)), target)
    one, two = (
        global_search(objective, seed=5, generations=GENERATIONS, population=POPULATION, workers=w)
        for w in (1, 2)
    )
    assert np.array_equal(one.x, two.x)
    assert one.objective == two.objective


def test_start_populations_follow_their_distributions():
    """Uniform: u maps linearly onto [lo, hi]; prior: the quantiles of N(0, sigma^2) truncated to it."""
    from scipy.stats import truncnorm

    from locodrive.calibration.search import _population

    u = np.array([[0.1], [0.5], [0.9]])
    lo, hi, sigma = np.array([-1.0]), np.array([2.0]), np.array([0.5])
    np.testing.assert_allclose(_population(u, lo, hi, sigma, "uniform")[:, 0], [-0.7, 0.5, 1.7])
    ref = truncnorm.ppf(u[:, 0], lo / sigma, hi / sigma, scale=sigma)
    np.testing.assert_allclose(_population(u, lo, hi, sigma, "prior")[:, 0], ref, rtol=1e-9)


def test_residuals_square_to_the_objective(synthetic):
    """J(x) = sum r(x)^2 at the target's character weight; the weight scales the character rows only."""
    doc, target = synthetic
    objective = CharacterObjective(fast_model(doc, tuple(p.path for p in target.parameters)), target)
    x = np.array([0.3, -0.2, 0.1])
    r = objective.residuals(x)
    assert r @ r == pytest.approx(objective(x), rel=1e-12)
    rows = len(target.modes)
    plain = objective.residuals(x, 0.0)
    np.testing.assert_array_equal(plain[:rows], r[:rows])
    assert not np.any(plain[rows : 2 * rows])
    np.testing.assert_allclose(
        objective.residuals(x, 4 * target.character_weight)[rows : 2 * rows], 2 * r[rows : 2 * rows]
    )


def test_refine_weights_step_down_to_the_local_weight():
    doc = builtin_document()
    block = parameter_block("disc_clutch.stiffness", 1e4, 1e7)
    text = target_text([*synthetic_modes(doc, [1]), block], 0.0)
    target = target_from_toml(
        text.replace("[target]", "[target]\ncharacter_weight = 0.3\nlocal_character_weight = 3e-4"), doc
    )
    assert target.local_character_weight == 3e-4
    weights = refine_weights(target)
    np.testing.assert_allclose(weights, [0.03, 0.003, 3e-4], rtol=1e-12)
    plain = refine_weights(target_from_toml(text, doc))
    assert plain[-1] == 0.0
    assert len(plain) == 3


def test_distinct_members_skip_near_copies_of_better_ones():
    population = np.array([[0.0, 0.0], [0.01, 0.0], [1.0, 1.0], [0.5, 0.5], [0.02, 0.01]])
    energies = np.array([1.0, 0.5, 3.0, 2.0, 0.1])
    lo, hi = np.zeros(2), np.ones(2)
    assert distinct_members(population, energies, lo, hi, 3) == [4, 3, 2]
    assert distinct_members(population, energies, lo, hi, 1) == [4]


def test_refinement_recovers_the_truth_better_and_is_independent_of_workers(synthetic):
    """Refined members of a short search end nearer the target frequencies, alike in one or two processes."""
    doc, target = synthetic
    objective = CharacterObjective(fast_model(doc, tuple(p.path for p in target.parameters)), target)
    plain = global_search(objective, seed=3, generations=GENERATIONS, population=POPULATION)
    refined = [
        global_search(objective, seed=3, generations=GENERATIONS, population=POPULATION, refine=2, workers=w)
        for w in (1, 2)
    ]
    assert refined[0].refined == 2
    assert refined[0].refine_evaluations > 0
    np.testing.assert_array_equal(refined[0].x, refined[1].x)
    f_target = np.array([t.frequency_hz for t in target.modes])
    elastic = f_target > 0

    def miss(result):
        return np.abs(np.log(result.frequencies_hz[elastic] / f_target[elastic])).max()

    assert miss(refined[0]) < 1e-4 < miss(plain)
