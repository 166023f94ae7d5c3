"""What a Foxglove user sees at every instant of a recording, rebuilt from its messages.

"The same content" of two recordings (format 2, `mcap_reference`, and formats 3 and 4,
`mcap_writer`) is defined here and nowhere else: at every log time of either file, once every
message logged at or before it is applied,

- the latest message of each per-step topic (frame transform, ships, fix, static scene) is the
  same bytes, and the latest metrics are the same dict, key order and every double included
  (JSON in formats 2 and 3, `mvff.RunMetrics` protobuf in format 4, both decoded by
  `mcap_reader.metrics_decoder`);
- the oracle log so far (the Log panel shows every message) is the same messages, in order;
- each past track is the same polyline: entity id, frame, colour, thickness, line type, pose
  and the same points, float for float (the positions are the simulator's float64, written as
  doubles by both writers, so exact);
- the own path is the same poses, exactly.

Entity and message timestamps of the tracks and path are not content: they are drawn in the
fixed `world` frame, where a timestamp selects no transform. A format 3 track is the part up to
the block boundary (its topic's latest message) joined at their shared point to the recent part
(the other topic's latest message), which is what a panel shows both while playing (an entity
replaces the one of its id on its topic) and after a seek (the latest message per topic).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.reader import make_reader

from harness.storage.mcap_reader import check_data_section, metrics_decoder
from harness.storage.topics import (
    TOPIC_FIX, TOPIC_METRICS, TOPIC_ORACLE_LOG, TOPIC_PATH, TOPIC_PATH_RECENT, TOPIC_SCENE_SHIPS,
    TOPIC_SCENE_STATIC, TOPIC_SCENE_TRACKS, TOPIC_SCENE_TRACKS_RECENT, TOPIC_TF,
)
from mvff.errors import InputError

__all__ = ["State", "difference_across_formats", "first_difference", "states"]

PLAIN_TOPICS = (TOPIC_TF, TOPIC_SCENE_STATIC, TOPIC_SCENE_SHIPS, TOPIC_FIX, TOPIC_METRICS)
_DECODED = (TOPIC_SCENE_TRACKS, TOPIC_SCENE_TRACKS_RECENT, TOPIC_PATH, TOPIC_PATH_RECENT)


@dataclass(frozen=True)
class State:
    """What is shown at one log time: latest bytes per per-step topic, the oracle log so far,
    the tracks {entity id: (attributes, points)} and the own path (poses)."""

    latest: tuple[tuple[str, bytes], ...]
    oracle_log: tuple[bytes, ...]
    tracks: tuple[tuple[str, tuple, tuple], ...]
    path: tuple[tuple[float, ...], ...]


def _xyz(p) -> tuple[float, float, float]:
    return (p.x, p.y, p.z)


def _pose(p) -> tuple[float, ...]:
    return (*_xyz(p.position), p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)


def _lines(scene) -> dict[str, tuple[tuple, tuple]]:
    out = {}
    for e in scene.entities:
        if len(e.lines) != 1:
            raise ValueError(f"track entity {e.id!r} has {len(e.lines)} lines, expected 1")
        line = e.lines[0]
        attrs = (e.frame_id, e.frame_locked, line.type, line.thickness, line.scale_invariant, _pose(line.pose),
                 (line.color.r, line.color.g, line.color.b, line.color.a))
        out[e.id] = (attrs, tuple(_xyz(p) for p in line.points))
    return out


def _joined(upto: tuple, recent: tuple, what: str) -> tuple:
    """A polyline's boundary part and recent part, joined at their shared point."""
    if not recent:
        return upto
    if upto and recent[0] != upto[-1]:
        raise ValueError(f"{what}: the recent part starts at {recent[0]}, not at the boundary part's end {upto[-1]}")
    return upto + recent[1:] if upto else recent


def _tracks(upto, recent) -> tuple:
    a = _lines(upto) if upto is not None else {}
    b = _lines(recent) if recent is not None else {}
    if recent is not None and a.keys() != b.keys():
        raise ValueError(f"track entities differ between the parts: {sorted(a)} and {sorted(b)}")
    out = []
    for eid in sorted(a):
        attrs, points = a[eid]
        if eid in b:
            if b[eid][0] != attrs:
                raise ValueError(f"track {eid!r}: the parts are drawn differently")
            points = _joined(points, b[eid][1], f"track {eid!r}")
        out.append((eid, attrs, points))
    return tuple(out)


def _path(upto, recent) -> tuple:
    if upto is None:
        return ()
    poses = tuple(_pose(p) for p in upto.poses)
    if recent is None:
        return (upto.frame_id, poses)
    if recent.frame_id != upto.frame_id:
        raise ValueError("path: the parts are in different frames")
    return (upto.frame_id, _joined(poses, tuple(_pose(p) for p in recent.poses), "path"))


