"""One recording's MCAP file from its finished messages, the chunk built in one pass.

Why not the foxglove-sdk's writer (which `mcap_reference` still uses): its `log` costs about 3 us
per message, and a recording has about 2,000 of them, so the container alone took more than a
tenth of the original writer's whole cost (docs/recordings.md). Here the messages are already
bytes (`pbwire`, `mcap_writer`), so the one chunk is assembled with one join: the 31-byte record
headers of all messages are one numpy array, the message index of each channel comes from the
same offsets, and the chunk is compressed once with zstd. The file around the chunk (magic,
header, schemas, channels, attachments, metadata, the summary with its indexes and statistics,
footer and the CRCs) is written by `small_mcap`'s raw writer, the library pymcap-cli is built
on, so no record layout but the message record's is spelled out here (MCAP specification,
"Message" op 0x05: channel_id u16, sequence u32, log_time u64, publish_time u64, data).

Ids and sequences follow the SDK's habits, so recordings read the same in every tool: schema and
channel ids are assigned in the order of their first message (a channel with no message is
still written), sequences count from 1 per channel, publish time = log time.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import BinaryIO

import numpy as np

__all__ = ["Container", "ZSTD_LEVEL"]

# zstd level 3, the library default and what the SDK's writer used: on the recordings of
# benchmarks.recording_cost, level 1 saved 0.6 ms of 2.1 for 1 % more bytes.
ZSTD_LEVEL = 3
_MESSAGE_OPCODE = 0x05
_HEADER = np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"),
                    ("log_time", "<u8"), ("publish_time", "<u8")])
_FIXED = _HEADER.itemsize - 9          # the message record's fields before its data


@dataclass
class _Channel:
    topic: str
    message_encoding: str
    schema: tuple[str, str, bytes]       # name, encoding, data
    id: int = 0


@dataclass
class Container:
    """Channels, messages in file order, attachments and metadata of one recording; `write`
    puts them in one MCAP file."""

    channels: list[_Channel] = field(default_factory=list)
    _channel: list[int] = field(default_factory=list)
    _log_time: list[int] = field(default_factory=list)
    _data: list[bytes] = field(default_factory=list)
    attachments: list[tuple[int, int, str, str, bytes]] = field(default_factory=list)
    metadata: list[tuple[str, dict[str, str]]] = field(default_factory=list)

    def channel(self, topic: str, message_encoding: str, schema_name: str, schema_encoding: str,
                schema_data: bytes):
        """A new channel; returns its `log(data, log_time_ns)`."""
        index = len(self.channels)
        self.channels.append(_Channel(topic, message_encoding, (schema_name, schema_encoding, bytes(schema_data))))
        channel, times, data = self._channel.append, self._log_time.append, self._data.append

        def log(message: bytes, log_time_ns: int) -> None:
            channel(index)
            times(log_time_ns)
            data(message)

        return log

    def attach(self, log_time: int, create_time: int, name: str, media_type: str, data: bytes) -> None:
        self.attachments.append((log_time, create_time, name, media_type, data))

    def write_metadata(self, name: str, values: dict[str, str]) -> None:
        self.metadata.append((name, dict(values)))

    def write(self, fh: BinaryIO, library: str) -> None:
        import io

        from small_mcap.records import Channel, Chunk, MessageIndex, Schema
        from small_mcap.writer import McapWriterRaw

        ids = self._assign_ids()
        writer = McapWriterRaw(fh)
        writer.start(profile="", library=library)
        # Schemas and channels go inside the chunk, compressed, as the SDK puts them; the writer
        # holds them too, for the summary's copies.
        head = io.BytesIO()
        schema_ids: dict[tuple[str, str, bytes], int] = {}
        for ch in sorted(self.channels, key=lambda c: c.id):
            sid = schema_ids.get(ch.schema)
            if sid is None:
                sid = schema_ids[ch.schema] = len(schema_ids) + 1
                name, encoding, data = ch.schema
                schema = writer.schemas[sid] = Schema(id=sid, name=name, encoding=encoding, data=data)
                schema.write_record_to(head)
            channel = writer.channels[ch.id] = Channel(id=ch.id, schema_id=sid, topic=ch.topic,
                                                       message_encoding=ch.message_encoding, metadata={})
            channel.write_record_to(head)
        prefix = head.getvalue()
        channel = ids[np.asarray(self._channel, dtype=np.intp)]
        times = np.asarray(self._log_time, dtype=np.uint64)
        sizes = np.fromiter(map(len, self._data), dtype=np.int64, count=len(self._data))
        heads = np.zeros(len(self._data), dtype=_HEADER)
        heads["op"] = _MESSAGE_OPCODE
        heads["length"] = _FIXED + sizes
        heads["channel"] = channel
        heads["sequence"] = _sequences(channel)
        heads["log_time"] = heads["publish_time"] = times
        blob, w = heads.tobytes(), _HEADER.itemsize
        parts: list[bytes] = [b""] * (2 * len(self._data) + 1)
        parts[0] = prefix
        parts[1::2] = [blob[i:i + w] for i in range(0, len(blob), w)]
        parts[2::2] = self._data
        records = b"".join(parts)
        offsets = len(prefix) + np.concatenate(([0], np.cumsum(w + sizes)[:-1])).astype(np.int64)
        indexes = {cid: MessageIndex(cid, times[channel == cid].tolist(), offsets[channel == cid].tolist())
                   for cid in np.unique(channel).tolist()}
        writer.add_chunk(Chunk(message_start_time=int(times.min()) if times.size else 0,
                               message_end_time=int(times.max()) if times.size else 0,
                               uncompressed_size=len(records), uncompressed_crc=zlib.crc32(records),
                               compression="zstd", data=_compress(records)), indexes)
        for log_time, create_time, name, media_type, data in self.attachments:
            writer.add_attachment(log_time, create_time, name, media_type, data)
        for name, values in self.metadata:
            writer.add_metadata(name, values)
        writer.finish()

    def _assign_ids(self) -> np.ndarray:
        """Channel ids by first message, then the silent channels; returns id per channel index."""
        order: dict[int, None] = dict.fromkeys(self._channel)
        order.update(dict.fromkeys(range(len(self.channels))))
        ids = np.zeros(len(self.channels), dtype=np.uint16)
        for new_id, index in enumerate(order, start=1):
            self.channels[index].id = new_id
            ids[index] = new_id
        return ids


def _sequences(channel: np.ndarray) -> np.ndarray:
    """1, 2, ... per channel, in file order."""
    order = np.argsort(channel, kind="stable")
    ranked = channel[order]
    starts = np.flatnonzero(np.r_[True, ranked[1:] != ranked[:-1]])
    counts = np.diff(np.r_[starts, ranked.size])
    seq = np.empty(channel.size, dtype=np.uint32)
    seq[order] = np.arange(channel.size) - np.repeat(starts, counts) + 1
    return seq


def _compress(records: bytes) -> bytes:
    # A compressor per recording (about 10 us to make) rather than a shared one: a zstandard
    # compressor must not be used by two threads at once, and a threaded scheduler may write two.
    import zstandard

    return zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(records)
