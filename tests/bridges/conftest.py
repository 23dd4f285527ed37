"""Session set-up of the bridge tests: the flight model's kernels compiled before any test starts
an ``rtsim serve`` (a cold numba cache made the first one miss the bridges' start-up waits)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _load_shared(name: str) -> None:
    """Import tests/<name>.py without putting tests/ on sys.path (as tests/server/conftest.py
    does): its room folders (recordings, pilot_io, bridges) would shadow the packages."""
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, REPO / "tests" / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)


_load_shared("signal_util")  # shared with the pilot node's tests


@pytest.fixture(scope="session", autouse=True)
def compiled_flight_model() -> None:
    from rtsim.numba_cache import warm

    warm()
