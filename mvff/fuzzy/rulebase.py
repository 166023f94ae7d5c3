"""The paper's two rule bases, loaded from the data files beside the package and validated.

- `memberships.toml`: the reconstructed partitions of every fuzzy variable, the t-norm, and the
  convention that maps Table 1's printed rows and columns to the four premises.
- `ca_rules.csv`: the 210 collision-avoidance rules of eq. (7), one row per combination of
  (d_obs, v_rel, theta, phi) terms with its consequent angle(F_ca) in degrees (+ = starboard).
- `table1_printed.csv`: Table 1 verbatim; a test checks ca_rules.csv against it.

The SHA-256 of the files is the rule base's identity, stored with every run.
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from mvff.errors import InputError
from mvff.fuzzy.partition import Partition
from mvff.fuzzy.sugeno import SugenoController, TNorm

CA_INPUTS = ("d_obs", "v_rel", "theta", "phi")
TRACK_ALPHA_TERMS = {"Near": "B", "Middle": "M", "Far": "S"}  # rules (6): alpha
TRACK_BETA_TERMS = {"Near": "S", "Middle": "M", "Far": "B"}   # rules (6): beta


@dataclass(frozen=True)
class RuleBase:
    track_d: Partition            # d as a fraction of the safe-region width
    track_alpha: SugenoController
    track_beta: SugenoController
    collision: SugenoController   # inputs (d_obs nm, v_rel nm/min, theta deg, phi deg)
    phi_from: bool                # phi = direction the obstacle comes from (else: moves toward)
    table1_rows: tuple[str, str]
    table1_columns: tuple[str, str]
    hash: str


def _data_text(name: str, directory: Path | None) -> tuple[str, str]:
    if directory is not None:
        path = directory / name
        return path.read_text(encoding="utf-8"), str(path)
    ref = resources.files("mvff") / "data" / name
    return ref.read_text(encoding="utf-8"), f"mvff/data/{name}"


def _partition(section: dict, name: str, source: str) -> Partition:
    for key in ("units", "terms", "cores"):
        if key not in section:
            raise InputError(source, f"{name}.{key}", "a value", "nothing")
    try:
        cores = tuple((float(lo), float(hi)) for lo, hi in section["cores"])
        return Partition(name=name, units=str(section["units"]), terms=tuple(section["terms"]), cores=cores)
    except (TypeError, ValueError) as exc:
        raise InputError(source, f"{name}.cores", "ordered [lo, hi] cores, one per term", str(exc)) from None


def read_table1(directory: Path | None = None) -> np.ndarray:
    """Table 1 as printed: (10, 21) degrees."""
    text, source = _data_text("table1_printed.csv", directory)
    rows = [line for line in text.splitlines() if line.strip() and not line.startswith("#")]
    table = np.array([[float(v) for v in line.split(",")] for line in rows])
    if table.shape != (10, 21):
        raise InputError(source, "<table>", "10 rows x 21 columns", f"{table.shape}")
    return table


def table1_to_rules(table: np.ndarray, rows: tuple[str, str], columns: tuple[str, str],
                    terms: dict[str, tuple[str, ...]]) -> np.ndarray:
    """Map the printed table to a consequent array indexed (d_obs, v_rel, theta, phi).

    rows = (outer, inner) over {d_obs, phi}; columns = (outer, inner) over {v_rel, theta}. Row r
    (0-based) is outer term r // n_inner, inner term r % n_inner; likewise for columns.
    """
    if sorted(rows) != ["d_obs", "phi"] or sorted(columns) != ["theta", "v_rel"]:
        raise ValueError(f"rows must order (d_obs, phi) and columns (v_rel, theta), got {rows}, {columns}")
    sizes = {name: len(t) for name, t in terms.items()}
    out = np.empty(tuple(sizes[n] for n in CA_INPUTS))
    for r in range(table.shape[0]):
        ro, ri = divmod(r, sizes[rows[1]])
        for c in range(table.shape[1]):
            co, ci = divmod(c, sizes[columns[1]])
            index = {rows[0]: ro, rows[1]: ri, columns[0]: co, columns[1]: ci}
            out[tuple(index[n] for n in CA_INPUTS)] = table[r, c]
    return out


def read_ca_rules(terms: dict[str, tuple[str, ...]], directory: Path | None = None) -> np.ndarray:
    """The 210 rules file, validated: every combination of terms exactly once, finite angles."""
    text, source = _data_text("ca_rules.csv", directory)
    reader = csv.DictReader(line for line in io.StringIO(text) if not line.startswith("#"))
    expected_header = list(CA_INPUTS) + ["psi_ca_deg"]
    if reader.fieldnames != expected_header:
        raise InputError(source, "<header>", ",".join(expected_header), reader.fieldnames)
    shape = tuple(len(terms[n]) for n in CA_INPUTS)
    table = np.full(shape, np.nan)
    for line_no, row in enumerate(reader, start=2):
        index = []
        for name in CA_INPUTS:
            if row[name] not in terms[name]:
                raise InputError(source, f"line {line_no}: {name}", f"one of {list(terms[name])}", row[name])
            index.append(terms[name].index(row[name]))
        try:
            value = float(row["psi_ca_deg"])
        except ValueError:
            raise InputError(source, f"line {line_no}: psi_ca_deg", "a number", row["psi_ca_deg"]) from None
        if not (np.isfinite(value) and -180.0 <= value <= 180.0):
            raise InputError(source, f"line {line_no}: psi_ca_deg", "a finite angle in [-180, 180]", value)
        if not np.isnan(table[tuple(index)]):
            raise InputError(source, f"line {line_no}", "each combination of terms exactly once",
                             "a duplicate of " + "/".join(row[n] for n in CA_INPUTS))
        table[tuple(index)] = value
    if np.isnan(table).any():
        missing = [
            "/".join(terms[n][i] for n, i in zip(CA_INPUTS, idx))
            for idx in itertools.product(*(range(s) for s in shape)) if np.isnan(table[idx])
        ]
        raise InputError(source, "<rules>", f"all {table.size} combinations", f"{len(missing)} missing, e.g. {missing[:3]}")
    return table


def load_rule_base(directory: Path | None = None) -> RuleBase:
    """Load and validate the packaged rule base (or the one in `directory`)."""
    text, source = _data_text("memberships.toml", directory)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(source, "<file>", "valid TOML", str(exc)) from None
    try:
        t_norm = TNorm(data.get("t_norm", "min"))
    except ValueError:
        raise InputError(source, "t_norm", "one of 'min', 'product'", data.get("t_norm")) from None
    track = data.get("track", {})
    collision = data.get("collision", {})
    track_d = _partition(track.get("d", {}), "track.d", source)
    singletons = track.get("alpha_beta_singletons", {})
    for term in ("S", "M", "B"):
        if term not in singletons:
            raise InputError(source, f"track.alpha_beta_singletons.{term}", "a number in [0, 1]", "nothing")
    alpha = np.array([singletons[TRACK_ALPHA_TERMS[t]] for t in track_d.terms], dtype=float)
    beta = np.array([singletons[TRACK_BETA_TERMS[t]] for t in track_d.terms], dtype=float)
    partitions = tuple(_partition(collision.get(n, {}), n, source) for n in CA_INPUTS)
    terms = {p.name: p.terms for p in partitions}
    rules = read_ca_rules(terms, directory)
    phi_convention = collision.get("phi_convention", "from")
    if phi_convention not in ("from", "toward"):
        raise InputError(source, "collision.phi_convention", "'from' or 'toward'", phi_convention)
    t1 = data.get("table1", {})
    digest = hashlib.sha256()
    for name in ("memberships.toml", "ca_rules.csv"):
        digest.update(_data_text(name, directory)[0].encode())
    return RuleBase(
        track_d=track_d,
        track_alpha=SugenoController((track_d,), alpha, t_norm),
        track_beta=SugenoController((track_d,), beta, t_norm),
        collision=SugenoController(partitions, rules, t_norm),
        phi_from=phi_convention == "from",
        table1_rows=tuple(t1.get("rows", ())),
        table1_columns=tuple(t1.get("columns", ())),
        hash=digest.hexdigest()[:16],
    )


def format_ca_rules(consequents: np.ndarray, terms: dict[str, tuple[str, ...]], header: str) -> str:
    """The CSV text of a consequent array (d_obs, v_rel, theta, phi): one row per rule."""
    lines = [f"# {line}" for line in header.splitlines()]
    lines.append(",".join(CA_INPUTS) + ",psi_ca_deg")
    for idx in itertools.product(*(range(len(terms[n])) for n in CA_INPUTS)):
        names = [terms[n][i] for n, i in zip(CA_INPUTS, idx)]
        lines.append(",".join(names) + f",{consequents[idx]:.1f}")
    return "\n".join(lines) + "\n"
