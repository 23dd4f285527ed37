"""Benchmark: what idling between frames costs the next frame's step.

    python tests/server/bench_idle_step.py [--frames 400] [--rounds 3] [--gap-ms 9]

Steps the utility (rigid blades, DI controller, 120 kt) on one thread, three ways, in
interleaved rounds: back to back; after sleeping ``--gap-ms`` between frames (as the real-time
loop does for most of its 10 ms period); after busy-waiting the same time on the clock. Prints the
step's p50 and p99 (us) of each way per round; nothing is asserted: this is a measurement.

Why: ``rtsim serve`` on a virtual machine measured ``Simulation.step`` p50 at 200-320 us where a
batch run takes 55 us on the same cores; a step after a sleep runs cold (caches, branch
predictors, a host core that served another guest meanwhile). The pacer's warm-up
(rtsim/realtime.py) was measured against it; see the README's speed table.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _steps(sim, pct, frames: int, gap_s: float, wait: str) -> np.ndarray:
    clock = time.perf_counter
    out = np.empty(frames)
    for k in range(frames):
        if wait == "sleep":
            time.sleep(gap_s)
        elif wait == "spin":
            end = clock() + gap_s
            while clock() < end:
                pass
        t0 = time.perf_counter_ns()
        sim.step(pct)
        out[k] = (time.perf_counter_ns() - t0) / 1e3
    return out[frames // 10 :]  # the first frames of a way settle into it


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=400)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--gap-ms", type=float, default=9.0)
    args = parser.parse_args(argv)
    from rtsim.sim import Simulation

    sim = Simulation("utility")
    sim.reset(120.0)
    pct = np.zeros(4)
    _steps(sim, pct, 50, 0.0, "none")  # compiled code loaded, caches filled
    for r in range(args.rounds):
        for wait in ("none", "sleep", "spin"):
            t = _steps(sim, pct, args.frames, args.gap_ms / 1e3, wait)
            p50, p99 = np.percentile(t, [50, 99])
            label = "back to back" if wait == "none" else f"after {wait} {args.gap_ms:g} ms"
            print(f"round {r + 1}: {label:<18} step p50 {p50:6.0f} us  p99 {p99:6.0f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
