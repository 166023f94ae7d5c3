"""The paper's two rule bases (track keeping, collision avoidance), loaded from data and validated.

A *rule base* is one member of the family of reconstructions of the lost Figs. 11, 12, 15-18:
a directory `mvff/data/rule_bases/<name>/` holding
- `memberships.toml`: the partitions of every fuzzy variable (Ruspini `cores` or free
  `trapezoids`), the t-norm, the phi convention, the v_rel reading, and the reading of Table 1's
  printed rows and columns;
- `ca_rules.csv`: the 210 collision-avoidance rules of eq. (7), one row per combination of
  (d_obs, v_rel, theta, phi) terms with its consequent angle(F_ca) in degrees (+ = starboard).
`mvff/data/table1_printed.csv` is Table 1 verbatim; a test checks every rules file against it.

A rule base is selected by name (`rule_base` in the navigator spec, `--rule-base` on the CLI);
its name and the SHA-256 of its two files are its identity, stored with every run.
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import tomllib
from dataclasses import dataclass
from enum import Enum
from importlib import resources
from pathlib import Path

import numpy as np

from mvff.errors import InputError
from mvff.fuzzy.partition import Partition
from mvff.fuzzy.sugeno import SugenoController, TNorm

CA_INPUTS = ("d_obs", "v_rel", "theta", "phi")
RULE_BASES_DIR = "rule_bases"
# The rule base a navigator uses when its spec names none. See docs/rule_base_identification.md.
DEFAULT_RULE_BASE = "identified"
CONSEQUENT_SOURCES = ("table1", "learned")
RULE_BASE_NAME_PATTERN = r"^[a-z0-9][a-z0-9_-]{0,63}$"
TRACK_ALPHA_TERMS = {"Near": "B", "Middle": "M", "Far": "S"}  # rules (6): alpha
TRACK_BETA_TERMS = {"Near": "S", "Middle": "M", "Far": "B"}   # rules (6): beta


class TermOrder(str, Enum):
    TEXT = "text"
    MIRRORED = "mirrored"


class VRelReading(str, Enum):
    RELATIVE_SPEED = "relative_speed"   # |v_obs - v_own|, the paper's wording
    CLOSING_SPEED = "closing_speed"     # -d(range)/dt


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
    name: str = DEFAULT_RULE_BASE
    v_rel_reading: VRelReading = VRelReading.RELATIVE_SPEED
    table1_theta_order: TermOrder = TermOrder.TEXT
    table1_phi_order: TermOrder = TermOrder.TEXT
    # Where the 210 consequents come from: "table1" (Table 1 under the [table1] reading, checked
    # by the tests) or "learned" (mvff.fuzzy.consequents: Table 1 shifted by learned offsets).
    consequents_source: str = "table1"
    # Streamlined bases: ((input, ((term, ..), ..)), ..) groups of terms whose cells share one
    # output (mvff.fuzzy.consequents), validated on loading; () = every cell its own rule.
    merges: tuple = ()

    @property
    def rule_count(self) -> int:
        """Distinct collision-avoidance rules (210 unless cells are merged)."""
        from mvff.fuzzy.consequents import rule_count
        return rule_count({p.name: p.terms for p in self.collision.inputs}, dict(self.merges))

    @property
    def key(self) -> str:
        """Name and content hash: the rule base's identity in run ids."""
        return f"{self.name}@{self.hash}"

    # The guidance asks through these, with the rule-base row of each input, so a stack of rule
    # bases (`mvff.fuzzy.stack.RuleBaseStack`) can stand in for one; a single base ignores rows.
    def alpha_beta(self, d_fraction: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.track_alpha.evaluate(d_fraction), self.track_beta.evaluate(d_fraction)

    def psi_ca_deg(self, d_obs, v_rel, theta, phi, rows: np.ndarray) -> np.ndarray:
        return self.collision.evaluate(d_obs, v_rel, theta, phi)

    def phi_from_rows(self, rows: np.ndarray) -> np.ndarray:
        return np.full(np.shape(rows), self.phi_from)

    def closing_rows(self, rows: np.ndarray) -> np.ndarray:
        return np.full(np.shape(rows), self.v_rel_reading is VRelReading.CLOSING_SPEED)


def rule_base_names() -> tuple[str, ...]:
    """The packaged rule bases, sorted."""
    root = resources.files("mvff") / "data" / RULE_BASES_DIR
    return tuple(sorted(p.name for p in root.iterdir() if p.is_dir() and (p / "memberships.toml").is_file()))


def _data_text(name: str, directory: Path | None) -> tuple[str, str]:
    if directory is not None:
        path = directory / name
        return path.read_text(encoding="utf-8"), str(path)
    ref = resources.files("mvff") / "data" / name
    return ref.read_text(encoding="utf-8"), f"mvff/data/{name}"


def _partition(section: dict, name: str, source: str) -> Partition:
    for key in ("units", "terms"):
        if key not in section:
            raise InputError(source, f"{name}.{key}", "a value", "nothing")
    extra = set(section) - {"units", "terms", "cores", "trapezoids"}
    if extra:
        raise InputError(source, f"{name}.{sorted(extra)[0]}", "units, terms and cores or trapezoids", "an unknown key")
    if ("cores" in section) == ("trapezoids" in section):
        raise InputError(source, name, "exactly one of cores (Ruspini) or trapezoids", sorted(section))
    try:
        if "cores" in section:
            cores = tuple((float(lo), float(hi)) for lo, hi in section["cores"])
            return Partition.from_cores(name, str(section["units"]), tuple(section["terms"]), cores)
        traps = tuple(tuple(float(v) for v in t) for t in section["trapezoids"])
        return Partition(name=name, units=str(section["units"]), terms=tuple(section["terms"]), trapezoids=traps)
    except (TypeError, ValueError) as exc:
        key = "cores" if "cores" in section else "trapezoids"
        raise InputError(source, f"{name}.{key}", "ordered terms covering the domain, one per term",
                         str(exc)) from None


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


def table1_corrected(table: np.ndarray) -> np.ndarray:
    """Table 1 with its two 45.5 cells read as 45.0 (every other cell is a multiple of 22.5)."""
    return np.where(table == 45.5, 45.0, table)


def consequents_from_table(table: np.ndarray, rows: tuple[str, str], columns: tuple[str, str],
                           theta_order: TermOrder, phi_order: TermOrder,
                           terms: dict[str, tuple[str, ...]]) -> np.ndarray:
    """Consequents (d_obs, v_rel, theta, phi) in the partitions' own term order under one reading.

    A mirrored order reads printed index k as term K-1-k.
    """
    printed = dict(terms)
    out = table1_to_rules(table, rows, columns, printed)
    if TermOrder(theta_order) is TermOrder.MIRRORED:
        out = out[:, :, ::-1, :]
    if TermOrder(phi_order) is TermOrder.MIRRORED:
        out = out[:, :, :, ::-1]
    return np.ascontiguousarray(out)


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


def rule_base_directory(name: str) -> Path:
    """The directory of a packaged rule base; an unknown name is an InputError listing the known ones."""
    names = rule_base_names()
    if name not in names:
        raise InputError("--rule-base / navigator.rule_base", "rule_base", f"one of {list(names)}", name)
    return Path(str(resources.files("mvff") / "data" / RULE_BASES_DIR / name))


def load_rule_base(source: str | Path | None = None) -> RuleBase:
    """Load and validate a rule base: a packaged one by name (None = the default) or a directory."""
    if source is None or isinstance(source, str):
        name = source or DEFAULT_RULE_BASE
        directory = rule_base_directory(name)
    else:
        directory = Path(source)
        name = directory.name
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
    try:
        v_rel_reading = VRelReading(data.get("v_rel_reading", "relative_speed"))
    except ValueError:
        raise InputError(source, "v_rel_reading", [v.value for v in VRelReading], data.get("v_rel_reading")) from None
    t1 = data.get("table1", {})
    try:
        orders = TermOrder(t1.get("theta_order", "text")), TermOrder(t1.get("phi_order", "text"))
    except ValueError:
        raise InputError(source, "table1.theta_order / phi_order", [o.value for o in TermOrder],
                         (t1.get("theta_order"), t1.get("phi_order"))) from None
    consequents_source = data.get("consequents", "table1")
    if consequents_source not in CONSEQUENT_SOURCES:
        raise InputError(source, "consequents", f"one of {list(CONSEQUENT_SOURCES)}", consequents_source)
    merges = _merges(data.get("streamline", {}), terms, rules, source)
    digest = hashlib.sha256()
    for file_name in ("memberships.toml", "ca_rules.csv"):
        digest.update(_data_text(file_name, directory)[0].encode())
    return RuleBase(
        track_d=track_d,
        track_alpha=SugenoController((track_d,), alpha, t_norm),
        track_beta=SugenoController((track_d,), beta, t_norm),
        collision=SugenoController(partitions, rules, t_norm),
        phi_from=phi_convention == "from",
        table1_rows=tuple(t1.get("rows", ())),
        table1_columns=tuple(t1.get("columns", ())),
        hash=digest.hexdigest()[:16],
        name=name,
        v_rel_reading=v_rel_reading,
        table1_theta_order=orders[0],
        table1_phi_order=orders[1],
        consequents_source=consequents_source,
        merges=merges,
    )


def _merges(section: dict, terms: dict[str, tuple[str, ...]], rules: np.ndarray, source: str) -> tuple:
    """The [streamline] groups, checked: they cover each named input's terms in order and the
    rules file gives every merged group one output."""
    from mvff.fuzzy.consequents import merged_cells_share_outputs

    unknown = set(section) - set(CA_INPUTS)
    if unknown:
        raise InputError(source, f"streamline.{sorted(unknown)[0]}", f"one of {list(CA_INPUTS)}", "an unknown key")
    merges = {}
    for name in CA_INPUTS:
        if name not in section:
            continue
        groups = section[name]
        if (not isinstance(groups, list) or not all(isinstance(g, list) and g for g in groups)
                or [t for g in groups for t in g] != list(terms[name])):
            raise InputError(source, f"streamline.{name}", f"groups covering the terms {list(terms[name])} in order",
                             groups)
        merges[name] = tuple(tuple(g) for g in groups)
    bad = merged_cells_share_outputs(rules, terms, merges) if merges else []
    if bad:
        raise InputError(source.replace("memberships.toml", "ca_rules.csv"), "psi_ca_deg",
                         "one output per merged group of [streamline]", f"{len(bad)} groups differ, e.g. {bad[0]}")
    return tuple(merges.items())


def format_ca_rules(consequents: np.ndarray, terms: dict[str, tuple[str, ...]], header: str) -> str:
    """The CSV text of a consequent array (d_obs, v_rel, theta, phi): one row per rule."""
    lines = [f"# {line}" for line in header.splitlines()]
    lines.append(",".join(CA_INPUTS) + ",psi_ca_deg")
    for idx in itertools.product(*(range(len(terms[n])) for n in CA_INPUTS)):
        names = [terms[n][i] for n, i in zip(CA_INPUTS, idx)]
        lines.append(",".join(names) + f",{consequents[idx]:.1f}")
    return "\n".join(lines) + "\n"
