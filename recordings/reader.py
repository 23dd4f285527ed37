"""Read an MCAP run log, complete or cut short by a crash.

The file is scanned record by record from the start (the summary section is never needed), so a
recording whose writer was killed is read up to its last complete chunk; a record cut at the end
of the file is the expected trace of a crash and only marks the recording as truncated. A bad
record in the middle of the file, or a file that is not MCAP, raises RecordingError.

``Recording(path, salvage=True)`` (what ``rtsim recordings recover`` uses) skips a damaged chunk or
record between good ones instead, and counts it (``skipped_records``, ``skipped_bytes``). A record
length that runs past the end of the file is a crash tail only when no valid chunk follows it;
when one does, the length field itself is damaged: salvage resumes at that chunk. Damage before the
first chunk (the header, the run's metadata and attachments) is always an error: a file without
them cannot be trusted or replayed.

``Recording.messages(topic)`` decodes (and validates) messages with the same msgspec types that
wrote them; ``Recording.arrays(topic)`` loads a channel as numpy arrays, one per leaf field.
"""

from __future__ import annotations

import io
import os
import struct
import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import msgspec
import numpy as np
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Header, Metadata, Schema

from recordings import channels as ch
from recordings.columns import to_arrays
from recordings.errors import RecordingError

MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEAD = struct.Struct("<BQ")
_MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHUNK_HEAD = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed crc
_U16 = struct.Struct("<H")  # a message record's first field: its channel id
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_OP_MESSAGE = int(Opcode.MESSAGE)  # a plain int: compared once per record read
_OPCODE_NAMES = {op.value: op.name.lower() for op in Opcode}
_KNOWN_OPCODES = frozenset(op.value for op in Opcode)
_COMPRESSIONS = frozenset({"zstd", "", "lz4"})
# no chunk of a recording decompresses to more (the writer closes chunks at 256 KiB, the mcap
# library's default is 1 MiB): a damaged size field must not make the reader allocate gigabytes
_MAX_CHUNK_BYTES = 256 << 20


class _BadRecord(ValueError):
    pass


_RECORD_ERRORS = (
    ValueError,
    McapError,
    zstandard.ZstdError,
    struct.error,
    OverflowError,  # a damaged length field too large to slice with
    MemoryError,  # or one that asks for more memory than the machine has
)  # ValueError: UTF-8, CRC


@dataclass
class ChannelInfo:
    """One channel of a recording, with what the scan counted."""

    id: int
    topic: str
    message_encoding: str
    schema_id: int
    schema_name: str
    schema_encoding: str
    schema_data: bytes  # the schema record's data ("" without a schema)
    metadata: dict[str, str]
    count: int = 0
    first_ns: int | None = None
    last_ns: int | None = None

    @property
    def schema(self) -> dict | None:
        """The parsed JSON schema, None if not JSON schema (parsed on demand: it is large)."""
        if self.schema_encoding != ch.SCHEMA_ENCODING:
            return None
        return _parse_schema(self.schema_data)

    @property
    def spec(self) -> ch.ChannelSpec | None:
        """The rtsim channel spec when this channel carries a known type."""
        spec = ch.BY_SCHEMA_NAME.get(self.schema_name)
        return spec if spec is not None and self.message_encoding == ch.MESSAGE_ENCODING else None


@dataclass
class _Block:
    """Where messages live: a chunk (compressed) or a run of messages outside chunks."""

    offset: int  # of the record body
    length: int
    chunk: bool
    channel_ids: set[int] = field(default_factory=set)


class RawMessage(NamedTuple):
    """An undecoded message record (a tuple: made by the thousand per second in a replay's
    verification, where a frozen dataclass's construction cost 4x as much)."""

    channel_id: int
    sequence: int
    log_time_ns: int
    publish_time_ns: int
    data: bytes


