"""The metrics channel as protobuf (format 4): its schema, its encoding and its decoding to the
JSON form's dict.

Formats 2 and 3 sent each step's metrics as JSON text (`METRICS_JSON_SCHEMA`): formatting about
5,000 doubles a run as shortest-repr text was the largest part of a recording's encoding left.
Format 4 sends the same values as protobuf (`mvff.RunMetrics`, a schema written into each file,
as Foxglove's Plot and Raw Messages panels read any schema'd channel), the doubles as their 8
bytes. The content is the same: `metrics_dict` decodes a message to exactly the dict `json.loads`
gives for the JSON form of the same step (shortest-repr text reads back to the same double), key
order included, and `recording_state` compares the two forms through it.

JSON null (a non-finite value, no speed command, no target) is an absent field: every number
is a proto3 `optional`, written whenever it is finite, zero included. The navigator's
diagnostics are a nested message with one optional field per name the batch reports; a name
absent at a step is left out of that step's dict, as the JSON form leaves it out. A name must be
a protobuf identifier (`[A-Za-z_][A-Za-z0-9_]*`: the process protocol's names,
`mvff.navigators.protocol.DIAGNOSTIC_NAME_PATTERN`, are; an in-process navigator's are checked
here), and each field's JSON name is its own name, so names such as `x_1` and `x1`, which
protobuf's default camel-case JSON names would make clash, both stay. Field numbers: the JSON
form's keys in order, from 1. Every schema is loaded into a fresh descriptor pool once, when it
is first built, so a schema a reader would refuse is an error here, naming the names.
"""

from __future__ import annotations

import functools
import re
from typing import Any

from harness.storage.topics import METRICS_SCHEMA_NAME
from mvff.errors import InputError

__all__ = ["FIELDS", "NUMBER", "TARGET_FIELDS", "TARGET_NUMBER", "metrics_dict", "schema_bytes"]

# (name, kind) in the JSON form's key order; kind: "double" (optional), "string" (optional),
# "text" (a string never null), "int" (int32), "diagnostics", "targets".
FIELDS = (
    ("t_min", "double"), ("heading_deg", "double"), ("surge_kn", "double"), ("speed_over_ground_kn", "double"),
    ("course_over_ground_deg", "double"), ("rudder_deg", "double"), ("psi_tk_deg", "double"),
    ("psi_ca_deg", "double"), ("psi_d_deg", "double"), ("cross_track_nm", "double"), ("speed_cmd_kn", "double"),
    ("diagnostics", "diagnostics"), ("mode", "text"), ("mode_code", "int"), ("nearest_target_id", "string"),
    ("nearest_distance_nm", "double"), ("nearest_dcpa_nm", "double"), ("nearest_tcpa_min", "double"),
    ("targets", "targets"),
)
TARGET_FIELDS = (("id", "text"), ("encounter", "string"), ("distance_nm", "double"), ("dcpa_nm", "double"),
                 ("tcpa_min", "double"))
NUMBER = {name: i + 1 for i, (name, _) in enumerate(FIELDS)}
TARGET_NUMBER = {name: i + 1 for i, (name, _) in enumerate(TARGET_FIELDS)}
_PACKAGE, _MESSAGE = METRICS_SCHEMA_NAME.rsplit(".", 1)
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _message_proto(d, name: str, fields, nested=()):
    F = d.FieldDescriptorProto
    kinds = {"double": (F.TYPE_DOUBLE, True), "string": (F.TYPE_STRING, True), "text": (F.TYPE_STRING, False),
             "int": (F.TYPE_INT32, False)}
    msg = d.DescriptorProto(name=name)
    for number, (field, kind) in enumerate(fields, start=1):
        if kind in kinds:
            ftype, optional = kinds[kind]
            f = msg.field.add(name=field, json_name=field, number=number, type=ftype, label=F.LABEL_OPTIONAL)
            if optional:       # proto3 optional: explicit presence through a synthetic oneof
                f.proto3_optional = True
                f.oneof_index = len(msg.oneof_decl)
                msg.oneof_decl.add(name=f"_{field}")
        else:
            sub = {"diagnostics": "Diagnostics", "targets": "Target"}[kind]
            msg.field.add(name=field, json_name=field, number=number, type=F.TYPE_MESSAGE,
                          type_name=f".{_PACKAGE}.{_MESSAGE}.{sub}",
                          label=F.LABEL_REPEATED if kind == "targets" else F.LABEL_OPTIONAL)
    msg.nested_type.extend(nested)
    return msg


@functools.lru_cache(maxsize=64)
def schema_bytes(diagnostic_names: tuple[str, ...]) -> bytes:
    """The FileDescriptorSet of `mvff.RunMetrics` for a batch reporting these diagnostics."""
    from google.protobuf import descriptor_pb2 as d
    from google.protobuf.descriptor_pool import DescriptorPool

    bad = [n for n in diagnostic_names if not _IDENTIFIER.fullmatch(n)]
    if bad:
        raise InputError("the navigator's diagnostics", "name", "protobuf identifiers ([A-Za-z_][A-Za-z0-9_]*) "
                         "for the recording's metrics", bad)
    diagnostics = _message_proto(d, "Diagnostics", [(n, "double") for n in diagnostic_names])
    target = _message_proto(d, "Target", TARGET_FIELDS)
    top = _message_proto(d, _MESSAGE, FIELDS, nested=(diagnostics, target))
    fd = d.FileDescriptorProto(name="mvff/run_metrics.proto", package=_PACKAGE, syntax="proto3", message_type=[top])
    try:
        DescriptorPool().Add(fd)
    except (TypeError, ValueError) as exc:   # what upb says of a descriptor it refuses
        raise InputError("the navigator's diagnostics", "name", "names a protobuf schema accepts",
                         f"{list(diagnostic_names)}: {exc}") from None
    return d.FileDescriptorSet(file=[fd]).SerializeToString(deterministic=True)


def _value(message, field) -> Any:
    if field.has_presence and not message.HasField(field.name):
        return None
    return getattr(message, field.name)


def _plain(message) -> dict[str, Any]:
    return {f.name: _value(message, f) for f in message.DESCRIPTOR.fields}


def metrics_dict(message) -> dict[str, Any]:
    """A decoded `mvff.RunMetrics` as the JSON form's dict: absent numbers and strings are None,
    diagnostics hold only the names reported, targets are dicts."""
    out: dict[str, Any] = {}
    for f in message.DESCRIPTOR.fields:
        if f.name == "diagnostics":
            diag = message.diagnostics
            out["diagnostics"] = {g.name: getattr(diag, g.name) for g in diag.DESCRIPTOR.fields if diag.HasField(g.name)}
        elif f.name == "targets":
            out["targets"] = [_plain(t) for t in message.targets]
        else:
            out[f.name] = _value(message, f)
    return out
