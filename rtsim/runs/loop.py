"""The run loop: the single code path of batch runs and replays."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rtsim import messages as m
from rtsim.messages import InputStatus
from rtsim.runs.frame_thread import FrameThread
from rtsim.runs.plan import InputPlan
from rtsim.runs.record import StepRecorder
from rtsim.runs.trace import Trace
from rtsim.runs.trim_state import Trims
from rtsim.runs.verify import Verifier

PROGRESS_EVERY = 50  # steps (0.5 s of flight) between progress calls: no cost per frame


@dataclass
class RunOutcome:
    steps: int
    dt_s: float
    wall_s: float  # the step loop and finishing the file (trim and opening excluded)
    trace: Trace | None
    recording: str | None
    recorder_stats: dict | None
    verifier: Verifier | None

    @property
    def sim_s(self) -> float:
        return self.steps * self.dt_s


def run_plan(
    sim,
    plan: InputPlan,
    trims: Trims,
    *,
    writer=None,
    verifier: Verifier | None = None,
    trace: bool = True,
    reset_sender: str = "replay",
    progress: Callable[[int, int], None] | None = None,
    pilot: Callable[[object], np.ndarray] | None = None,
) -> RunOutcome:
    """Reset to the plan's trim, run every step, record and verify; the single run loop.

    ``writer`` (a ``RunWriter``, or None: nothing written) receives the server's channels;
    ``verifier`` compares each step with a recording; both work on a thread of their own
    (``FrameThread``: a frame's messages are built, written and compared while the next frame
    steps); ``trace`` keeps per-step arrays;
    ``progress(steps_done, steps)`` is called every ``PROGRESS_EVERY`` steps and at the end.
    ``pilot(frame)``, when given, is a closed-loop input source (the pilot model): called before
    every step with the last frame, it returns the step's pilot input, which is written into
    ``plan.pilot_pct`` (and recorded as the applied input, so the run replays like any other).
    """
    model = sim.model
    sim.reset(trims.get(plan.trim_speed_kt))
    tr = Trace(plan.steps, model.nb, model.substeps, sim.dt_s) if trace else None
    refs = [(0, _trim_euler(sim))]
    rec = StepRecorder(writer) if writer is not None else None
    consumers = None
    if rec is not None or verifier is not None:
        consumers = FrameThread(sim, rec, verifier)
    t0 = time.perf_counter()
    try:
        _steps(sim, plan, trims, tr, refs, consumers, reset_sender, progress, pilot)
        if consumers is not None:
            consumers.close()  # every frame written and compared (or the thread's error raised)
    finally:
        if consumers is not None:
            consumers.close(raise_error=False)  # after an error in the loop: stop the thread
    stats = writer.close().as_dict() if writer is not None else None  # the file complete
    wall_s = time.perf_counter() - t0
    return RunOutcome(
        steps=plan.steps,
        dt_s=sim.dt_s,
        wall_s=wall_s,
        trace=tr.finish(refs) if tr is not None else None,
        recording=str(writer.path) if writer is not None else None,
        recorder_stats=stats,
        verifier=verifier,
    )


def _steps(sim, plan, trims, tr, refs, consumers, reset_sender, progress, pilot) -> None:
    """run_plan's step loop (its arguments are run_plan's, made ready)."""
    rec = consumers.rec if consumers is not None else None  # its calls queue in frame order
    pct = np.zeros(4)
    dmc_last = plan.dmc_start
    dt = sim.dt_s
    for k in range(plan.steps):
        speed = plan.resets.get(k)
        if speed is not None:
            if rec is not None:
                consumers.call(rec.reset, sim.tick, sim.tick * dt, speed, reset_sender)
            sim.reset(trims.get(speed))
            refs.append((k, _trim_euler(sim)))
        dmc = bool(plan.dmc_on[k])
        tick = sim.tick
        if dmc != dmc_last and rec is not None:
            consumers.call(rec.dmc, tick, tick * dt, dmc, plan.dmc_source)
        dmc_last = dmc
        if pilot is not None:  # reads the state the last step left, as a person would
            plan.pilot_pct[k] = pilot(sim.frame)
        pct[:] = plan.pilot_pct[k]
        trim = plan.trim_at(k)
        sim.step(pct, dmc, trim)
        if tr is not None:
            tr.add(sim, pct, dmc)
        if consumers is not None:
            applied = _applied(plan, k, tick, tick * dt, pct, dmc, sim) if rec is not None else None
            consumers.frame(k, sim, applied)
        if progress is not None and k % PROGRESS_EVERY == 0:
            progress(k, plan.steps)
    if progress is not None:
        progress(plan.steps, plan.steps)


def _trim_euler(sim) -> np.ndarray:
    return np.array([sim.trim.roll_rad, sim.trim.pitch_rad, 0.0])


def _applied(plan: InputPlan, k: int, tick: int, t_s: float, pct, dmc: bool, sim) -> m.AppliedInput:
    lng, lat, col, ped = pct.tolist()
    beep_lng, beep_lat, release = plan.trim_at(k) or (0, 0, False)
    offset = sim.stick_trim.offset_pct
    return m.AppliedInput(
        tick=tick,
        t_s=t_s,
        lng_pct=lng,
        lat_pct=lat,
        col_pct=col,
        ped_pct=ped,
        dmc_on=dmc,
        status=InputStatus(int(plan.status[k])),
        source_seq=int(plan.source_seq[k]),
        trim_beep_lng=beep_lng,
        trim_beep_lat=beep_lat,
        trim_release=release,
        trim_lng_pct=float(offset[0]),
        trim_lat_pct=float(offset[1]),
    )


def real_time_factor(outcome: RunOutcome) -> float:
    return outcome.sim_s / outcome.wall_s if outcome.wall_s > 0 else float("inf")