class Recording:
    """An MCAP recording opened for reading (the scan happens here, once).

    Attributes: ``path``, ``metadata`` (name -> dict), ``attachments`` (name -> bytes),
    ``attachment_media_types``, ``complete`` (summary and footer present), ``lost_bytes`` (bytes
    after the last complete record of a truncated file), ``library``, ``profile``; with
    ``salvage``: ``skipped_records`` and ``skipped_bytes`` (damaged records passed over).
    ``data``: the file's bytes, already in memory (``path`` then only names it in messages).
    """

    def __init__(self, path: str | os.PathLike, salvage: bool = False, data: bytes | None = None):
        self.path = Path(path)
        self._data = data
        self.salvage = salvage
        self.skipped_records = 0
        self.skipped_bytes = 0
        self.metadata: dict[str, dict[str, str]] = {}
        self.attachments: dict[str, bytes] = {}
        self.attachment_media_types: dict[str, str] = {}
        self.library = self.profile = ""
        self.complete = False
        self.lost_bytes = 0
        self.chunk_count = 0
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, ChannelInfo] = {}
        self._blocks: list[_Block] = []
        try:
            self.size_bytes = self.path.stat().st_size if data is None else len(data)
            with self._open() as f:
                self._scan(f)
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot read: {exc.strerror or exc}") from exc

    # ---- summary of the scan -----------------------------------------------------------------

    @property
    def channels(self) -> dict[str, int]:
        """Topic -> number of messages."""
        counts: dict[str, int] = {}
        for info in self._channels.values():
            counts[info.topic] = counts.get(info.topic, 0) + info.count
        return counts

    @property
    def channel_info(self) -> dict[str, ChannelInfo]:
        return {info.topic: info for info in self._channels.values()}

    @property
    def truncated(self) -> bool:
        return not self.complete

    @property
    def message_count(self) -> int:
        return sum(info.count for info in self._channels.values())

    @property
    def start_utc_ns(self) -> int:
        """The run's wall-clock start (unix epoch, ns): its messages' log time minus this is
        their simulated time since the start. 0 for recordings before ``recording.start_utc_ns``
        existed, whose log times were already run times."""
        text = self.metadata.get("recording", {}).get("start_utc_ns", "0")
        try:
            return int(text)
        except ValueError:
            return 0

    @property
    def start_ns(self) -> int | None:
        firsts = [i.first_ns for i in self._channels.values() if i.first_ns is not None]
        return min(firsts) if firsts else None

    @property
    def end_ns(self) -> int | None:
        lasts = [i.last_ns for i in self._channels.values() if i.last_ns is not None]
        return max(lasts) if lasts else None

    @property
    def duration_s(self) -> float:
        if self.start_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) / 1e9

    # ---- messages ----------------------------------------------------------------------------

    def messages(self, topic: str) -> Iterator[tuple[int, msgspec.Struct | dict | bytes]]:
        """(log_time_ns, message) of one topic, in file order (the order they were written).

        rtsim channels decode to their msgspec struct (validated, version-checked), other JSON
        channels to dicts, other encodings to bytes.
        """
        infos = self._infos_of(topic)
        for raw in self._iter_raw({i.id for i in infos}):
            yield raw.log_time_ns, self._decode(self._channels[raw.channel_id], raw)

    def iter_all(
        self, topics: Iterable[str] | None = None
    ) -> Iterator[tuple[int, str, msgspec.Struct | dict | bytes]]:
        """(log_time_ns, topic, message) of several topics (all if None), in file order."""
        if topics is None:
            ids = set(self._channels)
        else:
            ids = {i.id for t in topics for i in self._infos_of(t)}
        for raw in self._iter_raw(ids):
            info = self._channels[raw.channel_id]
            yield raw.log_time_ns, info.topic, self._decode(info, raw)

    def arrays(self, topic: str) -> dict[str, np.ndarray]:
        """One channel as numpy arrays: field name -> array with one row per message.

        Scalars give shape [n]; fixed-length lists [n, k]; ragged lists are padded with NaN
        (float); nested structs are flattened with dotted names (``input.lng_pct``); a value
        missing in some messages (an optional struct that is None) makes a float array with NaN.
        Bools stay bool arrays, strings and str enums are str arrays, int enums are int arrays.
        ``log_time_ns`` (int64) is added.
        """
        infos = self._infos_of(topic)
        times: list[int] = []
        msgs: list = []
        for t, msg in self.messages(topic):
            times.append(t)
            msgs.append(msg)
        spec = infos[0].spec
        return to_arrays(msgs, times, spec.type if spec is not None else None)

    def raw_messages(self, channel_ids: set[int] | None = None) -> Iterator[RawMessage]:
        """Undecoded messages in file order (for copying a recording)."""
        return self._iter_raw(set(self._channels) if channel_ids is None else channel_ids)

    @property
    def schemas(self) -> dict[int, Schema]:
        return dict(self._schemas)

    @property
    def channel_records(self) -> dict[int, ChannelInfo]:
        return dict(self._channels)

    def __enter__(self) -> Recording:
        return self

    def __exit__(self, *exc_info) -> None:
        return None

    def __repr__(self) -> str:
        state = "complete" if self.complete else f"truncated, {self.lost_bytes} bytes lost"
        return f"Recording({str(self.path)!r}, {self.message_count} messages, {state})"

    # ---- internals: decoding -----------------------------------------------------------------

    def _infos_of(self, topic: str) -> list[ChannelInfo]:
        infos = [i for i in self._channels.values() if i.topic == topic]
        if not infos:
            known = ", ".join(sorted(self.channels)) or "none"
            raise KeyError(f"{self.path}: no channel {topic!r} (channels: {known})")
        return infos

    def _decode(self, info: ChannelInfo, raw: RawMessage):
        try:
            spec = info.spec
            if spec is not None:
                return ch.decode(spec, raw.data)
            if info.message_encoding == "json":
                return msgspec.json.decode(raw.data)
            return raw.data
        except (msgspec.DecodeError, msgspec.ValidationError) as exc:
            raise RecordingError(
                f"{self.path}: message {raw.sequence} on {info.topic} at log time "
                f"{raw.log_time_ns} ns does not decode: {exc}"
            ) from exc

    def _iter_raw(self, channel_ids: set[int]) -> Iterator[RawMessage]:
        with self._open() as f:
            for block in self._blocks:
                if not (block.channel_ids & channel_ids):
                    continue
                f.seek(block.offset)
                body = f.read(block.length)
                if block.chunk:
                    yield from _chunk_messages(_chunk_data(body), channel_ids)
                elif _U16.unpack_from(body)[0] in channel_ids:
                    yield _parse_message(body)

    def _open(self):
        return open(self.path, "rb") if self._data is None else io.BytesIO(self._data)

    # ---- internals: the scan -----------------------------------------------------------------

    def _scan(self, f) -> None:
        if f.read(len(MAGIC)) != MAGIC:
            raise RecordingError(f"{self.path}: not an MCAP file (bad magic bytes)")
        pos = len(MAGIC)
        size = self.size_bytes
        while True:
            f.seek(pos)
            head = f.read(_RECORD_HEAD.size)
            if len(head) < _RECORD_HEAD.size:
                self._cut_at(pos)  # the last record was being written when the writer died
                return
            opcode, length = _RECORD_HEAD.unpack(head)
            body_at = pos + _RECORD_HEAD.size
            if pos == len(MAGIC) and opcode != Opcode.HEADER:
                raise RecordingError(f"{self.path}: corrupt MCAP file (no header record)")
            if body_at + length > size:
                resume = self._damaged_length(f, pos, opcode)
                if resume is None:
                    self._cut_at(pos)  # a crash tail: nothing valid after it
                    return
                pos = resume
                continue
            body = f.read(length)
            try:
                self._handle(opcode, body, body_at)
            except _RECORD_ERRORS as exc:
                if body_at + length < size:
                    self._damaged_record(pos, opcode, length, exc)
                    pos = body_at + length
                    continue
                self._cut_at(pos)  # a damaged final record: the trace of a crash
                return
            if self.salvage and opcode not in _KNOWN_OPCODES:
                self._skip(pos, body_at + length)  # a flipped opcode byte hides a record
            pos = body_at + length
            if opcode == Opcode.FOOTER:
                self.complete = f.read(len(MAGIC)) == MAGIC
                if not self.complete:
                    self._cut_at(pos)
                return

    def _damaged_length(self, f, pos: int, opcode: int) -> int | None:
        """A record at ``pos`` longer than the rest of the file: None for a crash tail, else (a
        valid chunk follows, so its length field is damaged) where salvage resumes; raises
        RecordingError when not salvaging or before the first chunk."""
        resume = _next_chunk(f, pos + 1, self.size_bytes)
        if resume is None:
            return None
        name = _OPCODE_NAMES.get(opcode, f"opcode 0x{opcode:02x}")
        problem = f"corrupt length of the {name} record at byte {pos} (a valid chunk follows)"
        if not self.chunk_count:
            raise RecordingError(f"{self.path}: {problem}: the header section is damaged")
        if not self.salvage:
            raise RecordingError(f"{self.path}: {problem}")
        self._skip(pos, resume)
        return resume

    def _damaged_record(self, pos: int, opcode: int, length: int, exc: Exception) -> None:
        """A record inside the file that does not parse: skipped when salvaging a data section,
        else RecordingError naming it."""
        name = _OPCODE_NAMES.get(opcode, f"opcode 0x{opcode:02x}")
        problem = f"corrupt {name} record at byte {pos}: {exc}"
        if not self.salvage:
            raise RecordingError(f"{self.path}: {problem}") from exc
        if not self.chunk_count and opcode != Opcode.CHUNK:
            raise RecordingError(f"{self.path}: {problem} (header section)") from exc
        self._skip(pos, pos + _RECORD_HEAD.size + length)

    def _skip(self, start: int, end: int) -> None:
        self.skipped_records += 1
        self.skipped_bytes += end - start

    def _cut_at(self, pos: int) -> None:
        if pos == len(MAGIC):
            raise RecordingError(f"{self.path}: MCAP file cut before the end of its header")
        self.lost_bytes = self.size_bytes - pos

    def _handle(self, opcode: int, body: bytes, body_at: int) -> None:
        if opcode == Opcode.CHUNK:
            self._scan_chunk(body, body_at)
        elif opcode == Opcode.MESSAGE:
            self._count_message(_parse_message(body), body_at, len(body))
        elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
            self._register(opcode, body)
        elif opcode == Opcode.METADATA:
            record = Metadata.read(_stream(body))
            self.metadata[record.name] = dict(record.metadata)
        elif opcode == Opcode.ATTACHMENT:
            self._read_attachment(body)
        elif opcode == Opcode.HEADER:
            header = Header.read(_stream(body))
            self.profile, self.library = header.profile, header.library
        elif opcode == Opcode.FOOTER and len(body) < 20:
            raise _BadRecord(f"footer of {len(body)} bytes")

    def _scan_chunk(self, body: bytes, body_at: int) -> None:
        """Index one chunk; its messages are counted only once all of it parsed, so a chunk
        skipped by salvage leaves no count behind."""
        block = _Block(offset=body_at, length=len(body), chunk=True)
        times: list[tuple[int, int]] = []
        for opcode, rec in _chunk_records(body):
            if opcode == Opcode.MESSAGE:
                channel_id, _seq, log_time, _pub = _MESSAGE_HEAD.unpack_from(rec)
                if channel_id not in self._channels:
                    raise _BadRecord(f"message on channel {channel_id} before its channel record")
                times.append((channel_id, log_time))
                block.channel_ids.add(channel_id)
            elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
                self._register(opcode, bytes(rec))
        for channel_id, log_time in times:
            self._count(channel_id, log_time)
        self._blocks.append(block)
        self.chunk_count += 1

    def _count_message(self, raw: RawMessage, body_at: int, length: int) -> None:
        self._count(raw.channel_id, raw.log_time_ns)
        self._blocks.append(_Block(body_at, length, False, {raw.channel_id}))

    def _count(self, channel_id: int, log_time: int) -> None:
        info = self._channels.get(channel_id)
        if info is None:
            raise _BadRecord(f"message on channel {channel_id} before its channel record")
        info.count += 1
        if info.first_ns is None or log_time < info.first_ns:
            info.first_ns = log_time
        if info.last_ns is None or log_time > info.last_ns:
            info.last_ns = log_time

    def _register(self, opcode: int, body: bytes) -> None:
        if opcode == Opcode.SCHEMA:
            schema = Schema.read(_stream(body))
            self._schemas.setdefault(schema.id, schema)
            return
        channel = Channel.read(_stream(body))
        if channel.id in self._channels:
            return  # repeated in the summary section
        schema = self._schemas.get(channel.schema_id)
        self._channels[channel.id] = ChannelInfo(
            id=channel.id,
            topic=channel.topic,
            message_encoding=channel.message_encoding,
            schema_id=channel.schema_id,
            schema_name=schema.name if schema else "",
            schema_encoding=schema.encoding if schema else "",
            schema_data=bytes(schema.data) if schema else b"",
            metadata=dict(channel.metadata),
        )

    def _read_attachment(self, body: bytes) -> None:
        record = Attachment.read(_stream(body))
        (crc,) = _U32.unpack_from(body, len(body) - 4)
        if crc and zlib.crc32(body[:-4]) != crc:
            raise _BadRecord(f"attachment {record.name!r} fails its CRC")
        self.attachments[record.name] = record.data
        self.attachment_media_types[record.name] = record.media_type


