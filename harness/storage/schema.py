"""The fixed Arrow schemas of the three stored tables and their units.

Every table has a fixed column set so part files of all batches share one schema (the queries
and the dashboards rely on it). The `runs` table adds the caller's scalar metrics and oracle
results, declared once per campaign in a `RunColumns` so that their set and types do not drift
between batches either.

Float precision: step-wise floats are float32. Positions are kept relative to the scenario origin,
where float32 has a spacing of 7.6e-6 nm (1.4 cm) up to 128 nm and 6.1e-5 nm (11 cm) up to
1024 nm; the smallest distance threshold in use (a 30 m collision radius, REFERENCE.md section 3)
is 0.016 nm, three orders of magnitude above that error, so float64 would double the largest
columns for nothing. Times (<= 1440 min) have a spacing of at most 1.2e-4 min (7 ms); `step` is
an exact integer index for joins. The caller's per-run metrics stay float64 (regression records
compare them at 1e-9). The oracle verdict columns (`oracle_<name>_margin`, `_t_min`) are float32:
they are the query copies of what `oracles_json` holds at full precision, 28 columns of a 14-oracle
profile (0.35 MB of a 10,000-run night's runs table as float64); a margin up to 1,000 units keeps
6.1e-5 of them, and a time up to 1,440 min 1.2e-4 min.
"""

from __future__ import annotations

import functools
import json
import re
from dataclasses import dataclass
from enum import Enum
from importlib import metadata as importlib_metadata
from typing import Any, Iterable, Mapping

import pyarrow as pa

from mvff.errors import InputError

# 2: runs record the oracle profile (name and hash) that judged them.
# 3: runs record the navigator's spec, version and params hash; steps the commanded speed and
#    the navigator's diagnostics.
# 4: runs record their trajectory digest and whether their steps are kept (--steps).
# 5: the oracle verdict columns are float32; oracles_json's results leave out the scenario id
#    (the row's own, as the batch row "run" already was).
STORAGE_FORMAT_VERSION = 5
PARTITION_KEYS = ("campaign", "encounter")
# Partition values and part names become path components: keep them portable and unambiguous.
PATH_TOKEN_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,127}$")
METRIC_NAME_PATTERN = re.compile(r"^[a-z][a-z0-9_]{0,62}$")

CATEGORY = pa.dictionary(pa.int32(), pa.string())


class Table(str, Enum):
    RUNS = "runs"
    STEPS = "steps"
    TARGET_STEPS = "target_steps"


class ColumnType(str, Enum):
    """Types a caller's run-level metric column may have."""

    FLOAT64 = "float64"
    INT64 = "int64"
    BOOL = "bool"
    STRING = "string"

    @property
    def arrow(self) -> pa.DataType:
        return {"float64": pa.float64(), "int64": pa.int64(), "bool": pa.bool_(), "string": pa.string()}[self.value]


# Longest suffix first: `yaw_rate_deg_per_min` must not be read as minutes.
_UNIT_SUFFIXES = (
    ("_deg_per_min", "deg/min"),
    ("_nm_per_min", "nm/min"),
    ("_per_min", "1/min"),
    ("_nm", "nm"),
    ("_min", "min"),
    ("_deg", "deg"),
    ("_kn", "kn"),
    ("_m", "m"),
    ("_s", "s"),
)


def unit_of(column: str) -> str:
    """The unit a column name carries by its suffix ('' when it is dimensionless or a label)."""
    for suffix, unit in _UNIT_SUFFIXES:
        if column.endswith(suffix):
            return unit
    return ""


@dataclass(frozen=True)
class Column:
    name: str
    type: pa.DataType
    unit: str = ""
    note: str = ""

    @property
    def field(self) -> pa.Field:
        meta = {"unit": self.unit}
        if self.note:
            meta["note"] = self.note
        return pa.field(self.name, self.type, nullable=True, metadata=meta)


F32 = pa.float32()

