"""Fixtures for the pilot-node tests: a Zenoh peer in the test process, pilot-io subprocesses."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _load_shared(name: str) -> None:
    """Import tests/<name>.py without putting tests/ on sys.path: its room folders (recordings,
    pilot_io, bridges) would shadow the packages of the same names."""
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, REPO / "tests" / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)


_load_shared("zenoh_util")  # shared with the other rooms
_load_shared("signal_util")  # shared with the bridges' tests

from pio_helpers import Collector  # noqa: E402
from zenoh_util import free_tcp_port, loopback_session  # noqa: E402


@pytest.fixture(scope="module")
def headless_sdl():
    """SDL's dummy video driver for in-process pygame; the process environment restored after."""
    saved = dict(os.environ)
    os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ["SDL_AUDIODRIVER"] = "dummy"
    yield
    os.environ.clear()
    os.environ.update(saved)


@pytest.fixture
def pilot_env() -> dict[str, str]:
    """Environment for pilot-io subprocesses: this checkout first on the path, SDL headless."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    env["SDL_VIDEODRIVER"] = "dummy"
    env["SDL_AUDIODRIVER"] = "dummy"
    return env


@pytest.fixture
def peer():
    """A Zenoh peer listening on a free loopback port, collecting pilot inputs and liveliness."""
    port = free_tcp_port()
    with loopback_session(listen_port=port) as session:
        collector = Collector(session, port, sim_id="pio-test")
        yield collector
        collector.close()