def _parse_schema(data: bytes) -> dict | None:
    """A JSON schema as a dict, None if it is not one (msgspec: ~10x json.loads)."""
    try:
        parsed = msgspec.json.decode(data)
    except msgspec.DecodeError:
        return None
    return parsed if isinstance(parsed, dict) else None


def _stream(body: bytes) -> ReadDataStream:
    return ReadDataStream(io.BytesIO(body))


def _parse_message(rec: bytes | memoryview) -> RawMessage:
    channel_id, seq, log_time, publish_time = _MESSAGE_HEAD.unpack_from(rec)
    return RawMessage(channel_id, seq, log_time, publish_time, bytes(rec[_MESSAGE_HEAD.size :]))


def _next_chunk(f, start: int, size: int) -> int | None:
    """Offset of the first valid chunk record (its framing, compression and CRC check out) at or
    after ``start``, or None. Reads the rest of the file: only for a damaged length field."""
    f.seek(start)
    rest = f.read()
    at = rest.find(b"\x06")
    while at >= 0:
        if at + _RECORD_HEAD.size <= len(rest):
            (length,) = _U64.unpack_from(rest, at + 1)
            body_at = at + _RECORD_HEAD.size
            if body_at + length <= len(rest) and _chunk_parses(rest[body_at : body_at + length]):
                return start + at
        at = rest.find(b"\x06", at + 1)
    return None