STEP_COLUMNS: tuple[Column, ...] = (
    Column("part_id", CATEGORY, note="the batch part that stored this row (dedupe key)"),
    Column("run_id", CATEGORY),
    Column("step", pa.int32(), note="index into the run's time axis"),
    Column("t_min", F32, "min"),
    Column("north_nm", F32, "nm", "own ship, north of the scenario origin"),
    Column("east_nm", F32, "nm", "own ship, east of the scenario origin"),
    Column("heading_deg", F32, "deg", "compass, clockwise from north"),
    Column("surge_kn", F32, "kn", "body-fixed forward speed"),
    Column("sway_kn", F32, "kn", "body-fixed starboard speed"),
    Column("yaw_rate_deg_per_min", F32, "deg/min"),
    Column("psi_tk_deg", F32, "deg", "track-keeping heading command, compass"),
    Column("psi_ca_deg", F32, "deg", "collision-avoidance offset, + = starboard"),
    Column("psi_d_deg", F32, "deg", "desired heading, compass"),
    Column("rudder_deg", F32, "deg", "+ = starboard"),
    Column("mode", CATEGORY, note="GuidanceMode label"),
    Column("leg_index", pa.int16(), note="active route leg"),
    Column("cross_track_nm", F32, "nm", "+ = starboard of the active leg"),
    Column("speed_cmd_kn", F32, "kn", "speed commanded by the navigator; NaN = none (service speed)"),
    # One map column, so any navigator's diagnostics are stored under their own names without a
    # schema change per navigator, on the step row they belong to (DuckDB: diagnostics['name']).
    Column("diagnostics", pa.map_(pa.string(), F32),
           note="the navigator's named diagnostics at this step (Command.diagnostics); units by name"),
)

TARGET_STEP_COLUMNS: tuple[Column, ...] = (
    Column("part_id", CATEGORY, note="the batch part that stored this row (dedupe key)"),
    Column("run_id", CATEGORY),
    Column("target_id", CATEGORY, note="obstacle id from the scenario"),
    Column("step", pa.int32(), note="index into the run's time axis"),
    Column("t_min", F32, "min"),
    Column("north_nm", F32, "nm", "target, north of the scenario origin"),
    Column("east_nm", F32, "nm", "target, east of the scenario origin"),
    Column("course_deg", F32, "deg", "compass; 0 for a static obstacle"),
    Column("speed_kn", F32, "kn"),
    Column("distance_nm", F32, "nm", "range from own ship"),
    Column("dcpa_nm", F32, "nm", "predicted distance at CPA, constant velocities"),
    Column("tcpa_min", F32, "min", "time to CPA, constant velocities; < 0 = CPA passed"),
    Column("target_encounter", CATEGORY,
           note="encounter type of this target (named apart from the run's partition key 'encounter')"),
)

RUN_CORE_COLUMNS: tuple[Column, ...] = (
    Column("part_id", CATEGORY, note="the batch part that stored this row (dedupe key)"),
    Column("run_id", pa.string()),
    Column("scenario_id", pa.string()),
    Column("scenario_json", pa.string(), note="Scenario.canonical_json()"),
    Column("navigator", CATEGORY, note="the navigator's name (Navigator.name)"),
    Column("navigator_spec", pa.string(), note="the spec it was loaded by (scenario own_ship.navigator.kind)"),
    Column("navigator_version", pa.string(), note="Navigator.version"),
    Column("navigator_params_hash", pa.string(), note="12 hex of its validated params"),
    Column("navigator_config_hash", pa.string()),
    Column("rule_base", pa.string(), note="name of the fuzzy rule base (mvff/data/rule_bases/)"),
    Column("rule_base_hash", pa.string()),
    Column("code_version", pa.string()),
    Column("oracles_name", pa.string(), note="name of the oracle profile that judged the run"),
    Column("oracles_hash", pa.string(), note="OracleConfig.hash: 12 hex of its thresholds"),
    Column("seed", pa.int64()),
    Column("n_targets", pa.int32()),
)
ORACLES_JSON_COLUMN = Column("oracles_json", pa.string(), note="the full oracle result list, JSON")
TARGETS_JSON_COLUMN = Column("targets_json", pa.string(),
                             note="per-target measurements (harness.metrics.STORED_TARGET_METRICS), JSON")
# Appended after the JSON columns (older datasets read it as NULL): harness.degenerate.label.
DEGENERATE_COLUMN = Column("degenerate", pa.string(),
                           note="targets starting inside the collision distance, or inside the minimum passing "
                                "distance on a closing course (harness.degenerate): 'T1:collision;...'; NULL = none")
# Appended after targets_json (older parts lack them: the views read NULL there).
RUN_STEPS_COLUMNS: tuple[Column, ...] = (
    Column("trajectory_digest", pa.string(),
           note="harness.storage.digest of the run's trajectory; a re-simulation must give it again"),
    Column("steps_kept", pa.bool_(), note="its steps and target_steps rows are stored (--steps)"),
)
RUN_PROVENANCE_KEYS = ("run_id", "navigator_config_hash", "rule_base", "rule_base_hash", "code_version",
                       "oracles_name", "oracles_hash")
RUN_DERIVED_KEYS = ("scenario_id", "scenario_json", "navigator", "navigator_spec", "navigator_version",
                    "navigator_params_hash", "seed", "n_targets")


@functools.lru_cache(maxsize=1024)     # a few dozen names, looked up per result of every stored run
def oracle_token(name: str) -> str:
    """Oracle name as a column-name token: 'rule14-head-on' -> 'rule14_head_on'."""
    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")


