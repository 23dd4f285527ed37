"""A pilot node that cannot finish its shutdown still ends after a signal, and says where.

The programs are a node's skeleton: ``pilot_io.runtime.StopFlag`` entered, a loop until the
signal, then a context inside it whose close blocks in native code for good (a lock acquired
twice, as a Zenoh close waiting on a callback would). The watchdog the signal armed ends it
with status 1 and the stacks on stderr; a node that closes in time is not cut short, and leaving
the StopFlag's context disarms the watchdog (the program may go on).
"""

from __future__ import annotations

import signal

from signal_util import run_until_signal

HUNG = """
import contextlib, threading, time
from pilot_io.runtime import StopFlag

@contextlib.contextmanager
def link():
    yield
    lock = threading.Lock()
    lock.acquire()
    lock.acquire()  # a close that never returns

with StopFlag(grace_s=1.0) as stop, link():
    print("ready", flush=True)
    while not stop:
        time.sleep(0.01)
"""

CLEAN_THEN_ON = """
import time
from pilot_io.runtime import StopFlag

with StopFlag(grace_s=1.0) as stop:
    print("ready", flush=True)
    while not stop:
        time.sleep(0.01)
time.sleep(2.0)  # past the grace: the watchdog was disarmed when the context closed
print("went on after", stop.signal_name, flush=True)
"""


def test_a_hung_close_ends_with_its_stacks(pilot_env):
    rc, _, err, took = run_until_signal(HUNG, pilot_env, signal.SIGINT)
    assert rc == 1, err
    assert "in link" in err  # the stack names the hung close
    assert 0.9 < took < 15.0


def test_a_node_that_closes_in_time_is_not_cut_short(pilot_env):
    rc, out, err, _ = run_until_signal(CLEAN_THEN_ON, pilot_env, signal.SIGTERM)
    assert rc == 0, err
    assert "went on after SIGTERM" in out
    assert "Thread" not in err
