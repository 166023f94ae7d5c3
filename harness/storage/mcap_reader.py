"""Read a run recording back with the real `mcap` reader, CRCs validated, every message decoded.

Protobuf messages (Foxglove's well-known types) decode through `mcap-protobuf-support` from the
schemas stored in the file; JSON messages through a small decoder here (mcap ships none).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from mcap.decoder import DecoderFactory
from mcap.reader import make_reader

from mvff.errors import InputError


class _JsonDecoderFactory(DecoderFactory):
    def decoder_for(self, message_encoding: str, schema) -> Callable[[bytes], Any] | None:
        if message_encoding != "json":
            return None
        return lambda data: json.loads(data)


@dataclass(frozen=True)
class McapRun:
    """What a recording holds: schema name per topic, decoded messages per topic as
    (log_time_ns, message) in file order, metadata records and attachments."""

    schema_by_topic: dict[str, str]
    messages: dict[str, list[tuple[int, Any]]]
    metadata: dict[str, dict[str, str]]
    attachments: dict[str, bytes]
    message_count: int


def read_run_mcap(path: str | Path) -> McapRun:
    """Decode a whole recording; raise InputError naming the file when it is truncated,
    corrupted (CRC mismatch) or not MCAP."""
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

    path = Path(path)
    try:
        fh = open(path, "rb")
    except OSError as exc:
        raise InputError(str(path), "<file>", "a readable MCAP file", exc.strerror) from None
    try:
        with fh:
            reader = make_reader(fh, validate_crcs=True,
                                 decoder_factories=[ProtobufDecoderFactory(), _JsonDecoderFactory()])
            summary = reader.get_summary()
            if summary is None:
                raise ValueError("no summary section (the file was not closed)")
            schema_by_topic = {
                c.topic: (summary.schemas[c.schema_id].name if c.schema_id in summary.schemas else "")
                for c in summary.channels.values()
            }
            messages: dict[str, list[tuple[int, Any]]] = {t: [] for t in schema_by_topic}
            count = 0
            for _schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
                messages.setdefault(channel.topic, []).append((message.log_time, decoded))
                count += 1
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
            attachments = {a.name: bytes(a.data) for a in reader.iter_attachments()}
            expected = summary.statistics.message_count if summary.statistics else count
            if count != expected:
                raise ValueError(f"read {count} messages, the summary says {expected}")
    except InputError:
        raise
    # Corrupt bytes surface from the container parser, the decompressor, protobuf or JSON as
    # many unrelated exception types; each means the same thing to the caller.
    except Exception as exc:  # noqa: BLE001
        raise InputError(str(path), "<file>", "a complete MCAP file with valid CRCs",
                         f"{type(exc).__name__}: {exc}") from None
    return McapRun(schema_by_topic, messages, metadata, attachments, count)
