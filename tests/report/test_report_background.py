"""The report's studies in a second process (report/background.py): same result, data files, errors."""

from __future__ import annotations

import os

import pytest

import locodrive as ld
from locodrive.report import background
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


@pytest.fixture
def two_idle_cores(monkeypatch):
    """The worker path whatever the machine's load (the decision itself is tested below)."""
    monkeypatch.setattr(background, "_cores", lambda: 2)
    monkeypatch.setattr(background, "idle_cores", lambda: 2.0)


def test_worker_result_equals_the_in_process_result(model, two_idle_cores):
    point = ld.OperatingPoint(creepage=0.003, speed=30.0, wheel_load=1e5)
    here, there = {}, {}
    local = start_studies(small_study, model, point, parallel=False).result(here)
    remote = start_studies(small_study, model, point, parallel=True).result(there)
    assert here == there == {"study.csv": f"0.003,{model.name}\n"}
    assert {k: v for k, v in local.items() if k != "pid"} == {k: v for k, v in remote.items() if k != "pid"}
    assert local["pid"] == os.getpid()
    assert remote["pid"] != os.getpid()


def test_a_local_function_runs_in_this_process(model):
    def local_study(model, data_files, point):  # cannot be pickled
        return os.getpid()

    assert start_studies(local_study, model, model.operating_point).result({}) == os.getpid()


def test_errors_of_the_worker_reach_the_caller(model, two_idle_cores):
    pending = start_studies(failing_study, model, model.operating_point, parallel=True)
    with pytest.raises(ld.ModelError, match="creepage"):
        pending.result({})


def test_busy_or_single_core_machines_keep_the_studies_here(model, monkeypatch):
    monkeypatch.setattr(background, "_cores", lambda: 2)
    monkeypatch.setattr(background, "idle_cores", lambda: 0.4)  # one of two cores taken by another job
    assert start_studies(small_study, model, model.operating_point).future is None
    monkeypatch.setattr(background, "_cores", lambda: 1)
    monkeypatch.setattr(background, "idle_cores", lambda: 1.0)
    assert start_studies(small_study, model, model.operating_point).future is None


def test_split_studies_merge_in_order_and_keep_the_stability_map():
    """The report's two halves (StudySplit) give the sections of the first half, then of the second."""
    from locodrive.report.build import StudyResults, merged_studies
    from locodrive.report.document import Section

    front = StudyResults((Section("Campbell"),), None, "front damping")
    back = StudyResults((Section("Stability"), Section("Transient")), "map", "back damping")
    merged = merged_studies(front, back)
    assert [s.title for s in merged.sections] == ["Campbell", "Stability", "Transient"]
    assert merged.stability == "map"
    assert merged.damping == "back damping"
    alone = merged_studies(StudyResults((), "first map", "d"), StudyResults((Section("x"),)))
    assert alone.stability == "first map"
    assert alone.damping == "d"
