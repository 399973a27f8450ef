"""Shared fixtures of the robot tests; ``ARMPLAN_TEST_SIZE=large`` runs the big randomised budgets."""
from __future__ import annotations

import os

import pytest

from armplan.robot import load_robot

LARGE = os.environ.get("ARMPLAN_TEST_SIZE", "").lower() == "large"


def size(default: int, large: int) -> int:
    """Number of random cases: ``default`` in the normal suite, ``large`` with ARMPLAN_TEST_SIZE=large."""
    return large if LARGE else default


@pytest.fixture(scope="session")
def model():
    return load_robot("fanuc_r2000ic_165f")


@pytest.fixture(scope="session", params=["fanuc_r2000ic_165f", "fanuc_r2000ic_165f_paper"])
def any_model(request):
    return load_robot(request.param)


@pytest.fixture(scope="session")
def sized():
    """The :func:`size` function, as a fixture (test modules are not a package)."""
    return size