def _chunk_parses(body: bytes) -> bool:
    try:
        _chunk_records(body)
    except _RECORD_ERRORS:
        return False
    return True


def _chunk_records(body: bytes) -> Iterator[tuple[int, memoryview]]:
    """Decompress a chunk (checking its CRC) and split it into (opcode, record body)."""
    view = memoryview(_chunk_data(body))
    pos, size = 0, len(view)
    records = []
    while pos < size:
        if pos + _RECORD_HEAD.size > size:
            raise _BadRecord("record cut inside a chunk")
        opcode, length = _RECORD_HEAD.unpack_from(view, pos)
        pos += _RECORD_HEAD.size
        if pos + length > size:
            raise _BadRecord("record longer than its chunk")
        records.append((opcode, view[pos : pos + length]))
        pos += length
    return iter(records)


def _chunk_messages(data: bytes, channel_ids: set[int]) -> list[RawMessage]:
    """The message records on ``channel_ids`` in a chunk's decompressed ``data``, in order.

    The chunk parsed whole when the file was opened (``Recording._scan_chunk``), so its framing
    is known good here; a file changed since then raises ``RecordingError``. Only the wanted
    records are copied out (a replay's verification reads 4 of a tick's 11)."""
    head, message = _RECORD_HEAD.unpack_from, _MESSAGE_HEAD.unpack_from
    peek, op_message = _U16.unpack_from, _OP_MESSAGE
    skip, size = _RECORD_HEAD.size, len(data)
    out, pos = [], 0
    while pos < size:
        opcode, length = head(data, pos)
        pos += skip
        end = pos + length
        if end > size:
            raise RecordingError("recording changed since it was opened: record past its chunk")
        if opcode == op_message and peek(data, pos)[0] in channel_ids:
            ch_id, seq, log_t, pub_t = message(data, pos)
            out.append(RawMessage(ch_id, seq, log_t, pub_t, data[pos + _MESSAGE_HEAD.size : end]))
        pos = end
    return out


