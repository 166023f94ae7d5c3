"""The out-of-process navigator protocol, version 1: its messages as strict pydantic models.

One JSON object per line over the child's stdin (mvff -> navigator) and stdout (navigator ->
mvff), in lockstep: mvff sends a request and waits for its one reply before it sends the next.
docs/navigator_protocol.md describes every message, its units, frame and signs, an example
exchange and the versioning rule; the models below are the schema that both documents and
checks them.

Units at this edge are the user-facing ones: positions in nautical miles north and east of the
scenario's origin, compass degrees (0 = north, clockwise), speeds in knots, time in minutes.
mvff converts to and from its internal units (radians, nm/min) in mvff.navigators.process only.

Replies are validated strictly (unknown keys, a string where a number belongs, NaN, a missing
field are errors): a navigator that is misread would be tested on commands it never gave.
"""

from __future__ import annotations

from enum import Enum
from typing import Annotated, Any, Literal

from pydantic import Field, StringConstraints

# The bound of a commanded speed is mvff.navigators.commands' (one check for both navigator kinds).
from mvff.navigators.commands import MAX_SPEED_KN
from mvff.navigators.modes import GuidanceMode
from mvff.strict import StrictTypesModel

PROTOCOL_VERSION = 1

# Diagnostics become stored columns and MCAP fields: short lower-case identifiers, few of them.
DIAGNOSTIC_NAME_PATTERN = r"^[a-z][a-z0-9_]{0,63}$"
MAX_DIAGNOSTICS = 32
MAX_ERROR_MESSAGE_CHARS = 2000


class _Message(StrictTypesModel):
    """A wire message read as it came: no type conversion, no unknown key, no NaN."""


Finite = Annotated[float, Field(allow_inf_nan=False)]
NonNegativeInt = Annotated[int, Field(ge=0)]
DiagnosticName = Annotated[str, StringConstraints(pattern=DIAGNOSTIC_NAME_PATTERN)]


class MessageType(str, Enum):
    """The `type` of every message, both directions."""

    HELLO = "hello"
    RESET = "reset"
    READY = "ready"
    STEP = "step"
    COMMAND = "command"
    SHUTDOWN = "shutdown"
    ERROR = "error"


class CommandMode(str, Enum):
    """What produced a heading command (optional in a reply); stored as the run's guidance mode."""

    TRACK_KEEPING = "track-keeping"
    ESCAPE = "escape"
    COLLISION_AVOIDANCE = "collision-avoidance"

    @property
    def guidance_mode(self) -> GuidanceMode:
        return GuidanceMode[self.name]


# --- mvff -> navigator ----------------------------------------------------------------------


class Hello(_Message):
    """The first message: the protocol version mvff speaks and the navigator it expects."""

    type: Literal["hello"] = "hello"
    protocol: int = PROTOCOL_VERSION
    mvff_version: str
    navigator: str
    navigator_version: str


class RunSpec(_Message):
    """One run of a batch: its row (the index used in every later message), its scenario and
    the navigator parameters read from the scenario file."""

    row: NonNegativeInt
    scenario_id: str
    seed: int
    dt_min: Finite
    duration_min: Finite
    params: dict[str, Any]


class Reset(_Message):
    """Start of a batch of runs: every row's state starts afresh."""

    type: Literal["reset"] = "reset"
    batch: NonNegativeInt
    runs: list[RunSpec]


class Point(_Message):
    north_nm: Finite
    east_nm: Finite


class OwnShip(_Message):
    north_nm: Finite
    east_nm: Finite
    heading_deg: Finite          # compass, [0, 360)
    course_deg: Finite           # over ground, compass, [0, 360)
    speed_kn: Finite             # over ground
    service_speed_kn: Finite     # the speed the ship runs at when no speed is commanded


class Leg(_Message):
    """The active route leg: from `start` to `end` (the next waypoint)."""

    start: Point
    end: Point
    length_nm: Finite
    along_nm: Finite             # progress along the leg from its start
    cross_track_nm: Finite       # signed distance from the track line, + = starboard of it
    to_end_nm: Finite            # distance to the next waypoint


class Target(_Message):
    id: str
    north_nm: Finite
    east_nm: Finite
    course_deg: Finite           # over ground, compass, [0, 360)
    speed_kn: Finite             # over ground


class RowObservation(_Message):
    row: NonNegativeInt
    scenario_id: str
    t_min: Finite                # since the start of the run
    own: OwnShip
    leg: Leg
    targets: list[Target]


class Step(_Message):
    """One guidance step of the rows still running (in ascending row order)."""

    type: Literal["step"] = "step"
    batch: NonNegativeInt
    step: NonNegativeInt         # 0, 1, 2, ... since the batch's reset
    rows: list[RowObservation]


class Shutdown(_Message):
    """The last message: the navigator exits (no reply)."""

    type: Literal["shutdown"] = "shutdown"


# --- navigator -> mvff ----------------------------------------------------------------------


class HelloReply(_Message):
    type: Literal["hello"]
    protocol: int
    name: str
    version: str


class Ready(_Message):
    type: Literal["ready"]
    batch: NonNegativeInt


class RowCommand(_Message):
    row: NonNegativeInt
    heading_deg: Finite                                   # desired heading, compass (any angle)
    speed_kn: Annotated[float, Field(ge=0.0, le=MAX_SPEED_KN, allow_inf_nan=False)] | None = None
    mode: Annotated[CommandMode, Field(strict=False)] | None = None
    diagnostics: Annotated[dict[DiagnosticName, Finite | None], Field(max_length=MAX_DIAGNOSTICS)] = {}


class CommandReply(_Message):
    type: Literal["command"]
    batch: NonNegativeInt
    step: NonNegativeInt
    commands: list[RowCommand]


class ErrorReply(_Message):
    """The navigator cannot go on: mvff stops the batch with this message."""

    type: Literal["error"]
    message: Annotated[str, StringConstraints(max_length=MAX_ERROR_MESSAGE_CHARS)]


# The reply each request expects (Shutdown has none).
REPLY_TO: dict[MessageType, tuple[MessageType, type[_Message]]] = {
    MessageType.HELLO: (MessageType.HELLO, HelloReply),
    MessageType.RESET: (MessageType.READY, Ready),
    MessageType.STEP: (MessageType.COMMAND, CommandReply),
}

REQUESTS: dict[MessageType, type[_Message]] = {
    MessageType.HELLO: Hello, MessageType.RESET: Reset, MessageType.STEP: Step,
    MessageType.SHUTDOWN: Shutdown,
}
REPLIES: dict[MessageType, type[_Message]] = {
    MessageType.HELLO: HelloReply, MessageType.READY: Ready, MessageType.COMMAND: CommandReply,
    MessageType.ERROR: ErrorReply,
}


def encode(message: _Message) -> bytes:
    """One line of the protocol: compact JSON, keys in schema order, floats as shortest repr
    (which reads back to the same double, so the navigator sees mvff's numbers exactly)."""
    return message.model_dump_json().encode("utf-8") + b"\n"
