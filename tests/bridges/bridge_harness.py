"""Real processes for the bridge tests: the simulator (stand-in), the bridges, a Zenoh listener in
the test process, a UDP receiver, and an independent reader of X-Plane packets.

The bridges are fed by a real ``rtsim serve``; ``RTSIM_BRIDGE_TESTS_SERVER=standin`` swaps in the
light ``state_source.py``. ``server_cmd`` passes ``rtsim serve``'s flags: ``--aircraft utility``
(or another) ``--trim-speed 120 --duration D --zenoh-listen tcp/127.0.0.1:PORT``. Every process
runs in the folder of its log (the test's tmp_path), so the server's recordings land there, not
in the checkout.
"""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import zenoh

from rtsim import messages as m

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
STAND_IN_SERVER = [sys.executable, str(HERE / "state_source.py")]
REAL_SERVER = [sys.executable, "-m", "rtsim.cli", "serve", "--no-rt"]
# the real server feeds the bridges; RTSIM_BRIDGE_TESTS_SERVER=standin uses the light stand-in
SERVER_PROGRAM = (
    STAND_IN_SERVER if os.environ.get("RTSIM_BRIDGE_TESTS_SERVER") == "standin" else REAL_SERVER
)
BRIDGE_PROGRAM = [sys.executable, "-m", "bridges.cli"]


def rerun_binary() -> str:
    """The rerun CLI binary itself (signals to the Python wrapper on PATH would not reach it)."""
    from bridges.rerun_viewer import rerun_executable

    return rerun_executable()


# Run a program with default SIGINT/SIGTERM, no blocked signals and nice 0, whatever the test
# process has come to (an ignored signal and a nice value are inherited through fork and exec; the
# rerun CLI's "--save" relies on the default SIGINT to stop, and a pytest worker may carry state
# from earlier tests). The program replaces the trampoline (same pid), so signals reach it.
_CLEAN_EXEC = (
    "import os, signal, sys\n"
    "for s in (signal.SIGINT, signal.SIGTERM):\n"
    "    signal.signal(s, signal.SIG_DFL)\n"
    "signal.pthread_sigmask(signal.SIG_SETMASK, [])\n"
    "try:\n"
    "    os.setpriority(os.PRIO_PROCESS, 0, 0)\n"
    "except OSError:\n"
    "    pass\n"
    "os.execv(sys.argv[1], sys.argv[1:])\n"
)


def clean_exec(cmd: list[str]) -> list[str]:
    """``cmd`` started through the trampoline above (for programs that are not rtsim's own)."""
    return [sys.executable, "-c", _CLEAN_EXEC, *cmd]


def _signal_state(pid: int) -> str:
    """The kernel's view of a process's signals and nice value, for a failure message."""
    try:
        status = Path(f"/proc/{pid}/status").read_text().splitlines()
        nice = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[16]
    except (OSError, IndexError):
        return "(no /proc entry)"
    sigs = [line.replace("\t", " ") for line in status if line.startswith(("SigBlk", "SigIgn"))]
    return f"{', '.join(sigs)}, nice {nice}"


def server_cmd(zenoh_port: int, duration_s: float, aircraft: str = "utility") -> list[str]:
    return SERVER_PROGRAM + [
        "--aircraft", aircraft,
        "--trim-speed", "120",
        "--duration", f"{duration_s:g}",
        "--zenoh-listen", f"tcp/127.0.0.1:{zenoh_port}",
    ]  # fmt: skip


def free_tcp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def subprocess_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env["PYTHONUNBUFFERED"] = "1"
    env["PYTHONFAULTHANDLER"] = "1"  # a hung child's stacks on SIGABRT (Proc.stop)
    return env


@dataclass
class Proc:
    """A child process whose stdout and stderr go to files (no pipe can fill up)."""

    popen: subprocess.Popen
    log_path: Path

    def output(self) -> str:
        return self.log_path.read_text(errors="replace")

    def alive(self) -> bool:
        return self.popen.poll() is None

    def stop(self, sig: int = signal.SIGINT, timeout_s: float = 20.0) -> int:
        """Signal, wait, and return the exit code; kill and raise if it does not exit."""
        if self.alive():
            self.popen.send_signal(sig)
        try:
            return self.popen.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired as exc:
            state = _signal_state(self.popen.pid)
            stacks = self._stacks()
            raise AssertionError(
                f"{self.popen.args} did not exit {timeout_s} s after {sig} ({state}); "
                f"its threads then:\n{stacks}"
            ) from exc

    def _stacks(self) -> str:
        """Every thread's Python stack of a hung child, then the child killed: SIGABRT makes
        the fault handler (PYTHONFAULTHANDLER, subprocess_env) write them to its log."""
        size = self.log_path.stat().st_size
        self.popen.send_signal(signal.SIGABRT)
        try:
            self.popen.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait()
        with open(self.log_path, "rb") as f:
            f.seek(size)
            return f.read().decode(errors="replace")[-6000:]


def start(cmd: list[str], log_path: Path) -> Proc:
    out = open(log_path, "wb")  # noqa: SIM115 - closed when the process is reaped by the OS
    popen = subprocess.Popen(
        cmd, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT, cwd=log_path.parent,
        env=subprocess_env(),
    )  # fmt: skip
    out.close()
    return Proc(popen, log_path)


def wait_for(predicate: Callable[[], bool], timeout_s: float, step_s: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step_s)
    return predicate()


def zenoh_client_config(port: int) -> zenoh.Config:
    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    config.insert_json5(
        "connect/retry", "{period_init_ms: 100, period_max_ms: 500, period_increase_factor: 2}"
    )
    return config


