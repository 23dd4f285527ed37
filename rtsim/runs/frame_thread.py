"""The run loop's second thread: the stepped frames' messages built, recorded and verified
beside the stepping.

The compiled frame step runs without the interpreter lock (rtsim/frame_kernel.py, numba
``nogil``), so while the run loop steps frame k + 1 on one core, this thread builds frame k's
messages, hands them to the recorder and compares them with the recording on the other. The
loop copies each frame into a free snapshot (``rtsim.frame_messages.FrameSnapshot``, whose
messages are the live frame's bit for bit) of a ring of ``RING`` and queues it; when the thread
lags, the loop waits for a free snapshot, so memory stays bounded and nothing is dropped. The
recorder's other records (DMC switches, resets) go through the same queue, so the file's order
is the loop's.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable

from rtsim import messages as m

# snapshots in flight: enough to ride out a slow tick of either side (a collection, a chunk to
# decompress or compress), few enough to stay in cache
RING = 8


class FrameThread:
    """Consumers of the stepped frames on a thread of their own: ``rec`` (a ``StepRecorder``)
    and ``verifier`` (a ``Verifier``), either may be None.

    ``frame(step, sim, applied)`` queues the frame ``sim`` just stepped, with its applied input
    (for the recorder); ``call(fn, *args)`` queues any other recorder call in order; ``close``
    waits for everything queued and raises what the thread raised (the exception itself: a
    failing recorder or a recording that can no longer be read fails the run as it did on the
    loop's thread)."""

    def __init__(self, sim, rec=None, verifier=None, ring: int = RING):
        from rtsim.frame_messages import FrameSnapshot

        self.rec, self.verifier = rec, verifier
        # the recorder writes every message; a verifier alone needs only the ones it compares
        self._topics = None if rec is not None or verifier is None else verifier.topics
        self._free: queue.SimpleQueue = queue.SimpleQueue()
        self._work: queue.SimpleQueue = queue.SimpleQueue()
        for _ in range(ring):
            self._free.put(FrameSnapshot(sim))
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="rtsim-frames", daemon=True)
        self._thread.start()

    def frame(self, step: int, sim, applied: m.AppliedInput | None) -> None:
        """Queue the frame ``sim`` just stepped (step ``step`` of the run)."""
        snapshot = self._free.get()
        snapshot.capture(sim)
        self._work.put((step, snapshot, applied))

    def call(self, fn: Callable, *args) -> None:
        """Queue ``fn(*args)`` after the frames queued so far (a recorder's event record)."""
        self._work.put((-1, fn, args))

    def close(self, raise_error: bool = True) -> None:
        """Wait until every queued item is done; re-raise the thread's error (unless
        ``raise_error`` is False: closing after another error)."""
        if self._thread.is_alive():
            self._work.put(None)
            self._thread.join()
        if raise_error and self._error is not None:
            raise self._error

    def _run(self) -> None:
        while (item := self._work.get()) is not None:
            step, what, extra = item
            try:
                if self._error is None:
                    self._handle(step, what, extra)
            except BaseException as exc:  # reported by close(), on the run loop's thread
                self._error = exc
            finally:
                if step >= 0:
                    what.release()
                    self._free.put(what)

    def _handle(self, step: int, what, extra) -> None:
        if step < 0:
            what(*extra)
            return
        messages = what.messages(self._topics)
        if self.rec is not None:
            self.rec.step(extra, messages)
        verifier = self.verifier
        if verifier is not None and verifier.first is None:
            verifier.check(step, messages)
