"""The wire messages of one frame, built from its numbers: live (``Frame.messages``) or from a
copy taken at the tick (``FrameSnapshot``), so that another thread can build, encode, publish and
record them while the simulation steps on.

One builder serves both: a snapshot's messages are the frame's messages bit for bit, because
``build`` reads the same numbers through the same arithmetic (``rtsim/sim.py`` orders the frame;
this module only turns its outputs into messages).
"""

from __future__ import annotations

from collections.abc import Collection

import numpy as np

from rtsim import messages as msg
from rtsim.control.compiled import CompiledController, CompiledInternals
from rtsim.physics import layout as L
from rtsim.physics.flight_model import StateView, dcm_body_to_ned
from rtsim.sim import N_TO_LB, NM_TO_LBFT, load_estimate_message
from rtsim.trim import KT

# the Frame attributes a message reads; arrays are copied by a snapshot, scalars taken
_FRAME_ARRAYS = (
    "euler_rad",
    "accel_body_mps2",
    "pitch_link_n",
    "azimuth_rad",
    "blade_pitch_rad",
    "sub_pitch_link_n",
    "sub_azimuth_rad",
    "sub_loads",
)
_FRAME_SCALARS = ("tick", "t_s", "nz_g", "airspeed_mps", "power_w")
_FRAME_FIELDS = _FRAME_ARRAYS + _FRAME_SCALARS
DEG = 180.0 / np.pi  # degrees per radian, the factor of np.degrees


class FrameNumbers:
    """The numbers a frame's messages are made of: the Frame's outputs (SI), the state vector's
    named views, the flight model's output vector, the controller's message fields and the
    revolution just completed (or None), with the model constants they need."""

    __slots__ = (
        *_FRAME_FIELDS,
        "state",
        "out",
        "control",
        "done",
        "nb",
        "ns",
        "dt_frame_s",
        "dt_sub_s",
        "shaft_station_m",
        "scissors_arm_m",
    )


def _constants(numbers: FrameNumbers, model) -> None:
    numbers.nb, numbers.ns = model.nb, model.substeps
    numbers.dt_frame_s, numbers.dt_sub_s = model.dt_frame_s, model.dt_sub_s
    numbers.shaft_station_m = model.param("shaft_station")
    numbers.scissors_arm_m = model.param("scissors_arm")


def live_numbers(frame) -> FrameNumbers:
    """A frame's numbers as references to its buffers (valid until the next step)."""
    n = FrameNumbers()
    f, sim = frame, frame.sim
    for name in _FRAME_FIELDS:
        setattr(n, name, getattr(f, name))
    n.state = f.state
    n.out = sim.fm.out
    n.control = sim.controller.internal.message_fields()
    n.done = sim.estimator.done if sim.estimator is not None else None
    _constants(n, sim.model)
    return n


_NO_CONTROL: dict = {}  # a released snapshot's fields (made at import: frozen with the rest)


