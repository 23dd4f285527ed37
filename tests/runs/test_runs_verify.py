"""``rtsim replay --verify`` can fail: a recording with one float moved by one ulp is named at the
tick, topic and field where it was changed (the verifier reads every topic in one pass)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import msgspec
from mcap.writer import CompressionType, Writer
from runs_helpers import cli

from recordings import Recording
from recordings import channels as ch
from rtsim import messages as m


def tampered_copy(src: Path, dst: Path, changes: dict[tuple[str, int], str]) -> None:
    """Copy a recording record for record, with the first element of list field ``name`` of the
    message at (topic, tick) moved to the next float up: ``changes[(topic, tick)] = name``
    (``name`` None: the message's bytes cut in half)."""
    rec = Recording(src)
    with open(dst, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        w.start(profile=rec.profile, library=rec.library)
        for name, values in rec.metadata.items():
            w.add_metadata(name, values)
        for name, data in rec.attachments.items():
            w.add_attachment(0, 0, name, rec.attachment_media_types[name], data)
        schemas = {i: w.register_schema(s.name, s.encoding, s.data) for i, s in rec.schemas.items()}
        channels = {}
        for i, c in rec.channel_records.items():
            schema = schemas.get(c.schema_id, 0)
            channels[i] = w.register_channel(c.topic, c.message_encoding, schema, c.metadata)
        topic_of = {i: c.topic for i, c in rec.channel_records.items()}
        done = set()
        for raw in rec.raw_messages():
            data, topic = raw.data, topic_of[raw.channel_id]
            spec = ch.BY_TOPIC.get(topic)
            if spec is not None and not spec.derived and any(t == topic for t, _ in changes):
                msg = ch.decode(spec, data)
                field = changes.get((topic, msg.tick))
                if (topic, msg.tick) in changes and field is None:
                    data = data[: len(data) // 2]
                    done.add((topic, msg.tick))
                elif field is not None:
                    values = list(getattr(msg, field))
                    values[0] = math.nextafter(values[0], math.inf)
                    data = m.encode(msgspec.structs.replace(msg, **{field: values}))
                    done.add((topic, msg.tick))
            w.add_message(
                channels[raw.channel_id], raw.log_time_ns, data, raw.publish_time_ns, raw.sequence
            )
        w.finish()
    assert done == set(changes), done


def test_a_tampered_recording_fails_verify_at_the_first_changed_field(tiny_run, tmp_path):
    _, recording = tiny_run
    bad = tmp_path / "tampered.mcap"
    changes = {("/rotor/blades", 40): "flap_rad", ("/vehicle/state", 120): "velocity_body_mps"}
    tampered_copy(recording, bad, changes)
    out = cli("replay", str(bad), "--verify", "--json")
    assert out.returncode == 1, out.stdout + out.stderr
    result = json.loads(out.stdout)
    first = result["first_difference"]
    assert (first["tick"], first["topic"], first["field"]) == (40, "/rotor/blades", "flap_rad[0]")
    assert first["recorded"] == math.nextafter(first["replayed"], math.inf)  # one ulp
    assert not result["identical"] and result["compared_ticks"] == first["step"]


def test_the_last_verified_topic_is_checked_too(tiny_run, tmp_path):
    """A change on ``/loads/components`` alone (the fourth topic of the one-pass read)."""
    from rtsim.runs import ReplaySettings, open_recorded_run, replay

    _, recording = tiny_run
    bad = tmp_path / "components.mcap"
    tampered_copy(recording, bad, {("/loads/components", 250): "sub_scissors_n"})
    result = replay(open_recorded_run(bad), ReplaySettings(), verify=True, trace=False)
    d = result.divergence
    assert not result.identical and d is not None
    assert (d.tick, d.topic, d.field) == (250, "/loads/components", "sub_scissors_n[0]")
    clean = replay(open_recorded_run(recording), ReplaySettings(), verify=True, trace=False)
    assert clean.identical and clean.outcome.verifier.compared == 300


def test_a_damaged_recorded_message_is_a_named_divergence(tiny_run, tmp_path):
    """A recorded message cut in half does not decode: the verification (on its own thread)
    names its tick and topic instead of failing the replay."""
    from rtsim.runs import ReplaySettings, open_recorded_run, replay

    _, recording = tiny_run
    bad = tmp_path / "cut-message.mcap"
    tampered_copy(recording, bad, {("/loads/pitch_link", 75): None})
    result = replay(open_recorded_run(bad), ReplaySettings(), verify=True, trace=False)
    d = result.divergence
    assert (d.tick, d.topic, d.field) == (75, "/loads/pitch_link", "(message)")
    assert d.recorded.startswith("does not decode") and result.outcome.verifier.compared == d.step


def test_an_error_on_the_verifying_thread_reaches_the_caller(tiny_run, tmp_path):
    """The recording removed after it was opened: the verifying thread's read fails, and the
    replay raises that error (not a silent "identical")."""
    import pytest

    from rtsim.runs import ReplaySettings, open_recorded_run, replay

    _, recording = tiny_run
    gone = tmp_path / "gone.mcap"
    gone.write_bytes(recording.read_bytes())
    source = open_recorded_run(gone)
    gone.unlink()
    with pytest.raises(FileNotFoundError):
        replay(source, ReplaySettings(), verify=True, trace=False)
