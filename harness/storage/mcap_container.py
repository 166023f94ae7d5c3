"""An MCAP file written in one pass from a run's messages, already encoded and in log order.

Why not the foxglove-sdk's writer: it takes one call per message. For a recording's ~2,000
messages its native logging was the largest part of the writer's CPU (4.7 of 12.8 ms a
recording, 10 a call, `docs/recordings.md`), and turning the encoders' rows into one bytes
object per message for those calls another 0.8. Here the file's layout is the SDK's (one zstd
chunk holding the schemas, channels and messages, a message index per channel, attachments and
metadata after it, a summary with every index, statistics and summary offsets, CRCs throughout),
every record but the messages is serialised by the mcap library (`mcap.records`), and the
chunk's message records are laid out by one compiled loop (`_mcap_chunk_loop`). Measured side
by side on 40 recordings' messages: see docs/recordings.md.

Channel and schema ids are given in the order of their first message, as the SDK gives them,
and a topic without messages gets no channel. The same arguments give the same bytes.
"""

from __future__ import annotations

import functools
import struct
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

__all__ = ["CHUNK_BYTES", "Attached", "Messages", "Topic", "mcap_bytes", "write_mcap"]

MAGIC = b"\x89MCAP0\r\n"
COMPRESSION = "zstd"
# One zstd chunk per recording (the SDK's default is 1 MiB, so 4 for a typical run): the tracks
# and path re-sent at every update are mostly the previous update's points, which zstd finds
# again only within a chunk. Measured with the SDK on 10 recordings of a 2,000-encounter
# campaign, the same messages: 255 KiB per file with the defaults, 199 KiB with one chunk; and
# compression on the writing thread (compression_threads=0) cost 7 against 10 CPU ms per file,
# without the SDK's thread pool per recording. 16 MiB bounds the chunk a reader holds for the
# longest runs: a chunk ends after the record that crosses a multiple of it.
CHUNK_BYTES = 16 << 20
# zstd level 2: the level the SDK writer was given (harness.storage.mcap_writer.writer_options):
# level 1 made format 3 larger than format 2 on 2 of 7 test runs; the default, 3, costs more.
ZSTD_LEVEL = 2


@dataclass(frozen=True)
class Topic:
    """A channel: its topic and message encoding, and its schema (name, encoding, data)."""

    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes


@dataclass(frozen=True)
class Messages:
    """n encoded messages: message i is blob[start[i]:end[i]], anywhere in the blob (the
    encoders' rows, in log order, without a bytes object each)."""

    blob: np.ndarray      # uint8, writable (numba compiles read-only arrays on a slower path)
    start: np.ndarray     # int64, n
    end: np.ndarray       # int64, n

    @classmethod
    def of(cls, items: Sequence[bytes]) -> "Messages":
        lengths = np.fromiter(map(len, items), dtype=np.int64, count=len(items))
        end = np.cumsum(lengths)
        return cls(np.frombuffer(bytearray().join(items), dtype=np.uint8), end - lengths, end)

    @property
    def n(self) -> int:
        return self.start.size


@dataclass(frozen=True)
class Attached:
    """An attachment record."""

    name: str
    media_type: str
    log_time_ns: int
    create_time_ns: int
    data: bytes


def write_mcap(path: str | Path, topics: Sequence[Topic], topic_of: np.ndarray, log_time_ns: np.ndarray,
               messages: Messages, attachments: Sequence[Attached] = (),
               metadata: Sequence[tuple[str, Mapping[str, str]]] = (), *, library: str,
               chunk_bytes: int = CHUNK_BYTES) -> None:
    """Write the file at `path`, which must not exist (the caller writes to a temporary name and
    renames it: harness.atomic_files)."""
    data = mcap_bytes(topics, topic_of, log_time_ns, messages, attachments, metadata, library=library,
                      chunk_bytes=chunk_bytes)
    with open(path, "xb") as fh:
        fh.write(data)