def states(path: str | Path) -> list[tuple[int, State]]:
    """(log time, what is shown once every message at or before it is applied), per distinct
    log time of the file, in time order. Raises InputError naming the file when it cannot be
    read or its parts do not join."""
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

    path = Path(path)
    decode = ProtobufDecoderFactory()
    decoders: dict[int, Any] = {}
    latest: dict[str, bytes] = {}
    decoded: dict[str, Any] = {}
    log: list[bytes] = []
    out: list[tuple[int, State]] = []
    tracks: tuple = ()
    path_state: tuple = ()
    dirty = False

    def snapshot(t: int) -> None:
        nonlocal tracks, path_state, dirty
        if dirty:
            tracks = _tracks(decoded.get(TOPIC_SCENE_TRACKS), decoded.get(TOPIC_SCENE_TRACKS_RECENT))
            path_state = _path(decoded.get(TOPIC_PATH), decoded.get(TOPIC_PATH_RECENT))
            dirty = False
        out.append((t, State(tuple(sorted(latest.items())), tuple(log), tracks, path_state)))

    try:
        with open(path, "rb") as fh:
            reader = make_reader(fh, validate_crcs=True)
            summary = reader.get_summary()
            last_t = None
            for schema, channel, message in reader.iter_messages(log_time_order=True):
                t = message.log_time
                if last_t is not None and t != last_t:
                    snapshot(last_t)
                last_t = t
                topic = channel.topic
                if topic == TOPIC_METRICS:
                    if channel.id not in decoders:
                        decoders[channel.id] = metrics_decoder(channel.message_encoding, schema)
                    # repr of each double: exact, so equal text is equal values
                    latest[topic] = json.dumps(decoders[channel.id](message.data)).encode()
                elif topic in PLAIN_TOPICS:
                    latest[topic] = bytes(message.data)
                elif topic == TOPIC_ORACLE_LOG:
                    log.append(bytes(message.data))
                elif topic in _DECODED:
                    if channel.id not in decoders:
                        decoders[channel.id] = decode.decoder_for(channel.message_encoding, schema)
                    decoded[topic] = decoders[channel.id](message.data)
                    dirty = True
                else:
                    raise ValueError(f"unknown topic {topic!r}")
            if last_t is not None:
                snapshot(last_t)
            if summary is None:
                raise ValueError("no summary section (the file was not closed)")
            check_data_section(fh)
    except OSError as exc:
        raise InputError(str(path), "<file>", "a readable MCAP file", exc.strerror) from None
    # Corrupt bytes and parts that do not join surface as many exception types; each means the
    # recording does not show a well-defined content.
    except Exception as exc:  # noqa: BLE001
        raise InputError(str(path), "<file>", "a complete recording of format 2, 3 or 4",
                         f"{type(exc).__name__}: {exc}") from None
    return out


def first_difference(a: str | Path, b: str | Path) -> str | None:
    """None when the two recordings show the same content at every log time of either;
    otherwise the first time and what differs there."""
    sa, sb = states(a), states(b)
    times = sorted({t for t, _ in sa} | {t for t, _ in sb})
    ia = ib = 0
    cur_a = cur_b = None
    for t in times:
        while ia < len(sa) and sa[ia][0] <= t:
            cur_a = sa[ia][1]
            ia += 1
        while ib < len(sb) and sb[ib][0] <= t:
            cur_b = sb[ib][1]
            ib += 1
        if cur_a != cur_b:
            if cur_a is None or cur_b is None:
                return f"t={t} ns: only one recording has begun"
            for field in ("latest", "oracle_log", "tracks", "path"):
                if getattr(cur_a, field) != getattr(cur_b, field):
                    return f"t={t} ns: {field} differs"
    return None


def difference_across_formats(a: str | Path, b: str | Path, steps: int, max_points: int) -> str | None:
    """`first_difference` of two recordings of one run in different formats, except for a run of
    more than `max_points` steps: format 2 widened the tracks' stride as the run went on, where
    format 3 onwards keeps one stride for the whole run, so only their last states (and times)
    are compared."""
    if steps <= max_points:
        return first_difference(a, b)
    (t_a, end_a), (t_b, end_b) = states(a)[-1], states(b)[-1]
    fields = [f for f in ("latest", "oracle_log", "tracks", "path") if getattr(end_a, f) != getattr(end_b, f)]
    if fields or t_a != t_b:
        return f"at the end: {', '.join(fields) or 'the time'} differs"
    return None