@dataclass(frozen=True)
class RunColumns:
    """The campaign's run-level columns beyond the fixed core: scalar metrics and oracles.

    metrics: (column name, type) pairs; names carry units (`min_distance_nm`).
    oracles: oracle names; each becomes `oracle_<token>_passed` (bool), `_margin` (float32)
    and `_t_min` (float32) columns, plus one `oracles_json` column with the full list.

    A run may carry several results of one oracle (one per target): the columns then hold the
    run's verdict, passed = all applicable results passed, margin = the smallest margin and
    t_min = the time of the result with that margin (first violation). Results marked
    `applicable: false` are left out; an oracle with no applicable result is NULL in all three
    columns, so pass rates count only runs where it applied.
    """

    metrics: tuple[tuple[str, ColumnType], ...] = ()
    oracles: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        reserved = {c.name for c in RUN_CORE_COLUMNS + RUN_STEPS_COLUMNS} | {
            ORACLES_JSON_COLUMN.name, TARGETS_JSON_COLUMN.name, DEGENERATE_COLUMN.name, *PARTITION_KEYS, "oracles",
            "targets"}
        names = [name for name, _ in self.metrics]
        for name in names:
            if not METRIC_NAME_PATTERN.match(name) or name in reserved or name.startswith("oracle_"):
                raise InputError("RunColumns", "metrics", "snake_case names that are not core columns "
                                 "and do not start with 'oracle_'", name)
        if len(set(names)) != len(names):
            raise InputError("RunColumns", "metrics", "unique names", names)
        tokens = [oracle_token(o) for o in self.oracles]
        if len(set(tokens)) != len(tokens) or not all(tokens):
            raise InputError("RunColumns", "oracles", "names that differ as column tokens", list(self.oracles))

    @classmethod
    def from_rows(cls, rows: Iterable[Mapping[str, Any]]) -> "RunColumns":
        """Infer the columns from sample rows (use once per campaign, then reuse the result)."""
        metrics: dict[str, ColumnType] = {}
        oracles: dict[str, None] = {}
        skip = set(RUN_PROVENANCE_KEYS) | set(RUN_DERIVED_KEYS)
        for row in rows:
            for key, value in row.items():
                if key in ("targets", DEGENERATE_COLUMN.name):
                    continue
                if key == "oracles":
                    for o in value or ():
                        oracles[str(oracle_as_dict(o)["name"])] = None
                elif key not in skip and key not in metrics and value is not None:
                    metrics[key] = _infer_type(key, value)
        return cls(tuple(metrics.items()), tuple(oracles))

    def columns(self) -> tuple[Column, ...]:
        cols = [Column(name, kind.arrow, unit_of(name)) for name, kind in self.metrics]
        for name in self.oracles:
            tok = oracle_token(name)
            cols.append(Column(f"oracle_{tok}_passed", pa.bool_(), note=f"oracle '{name}'"))
            cols.append(Column(f"oracle_{tok}_margin", F32, note=f"oracle '{name}', in the oracle's units"))
            cols.append(Column(f"oracle_{tok}_t_min", F32, "min", f"oracle '{name}'"))
        return tuple(cols)


def _infer_type(key: str, value: Any) -> ColumnType:
    if isinstance(value, bool):
        return ColumnType.BOOL
    if isinstance(value, int):
        return ColumnType.INT64
    if isinstance(value, float):
        return ColumnType.FLOAT64
    if isinstance(value, str):
        return ColumnType.STRING
    # numpy scalars
    if hasattr(value, "dtype"):
        kind = value.dtype.kind
        return {"b": ColumnType.BOOL, "i": ColumnType.INT64, "u": ColumnType.INT64,
                "f": ColumnType.FLOAT64}.get(kind, ColumnType.STRING)
    raise InputError("run_rows", key, "a scalar metric (bool, int, float or str)", type(value).__name__)


def oracle_as_dict(result: Any) -> dict[str, Any]:
    """An oracle result (dict, dataclass or pydantic model) as a plain dict."""
    if isinstance(result, Mapping):
        out = dict(result)
    elif hasattr(result, "to_dict"):
        out = result.to_dict()
    elif hasattr(result, "model_dump"):
        out = result.model_dump(mode="json")
    else:
        import dataclasses

        if not dataclasses.is_dataclass(result):
            raise InputError("run_rows", "oracles", "a list of dicts, dataclasses or pydantic models",
                             type(result).__name__)
        out = dataclasses.asdict(result)
    if "name" in out:
        # str(StrEnum member) is "Class.MEMBER" before Python 3.11's StrEnum: use the value.
        out["name"] = getattr(out["name"], "value", out["name"])
    return out