def mcap_bytes(topics: Sequence[Topic], topic_of: np.ndarray, log_time_ns: np.ndarray, messages: Messages,
               attachments: Sequence[Attached] = (), metadata: Sequence[tuple[str, Mapping[str, str]]] = (), *,
               library: str, chunk_bytes: int = CHUNK_BYTES) -> bytes:
    """The file's bytes. Message i of `messages` is on topics[topic_of[i]] at log_time_ns[i]
    (also its publish time); the messages are in log order, as they are written. A chunk takes
    the records that start below the next multiple of `chunk_bytes` (the first chunk begins
    with the schema and channel records)."""
    import zstandard
    from mcap.data_stream import RecordBuilder
    from mcap.records import (Attachment, AttachmentIndex, Chunk, ChunkIndex, DataEnd, Footer, Header, Metadata,
                              MetadataIndex, Opcode, Statistics, SummaryOffset)

    from harness.storage._mcap_chunk_loop import MESSAGE_HEADER_BYTES, lay_messages

    n = messages.n
    topic_of = np.asarray(topic_of, dtype=np.int64)
    times = np.asarray(log_time_ns, dtype=np.int64)
    if n == 0 or topic_of.shape != (n,) or times.shape != (n,):
        raise ValueError(f"{n} messages with {topic_of.shape} topics and {times.shape} times (one each, at least one)")
    if (np.diff(times) < 0).any():
        raise ValueError("the messages are not in log order")
    # Channel ids 1.. in the order of first use, as the SDK gives them.
    used, first_at = np.unique(topic_of, return_index=True)
    by_first = used[np.argsort(first_at)]
    channel_of_topic = np.zeros(len(topics), dtype=np.int64)
    channel_of_topic[by_first] = np.arange(1, by_first.size + 1)
    channel = channel_of_topic[topic_of]
    records = _schema_channel_records(tuple(topics[i] for i in by_first.tolist()))
    # Sequence numbers from 1 per channel, in log order.
    order = np.argsort(channel, kind="stable")
    starts = np.r_[0, np.flatnonzero(np.diff(channel[order])) + 1]
    counts = np.diff(np.r_[starts, n])
    sequence = np.empty(n, dtype=np.int64)
    sequence[order] = np.arange(n) - np.repeat(starts, counts) + 1

    first, end = np.asarray(messages.start, dtype=np.int64), np.asarray(messages.end, dtype=np.int64)
    if messages.blob.dtype != np.uint8 or messages.blob.ndim != 1:
        raise ValueError(f"the messages' blob is {messages.blob.dtype} of {messages.blob.ndim} dimensions, not bytes")
    if first.shape != (n,) or end.shape != (n,) or first.min() < 0 or end.max() > messages.blob.size \
            or (end < first).any():
        raise ValueError("a message's span lies outside its blob")
    prefix = records.in_chunk
    sizes = MESSAGE_HEADER_BYTES + (end - first)
    starts_at = len(prefix) + np.cumsum(sizes) - sizes
    cuts = np.flatnonzero(np.diff(starts_at // chunk_bytes)) + 1
    bounds = list(zip(np.r_[0, cuts].tolist(), np.r_[cuts, n].tolist()))

    out = RecordBuilder()
    out.write(MAGIC)
    Header(profile="", library=library).write(out)
    chunk_indexes = []
    for a, b in bounds:
        head = prefix if a == 0 else b""
        raw = np.empty(len(head) + int(sizes[a:b].sum()), dtype=np.uint8)
        raw[:len(head)] = np.frombuffer(head, dtype=np.uint8)
        record_offset = np.empty(b - a, dtype=np.int64)
        lay_messages(messages.blob, first[a:b], end[a:b], channel[a:b], sequence[a:b], times[a:b], raw, len(head),
                     record_offset)
        t0, t1 = int(times[a]), int(times[b - 1])
        chunk_start = out.count
        # A compressor a chunk: making one costs about 25 us, and one is not safe to share between threads.
        compressed = zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(raw)
        Chunk(compression=COMPRESSION, data=compressed, message_start_time=t0, message_end_time=t1,
              uncompressed_crc=zlib.crc32(raw), uncompressed_size=raw.size).write(out)
        chunk_length = out.count - chunk_start
        index_start = out.count
        index_offsets: dict[int, int] = {}
        # Each channel's index written from one array of (log time, offset) pairs: the mcap
        # library's MessageIndex takes a list of tuples, a Python object a message.
        in_chunk = channel[a:b]
        by_channel = np.argsort(in_chunk, kind="stable")
        runs = np.r_[0, np.flatnonzero(np.diff(in_chunk[by_channel])) + 1]
        for c, at, k in zip(in_chunk[by_channel[runs]].tolist(), runs.tolist(), np.diff(np.r_[runs, b - a]).tolist()):
            rows = by_channel[at:at + k]
            pairs = np.empty((k, 2), dtype="<u8")
            pairs[:, 0] = times[a:b][rows]
            pairs[:, 1] = record_offset[rows]
            index_offsets[c] = out.count
            out.start_record(Opcode.MESSAGE_INDEX)
            out.write2(c)
            out.write4(pairs.nbytes)
            out.write(pairs.tobytes())
            out.finish_record()
        chunk_indexes.append(ChunkIndex(
            message_start_time=t0, message_end_time=t1, chunk_start_offset=chunk_start, chunk_length=chunk_length,
            message_index_offsets=index_offsets, message_index_length=out.count - index_start,
            compression=COMPRESSION, compressed_size=len(compressed), uncompressed_size=raw.size))
    attachment_index = []
    for a in attachments:
        at = out.count
        Attachment(log_time=a.log_time_ns, create_time=a.create_time_ns, name=a.name, media_type=a.media_type,
                   data=a.data).write(out)
        attachment_index.append(AttachmentIndex(offset=at, length=out.count - at, log_time=a.log_time_ns,
                                                create_time=a.create_time_ns, data_size=len(a.data), name=a.name,
                                                media_type=a.media_type))
    metadata_index = []
    for name, values in metadata:
        at = out.count
        Metadata(name=name, metadata=dict(values)).write(out)
        metadata_index.append(MetadataIndex(offset=at, length=out.count - at, name=name))
    data_section = out.end()
    data_end_record = RecordBuilder()
    DataEnd(data_section_crc=zlib.crc32(data_section)).write(data_end_record)
    data_end = data_end_record.end()
    summary_start = len(data_section) + len(data_end)

    summary = RecordBuilder()
    groups: list[SummaryOffset] = []

    def group(opcode: int, write) -> None:
        at = summary.count
        write()
        groups.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + at,
                                    group_length=summary.count - at))

    def each(items):
        return lambda: [item.write(summary) for item in items]

    group(Opcode.SCHEMA, lambda: summary.write(records.schemas))
    group(Opcode.CHANNEL, lambda: summary.write(records.channels))
    group(Opcode.STATISTICS, each([Statistics(
        message_count=n, schema_count=records.n_schemas, channel_count=by_first.size,
        attachment_count=len(attachment_index), metadata_count=len(metadata_index), chunk_count=len(chunk_indexes),
        message_start_time=int(times[0]), message_end_time=int(times[-1]),
        channel_message_counts=dict(zip(channel[order[starts]].tolist(), counts.tolist())))]))
    group(Opcode.CHUNK_INDEX, each(chunk_indexes))
    if attachment_index:
        group(Opcode.ATTACHMENT_INDEX, each(attachment_index))
    if metadata_index:
        group(Opcode.METADATA_INDEX, each(metadata_index))
    offsets_start = summary_start + summary.count
    for g in groups:
        g.write(summary)
    summary_bytes = summary.end()
    # The footer's CRC covers the summary and the footer's fields before it (the spec's rule).
    crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, offsets_start),
                     zlib.crc32(summary_bytes))
    footer = RecordBuilder()
    Footer(summary_start=summary_start, summary_offset_start=offsets_start, summary_crc=crc).write(footer)
    return b"".join((data_section, data_end, summary_bytes, footer.end(), MAGIC))