class FrameSnapshot(FrameNumbers):
    """Preallocated copies of a frame's numbers (a slot of the server's ring): ``capture``
    copies them at the tick (a few array copies, nothing allocated), ``messages`` builds the
    frame's messages from the copy, on any thread.

    With the compiled controller the copy holds its state and flag arrays, and the
    ``/control/internal`` fields are built from them by ``messages`` (on the publisher thread):
    the same ``message_fields`` over the same numbers. With a Python controller (the reference,
    in tests) ``capture`` takes its fields as they are."""

    __slots__ = ("_x", "_buffer", "_ctl_s", "_ctl_f", "_internals")

    def __init__(self, sim) -> None:
        frame = sim.frame
        self._buffer = None
        whole = getattr(frame, "buffer", None)  # the compiled frame's one buffer of outputs
        if isinstance(whole, np.ndarray) and all(
            _view_of(getattr(frame, name), whole) is not None for name in _FRAME_ARRAYS
        ):
            self._buffer = np.empty_like(whole)  # one copy per capture, the same layout
            for name in _FRAME_ARRAYS:
                setattr(self, name, _same_view(getattr(frame, name), whole, self._buffer))
        else:
            for name in _FRAME_ARRAYS:
                setattr(self, name, np.empty_like(getattr(frame, name)))
        for name in _FRAME_SCALARS:
            setattr(self, name, getattr(frame, name))
        self._x = np.empty_like(sim.fm.x)
        self.state = StateView(self._x, sim.model.nb)
        self.out = np.empty_like(sim.fm.out)
        self.control = _NO_CONTROL
        self.done = None
        self._ctl_s = self._ctl_f = self._internals = None
        ctl = sim.controller
        if isinstance(ctl, CompiledController):
            self._ctl_s, self._ctl_f = np.empty_like(ctl.S), np.empty_like(ctl.F)
            self._internals = CompiledInternals(ctl.mode, self._ctl_s, self._ctl_f)
        _constants(self, sim.model)

    def capture(self, sim) -> None:
        """Copy the numbers of the frame just stepped (the loop thread, between steps)."""
        f, copy = sim.frame, np.copyto
        if self._buffer is not None:
            copy(self._buffer, f.buffer)
        else:
            for name in _FRAME_ARRAYS:
                copy(getattr(self, name), getattr(f, name))
        self.tick, self.t_s, self.nz_g = f.tick, f.t_s, f.nz_g
        self.airspeed_mps, self.power_w = f.airspeed_mps, f.power_w
        fm = sim.fm
        copy(self._x, fm.x)
        copy(self.out, fm.out)
        if self._internals is not None:  # the fields are built from the copy, in messages()
            ctl = sim.controller
            copy(self._ctl_s, ctl.S)
            copy(self._ctl_f, ctl.F)
        else:
            self.control = sim.controller.internal.message_fields()  # fresh lists, not views
        estimator = sim.estimator
        self.done = estimator.done if estimator is not None else None  # a new object each rev

    def messages(self, topics: Collection[str] | None = None) -> dict[str, msg.Message]:
        """The snapshot's messages (those in ``topics`` only, None: all), as ``build``."""
        if self._internals is not None and (topics is None or "/control/internal" in topics):
            self.control = self._internals.message_fields()
        return build(self, topics)

    def release(self) -> None:
        """Drop the objects the capture or ``messages`` made (the controller's fields, the
        revolution): a ring of snapshots holding them would leave thousands of containers for
        every collection of the loop's garbage collector to walk (measured: 2-3 ms instead of
        0.4 ms)."""
        self.control = _NO_CONTROL
        self.done = None


def _view_of(a: np.ndarray, whole: np.ndarray) -> int | None:
    """The byte offset of array ``a`` inside the 1-D float64 buffer ``whole``, None if it is
    not a view of it."""
    if a.base is None or not np.shares_memory(a, whole) or a.dtype != whole.dtype:
        return None
    offset = a.__array_interface__["data"][0] - whole.__array_interface__["data"][0]
    return offset if 0 <= offset < whole.nbytes else None


def _same_view(a: np.ndarray, whole: np.ndarray, other: np.ndarray) -> np.ndarray:
    """The view of ``other`` that ``a`` is of ``whole`` (same offset, shape and strides)."""
    return np.ndarray(a.shape, a.dtype, buffer=other, offset=_view_of(a, whole), strides=a.strides)


def build(n: FrameNumbers, topics: Collection[str] | None = None) -> dict[str, msg.Message]:
    """The wire messages of a frame, by MCAP topic (those in ``topics`` only, None: all);
    ``/loads/estimate`` only on the tick that completed a rotor revolution (and only with a
    loads model)."""
    out = {}
    for topic, make in _BUILDERS.items():
        if topics is None or topic in topics:
            out[topic] = make(n)
    if n.done is not None and (topics is None or TOPIC_ESTIMATE in topics):
        out[TOPIC_ESTIMATE] = load_estimate_message(n.done)  # once per revolution
    return out


def vehicle_state(n: FrameNumbers) -> msg.VehicleState:
    v, out = n.state, n.out
    dcm = dcm_body_to_ned(v.quat_wxyz)
    vel_ned = dcm @ v.vel_body_mps
    return msg.VehicleState(
        tick=n.tick,
        t_s=n.t_s,
        position_ned_m=v.pos_ned_m.tolist(),
        velocity_body_mps=v.vel_body_mps.tolist(),
        velocity_ned_mps=vel_ned.tolist(),
        quaternion_wxyz=v.quat_wxyz.tolist(),
        euler_rad=n.euler_rad.tolist(),
        omega_body_radps=v.omega_body_radps.tolist(),
        accel_body_mps2=n.accel_body_mps2.tolist(),
        airspeed_mps=n.airspeed_mps,
        airspeed_kt=n.airspeed_mps / KT,
        alpha_rad=float(out[L.O_ALPHA]),
        beta_rad=float(out[L.O_BETA]),
        nz_g=n.nz_g,
        altitude_m=float(-v.pos_ned_m[2]),
        rotor_power_w=n.power_w,
    )