def _chunk_data(body: bytes) -> bytes:
    """A chunk record's decompressed records, its CRC checked."""
    start, end, uncompressed_size, crc = _CHUNK_HEAD.unpack_from(body)
    pos = _CHUNK_HEAD.size
    (n,) = _U32.unpack_from(body, pos)
    if n > 16:
        raise _BadRecord(f"chunk compression name of {n} bytes")
    compression = body[pos + 4 : pos + 4 + n].decode()
    if compression not in _COMPRESSIONS:
        raise _BadRecord(f"unknown chunk compression {compression!r}")
    pos += 4 + n
    (n,) = _U64.unpack_from(body, pos)
    pos += 8
    if pos + n > len(body):
        raise _BadRecord("chunk data longer than its record")
    if uncompressed_size > _MAX_CHUNK_BYTES:
        raise _BadRecord(f"chunk claims {uncompressed_size} bytes uncompressed")
    data = _decompress(compression, body[pos : pos + n], uncompressed_size)
    if crc and zlib.crc32(data) != crc:
        raise _BadRecord("chunk fails its CRC")
    return data


def _decompress(compression: str, data: bytes, uncompressed_size: int) -> bytes:
    if compression == "zstd":
        out = zstandard.ZstdDecompressor().decompress(data, max_output_size=uncompressed_size)
    elif compression == "":
        out = data
    elif compression == "lz4":
        try:
            import lz4.frame
        except ImportError as exc:
            raise _BadRecord("lz4 chunk and the lz4 package is not installed") from exc
        out = lz4.frame.decompress(data)
    else:
        raise _BadRecord(f"unknown chunk compression {compression!r}")
    if len(out) != uncompressed_size:
        raise _BadRecord(f"chunk decompressed to {len(out)} bytes, expected {uncompressed_size}")
    return out
