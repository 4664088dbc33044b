"""Shared report fixtures: report builds are the slowest steps of the suite, so each is made once."""

from __future__ import annotations

import dataclasses

import pytest

import locodrive as ld
from locodrive.report import build as report_build
from locodrive.report import build_report


@pytest.fixture(scope="session")
def plain_report():
    """The built-in model's report without the operating-range studies, built once for the writer tests.

    At the operating creepage 0.004 (not the model's), compared with 0.002: the views test checks that
    the summary takes its creepage from the first one compared.  One mode-shape figure: the tests of this
    report are about writing, the PDF fallback and the summary (the built-in report has every figure).
    """
    model = ld.builtin_model()
    point = dataclasses.replace(model.operating_point, creepage=0.004)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(report_build, "SHAPE_MODES", 1)
        return build_report(model, point, [0.004, 0.002])