def versions() -> dict[str, str]:
    return dict(_versions())


@functools.lru_cache(maxsize=1)
def _versions() -> tuple[tuple[str, str], ...]:
    # Cached: importlib.metadata reads the installed metadata files (about 12 ms a call), and a
    # process's installed versions do not change while it runs.
    def v(dist: str) -> str:
        try:
            return importlib_metadata.version(dist)
        except importlib_metadata.PackageNotFoundError:
            return "unknown"

    return (("storage_format", str(STORAGE_FORMAT_VERSION)), ("mvff", v("mvff")), ("pyarrow", pa.__version__))


def table_schema(table: Table, columns: tuple[Column, ...]) -> pa.Schema:
    """Arrow schema with per-field units and table-level units and versions in the metadata."""
    meta = {
        "mvff.table": table.value,
        "mvff.storage_format_version": str(STORAGE_FORMAT_VERSION),
        "mvff.units": json.dumps({c.name: c.unit for c in columns}, sort_keys=True),
        "mvff.versions": json.dumps(versions(), sort_keys=True),
        "mvff.partitioning": "hive: " + "/".join(f"{k}=<{k}>" for k in PARTITION_KEYS),
    }
    return pa.schema([c.field for c in columns], metadata=meta)


def steps_schema() -> pa.Schema:
    return table_schema(Table.STEPS, STEP_COLUMNS)


def target_steps_schema() -> pa.Schema:
    return table_schema(Table.TARGET_STEPS, TARGET_STEP_COLUMNS)


def run_columns_all(spec: RunColumns) -> tuple[Column, ...]:
    return (RUN_CORE_COLUMNS + spec.columns() + (ORACLES_JSON_COLUMN, TARGETS_JSON_COLUMN, DEGENERATE_COLUMN)
            + RUN_STEPS_COLUMNS)


def runs_schema(spec: RunColumns) -> pa.Schema:
    return table_schema(Table.RUNS, run_columns_all(spec))


def categorical_columns(schema: pa.Schema) -> list[str]:
    """Columns that get Parquet dictionary encoding (REFERENCE.md section 6: restrict it to these
    so BYTE_STREAM_SPLIT can take effect on the floats)."""
    cats = [f.name for f in schema if pa.types.is_dictionary(f.type)]
    if schema.metadata and schema.metadata.get(b"mvff.table") == b"runs":
        # Few distinct values per file even though they are plain strings.
        cats += [n for n in ("navigator_config_hash", "rule_base", "rule_base_hash", "code_version", "oracles_name",
                              "oracles_hash") if n in schema.names]
    return cats


def float_columns(schema: pa.Schema) -> list[str]:
    return [f.name for f in schema if pa.types.is_floating(f.type)]


def check_path_token(value: str, source: str, field: str) -> str:
    if not isinstance(value, str) or not PATH_TOKEN_PATTERN.match(value):
        raise InputError(source, field, "a name of letters, digits, '.', '_' or '-' "
                         "starting with a letter or digit (at most 128 characters)", value)
    return value


# --- the witness labels (harness.witness.store): their own table beside the runs, keyed by
# (campaign, run_id), because run parts are never rewritten and a stored campaign can be labelled
# later; the query layer joins WITNESS_RUN_COLUMNS onto the `runs` view.
WITNESS_TABLE = "witness"
WITNESS_COLUMNS: tuple[Column, ...] = (
    Column("run_id", pa.string()),
    Column("scenario_id", pa.string()),
    Column("navigator", pa.string(), note="the navigator whose failed run is labelled"),
    Column("witness_label", pa.string(), note="avoidable (a manoeuvre passes every applicable oracle) or unavoidable"),
    Column("witness_spec", pa.string(), note="manoeuvre {params}: the witness, or the closest candidate"),
    Column("witness_margins_json", pa.string(), note="worst margin per applicable oracle of that manoeuvre, JSON"),
    Column("witness_failed_oracles", pa.string(), note="oracles the closest candidate fails (unavoidable), comma-separated"),
    Column("witness_candidates", pa.int32(), note="candidates tried for the encounter"),
    Column("witness_replay", pa.string(), note="the witness scenario file, relative to the run directory"),
)
WITNESS_RUN_COLUMNS = ("witness_label", "witness_spec", "witness_margins_json", "witness_failed_oracles",
                       "witness_replay")


def witness_schema() -> pa.Schema:
    return table_schema_named(WITNESS_TABLE, WITNESS_COLUMNS)


def table_schema_named(name: str, columns: tuple[Column, ...]) -> pa.Schema:
    return pa.schema([c.field for c in columns], metadata={"mvff.table": name,
                                                           "mvff.storage_format_version": str(STORAGE_FORMAT_VERSION)})
