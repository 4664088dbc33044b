"""Sweeps: labelled datasets, NetCDF round trip, local processes vs a Dask cluster, resume, model paths."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import locodrive as ld
from locodrive.studies import engine
from locodrive.studies.paths import model_value, with_value
from locodrive.studies.sweep import Axis, read_netcdf, sweep, write_netcdf

AXES = (Axis("creepage", (0.001, 0.01, 0.08)), Axis("speed", (30.0, 60.0)), Axis("rail", ("dry", "wet")))


@pytest.fixture(scope="module")
def model():
    return ld.builtin_model()


@pytest.fixture(scope="module")
def serial(model):
    return sweep(model, AXES, workers=1, progress=False)


def test_dataset_is_labelled_and_self_describing(model, serial):
    ds = serial
    assert ds["beta_hz"].dims == ("creepage", "speed", "rail", "mode")
    assert ds["gear_force_amplitude_n"].dims == ("creepage", "speed", "rail", "harmonic")
    assert list(ds["rail"].values) == ["dry", "wet"]
    np.testing.assert_allclose(ds["harmonic_hz"], [663, 939, 1602, 2265, 2541])
    assert ds.attrs["model_sha256"] == ld.modelfile.text_hash(model.source_text)
    assert ds.attrs["model_file"] == model.source_text
    assert ds.attrs["locodrive_version"] == ld.__version__
    assert "creepage" in ds.attrs["grid"]
    assert ds["speed"].attrs["units"] == "m/s"
    # one point against the single-point modal analysis
    point = ld.OperatingPoint(creepage=0.01, speed=60.0, wheel_load=model.operating_point.wheel_load)
    full = ld.modal_analysis(ld.drive_system(model, point))
    beta = ds["beta_hz"].sel(creepage=0.01, speed=60.0, rail="dry").values
    np.testing.assert_allclose(beta[:20], [m.beta_hz for m in full.modes[:20]], rtol=1e-4, atol=1e-6)


def test_netcdf_round_trip(serial, tmp_path):
    path = write_netcdf(serial, tmp_path / "sweep.nc")
    back = read_netcdf(path)
    assert back.identical(serial)
    assert not list(tmp_path.glob(".sweep.nc.*"))  # no temporary left behind


def test_local_processes_and_dask_give_identical_datasets(model, serial):
    distributed = pytest.importorskip("distributed")
    local = sweep(model, AXES, workers=2, progress=False)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = sweep(model, AXES, scheduler=client, progress=False)
        by_address = sweep(model, AXES[:1], scheduler=cluster.scheduler_address, progress=False)
    assert local.identical(serial)
    # In-process Dask workers are threads of one process: they share its BLAS thread pool, whose limit
    # threadpoolctl sets process-wide, so the two threads race on it and a BLAS call may run with another
    # thread count and summation order.  Values then agree to round-off, not bit for bit.
    assert remote.attrs == serial.attrs
    xr.testing.assert_allclose(remote, serial, rtol=1e-12, atol=0)
    assert by_address["beta_hz"].shape == (3, 55)


def test_interrupted_sweep_resumes_without_recomputing(model, serial, tmp_path, monkeypatch):
    store = tmp_path / "out.nc.partial"
    real = engine.evaluate_chunk
    calls: list[int] = []

    def failing(task):
        if len(calls) == 5:
            raise RuntimeError("injected failure")
        calls.append(len(task.points))
        return real(task)

    monkeypatch.setattr(engine, "evaluate_chunk", failing)
    with pytest.raises(RuntimeError, match="injected"):
        sweep(model, AXES, workers=1, store=store, progress=False)
    assert len(list(store.glob("chunk-*.npz"))) == 5
    calls.clear()
    monkeypatch.setattr(engine, "evaluate_chunk", lambda task: calls.append(len(task.points)) or real(task))
    resumed = sweep(model, AXES, workers=1, store=store, progress=False)
    assert sum(calls) == 12 - 5  # chunks of one point: only the 7 unfinished ones ran
    assert resumed.identical(serial)
    # another grid under the same store starts afresh
    calls.clear()
    sweep(model, AXES[:1], workers=1, store=store, progress=False)
    assert sum(calls) == 3


def test_model_parameter_axis(model):
    ds = sweep(
        model,
        [Axis("disc_clutch.stiffness", (9.2e4, 4e5)), Axis("wheelset.stiffnesses[1]", (1e7,))],
        workers=1,
        progress=False,
    )
    assert ds["f_conservative_hz"].dims == ("disc_clutch.stiffness", "wheelset.stiffnesses_1", "mode")
    f = ds["f_conservative_hz"].isel({"wheelset.stiffnesses_1": 0}).values
    assert not np.allclose(f[0], f[1])  # a stiffer clutch moves modes


def test_paths_and_bad_axes(model):
    stiffer = with_value(model, "bearings[0].stiffness[1]", 1e9)
    assert model_value(stiffer, "bearings[0].stiffness[1]") == 1e9
    assert model_value(model, "bearings[0].stiffness[1]") != 1e9  # the original is untouched
    with pytest.raises(ld.ModelError, match="parameter path"):
        model_value(model, "disc_clutch.stiffnes")
    with pytest.raises(ld.ModelError, match="parameter path"):
        model_value(model, "wheelset.stiffnesses[99]")
    with pytest.raises(ld.ModelError, match="rail"):
        Axis("rail", ("icy",))
    with pytest.raises(ld.ModelError, match="speed"):
        Axis("speed", ())


def test_meanwhile_runs_once_beside_the_workers_and_changes_nothing(model):
    """``workers=2`` (one spawned worker and this process): ``meanwhile`` runs once, the rows are the same."""
    points = engine_points(model)
    settings = engine.default_settings(model, method="dense")
    calls = []
    here = engine.run_points(
        model, points, settings, workers=2, progress=False, meanwhile=lambda: calls.append(1)
    )
    alone = engine.run_points(
        model, points, settings, workers=1, progress=False, meanwhile=lambda: calls.append(2)
    )
    assert calls == [1]  # called with workers, not when this process computes alone
    for key, values in alone.items():
        np.testing.assert_array_equal(here[key], values, err_msg=key)


def engine_points(model):
    """Twelve points in several chunks (the chunk size is 1/32 of a study, at least 1)."""
    return [
        engine.StudyPoint((), s0, v / 3.6, 1e5)
        for s0 in (0.001, 0.005, 0.02)
        for v in (30.0, 90.0, 150.0, 220.0)
    ]
