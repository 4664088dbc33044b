"""Fixtures of the studies' tests: the built-in 109E and its reduced modal model (a module's own
fixture of the same name takes precedence)."""

from __future__ import annotations

import pytest

import locodrive as ld
from locodrive.studies.reduced import reduced_drive


@pytest.fixture(scope="module")
def model():
    return ld.builtin_model()


@pytest.fixture(scope="module")
def reduced(model):
    return reduced_drive(model)