@dataclass
class StateLog:
    """Vehicle states seen on Zenoh by the test itself, split into runs at a tick reset."""

    runs: list[dict[int, m.VehicleState]] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def add(self, state: m.VehicleState) -> None:
        with self.lock:
            if not self.runs or state.tick < max(self.runs[-1], default=-1):
                self.runs.append({})
            self.runs[-1][state.tick] = state

    def count(self) -> int:
        with self.lock:
            return sum(len(r) for r in self.runs)


class StateListener:
    """The test's own Zenoh session on the simulator: records every VehicleState (split into
    runs) and, for ``extra`` leaves, every message (``messages[leaf]``)."""

    def __init__(self, zenoh_port: int, extra: tuple[str, ...] = ()) -> None:
        self.log = StateLog()
        self.messages: dict[str, list[m.Message]] = {leaf: [] for leaf in extra}
        self._lock = threading.Lock()
        self._session = zenoh.open(zenoh_client_config(zenoh_port))
        self._subs = [self._session.declare_subscriber(m.key("*", m.KEY_STATE), self._on_state)]
        self._subs += [
            self._session.declare_subscriber(m.key("*", leaf), self._on_other) for leaf in extra
        ]

    def _on_state(self, sample: zenoh.Sample) -> None:
        self.log.add(m.decode(sample.payload.to_bytes(), m.VehicleState))

    def _on_other(self, sample: zenoh.Sample) -> None:
        leaf = str(sample.key_expr).split("/", 2)[2]
        msg = m.decode(sample.payload.to_bytes(), TYPES[leaf])
        with self._lock:
            self.messages[leaf].append(msg)

    def close(self) -> None:
        for sub in self._subs:
            sub.undeclare()
        self._session.close()


TYPES = {
    m.KEY_BLADES: m.RotorBlades,
    m.KEY_PITCH_LINK: m.PitchLinkLoads,
    m.KEY_CONTROL: m.ControlInternal,
}


class UdpReceiver:
    """A real UDP socket on loopback that records every datagram with its arrival time."""

    def __init__(self, port: int = 0) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", port))
        self.sock.settimeout(0.1)
        self.port = self.sock.getsockname()[1]
        self.packets: list[tuple[float, bytes]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                data = self.sock.recv(4096)
            except TimeoutError:
                continue
            except OSError:
                return
            self.packets.append((time.monotonic(), data))

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.sock.close()


# ---- independent decoding of the X-Plane packets (layout from the issue, not the bridge) ------


@dataclass(frozen=True)
class Vehx:
    index: int
    lat_deg: float
    lon_deg: float
    elev_m: float
    heading_deg: float
    pitch_deg: float
    roll_deg: float


def decode_vehx(data: bytes) -> Vehx:
    """45 bytes: b'VEHX', 0, int32 index, 3 x float64 lat/lon/elev, 3 x float32 psi/theta/phi."""
    assert len(data) == 45, len(data)
    assert data[:5] == b"VEHX\x00"
    (index,) = struct.unpack_from("<i", data, 5)
    lat, lon, elev = struct.unpack_from("<3d", data, 9)
    psi, theta, phi = struct.unpack_from("<3f", data, 33)
    return Vehx(index, lat, lon, elev, psi, theta, phi)


def decode_dref(data: bytes) -> tuple[float, str]:
    """509 bytes: b'DREF', 0, float32 value, 500-byte zero-padded path."""
    assert len(data) == 509, len(data)
    assert data[:5] == b"DREF\x00"
    (value,) = struct.unpack_from("<f", data, 5)
    raw_path = data[9:509]
    path = raw_path.split(b"\x00", 1)[0]
    assert raw_path[len(path) :] == b"\x00" * (500 - len(path)), "path not zero-padded"
    return value, path.decode("ascii")


# ---- an independent small-offset geodetic placement for matching packets to states ---------

_A = 6378137.0
_E2 = 6.69437999014e-3  # WGS-84 first eccentricity squared (NIMA TR8350.2 table 3.1)


def flat_earth_geodetic(
    origin: tuple[float, float, float], ned_m: list[float]
) -> tuple[float, float, float]:
    """Latitude, longitude (deg) and height (m) of a NED offset near the origin, from the
    meridian and prime-vertical radii of curvature at the origin (within 3 mm of the exact
    WGS-84 placement at 2 km; well
    below 1 mm within the few hundred metres the tests fly).

    References: Farrell & Barth (1999) eq. 2.7-2.8 (M, N); the rise of the tangent plane above
    the ellipsoid, (n^2/M + e^2/N)/2.
    """
    lat0 = math.radians(origin[0])
    s2 = math.sin(lat0) ** 2
    n_radius = _A / math.sqrt(1 - _E2 * s2)
    m_radius = _A * (1 - _E2) / (1 - _E2 * s2) ** 1.5
    n, e, d = ned_m
    h = origin[2] - d
    # moving east along the tangent plane leaves the parallel towards the equator
    dlat = n / (m_radius + h) - e * e * math.tan(lat0) / (2 * m_radius * n_radius)
    # the point's distance from the polar axis shrinks by n sin(lat0) as it moves north
    dlon = math.atan2(e, (n_radius + h) * math.cos(lat0) - n * math.sin(lat0))
    drop = 0.5 * (n * n / m_radius + e * e / n_radius)  # tangent plane above the ellipsoid
    return origin[0] + math.degrees(dlat), origin[1] + math.degrees(dlon), h + drop


def metres_between(origin_lat_deg: float, a: tuple[float, float], b: tuple[float, float]) -> float:
    lat0 = math.radians(origin_lat_deg)
    dn = math.radians(a[0] - b[0]) * _A
    de = math.radians(a[1] - b[1]) * _A * math.cos(lat0)
    return math.hypot(dn, de)
