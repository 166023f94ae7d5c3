"""Read a run recording back with the real `mcap` reader, CRCs validated, every message decoded.

Protobuf messages (Foxglove's well-known types) decode through `mcap-protobuf-support` from the
schemas stored in the file; JSON messages through a small decoder here (mcap ships none). The
metrics channel decodes to the same dict in either of its forms: JSON (formats 2 and 3) or
`mvff.RunMetrics` protobuf (format 4, `metrics_pb.metrics_dict`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from mcap.decoder import DecoderFactory
from mcap.reader import make_reader

from harness.storage.metrics_pb import metrics_dict
from harness.storage.topics import METRICS_SCHEMA_NAME
from mvff.errors import InputError


class _JsonDecoderFactory(DecoderFactory):
    def decoder_for(self, message_encoding: str, schema) -> Callable[[bytes], Any] | None:
        if message_encoding != "json":
            return None
        return lambda data: json.loads(data)


class _MetricsDecoderFactory(DecoderFactory):
    """`mvff.RunMetrics` protobuf as the JSON form's dict."""

    def __init__(self) -> None:
        from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

        self._protobuf = ProtobufDecoderFactory()

    def decoder_for(self, message_encoding: str, schema) -> Callable[[bytes], Any] | None:
        if schema is None or schema.name != METRICS_SCHEMA_NAME or message_encoding != "protobuf":
            return None
        decode = self._protobuf.decoder_for(message_encoding, schema)
        return None if decode is None else (lambda data: metrics_dict(decode(data)))


def metrics_decoder(message_encoding: str, schema) -> Callable[[bytes], dict[str, Any]]:
    """The metrics channel's decoder (either form) to the JSON form's dict."""
    if message_encoding == "json":
        return json.loads
    decode = _MetricsDecoderFactory().decoder_for(message_encoding, schema)
    if decode is None:
        raise ValueError(f"metrics in {message_encoding!r} with schema {getattr(schema, 'name', None)!r}: "
                         f"expected JSON or {METRICS_SCHEMA_NAME} protobuf")
    return decode


@dataclass(frozen=True)
class McapRun:
    """What a recording holds: schema name per topic, decoded messages per topic as
    (log_time_ns, message) in file order, metadata records and attachments."""

    schema_by_topic: dict[str, str]
    messages: dict[str, list[tuple[int, Any]]]
    metadata: dict[str, dict[str, str]]
    attachments: dict[str, bytes]
    message_count: int


def check_data_section(fh) -> None:
    """Read the file's records in order (chunks left compressed), so the data section's CRC in
    DataEnd is checked: the seeking reader checks only the chunks' and attachments' CRCs, and a
    flipped byte in a record outside them (a metadata record: the run's id, the versions) would
    otherwise go unseen."""
    from mcap.stream_reader import StreamReader

    fh.seek(0)
    for _ in StreamReader(fh, validate_crcs=True, emit_chunks=True).records:
        pass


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
                                 decoder_factories=[_MetricsDecoderFactory(), ProtobufDecoderFactory(),
                                                    _JsonDecoderFactory()])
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
            check_data_section(fh)
    except InputError:
        raise
    # Corrupt bytes surface from the container parser, the decompressor, protobuf or JSON as
    # many unrelated exception types; each means the same thing to the caller.
    except Exception as exc:  # noqa: BLE001
        raise InputError(str(path), "<file>", "a complete MCAP file with valid CRCs",
                         f"{type(exc).__name__}: {exc}") from None
    return McapRun(schema_by_topic, messages, metadata, attachments, count)
