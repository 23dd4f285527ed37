"""Test helper: run a small Python program until it is ready, signal it, and collect how it ended
(shared by the bridges' and the pilot node's shutdown-watchdog tests).

    from signal_util import run_until_signal

    rc, out, err, took_s = run_until_signal(PROGRAM, env, signal.SIGINT)

The program prints ``ready`` (flushed) once its handlers are installed; ``took_s`` is the time
from the signal to the exit. A program still running 30 s after the signal is killed and fails
the test with its stderr.
"""

from __future__ import annotations

import subprocess
import sys
import time

EXIT_TIMEOUT_S = 30.0


def run_until_signal(program: str, env: dict[str, str], sig: int) -> tuple[int, str, str, float]:
    proc = subprocess.Popen(
        [sys.executable, "-c", program],
        env={**env, "PYTHONUNBUFFERED": "1"},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout.readline().strip() == "ready"
    t0 = time.monotonic()
    proc.send_signal(sig)
    try:
        out, err = proc.communicate(timeout=EXIT_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        raise AssertionError(
            f"still running {EXIT_TIMEOUT_S:g} s after {sig!r}: {err[-2000:]}"
        ) from None
    return proc.returncode, out, err, time.monotonic() - t0
