"""RunDataset: a Hive-partitioned Parquet store of runs, their steps and their target steps.

Layout under the root directory (one directory per table, Hive partitions inside):

    runs/campaign=<name>/encounter=<type>/<part_id>.parquet
    steps/campaign=<name>/encounter=<type>/<part_id>.parquet
    target_steps/campaign=<name>/encounter=<type>/<part_id>.parquet

`encounter` is the run's primary encounter type (supplied by the caller). One `write_batch` call
writes one part per table and partition, holding many runs; `part_id` (the caller's part name
plus a random writer token and a sequence number) is the same in the three tables and is also
stored as a column.

Nothing lost, nothing doubled:
- Each file is written under a temporary name and renamed (see `parts`), so no reader ever sees
  a partial file.
- A batch writes its `steps` and `target_steps` parts first and its `runs` parts last: a runs
  row is the commit record of that run's rows. If a write is interrupted, the runs it had not
  committed are absent from `runs` and from `existing_run_ids`, and their orphaned step rows are
  ignored by the readers, so a rerun that skips `existing_run_ids(campaign)` stores them again.
- A run id stored twice (a part written twice, two campaigns racing on the same runs) is read
  once: the views in `query` keep, for each run_id, the copy in the smallest part_id and only
  the step rows of that same part. Copies are equal by construction: a run id names the run's
  full identity (scenario, navigator config, seed).
- Concurrent writers never touch the same file: part names carry a per-writer random token.
- A unit (campaign, part name) is written under an exclusive lock (`unit_lock`); under it, the
  steps and target_steps parts a killed writer of that unit left without their runs part are
  deleted first (`remove_orphans`), so the raw tables hold no (run, step) twice, and two
  writers of the same unit (two campaigns into one directory) store it once.
"""

from __future__ import annotations

import itertools
import json
import math
import uuid
import contextlib
import fcntl
import functools
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pyarrow as pa

from mvff.errors import InputError
from mvff.navigators.registry import navigator_identity
from mvff.sim.trajectory import GuidanceMode, Trajectory

from harness.verdicts import oracle_verdicts
from harness.storage.digest import trajectory_digests
from harness.storage.parts import check_parts, corrupt, list_parts, read_part, write_part
from harness.storage.schema import (
    DEGENERATE_COLUMN,
    RUN_PROVENANCE_KEYS,
    RUN_DERIVED_KEYS,
    RunColumns,
    Table,
    check_path_token,
    oracle_as_dict,
    oracle_token,
    run_columns_all,
    runs_schema,
    steps_schema,
    target_steps_schema,
)

SOURCE = "RunDataset.write_batch"
TARGET_EXTRA_KEYS = ("encounter", "dcpa_nm", "tcpa_min")
# Never computed here: the evaluation's CPA (harness.oracles.evaluation.TargetCpa) is stored.
TARGET_CPA_KEYS = ("dcpa_nm", "tcpa_min")


@dataclass(frozen=True)
class BatchWritten:
    part_id: str
    run_ids: tuple[str, ...]
    skipped_run_ids: tuple[str, ...]
    files: tuple[Path, ...]
    n_step_rows: int
    n_target_step_rows: int


