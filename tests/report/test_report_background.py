"""The report's studies in a second process (report/background.py): same result, data files, errors."""

from __future__ import annotations

import os

import pytest

import locodrive as ld
from locodrive.report.background import start_studies


def small_study(model, data_files, point):
    """A picklable stand-in for the studies: its result depends on model and point, it adds a file."""
    data_files["study.csv"] = f"{point.creepage},{model.name}\n"
    return {"pid": os.getpid(), "creepage": point.creepage, "name": model.name}


def failing_study(model, data_files, point):
    raise ld.ModelError("creepage", point.creepage, "a creepage this study accepts")


@pytest.fixture(scope="module")
def model():
    return ld.builtin_model()


def test_worker_result_equals_the_in_process_result(model):
    point = ld.OperatingPoint(creepage=0.003, speed=30.0, wheel_load=1e5)
    here, there = {}, {}
    local = start_studies(small_study, model, point, parallel=False).result(here)
    remote = start_studies(small_study, model, point, parallel=True).result(there)
    assert here == there == {"study.csv": f"0.003,{model.name}\n"}
    assert {k: v for k, v in local.items() if k != "pid"} == {k: v for k, v in remote.items() if k != "pid"}
    assert local["pid"] == os.getpid()
    if len(os.sched_getaffinity(0)) > 1:  # with one core the studies stay in this process
        assert remote["pid"] != os.getpid()


def test_a_local_function_runs_in_this_process(model):
    def local_study(model, data_files, point):  # cannot be pickled
        return os.getpid()

    assert start_studies(local_study, model, model.operating_point).result({}) == os.getpid()


def test_errors_of_the_worker_reach_the_caller(model):
    pending = start_studies(failing_study, model, model.operating_point, parallel=True)
    with pytest.raises(ld.ModelError, match="creepage"):
        pending.result({})
