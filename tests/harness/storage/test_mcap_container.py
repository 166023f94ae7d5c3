"""`mcap_container.Container`: the file it writes, read back by the official `mcap` readers
(seeking and streaming, every CRC checked) and by small-mcap's."""

from __future__ import annotations

import io

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader

from harness.storage.mcap_container import Container


def _container(chunk_bytes=1 << 20):
    c = Container(chunk_bytes=chunk_bytes, zstd_level=2)
    for topic in ("/a", "/b", "/c"):
        # /a and /b share a schema: it is written once
        c.channel(topic, schema_name="S" if topic != "/c" else "T", schema_encoding="protobuf",
                  schema_data=b"same" if topic != "/c" else b"other", message_encoding="protobuf")
    return c


def _write(c, **kwargs):
    buf = io.BytesIO()
    c.write(buf, library="test", attachments=kwargs.get("attachments", [(5, 6, "x.txt", "text/plain", b"hi")]),
            metadata=kwargs.get("metadata", [("m", {"k": "v"})]))
    return buf.getvalue()


def _messages(data: bytes):
    reader = make_reader(io.BytesIO(data), validate_crcs=True)
    summary = reader.get_summary()
    got = [(c.topic, m.log_time, m.sequence, m.data) for _, c, m in reader.iter_messages(log_time_order=False)]
    return got, summary


@pytest.mark.parametrize("chunk_bytes", [1 << 20, 200, 1])
def test_messages_come_back_in_order_with_their_times_in_one_or_many_chunks(chunk_bytes):
    rng = np.random.default_rng(7)
    c = _container(chunk_bytes)
    want = []
    for topic, slot in (("/a", 0), ("/b", 1), ("/c", 2)):
        steps = np.arange(0, 40, 1 + slot)
        data = [bytes(rng.integers(0, 256, int(k), dtype=np.uint8)) for k in rng.integers(0, 90, steps.size)]
        c.add(topic, data, steps * 1000, steps * 3 + slot)
        want += [(int(s) * 3 + slot, topic, int(s) * 1000, d) for s, d in zip(steps, data)]
    file = _write(c)
    got, summary = _messages(file)
    want.sort(key=lambda w: w[0])
    assert [(t, lt, d) for t, lt, _, d in got] == [(t, lt, d) for _, t, lt, d in want]
    for topic in ("/a", "/b", "/c"):           # sequence numbers per channel, from 1, in file order
        assert [s for t, _, s, _ in got if t == topic] == list(range(1, 1 + sum(t == topic for t, *_ in got)))
    assert summary.statistics.message_count == len(want)
    assert len(summary.schemas) == 2 and len(summary.channels) == 3
    assert (len(summary.chunk_indexes) == 1) is (chunk_bytes == 1 << 20)
    # The streaming reader checks the data section's CRC; the indexes locate every message.
    assert sum(1 for _ in StreamReader(io.BytesIO(file), validate_crcs=True).records) > len(want)
    reader = make_reader(io.BytesIO(file))
    assert [m.log_time for _, _, m in reader.iter_messages(topics=["/c"])] == [lt for _, t, lt, _ in want if t == "/c"]
    assert {a.name: a.data for a in reader.iter_attachments()} == {"x.txt": b"hi"}
    assert {m.name: m.metadata for m in reader.iter_metadata()} == {"m": {"k": "v"}}


def test_the_same_messages_give_the_same_bytes():
    files = []
    for _ in range(2):
        c = _container()
        c.add("/a", [b"x", b"yy"], [1, 2], [0, 1])
        c.add("/c", [b"z"], [1], [0])
        files.append(_write(c))
    assert files[0] == files[1]


def test_a_flipped_byte_anywhere_in_the_data_section_is_found():
    c = _container()
    c.add("/a", [b"x" * 50] * 20, np.arange(20), np.arange(20))
    file = bytearray(_write(c))
    file[file.index(b"same")] ^= 0x01         # schema data, in the data section outside the chunk
    _messages(bytes(file))                    # the seeking reader reads the summary's copy: unseen
    with pytest.raises(Exception, match="crc"):
        for _ in StreamReader(io.BytesIO(bytes(file)), validate_crcs=True, emit_chunks=True).records:
            pass


def test_a_topic_without_messages_has_no_channel_and_its_schema_is_left_out():
    c = _container()
    c.add("/a", [b"x"], [1], [0])
    _, summary = _messages(_write(c))
    assert [ch.topic for ch in summary.channels.values()] == ["/a"]
    assert [s.name for s in summary.schemas.values()] == ["S"]


def test_bad_messages_are_refused():
    c = _container()
    with pytest.raises(ValueError, match="/a: 2 messages, 1 log times"):
        c.add("/a", [b"x", b"y"], [1], [0, 1])
    with pytest.raises(ValueError, match="negative log time"):
        c.add("/a", [b"x"], [-1], [0])
    with pytest.raises(ValueError, match="unknown topic '/z'"):
        c.add("/z", [b"x"], [1], [0])
    with pytest.raises(ValueError, match="added twice"):
        c.channel("/a", schema_name="S", schema_encoding="protobuf", schema_data=b"", message_encoding="protobuf")
