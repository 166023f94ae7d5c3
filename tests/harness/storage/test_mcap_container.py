"""harness.storage.mcap_container: a file the mcap library reads back whole, CRCs checked, with
the SDK's layout (ids in the order of first use, no channel for a topic without messages)."""

from __future__ import annotations

import struct

import numpy as np
import pytest
import zstandard
from mcap.reader import make_reader
from mcap.records import Chunk, MessageIndex
from mcap.stream_reader import StreamReader

from harness.storage.mcap_container import Attached, Messages, Topic, mcap_bytes, write_mcap
from harness.storage.mcap_reader import check_data_section

TOPICS = (Topic("/a", "protobuf", "pkg.A", "protobuf", b"schema-a"),
          Topic("/b", "json", "B", "jsonschema", b"{}"),
          Topic("/unused", "protobuf", "pkg.A", "protobuf", b"schema-a"),
          Topic("/c", "protobuf", "pkg.A", "protobuf", b"schema-a"))
LIB = "test-writer/1"


def _args():
    topic_of = np.array([1, 0, 3, 1, 0, 1])
    times = np.array([0, 0, 5, 10, 10, 20]) * 1_000_000_000
    messages = Messages.of([b"b0", b"a0", b"c0", b"b1" * 50, b"", b"b2"])
    atts = [Attached("x.toml", "application/toml", 0, 0, b"k = 1\n")]
    meta = [("run", {"id": "r1"}), ("versions", {"mvff": "0"})]
    return topic_of, times, messages, atts, meta


def _indexed(path) -> list[tuple[int, int, int]]:
    """(chunk, channel, log time) of every entry of every message index, each checked to point
    at a message record of its chunk with that channel and log time."""
    out, chunk, raw = [], -1, b""
    with open(path, "rb") as fh:
        for record in StreamReader(fh, emit_chunks=True).records:
            if isinstance(record, Chunk):
                chunk += 1
                raw = zstandard.ZstdDecompressor().decompress(record.data, max_output_size=record.uncompressed_size)
            elif isinstance(record, MessageIndex):
                for t, offset in record.records:
                    opcode, _, channel, _, log_time = struct.unpack_from("<BQHIQ", raw, offset)
                    assert (opcode, channel, log_time) == (0x05, record.channel_id, t)
                    out.append((chunk, channel, t))
    return out


def test_the_file_reads_back_with_every_crc_checked(tmp_path):
    topic_of, times, messages, atts, meta = _args()
    path = tmp_path / "f.mcap"
    write_mcap(path, TOPICS, topic_of, times, messages, atts, meta, library=LIB)
    with open(path, "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        got = [(c.topic, s.name, m.log_time, m.publish_time, m.sequence, bytes(m.data))
               for s, c, m in reader.iter_messages(log_time_order=False)]
        summary = reader.get_summary()
        assert [(a.name, bytes(a.data)) for a in reader.iter_attachments()] == [("x.toml", b"k = 1\n")]
        assert [(m.name, m.metadata) for m in reader.iter_metadata()] == [(n, dict(v)) for n, v in meta]
        check_data_section(fh)
    assert got == [("/b", "B", 0, 0, 1, b"b0"), ("/a", "pkg.A", 0, 0, 1, b"a0"), ("/c", "pkg.A", 5e9, 5e9, 1, b"c0"),
                   ("/b", "B", 10e9, 10e9, 2, b"b1" * 50), ("/a", "pkg.A", 10e9, 10e9, 2, b""),
                   ("/b", "B", 20e9, 20e9, 3, b"b2")]
    # Ids by first use (/b first), one schema for the three channels of pkg.A, none for /unused.
    assert {c.id: c.topic for c in summary.channels.values()} == {1: "/b", 2: "/a", 3: "/c"}
    assert {s.id: s.name for s in summary.schemas.values()} == {1: "B", 2: "pkg.A"}
    st = summary.statistics
    assert (st.message_count, st.channel_message_counts, st.chunk_count) == (6, {1: 3, 2: 2, 3: 1}, 1)
    assert (st.message_start_time, st.message_end_time) == (0, 20_000_000_000)
    assert sorted(_indexed(path)) == sorted((0, c, t) for c, t in
                                            zip([1, 2, 3, 1, 2, 1], [0, 0, 5e9, 10e9, 10e9, 20e9]))
    # Seeking by topic finds every message of it.
    with open(path, "rb") as fh:
        assert [bytes(m.data) for _, _, m in make_reader(fh).iter_messages(topics=["/b"])] == [b"b0", b"b1" * 50, b"b2"]


