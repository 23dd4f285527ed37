"""What both bridges share: the Zenoh subscription to a simulator, run tracking, clean shutdown.

A bridge keeps no connection state: Zenoh in peer mode reconnects to a restarted server by itself
(the connect endpoint is retried), and a subscription on a key expression survives reconnects.
A restarted server starts again at tick 0, which ``RunTracker`` sees as a new run.
"""

from __future__ import annotations

import contextlib
import faulthandler
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import msgspec
import zenoh

from rtsim import messages as m
from rtsim.zenoh_setup import ServerWatch, session_config

DEFAULT_CONNECT = "tcp/127.0.0.1:7447"

# Zenoh leaf -> wire type, for every topic a bridge may listen to
TOPIC_TYPES: dict[str, type[m.Message]] = {
    m.KEY_STATE: m.VehicleState,
    m.KEY_BLADES: m.RotorBlades,
    m.KEY_PITCH_LINK: m.PitchLinkLoads,
    m.KEY_COMPONENTS: m.ComponentLoads,
    m.KEY_CONTROL: m.ControlInternal,
    m.KEY_APPLIED: m.AppliedInput,
    m.KEY_STATUS: m.ServerStatus,
    m.KEY_LIMIT_CUE: m.LimitCue,
}


def zenoh_config(
    connect: list[str] | None, listen: list[str] | None = None, file: str | None = None
) -> zenoh.Config:
    """Peer-mode config with multicast scouting off and explicit endpoints only, or a Zenoh
    config ``file`` (its endpoints replaced by those given; None: the file's). Raises
    ZenohConfigError (a ValueError) naming the file or endpoint.

    Without a file, reconnect attempts start after 0.2 s and back off to 1 s, so a restarted
    server is picked up within about a second.
    """
    return session_config(listen, connect, file, retry=True)


def connect_endpoints(given: list[str] | None, file: str | None) -> list[str] | None:
    """``--zenoh-connect`` as given; by default the local server, or with a file the file's."""
    if given is not None:
        return [e for e in given if e.strip()]
    return None if file else [DEFAULT_CONNECT]


@contextlib.contextmanager
def sim_session(connect: list[str] | None, file: str | None, sim_id: str, name: str):
    """The bridge's Zenoh session, logging whenever the server comes up or goes down (its
    liveliness token rtsim/<sim-id>/server/alive)."""

    def on_change(up: bool) -> None:
        log(f"{name}: server rtsim/{sim_id} is {'up' if up else 'down'}")

    with zenoh.open(zenoh_config(connect, None, file)) as session:
        watch = ServerWatch(session, sim_id, on_change)
        try:
            yield session
        finally:
            watch.close()


@dataclass
class Counters:
    """Per-topic received / rejected counts; the first rejection reasons are kept for reports."""

    received: dict[str, int] = field(default_factory=dict)
    rejected: dict[str, int] = field(default_factory=dict)
    reasons: list[str] = field(default_factory=list)

    def reject(self, leaf: str, reason: str) -> None:
        self.rejected[leaf] = self.rejected.get(leaf, 0) + 1
        if len(self.reasons) < 20:
            self.reasons.append(f"{leaf}: {reason}")

    def accept(self, leaf: str) -> None:
        self.received[leaf] = self.received.get(leaf, 0) + 1


def split_key(key: str) -> tuple[str, str] | None:
    """('sim_id', 'leaf') of ``rtsim/<sim_id>/<leaf>``, or None for any other key."""
    parts = key.split("/", 2)
    if len(parts) != 3 or parts[0] != "rtsim":
        return None
    return parts[1], parts[2]


