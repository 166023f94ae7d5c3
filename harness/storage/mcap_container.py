"""One recording's MCAP container, its chunk assembled in one pass (format 4's writer).

The foxglove-sdk logs a message at a time: about 2 us each, half of a format 3 recording's CPU
once its messages were encoded in bulk (docs/recordings.md). Here the messages of every topic
arrive encoded already, as `pbwire.Rows` with their log times; `Container.write` puts them in
file order, lays out the Message records of a chunk with one `pbprog` program (record headers
and message bytes, spans of two blobs), compresses it with zstd and writes it, its message
indexes and the rest of the file (schemas and channels of the topics with messages,
attachments, metadata, summary with chunk, attachment and metadata indexes and statistics,
CRCs) through small-mcap's raw writer, so the file layout is a maintained library's. Schema
and channel records sit in the data section before the chunks (the summary repeats them), not
inside a chunk as the SDK puts them: `mcap_reader.check_data_section` checks their CRC.

File order: by each message's `order` key, then by the order the topics were added (the writer
gives the reference's per-step order). A chunk holds at most `chunk_bytes` of records (one
chunk for a typical run; more for the longest, so a reader holds a bounded chunk).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import BinaryIO, Mapping

import numpy as np

from harness.storage import pbwire as pb
from harness.storage.pbprog import Program

__all__ = ["Container"]

MESSAGE_OPCODE = 0x05
# opcode, record length, then the Message record: channel id, sequence, log time, publish time.
_HEADER = np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"),
                    ("log_time", "<u8"), ("publish_time", "<u8")])
_MESSAGE_FIELDS_BYTES = 2 + 4 + 8 + 8


@dataclass
class _Topic:
    channel_id: int
    rows: list[pb.Rows] = field(default_factory=list)
    log_time_ns: list[np.ndarray] = field(default_factory=list)
    order: list[np.ndarray] = field(default_factory=list)


class Container:
    """Schemas, channels and their messages; `write` writes the whole file."""

    def __init__(self, *, chunk_bytes: int, zstd_level: int):
        self.chunk_bytes, self.zstd_level = chunk_bytes, zstd_level
        self._schemas: dict[tuple[str, str, bytes], int] = {}
        self._channels: list[tuple[int, str, str, int]] = []     # id, topic, message encoding, schema id
        self._topics: dict[str, _Topic] = {}

    def channel(self, topic: str, *, schema_name: str, schema_encoding: str, schema_data: bytes,
                message_encoding: str) -> str:
        """Add a topic (its schema once per distinct schema); returns the topic."""
        if topic in self._topics:
            raise ValueError(f"topic {topic!r} added twice")
        key = (schema_name, schema_encoding, bytes(schema_data))
        schema_id = self._schemas.setdefault(key, len(self._schemas) + 1)
        channel_id = len(self._channels) + 1
        self._channels.append((channel_id, topic, message_encoding, schema_id))
        self._topics[topic] = _Topic(channel_id)
        return topic

    def add(self, topic: str, rows: pb.AnyRows | list[bytes], log_time_ns, order) -> None:
        """Messages of a topic: rows (one message each), their log times (ns) and file-order keys."""
        rows = rows if isinstance(rows, (pb.Rows, pb.Joined)) else pb.from_bytes(list(rows))
        rows = rows.rows() if isinstance(rows, pb.Joined) else rows
        t = np.asarray(log_time_ns, dtype=np.int64).reshape(-1)
        o = np.asarray(order, dtype=np.int64).reshape(-1)
        if not rows.n == t.size == o.size:
            raise ValueError(f"{topic}: {rows.n} messages, {t.size} log times, {o.size} order keys")
        if t.size and t.min() < 0:
            raise ValueError(f"{topic}: a negative log time")
        entry = self._topics.get(topic)
        if entry is None:
            raise ValueError(f"unknown topic {topic!r}: add its channel first")
        entry.rows.append(rows)
        entry.log_time_ns.append(t)
        entry.order.append(o)

    def write(self, fh: BinaryIO, *, library: str, attachments: list[tuple[int, int, str, str, bytes]],
              metadata: list[tuple[str, Mapping[str, str]]]) -> None:
        """The file: header, schemas, channels, the chunks with their message indexes,
        attachments (log time, create time, name, media type, data), metadata, summary."""
        import zstandard
        from small_mcap.records import Chunk, MessageIndex
        from small_mcap.writer import McapWriterRaw

        parts = [(e.channel_id, r, t, o) for e in self._topics.values() for r, t, o in zip(e.rows, e.log_time_ns, e.order)]
        channel = np.concatenate([np.full(r.n, c, dtype=np.int64) for c, r, _, _ in parts]) if parts else np.zeros(0, np.int64)
        log_time = np.concatenate([t for _, _, t, _ in parts]) if parts else np.zeros(0, np.int64)
        order_key = np.concatenate([o for _, _, _, o in parts]) if parts else np.zeros(0, np.int64)
        blob = b"".join(r.data.tobytes() for _, r, _, _ in parts)
        bases = np.cumsum([0] + [r.data.size for _, r, _, _ in parts])[:-1]
        starts = np.concatenate([base + r.offsets[:-1] for base, (_, r, _, _) in zip(bases, parts)]) \
            if parts else np.zeros(0, np.int64)
        lengths = np.concatenate([r.lengths for _, r, _, _ in parts]) if parts else np.zeros(0, np.int64)
        file_order = np.argsort(order_key, kind="stable")        # ties: the order topics were added

        channel, log_time = channel[file_order], log_time[file_order]
        starts, lengths = starts[file_order], lengths[file_order]
        n = channel.size
        sequence = np.zeros(n, dtype=np.int64)           # per channel, from 1 (as the SDK), in file order
        for c in np.unique(channel):
            at = channel == c
            sequence[at] = np.arange(1, int(at.sum()) + 1)
        headers = np.zeros(n, dtype=_HEADER)
        headers["op"] = MESSAGE_OPCODE
        headers["length"] = _MESSAGE_FIELDS_BYTES + lengths
        headers["channel"] = channel
        headers["sequence"] = sequence
        headers["log_time"] = headers["publish_time"] = log_time
        records = Program(n)
        records.span(headers.tobytes(), np.arange(n) * _HEADER.itemsize, np.arange(1, n + 1) * _HEADER.itemsize)
        records.span(blob, starts, starts + lengths)
        laid = records.run()

        writer = McapWriterRaw(fh)
        writer.start(profile="", library=library)
        # Only the channels with messages, and their schemas (the SDK writes a channel with its
        # first message, so a run without oracle events has no Log channel either way).
        used = set(np.unique(channel).tolist())
        channels = [ch for ch in self._channels if ch[0] in used]
        schema_ids = {schema_id for *_, schema_id in channels}
        for (name, encoding, data), schema_id in self._schemas.items():
            if schema_id in schema_ids:
                writer.add_schema(schema_id, name, encoding, data)
        for channel_id, topic, message_encoding, schema_id in channels:
            writer.add_channel(channel_id, topic, message_encoding, schema_id)
        compressor = zstandard.ZstdCompressor(level=self.zstd_level)
        for lo, hi in _chunks(laid.offsets, self.chunk_bytes):
            data = laid.data[laid.offsets[lo]:laid.offsets[hi]]
            indexes = {}
            for c in np.unique(channel[lo:hi]):
                at = np.flatnonzero(channel[lo:hi] == c) + lo
                entries = np.empty((at.size, 2), dtype="<u8")
                entries[:, 0] = log_time[at]
                entries[:, 1] = laid.offsets[at] - laid.offsets[lo]
                raw = np.array([c], dtype="<u2").tobytes() + np.array([entries.nbytes], dtype="<u4").tobytes()
                indexes[int(c)] = MessageIndex(int(c), raw_content=raw + entries.tobytes())
            writer.add_chunk(Chunk(message_start_time=int(log_time[lo:hi].min()),
                                   message_end_time=int(log_time[lo:hi].max()), uncompressed_size=int(data.size),
                                   uncompressed_crc=zlib.crc32(data), compression="zstd",
                                   data=compressor.compress(data)), indexes)
        for log_time_ns, create_time_ns, name, media_type, data in attachments:
            writer.add_attachment(log_time_ns, create_time_ns, name, media_type, data)
        for name, values in metadata:
            writer.add_metadata(name, dict(values))
        writer.finish()


def _chunks(offsets: np.ndarray, chunk_bytes: int) -> list[tuple[int, int]]:
    """Consecutive message ranges [lo, hi) of at most chunk_bytes of records each (a record
    larger than that is a chunk alone)."""
    n, out, lo = offsets.size - 1, [], 0
    while lo < n:
        hi = int(np.searchsorted(offsets, offsets[lo] + chunk_bytes, side="right")) - 1
        hi = max(hi, lo + 1)
        out.append((lo, min(hi, n)))
        lo = min(hi, n)
    return out