@dataclass(frozen=True)
class _Records:
    in_chunk: bytes      # each schema, then each channel (the chunk's first records)
    schemas: bytes       # the summary's schema records
    channels: bytes      # and its channel records
    n_schemas: int


@functools.lru_cache(maxsize=64)
def _schema_channel_records(topics: tuple[Topic, ...]) -> _Records:
    """The schema and channel records of channels 1.. (`topics` in that order), schema ids in
    the order of first use: the same for every recording with those channels, so built once."""
    from mcap.data_stream import RecordBuilder
    from mcap.records import Channel, Schema

    schema_ids: dict[tuple[str, str, bytes], int] = {}
    for t in topics:
        schema_ids.setdefault((t.schema_name, t.schema_encoding, t.schema_data), len(schema_ids) + 1)
    schemas, channels = RecordBuilder(), RecordBuilder()
    for (name, encoding, data), sid in schema_ids.items():
        Schema(id=sid, name=name, encoding=encoding, data=data).write(schemas)
    for cid, t in enumerate(topics, start=1):
        Channel(id=cid, topic=t.topic, message_encoding=t.message_encoding, metadata={},
                schema_id=schema_ids[(t.schema_name, t.schema_encoding, t.schema_data)]).write(channels)
    s, c = schemas.end(), channels.end()
    return _Records(s + c, s, c, len(schema_ids))
