"""Fixtures for the trajectory tests: the robot model (or a reference-json stand-in)."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from _refchain import get_chain, get_model  # noqa: E402


@pytest.fixture(scope="session")
def model():
    m = get_model()
    if m is None:
        from types import SimpleNamespace
        return SimpleNamespace(chain=get_chain())
    return m