def rotor_blades(n: FrameNumbers) -> msg.RotorBlades:
    v = n.state
    return msg.RotorBlades(
        tick=n.tick,
        t_s=n.t_s,
        azimuth_rad=n.azimuth_rad.tolist(),
        flap_rad=v.flap_rad.tolist(),
        lag_rad=v.lag_rad.tolist(),
        pitch_rad=n.blade_pitch_rad.tolist(),
        torsion_rad=v.torsion_rad.tolist(),
    )


def pitch_link_loads(n: FrameNumbers) -> msg.PitchLinkLoads:
    """The pitch links' loads (lists scaled element by element: the same products as numpy's,
    see ``component_loads``)."""
    nb, ns, t = n.nb, n.ns, n.t_s
    force_n = n.pitch_link_n.tolist()
    return msg.PitchLinkLoads(
        tick=n.tick,
        t_s=t,
        force_lb=[f * N_TO_LB for f in force_n],
        force_n=force_n,
        azimuth_deg=[psi * DEG for psi in n.azimuth_rad.tolist()],
        substeps=ns,
        sub_t_s=[t - n.dt_frame_s + (k + 1) * n.dt_sub_s for k in range(ns)],
        sub_force_lb=[f * N_TO_LB for f in n.sub_pitch_link_n.reshape(nb * ns).tolist()],
        sub_azimuth_deg=[psi * DEG for psi in n.sub_azimuth_rad.reshape(nb * ns).tolist()],
    )


def control_internal(n: FrameNumbers) -> msg.ControlInternal:
    return msg.ControlInternal(tick=n.tick, t_s=n.t_s, **n.control)


def component_loads(n: FrameNumbers) -> msg.ComponentLoads:
    """The substeps' shaft-bending and scissors loads as a wire message (SI, and lb at the
    edge for the two headline loads), sampled at the substeps' starts.

    Built from one list of the loads' rows (a list per array costs more than the arithmetic);
    a float times a constant is the same IEEE product in Python as in numpy, and ``DEG`` is
    the factor ``np.degrees`` multiplies by (180 / pi, both rounded once), so the numbers are
    the array forms' bit for bit."""
    rows, ns = n.sub_loads.tolist(), n.ns
    t0 = n.t_s - n.dt_frame_s
    hub = rows[L.C_HUB_FX : L.C_HUB_FX + 3], rows[L.C_HUB_MX : L.C_HUB_MX + 3]
    bend, scissors = rows[L.C_BEND], rows[L.C_SCISSORS]
    return msg.ComponentLoads(
        tick=n.tick,
        t_s=n.t_s,
        substeps=ns,
        shaft_station_m=n.shaft_station_m,
        scissors_arm_m=n.scissors_arm_m,
        sub_t_s=[t0 + k * n.dt_sub_s for k in range(ns)],
        sub_blade0_azimuth_deg=[psi * DEG for psi in rows[L.C_PSI0]],
        sub_hub_force_shaft_n=_interleave(hub[0], ns),  # x, y, z per substep
        sub_hub_moment_shaft_nm=_interleave(hub[1], ns),
        sub_shaft_bending_x_nm=rows[L.C_BEND_X],
        sub_shaft_bending_y_nm=rows[L.C_BEND_Y],
        sub_shaft_bending_nm=bend,
        sub_shaft_bending_lbft=[m * NM_TO_LBFT for m in bend],
        sub_shaft_bending_rotating_nm=rows[L.C_BEND_ROT],
        sub_swashplate_torque_nm=rows[L.C_SWASH_Q],
        sub_scissors_n=scissors,
        sub_scissors_lb=[f * N_TO_LB for f in scissors],
    )


def _interleave(xyz: list[list[float]], ns: int) -> list[float]:
    """Rows x, y, z of ns samples as one list x0 y0 z0 x1 y1 z1 ..."""
    x, y, z = xyz
    return [v for k in range(ns) for v in (x[k], y[k], z[k])]


TOPIC_ESTIMATE = "/loads/estimate"
# the per-tick messages in the order a frame has always listed them (the recorder writes them so)
_BUILDERS = {
    "/vehicle/state": vehicle_state,
    "/rotor/blades": rotor_blades,
    "/loads/pitch_link": pitch_link_loads,
    "/loads/components": component_loads,
    "/control/internal": control_internal,
}
