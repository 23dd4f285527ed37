"""A bridge that cannot finish its shutdown still ends after a signal, and says where it hung.

The program is a bridge's skeleton: ``bridges.link.StopFlag`` installed, a loop until the
signal, then a shutdown that blocks in native code for good (a lock acquired twice: as a Zenoh
undeclare waiting for a callback would). The watchdog the signal armed must end it with status 1
and every thread's stack on stderr, naming the hung function.
"""

from __future__ import annotations

import signal

from bridge_harness import subprocess_env
from signal_util import run_until_signal

HUNG_SHUTDOWN = """
import threading
from bridges.link import StopFlag

stop = StopFlag(grace_s=1.0).install()
print("ready", flush=True)
stop.event.wait()
lock = threading.Lock()
lock.acquire()

def a_shutdown_that_never_returns():
    lock.acquire()

a_shutdown_that_never_returns()
"""

CLEAN_SHUTDOWN = """
from bridges.link import StopFlag

stop = StopFlag(grace_s=1.0).install()
print("ready", flush=True)
stop.event.wait()
print("stopped by", stop.signal_name, flush=True)
"""


def test_a_hung_shutdown_ends_with_its_stacks():
    rc, _, err, took = run_until_signal(HUNG_SHUTDOWN, subprocess_env(), signal.SIGINT)
    assert rc == 1, err
    assert "a_shutdown_that_never_returns" in err  # the stack names where it hung
    assert 0.9 < took < 15.0  # the grace, not the test's timeout


def test_a_clean_shutdown_is_not_cut_short():
    rc, out, err, _ = run_until_signal(CLEAN_SHUTDOWN, subprocess_env(), signal.SIGTERM)
    assert rc == 0, err
    assert "stopped by SIGTERM" in out
    assert "Thread" not in err  # no watchdog dump