class SimSubscription:
    """Subscribes to some leaves of ``rtsim/<sim_id>/...``, decodes and validates every sample.

    ``on_message(sim_id, leaf, msg)`` runs on Zenoh's threads, so it must not block. Malformed or
    out-of-range samples are counted in ``counters`` and dropped; a sample never raises out of the
    callback. ``sim_id`` may be ``*`` to follow whatever simulator publishes.
    """

    def __init__(
        self,
        session: zenoh.Session,
        sim_id: str,
        leaves: list[str],
        on_message: Callable[[str, str, m.Message], None],
    ) -> None:
        self.counters = Counters()
        self._on_message = on_message
        self._lock = threading.Lock()
        self._subscribers = [
            session.declare_subscriber(m.key(sim_id, leaf), self._handle) for leaf in leaves
        ]

    def _handle(self, sample: zenoh.Sample) -> None:
        parsed = split_key(str(sample.key_expr))
        if parsed is None or parsed[1] not in TOPIC_TYPES:
            return
        sim_id, leaf = parsed
        try:
            msg = m.decode(sample.payload.to_bytes(), TOPIC_TYPES[leaf])
        except (msgspec.DecodeError, msgspec.ValidationError) as exc:
            with self._lock:
                self.counters.reject(leaf, str(exc)[:200])
            return
        with self._lock:
            self.counters.accept(leaf)
        try:
            self._on_message(sim_id, leaf, msg)
        except Exception as exc:  # a consumer bug must not kill Zenoh's callback thread
            with self._lock:
                self.counters.reject(leaf, f"consumer error: {exc!r}"[:200])

    def snapshot(self) -> Counters:
        with self._lock:
            return Counters(dict(self.counters.received), dict(self.counters.rejected))

    def undeclare(self) -> None:
        for sub in self._subscribers:
            sub.undeclare()


class RunTracker:
    """Detects a new run: another simulator id, or a tick that goes backwards."""

    def __init__(self) -> None:
        self.sim_id: str | None = None
        self.last_tick = -1
        self.runs = 0

    def is_new_run(self, sim_id: str, tick: int) -> bool:
        """Feed the (sim_id, tick) of every VehicleState; True on the first one of each run."""
        new = self.sim_id != sim_id or tick < self.last_tick
        if new:
            self.runs += 1
            self.sim_id = sim_id
        self.last_tick = tick
        return new


# a bridge's clean shutdown (its flushes are bounded at 5 + 2 s) ends well within this; one that
# does not (a native call that never returns) is ended by StopFlag's watchdog
SHUTDOWN_GRACE_S = 15.0


class StopFlag:
    """Set by SIGINT or SIGTERM; the bridges' loops poll it and exit cleanly.

    The first signal also arms a watchdog: if the process is still alive ``grace_s`` later, every
    thread's Python stack goes to stderr and the process exits with status 1. It is faulthandler's
    (``dump_traceback_later``): its own C thread, which needs no interpreter lock, so a shutdown
    hung in native code holding the lock (a Zenoh undeclare waiting for a callback, a sink
    flush) still ends, and says where it hung. A CI run once saw ``rtsim-bridge rerun`` not exit
    20 s after SIGINT, without a trace (not reproduced since)."""

    def __init__(self, grace_s: float = SHUTDOWN_GRACE_S) -> None:
        self.event = threading.Event()
        self.signal_name = ""
        self.grace_s = grace_s

    def install(self) -> StopFlag:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handler)
        return self

    def _handler(self, signum: int, _frame: object) -> None:
        if not self.event.is_set():
            faulthandler.dump_traceback_later(self.grace_s, exit=True)
        self.signal_name = signal.Signals(signum).name
        self.event.set()

    @property
    def stopped(self) -> bool:
        return self.event.is_set()

    def wait(self, seconds: float) -> bool:
        return self.event.wait(max(0.0, seconds))


class Pacer:
    """Absolute-deadline pacing at a fixed rate; re-anchors after a stall instead of bursting."""

    def __init__(self, rate_hz: float) -> None:
        if not (0.1 <= rate_hz <= 1000.0):
            raise ValueError(f"rate must be 0.1..1000 Hz, got {rate_hz}")
        self.period_s = 1.0 / rate_hz
        self._next = time.monotonic()
        self.resyncs = 0

    def wait(self, stop: StopFlag) -> bool:
        """Sleep until the next deadline; False if stopped while waiting."""
        self._next += self.period_s
        delay = self._next - time.monotonic()
        if delay < -self.period_s:  # more than a frame late: start again from now
            self._next = time.monotonic()
            self.resyncs += 1
            delay = 0.0
        return not stop.wait(delay)


def log(text: str) -> None:
    """One status line on stderr, prefixed with the wall time."""
    print(f"[{time.strftime('%H:%M:%S')}] {text}", file=sys.stderr, flush=True)
