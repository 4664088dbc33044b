"""Monte Carlo: seeded and reproducible, probabilities of a harmonic near a mode, distribution parsing."""

from __future__ import annotations

import numpy as np
import pytest

import locodrive as ld
from locodrive.studies.montecarlo import Distribution, draw_samples, in_band, monte_carlo, parse_distribution


@pytest.fixture(scope="module")
def model():
    return ld.builtin_model()


def test_reproducible_and_consistent(model):
    dists = [
        parse_distribution("disc_clutch.stiffness=lognormal(nominal,0.3)", model),
        parse_distribution("gear_mesh.stiffness=uniform(0.8*nominal,1.2*nominal)", model),
    ]
    a = monte_carlo(model, dists, 6, seed=7, workers=1, progress=False)
    b = monte_carlo(model, dists, 6, seed=7, workers=1, progress=False)
    c = monte_carlo(model, dists, 6, seed=8, workers=1, progress=False)
    assert a.identical(b)
    assert not np.allclose(a["parameter_value"], c["parameter_value"])
    assert a["beta_hz"].dims == ("sample", "mode")
    assert list(a["parameter"].values) == ["disc_clutch.stiffness", "gear_mesh.stiffness"]
    np.testing.assert_allclose(a["parameter_value"].values, draw_samples(dists, 6, 7))
    hits = in_band(a["beta_hz"].values, a["harmonic_hz"].values, 0.05)
    np.testing.assert_allclose(a["harmonic_in_band_probability"], hits.any(axis=2).mean(axis=0))
    assert np.all((a["harmonic_in_band_probability"] >= 0) & (a["harmonic_in_band_probability"] <= 1))


def test_in_band():
    beta = np.array([[100.0, 200.0], [150.0, 0.0]])
    hits = in_band(beta, np.array([104.0, 210.0]), 0.05)
    assert hits[0, 0, 0]
    assert hits[0, 1, 1]
    assert not hits[1].any()


def test_bad_distributions(model):
    with pytest.raises(ld.ModelError, match="--param"):
        parse_distribution("disc_clutch.stiffness~normal(1,2)", model)
    with pytest.raises(ld.ModelError):
        Distribution("x", "normal", 1.0, -1.0)
    with pytest.raises(ld.ModelError, match="parameter path"):
        parse_distribution("nope.value=normal(1,0.1)", model)
