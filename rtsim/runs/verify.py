"""Bit-for-bit comparison of a replay with its recording, tick by tick."""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass

import msgspec

from rtsim import messages as m
from rtsim.runs.conventions import SPARSE_TOPICS, TOPIC_STATE, VERIFY_TOPICS


@dataclass(frozen=True)
class Divergence:
    """The first place a replay differs from its recording."""

    step: int
    tick: int
    t_s: float
    topic: str
    field: str
    recorded: object
    replayed: object

    def describe(self) -> str:
        return (
            f"differs from tick {self.tick} (step {self.step}, t {self.t_s:.2f} s): "
            f"{self.topic} {self.field}: recorded {self.recorded!r}, replayed {self.replayed!r}"
        )

    def as_dict(self) -> dict:
        return {
            "step": self.step,
            "tick": self.tick,
            "t_s": self.t_s,
            "topic": self.topic,
            "field": self.field,
            "recorded": _jsonable(self.recorded),
            "replayed": _jsonable(self.replayed),
        }


def _jsonable(value):
    if isinstance(value, float | int | bool | str) or value is None:
        return value
    return repr(value)


class Verifier:
    """Compares replayed messages with the recorded ones, tick by tick, bit for bit.

    The fast path compares the JSON bytes (msgspec writes the shortest repr that round-trips, so
    equal bytes mean equal float bits); when they differ the decoded messages are compared field
    by field (floats exactly, -0.0 apart from 0.0) to name the first differing field.
    """

    def __init__(self, rec, topics=VERIFY_TOPICS):
        from recordings import channels as ch

        info = rec.channel_info
        self.topics = tuple(t for t in topics if info.get(t) is not None and info[t].count > 0)
        self._specs = {t: ch.BY_TOPIC[t] for t in self.topics}
        self._decode = ch.decode
        self._streams = _Demux(rec, {info[t].id: t for t in self.topics})
        self._peeked: dict[str, object] = {}  # sparse topics: the next recorded message
        self.compared = 0
        self.first: Divergence | None = None

    @property
    def identical(self) -> bool:
        return self.first is None and self.compared > 0

    def check(self, step: int, frame_messages: dict) -> None:
        if self.first is not None:
            return
        for topic in self.topics:
            if topic in SPARSE_TOPICS:
                if not self._sparse(step, topic, frame_messages):
                    return
                continue
            raw = self._streams.next(topic)
            replayed = frame_messages[topic]
            if raw is None:
                return
            if raw.data != m.encode(replayed):
                where = self._first_field(topic, raw.data, replayed)
                if where is not None:
                    self.first = Divergence(step, replayed.tick, replayed.t_s, topic, *where)
                    return
        self.compared += 1

    def _sparse(self, step: int, topic: str, frame_messages: dict) -> bool:
        """A topic written on some ticks only: the recorded message due at this tick (by its
        tick and time) must be there exactly when the replay sends one. False: a divergence."""
        raw = self._peeked.get(topic)
        if raw is None:
            raw = self._peeked[topic] = self._streams.next(topic)
        replayed = frame_messages.get(topic)
        now = frame_messages[TOPIC_STATE].tick  # the tick of this step (it restarts at a reset)
        due = raw is not None and replayed is None and self._tick_of(topic, raw.data) == now
        if replayed is None and not due:
            return True
        if replayed is None or raw is None:
            tick = now
            t_s = replayed.t_s if replayed is not None else float("nan")
            rec_word, rep_word = ("a message", "none") if replayed is None else ("none", "one")
            self.first = Divergence(step, tick, t_s, topic, "(presence)", rec_word, rep_word)
            return False
        self._peeked[topic] = None
        if raw.data != m.encode(replayed):
            where = self._first_field(topic, raw.data, replayed)
            if where is not None:
                self.first = Divergence(step, replayed.tick, replayed.t_s, topic, *where)
                return False
        return True

    def _tick_of(self, topic: str, data: bytes) -> int:
        """The recorded message's tick; -1 when it does not decode (it is then compared with the
        next replayed message of its topic, which names it as ``(message)``)."""
        try:
            return int(self._decode(self._specs[topic], data).tick)
        except (msgspec.DecodeError, msgspec.ValidationError):
            return -1

    def _first_field(self, topic: str, data: bytes, replayed) -> tuple | None:
        try:
            recorded = self._decode(self._specs[topic], data)
        except (msgspec.DecodeError, msgspec.ValidationError) as exc:  # a damaged record
            return "(message)", f"does not decode: {exc}", "a message"
        for name in replayed.__struct_fields__:
            diff = first_difference(getattr(recorded, name), getattr(replayed, name), name)
            if diff is not None:
                return diff
        return None


class _Demux:
    """The recorded messages of several topics read in one pass over the file, handed out per
    topic in file order (one reading of each chunk instead of one per topic)."""

    def __init__(self, rec, topic_of: dict[int, str]):
        self._raw = rec.raw_messages(set(topic_of))
        self._topic_of = topic_of
        self._waiting: dict[str, collections.deque] = {
            t: collections.deque() for t in topic_of.values()
        }

    def next(self, topic: str):
        """The next recorded message of ``topic``, None after its last."""
        waiting = self._waiting[topic]
        while not waiting:
            raw = next(self._raw, None)
            if raw is None:
                return None
            self._waiting[self._topic_of[raw.channel_id]].append(raw)
        return waiting.popleft()


def first_difference(a, b, path: str) -> tuple[str, object, object] | None:
    """(field path, a value, b value) of the first leaf where a and b differ, else None."""
    if isinstance(a, list) and isinstance(b, list):
        for i, (x, y) in enumerate(zip(a, b, strict=False)):
            diff = first_difference(x, y, f"{path}[{i}]")
            if diff is not None:
                return diff
        if len(a) != len(b):
            return f"{path} (length)", len(a), len(b)
        return None
    if isinstance(a, msgspec.Struct) and isinstance(b, msgspec.Struct):
        for name in a.__struct_fields__:
            diff = first_difference(getattr(a, name), getattr(b, name, None), f"{path}.{name}")
            if diff is not None:
                return diff
        return None
    if isinstance(a, float) and isinstance(b, float):
        same = a == b and math.copysign(1.0, a) == math.copysign(1.0, b)
        return None if same else (path, a, b)
    return None if a == b and type(a) is type(b) else (path, a, b)
