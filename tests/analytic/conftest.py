"""Shared fixtures: the paper case and one cached 15 s Coulomb run (the expensive one)."""

import pytest

from analytic.runners import coulomb as coulomb_run
from analytic.case import PAPER_SI, Case


@pytest.fixture(scope="session")
def paper() -> Case:
    return Case(**PAPER_SI, name="paper")


@pytest.fixture(scope="session")
def coulomb_15s(paper):
    return coulomb_run.simulate(paper, t_end=15.0)

# CI runs the property tests derandomized (reproducible); locally they explore.
import os  # noqa: E402

from hypothesis import settings  # noqa: E402

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