def test_the_same_arguments_give_the_same_bytes_and_a_flipped_byte_is_found(tmp_path):
    data = mcap_bytes(TOPICS, *_args(), library=LIB)
    assert mcap_bytes(TOPICS, *_args(), library=LIB) == data
    # The same messages as spans anywhere in a blob (here backwards in it) give the same file.
    topic_of, times, messages, atts, meta = _args()
    items = [bytes(messages.blob[a:b]) for a, b in zip(messages.start, messages.end)]
    back = Messages.of(items[::-1])
    moved = Messages(back.blob, back.start[::-1].copy(), back.end[::-1].copy())
    assert mcap_bytes(TOPICS, topic_of, times, moved, atts, meta, library=LIB) == data
    # A byte of the compressed chunk flipped: the data section's CRC no longer holds.
    at = data.index(b"zstd") + 20
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(data[:at] + bytes([data[at] ^ 1]) + data[at + 1:])
    with open(bad, "rb") as fh, pytest.raises(Exception):
        for _ in StreamReader(fh, validate_crcs=True, emit_chunks=True).records:
            pass


def test_messages_out_of_log_order_or_of_other_lengths_are_refused(tmp_path):
    topic_of, times, messages, atts, meta = _args()
    with pytest.raises(ValueError, match="log order"):
        mcap_bytes(TOPICS, topic_of, times[::-1], messages, library=LIB)
    with pytest.raises(ValueError, match="6 messages"):
        mcap_bytes(TOPICS, topic_of[:5], times, messages, library=LIB)
    with pytest.raises(ValueError, match="outside its blob"):
        mcap_bytes(TOPICS, topic_of, times, Messages(messages.blob, messages.start, messages.end + 1), library=LIB)
    path = tmp_path / "f.mcap"
    path.write_bytes(b"x")
    with pytest.raises(FileExistsError):          # the caller's temporary name is new
        write_mcap(path, TOPICS, topic_of, times, messages, library=LIB)


def test_a_long_run_is_cut_into_chunks_of_about_the_chunk_size(tmp_path):
    """As the SDK bounded the chunk a reader must hold (CHUNK_BYTES, 16 MiB): here 200 bytes, so
    the six messages take three chunks, each found by its index and read back in order."""
    topic_of, times, messages, atts, meta = _args()
    path = tmp_path / "f.mcap"
    write_mcap(path, TOPICS, topic_of, times, messages, atts, meta, library=LIB, chunk_bytes=200)
    with open(path, "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary = reader.get_summary()
        got = [(c.topic, m.sequence, bytes(m.data)) for _, c, m in reader.iter_messages(log_time_order=False)]
        check_data_section(fh)
    indexed = _indexed(path)
    assert len(indexed) == 6 and len({chunk for chunk, _, _ in indexed}) == summary.statistics.chunk_count
    starts = [(ci.message_start_time, ci.message_end_time) for ci in summary.chunk_indexes]
    assert len(starts) == summary.statistics.chunk_count > 1
    assert starts == sorted(starts) and starts[0][0] == 0 and starts[-1][1] == 20_000_000_000
    assert got == [("/b", 1, b"b0"), ("/a", 1, b"a0"), ("/c", 1, b"c0"), ("/b", 2, b"b1" * 50), ("/a", 2, b""),
                   ("/b", 3, b"b2")]
    with open(path, "rb") as fh:
        assert [bytes(m.data) for _, _, m in make_reader(fh).iter_messages(topics=["/b"])] == [b"b0", b"b1" * 50, b"b2"]
    # Under the bound, one chunk: the same bytes as with the default.
    assert mcap_bytes(TOPICS, *_args(), library=LIB, chunk_bytes=1 << 20) == mcap_bytes(TOPICS, *_args(), library=LIB)