class RunDataset:
    """Writer and reader of a run dataset rooted at `root`.

    run_columns: the run-level metric and oracle columns. If None, they are inferred from the
    first batch this object writes and then held fixed for its later batches; pass them
    explicitly when several processes write one campaign so every part has the same schema.
    writer_token: makes part names unique per writer; a random one by default.
    """

    def __init__(self, root: str | Path, *, run_columns: RunColumns | None = None,
                 writer_token: str | None = None):
        self.root = Path(root)
        self._run_columns = run_columns
        self.writer_token = check_path_token(writer_token or uuid.uuid4().hex[:12], "RunDataset", "writer_token")
        if "-" in self.writer_token:  # part ids are split on '-' to find their part name
            raise InputError("RunDataset", "writer_token", "a token without '-'", self.writer_token)
        self._seq = itertools.count()

    @property
    def run_columns(self) -> RunColumns | None:
        return self._run_columns

    def declare_columns(self, columns: RunColumns) -> None:
        """Fix the runs table's columns before the first write (a later, different set is an error)."""
        if self._run_columns is None:
            self._run_columns = columns
        elif self._run_columns != columns:
            raise InputError(SOURCE, "run_columns", f"the columns already declared ({self._run_columns})", columns)

    def table_dir(self, table: Table | str) -> Path:
        return self.root / Table(table).value

    def part_files(self, table: Table | str, campaign: str | None = None) -> list[Path]:
        base = self.table_dir(table)
        if campaign is not None:
            base = base / f"campaign={check_path_token(campaign, 'RunDataset', 'campaign')}"
        return list_parts(base)

    # ----------------------------------------------------------------------------- reading

    def existing_run_ids(self, campaign: str) -> set[str]:
        """Run ids committed to `campaign` (read from the runs table only: see module doc)."""
        ids: set[str] = set()
        for path in self.part_files(Table.RUNS, campaign):
            try:
                st = path.stat()
            except OSError as exc:      # gone between the listing and now (a compaction's commit)
                raise corrupt(path, exc) from None
            ids.update(_part_run_ids(str(path), st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns))
        return ids

    def read(self, table: Table | str, *, campaign: str | None = None):
        """A table as a pandas DataFrame, deduplicated by run_id (via the query views)."""
        from harness.storage.query import query

        sql = f"SELECT * FROM {Table(table).value}"
        if campaign is not None:
            check_path_token(campaign, "RunDataset.read", "campaign")
            sql += f" WHERE campaign = '{campaign}'"
        order = "run_id" if Table(table) is Table.RUNS else (
            "run_id, step" if Table(table) is Table.STEPS else "run_id, target_id, step")
        return query(self.root, f"{sql} ORDER BY {order}")

    def verify(self, *, full: bool = True) -> None:
        """Raise InputError naming the first unreadable part file (full=True reads all pages)."""
        for table in Table:
            for err in check_parts(self.part_files(table), full=full):
                raise err

    # ----------------------------------------------------------------------------- writing

    def write_batch(
        self,
        trajectory: Trajectory,
        run_rows: Sequence[Mapping[str, Any]],
        *,
        campaign: str,
        encounter_by_run: Sequence[str],
        target_rows_extra: Mapping[str, np.ndarray],
        part_name: str = "batch",
        skip_existing: bool = False,
        keep_steps: Sequence[bool] | None = None,
    ) -> BatchWritten:
        """Store a batch of runs (only the active steps of each).

        run_rows[k] describes trajectory.scenarios[k]: run_id, navigator_config_hash,
        rule_base_hash, code_version, scalar metrics, and "oracles": a list of results (dicts,
        dataclasses or pydantic models with at least name and passed; margin and t_min optional),
        optionally "targets": a list of per-target measurement dicts (stored as targets_json),
        oracles_name and oracles_hash (the oracle profile that judged the run).
        scenario_id, scenario_json, navigator, seed and n_targets come from the scenario.
        target_rows_extra: "dcpa_nm" and "tcpa_min" (N, M, T), the predicted CPA of the run's
        evaluation (`BatchResult.cpa`; storage computes none of its own), and optionally
        "encounter" (N, M) or (N, M, T) per-target encounter types (None for unknown).
        skip_existing: leave out runs whose run_id is already committed to this campaign.
        keep_steps: per run, whether its steps and target_steps rows are stored (None: every
            run's); the runs table records it (`steps_kept`) and every run's trajectory digest.
        """
        check_path_token(campaign, SOURCE, "campaign")
        check_path_token(part_name, SOURCE, "part_name")
        n = trajectory.n_scenarios
        if len(run_rows) != n:
            raise InputError(SOURCE, "run_rows", f"one row per scenario ({n})", len(run_rows))
        encounters = [check_path_token(e, SOURCE, "encounter_by_run") for e in encounter_by_run]
        if len(encounters) != n:
            raise InputError(SOURCE, "encounter_by_run", f"one encounter type per scenario ({n})", len(encounters))
        extra = _check_extra(target_rows_extra, trajectory)
        run_ids = [_run_id(row, k) for k, row in enumerate(run_rows)]
        if len(set(run_ids)) != len(run_ids):
            dup = sorted({r for r in run_ids if run_ids.count(r) > 1})
            raise InputError(SOURCE, "run_rows.run_id", "unique run ids within a batch", dup[:5])

        keep_steps = np.ones(n, dtype=bool) if keep_steps is None else np.asarray(keep_steps, dtype=bool)
        if keep_steps.shape != (n,):
            raise InputError(SOURCE, "keep_steps", f"one bool per scenario ({n})", keep_steps.shape)
        with self.unit_lock(campaign, part_name):
            return self._write_locked(trajectory, run_rows, run_ids, encounters, extra, campaign=campaign,
                                      part_name=part_name, skip_existing=skip_existing, keep_steps=keep_steps)

    @contextlib.contextmanager
    def unit_lock(self, campaign: str, part_name: str):
        """An exclusive lock per (campaign, part name), held while that unit writes: a second
        writer of the same unit (two campaigns into one directory) waits, then finds the runs
        committed and skips them. flock locks die with their process, so a kill leaves none."""
        lock_dir = self.root / ".locks" / f"campaign={campaign}"
        try:
            lock_dir.mkdir(parents=True, exist_ok=True)
            fd = os.open(lock_dir / f"{part_name}.lock", os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            from harness.atomic_files import output_error
            raise output_error(lock_dir, exc) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            yield
        finally:
            os.close(fd)

    def remove_orphans(self, campaign: str, part_name: str) -> list[Path]:
        """Delete this unit's steps and target_steps parts whose runs part was never written (a
        writer killed between them), so the raw tables never hold a (run, step) twice. Call
        under `unit_lock`: no live writer of the unit can then be between its parts."""
        committed = {p.stem for p in self.part_files(Table.RUNS, campaign)}
        removed = []
        for table in (Table.STEPS, Table.TARGET_STEPS):
            for path in self.part_files(table, campaign):
                if path.stem not in committed and _part_name_of(path.stem) == part_name:
                    path.unlink(missing_ok=True)
                    removed.append(path)
        return removed

    def _write_locked(self, trajectory, run_rows, run_ids, encounters, extra, *, campaign: str,
                      part_name: str, skip_existing: bool, keep_steps: np.ndarray) -> BatchWritten:
        n = trajectory.n_scenarios
        self.remove_orphans(campaign, part_name)
        keep = np.ones(n, dtype=bool)
        if skip_existing:
            stored = self.existing_run_ids(campaign)
            keep = np.array([r not in stored for r in run_ids], dtype=bool)
        skipped = tuple(r for r, k in zip(run_ids, keep) if not k)
        idx = np.flatnonzero(keep)
        if idx.size == 0:
            return BatchWritten("", (), skipped, (), 0, 0)
        if idx.size < n:
            trajectory = trajectory.select(idx)
            run_rows = [run_rows[i] for i in idx]
            run_ids = [run_ids[i] for i in idx]
            encounters = [encounters[i] for i in idx]
            extra = {k: v[idx] for k, v in extra.items()}
            keep_steps = keep_steps[idx]

        if self._run_columns is None:
            self._run_columns = RunColumns.from_rows(run_rows)
        part_id = f"{part_name}-{self.writer_token}-{next(self._seq):04d}"

        active = trajectory.active()
        _check_modes(trajectory, active)      # every run's, whether or not its steps are kept
        # Only the kept runs' rows are built: a campaign keeps the steps of 10 runs of a 500-run
        # unit, and building every run's rows to filter them was about 3 % of its CPU.
        kept = active & keep_steps[:, None]
        steps, step_run = _steps_table(trajectory, run_ids, part_id, kept)
        tsteps, tstep_run = _target_steps_table(trajectory, run_ids, part_id, extra, kept)
        runs = _runs_table(trajectory, run_rows, run_ids, part_id, self._run_columns, keep_steps)

        enc = np.array(encounters, dtype=object)
        files: list[Path] = []
        # Steps first, runs last: a runs row commits its run (module docstring).
        for table, data, row_run in ((Table.STEPS, steps, step_run),
                                     (Table.TARGET_STEPS, tsteps, tstep_run),
                                     (Table.RUNS, runs, np.arange(len(run_ids)))):
            row_enc = enc[row_run] if len(row_run) else np.array([], dtype=object)
            for e in sorted(set(encounters)):
                sel = row_enc == e
                if not sel.any():
                    continue
                path = self.table_dir(table) / f"campaign={campaign}" / f"encounter={e}" / f"{part_id}.parquet"
                write_part(path, data.filter(pa.array(sel)))
                files.append(path)
        return BatchWritten(part_id, tuple(run_ids), skipped, tuple(files), steps.num_rows, tsteps.num_rows)


@functools.lru_cache(maxsize=2048)
def _part_run_ids(path: str, device: int, inode: int, size: int, mtime_ns: int) -> frozenset[str]:
    """The run ids of a runs part, read once per process for a given file. Each unit of a
    campaign checks every part committed before it, which made the reads grow with the square
    of the units (1,330 part reads for 20 units of 7 encounter kinds). A part's content changes
    only with a new file: parts are written under a temporary name and renamed into place, a
    compaction's too (`harness.nightly.gc`), so a file put in place has a new inode and mtime.
    What a cached read does not do again is verify the page checksums of a file read already
    in this process. About 70 ids a part: 2,048 parts hold about 15 MB."""
    return frozenset(read_part(Path(path), ["run_id"]).column("run_id").to_pylist())


def _part_name_of(part_id: str) -> str:
    # part_id = <part name>-<writer token (hex)>-<sequence>
    return part_id.rsplit("-", 2)[0]


# --------------------------------------------------------------------------------- builders


def _run_id(row: Mapping[str, Any], k: int) -> str:
    run_id = row.get("run_id")
    if not isinstance(run_id, str) or not run_id:
        raise InputError(SOURCE, f"run_rows[{k}].run_id", "a non-empty string", run_id)
    return run_id


def _check_extra(extra: Mapping[str, np.ndarray], traj: Trajectory) -> dict[str, np.ndarray]:
    n, m, t = traj.n_scenarios, traj.max_targets, traj.n_steps
    missing = [key for key in TARGET_CPA_KEYS if key not in extra]
    if missing:
        raise InputError(SOURCE, "target_rows_extra", f"the evaluation's CPA {TARGET_CPA_KEYS} "
                         f"(BatchResult.cpa), each of shape {(n, m, t)}", f"no {', '.join(missing)}")
    out: dict[str, np.ndarray] = {}
    for key, value in extra.items():
        if key not in TARGET_EXTRA_KEYS:
            raise InputError(SOURCE, "target_rows_extra", f"keys among {TARGET_EXTRA_KEYS}", key)
        arr = np.asarray(value)
        if key == "encounter":
            if arr.shape == (n, m):
                arr = np.broadcast_to(arr[:, :, None], (n, m, t))
            if arr.shape != (n, m, t):
                raise InputError(SOURCE, "target_rows_extra.encounter", f"shape {(n, m)} or {(n, m, t)}", arr.shape)
            out[key] = arr.astype(object)
        else:
            if arr.shape != (n, m, t):
                raise InputError(SOURCE, f"target_rows_extra.{key}", f"shape {(n, m, t)}", arr.shape)
            out[key] = arr.astype(float, copy=False)
    return out


def _category(values: Sequence[Any], indices: np.ndarray, mask: np.ndarray | None = None) -> pa.DictionaryArray:
    return pa.DictionaryArray.from_arrays(
        pa.array(indices.astype(np.int32), mask=mask), pa.array(list(values), type=pa.string()))


def _f32(x: np.ndarray) -> pa.Array:
    return pa.array(np.ascontiguousarray(x, dtype=np.float32))


def _mode_labels() -> list[str]:
    labels = [""] * (max(m.value for m in GuidanceMode) + 1)
    for m in GuidanceMode:
        labels[m.value] = m.label
    return labels


def _check_modes(traj: Trajectory, active: np.ndarray) -> None:
    """InputError unless every active step's mode is a GuidanceMode value."""
    labels = _mode_labels()
    modes = traj.mode[active].astype(np.int64)
    if modes.size and (modes.min() < 0 or modes.max() >= len(labels)):
        raise InputError(SOURCE, "trajectory.mode", f"GuidanceMode values 0..{len(labels) - 1}",
                         sorted(set(modes.tolist()) - set(range(len(labels)))))


def _steps_table(traj: Trajectory, run_ids: list[str], part_id: str,
                 steps: np.ndarray) -> tuple[pa.Table, np.ndarray]:
    """The steps `steps` (bool (N, T): the kept runs' active ones) as rows, and each row's
    run; their modes are checked already (`_check_modes`)."""
    labels = _mode_labels()
    n_idx, t_idx = np.nonzero(steps)
    mode = traj.mode[n_idx, t_idx].astype(np.int64)
    at = lambda a: a[n_idx, t_idx]  # noqa: E731
    arrays = [
        _category([part_id], np.zeros(n_idx.size)),
        _category(run_ids, n_idx),
        pa.array(t_idx.astype(np.int32)),
        _f32(traj.t_min[t_idx]),
        _f32(at(traj.own_north_nm)),
        _f32(at(traj.own_east_nm)),
        _f32(at(traj.own_heading_deg)),
        _f32(at(traj.own_surge_kn)),
        _f32(at(traj.own_sway_kn)),
        _f32(at(traj.own_yaw_rate_deg_per_min)),
        _f32(at(traj.psi_tk_deg)),
        _f32(at(traj.psi_ca_deg)),
        _f32(at(traj.psi_d_deg)),
        _f32(at(traj.rudder_deg)),
        _category(labels, mode),
        pa.array(at(traj.leg_index).astype(np.int16)),
        _f32(at(traj.cross_track_nm)),
        _f32(at(traj.speed_cmd_kn) if traj.speed_cmd_kn is not None else np.full(n_idx.size, np.nan)),
        _diagnostics_map(traj.diagnostics, at, n_idx.size),
    ]
    return pa.Table.from_arrays(arrays, schema=steps_schema()), n_idx


def _diagnostics_map(diagnostics: Mapping[str, np.ndarray], at, n_rows: int) -> pa.Array:
    """The (N, T) diagnostics at the stored steps as one map per row; a name is left out of a
    row where it is NaN (its run's navigator does not report it)."""
    names = sorted(diagnostics)
    if not names:
        return pa.MapArray.from_arrays(pa.array(np.zeros(n_rows + 1, dtype=np.int32)), pa.array([], pa.string()),
                                       pa.array([], pa.float32()))
    values = np.stack([at(diagnostics[name]) for name in names], axis=1).astype(np.float32)   # (rows, D)
    keep = ~np.isnan(values)
    offsets = np.concatenate([[0], np.cumsum(keep.sum(axis=1))]).astype(np.int32)
    keys = np.broadcast_to(np.arange(len(names)), values.shape)[keep]
    key_array = pa.DictionaryArray.from_arrays(pa.array(keys.astype(np.int32)), pa.array(names)).cast(pa.string())
    return pa.MapArray.from_arrays(pa.array(offsets), key_array, pa.array(values[keep], pa.float32()))


def _target_ids(traj: Trajectory) -> np.ndarray:
    """(N, M) the id of every target slot ("" for padding), from `Trajectory.target_ids`."""
    ids = np.full((traj.n_scenarios, traj.max_targets), "", dtype=object)
    for k in range(traj.n_scenarios):
        names = traj.target_ids(k)[: traj.max_targets]
        ids[k, : len(names)] = names
    return ids


def _target_steps_table(traj: Trajectory, run_ids: list[str], part_id: str,
                        extra: Mapping[str, np.ndarray], steps: np.ndarray) -> tuple[pa.Table, np.ndarray]:
    """The present targets at the steps `steps` (bool (N, T): the kept runs' active ones) as
    rows, and each row's run. The run_id and target_id columns' dictionaries are the batch's, the
    encounter column's the labels of the rows built (a batch's whole set was a Python loop
    over every run's rows)."""
    mask = traj.target_present[:, :, None] & steps[:, None, :]
    n_idx, m_idx, t_idx = np.nonzero(mask)           # ordered by run, target, step
    at3 = lambda a: a[n_idx, m_idx, t_idx]  # noqa: E731
    at2 = lambda a: a[n_idx, t_idx]  # noqa: E731
    tn, te = at3(traj.target_north_nm), at3(traj.target_east_nm)
    tc, ts = at3(traj.target_course_deg), at3(traj.target_speed_kn)
    on, oe = at2(traj.own_north_nm), at2(traj.own_east_nm)
    dist = np.hypot(tn - on, te - oe)
    dcpa, tcpa = at3(extra["dcpa_nm"]), at3(extra["tcpa_min"])

    ids = _target_ids(traj)
    id_values, id_inv = np.unique(ids.astype(str), return_inverse=True)
    id_inv = id_inv.reshape(ids.shape)
    if "encounter" in extra:
        enc = at3(extra["encounter"])
        is_null = np.array([e is None for e in enc], dtype=bool)
        enc_values, enc_inv = np.unique(np.where(is_null, "", enc).astype(str), return_inverse=True)
        encounter = _category(enc_values, enc_inv, mask=is_null)
    else:
        encounter = _category([], np.zeros(n_idx.size), mask=np.ones(n_idx.size, dtype=bool))

    arrays = [
        _category([part_id], np.zeros(n_idx.size)),
        _category(run_ids, n_idx),
        _category(id_values, id_inv[n_idx, m_idx]),
        pa.array(t_idx.astype(np.int32)),
        _f32(traj.t_min[t_idx]),
        _f32(tn), _f32(te), _f32(tc), _f32(ts),
        _f32(dist), _f32(dcpa), _f32(tcpa),
        encounter,
    ]
    return pa.Table.from_arrays(arrays, schema=target_steps_schema()), n_idx


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if hasattr(value, "item") and np.ndim(value) == 0:      # numpy scalar
        return _json_safe(value.item())
    if hasattr(value, "value") and not isinstance(value, (str, int, float, bool)):   # enum
        return value.value
    return value


# Values `_json_safe` returns as they are (a float only when finite): an oracle result's own.
_PLAIN_TYPES = frozenset({str, int, bool, type(None)})


def _json_safe_result(result: Mapping[str, Any]) -> dict[str, Any]:
    """`_json_safe` of one flat oracle result without its ROW_KEYS, in one pass over its values
    (most are str, bool or float); any other value takes `_json_safe`."""
    out: dict[str, Any] = {}
    for key, value in result.items():
        if key in ROW_KEYS:
            continue
        kind = type(value)
        if kind is float:
            out[str(key)] = value if math.isfinite(value) else None
        elif kind in _PLAIN_TYPES:
            out[str(key)] = value
        else:
            out[str(key)] = _json_safe(value)
    return out


def oracles_json(results: Sequence[Any]) -> str:
    """The runs table's `oracles_json` of a run's oracle results (dicts, dataclasses or models).
    Not the result's "run" (the run's row in its simulated batch, which depends on the batch
    size) nor its "scenario_id" (13 copies of the row's own column per run, 0.44 MB of a
    10,000-run night's runs table): a stored row is one run already."""
    return _oracles_text(results)[0]


def _oracles_text(results: Sequence[Any]) -> tuple[str, list[dict[str, Any]]]:
    """(`oracles_json`, the JSON-safe dicts it encodes): parsing the text gives those dicts back
    up to key order, tuples read as lists and str or int enum members read as their values."""
    safe = [_json_safe_result(oracle_as_dict(o)) for o in results]
    return json.dumps(safe, sort_keys=True, allow_nan=False), safe


# The keys of an oracle result that its stored row holds once for all of them.
ROW_KEYS = frozenset({"run", "scenario_id"})


def _scalar(value: Any) -> Any:
    """A metric value for Arrow: numpy scalars unwrapped, NaN stored as null (SQL-friendly)."""
    if value is None:
        return None
    if hasattr(value, "item") and np.ndim(value) == 0:
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def _runs_table(traj: Trajectory, rows: Sequence[Mapping[str, Any]], run_ids: list[str], part_id: str,
                spec: RunColumns, keep_steps: np.ndarray) -> pa.Table:
    columns = run_columns_all(spec)
    digests = trajectory_digests(traj)
    data: dict[str, list[Any]] = {c.name: [] for c in columns}
    metric_names = {name for name, _ in spec.metrics}
    oracle_tokens = {oracle_token(o): o for o in spec.oracles}
    allowed = set(RUN_PROVENANCE_KEYS) | set(RUN_DERIVED_KEYS) | metric_names | {"oracles", "targets",
                                                                                 DEGENERATE_COLUMN.name}
    for k, (sc, row) in enumerate(zip(traj.scenarios, rows)):
        unknown = set(row) - allowed
        if unknown:
            raise InputError(SOURCE, f"run_rows[{k}]", "only columns declared in RunColumns "
                             f"({sorted(metric_names)})", sorted(unknown))
        navigator = navigator_identity(sc.own_ship.navigator.kind, sc.own_ship.navigator.params)
        derived = {
            "scenario_id": sc.id,
            "scenario_json": sc.canonical_json(),
            "navigator": navigator.name,
            "navigator_spec": navigator.spec,
            "navigator_version": navigator.version,
            "navigator_params_hash": navigator.params_hash,
            "seed": sc.seed,
            "n_targets": len(sc.obstacles),
        }
        for key, value in derived.items():
            if key in row and row[key] != value:
                raise InputError(SOURCE, f"run_rows[{k}].{key}", f"the scenario's value {value!r}", row[key])
        record: dict[str, Any] = {"part_id": part_id, **derived}
        for key in RUN_PROVENANCE_KEYS:
            value = row.get(key)
            if not isinstance(value, str):
                raise InputError(SOURCE, f"run_rows[{k}].{key}", "a string", value)
            record[key] = value
        for name in metric_names:
            record[name] = _scalar(row.get(name))
        # The stored text is encoded once, and the results are checked and judged on the dicts
        # it encodes (`_oracles_text`): the name, passed, margin, t_min and target a parse of it
        # would give back.
        results_text, results = _oracles_text(row.get("oracles") or ())
        for res in results:
            if "name" not in res or "passed" not in res:
                raise InputError(SOURCE, f"run_rows[{k}].oracles", "results with 'name' and 'passed'", res)
            if oracle_token(str(res["name"])) not in oracle_tokens:
                raise InputError(SOURCE, f"run_rows[{k}].oracles", f"oracles declared in RunColumns "
                                 f"({list(spec.oracles)})", res["name"])
        for verdict in oracle_verdicts(results):
            tok = oracle_token(verdict.name)
            record.update({f"oracle_{tok}_passed": verdict.passed, f"oracle_{tok}_margin": verdict.margin,
                           f"oracle_{tok}_t_min": verdict.t_min})
        record["oracles_json"] = results_text
        record["targets_json"] = json.dumps([_json_safe(dict(t)) for t in row.get("targets") or ()],
                                            sort_keys=True, allow_nan=False)
        record[DEGENERATE_COLUMN.name] = row.get(DEGENERATE_COLUMN.name)
        record["trajectory_digest"] = digests[k]
        record["steps_kept"] = bool(keep_steps[k])
        for c in columns:
            data[c.name].append(record.get(c.name))

    schema = runs_schema(spec)
    arrays = []
    for field in schema:
        values = data[field.name]
        try:
            if pa.types.is_dictionary(field.type):
                uniq = sorted(set(values))
                arrays.append(_category(uniq, np.array([uniq.index(v) for v in values])))
            else:
                arrays.append(pa.array(values, type=field.type))
        except (pa.ArrowException, TypeError, ValueError) as exc:
            bad = next((r for r, v in zip(run_ids, values) if v is not None), "?")
            raise InputError(SOURCE, f"run_rows.{field.name}", f"values of type {field.type}",
                             f"{exc} (e.g. run {bad})") from None
    return pa.Table.from_arrays(arrays, schema=schema)
