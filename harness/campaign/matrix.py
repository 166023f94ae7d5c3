"""The compliance matrix of a campaign, from its compact run summaries only.

Cells are (navigator, encounter kind, oracle): runs where the oracle applied, how many passed,
and the worst (smallest) margin in the oracle's units (negative = violated by that much). The
matrix also counts collisions per (navigator, kind).

`frame()` is the brief's orientation (rows = (navigator, kind), columns = (oracle, statistic));
`grid(navigator)` is one navigator's table with oracles as rows and kinds as columns, which fits
a terminal better (14 oracles, 7 kinds); `render()` prints those tables as markdown (`mvff
campaign`), the HTML report draws the same tables, and `comparison()` sets the navigators side
by side. One matrix serves the campaign, the README and the report.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import pandas as pd

from harness.campaign.generate import ALL_KINDS
from harness.campaign.summary import RunSummary
from harness.oracles import default_oracles

__all__ = ["Cell", "ComplianceMatrix", "Count", "compliance_matrix"]

ALL_COLUMN = "all"
CELL_COLUMNS = ["navigator", "kind", "oracle", "units", "runs", "passed", "failed", "worst_margin"]
COLLISION_COLUMNS = ["navigator", "kind", "runs", "runs_passed", "collisions", "min_dist_nm"]


def _order(values: Iterable[str], preferred: Sequence[str]) -> list[str]:
    values = set(values)
    return [v for v in preferred if v in values] + sorted(values - set(preferred))


@dataclass(frozen=True)
class ComplianceMatrix:
    cells: pd.DataFrame        # long form, CELL_COLUMNS, one row per applicable cell
    collisions: pd.DataFrame   # COLLISION_COLUMNS, one row per (navigator, kind)

    def frame(self) -> pd.DataFrame:
        """Wide: index (navigator, kind), columns (oracle, runs/passed/worst_margin)."""
        if self.cells.empty:
            return pd.DataFrame()
        wide = self.cells.pivot(index=["navigator", "kind"], columns="oracle",
                                values=["runs", "passed", "worst_margin"])
        wide = wide.swaplevel(0, 1, axis=1)
        oracles = _order(self.cells["oracle"], [o.name.value for o in default_oracles()])
        cols = pd.MultiIndex.from_product([oracles, ["runs", "passed", "worst_margin"]])
        return wide.reindex(columns=cols)

    @property
    def total_collisions(self) -> int:
        return int(self.collisions["collisions"].sum()) if not self.collisions.empty else 0

    @property
    def navigators(self) -> list[str]:
        return _order(self.collisions["navigator"], [])

    def grid(self, navigator: str) -> tuple[list[str], list[tuple[str, list["Count | Cell | None"]]]]:
        """One navigator's table: the column labels (its kinds, then `all`) and the rows (label,
        one value per column): run counts (`Count`), then one row per oracle of `Cell`s (None
        where the oracle never applied to that kind)."""
        col = self.collisions[self.collisions["navigator"] == navigator].set_index("kind")
        kinds = _order(col.index, ALL_KINDS)
        cells = self.cells[self.cells["navigator"] == navigator]
        rows: list[tuple[str, list[Count | Cell | None]]] = [
            (label, [*(Count(int(col.loc[k, key])) for k in kinds), Count(int(col[key].sum()))])
            for label, key in (("runs", "runs"), ("runs passing every oracle", "runs_passed"),
                               ("collisions", "collisions"))]
        for oracle in _order(cells["oracle"], [o.name.value for o in default_oracles()]):
            oc = cells[cells["oracle"] == oracle].set_index("kind")
            units = oc["units"].iloc[0]
            row: list[Count | Cell | None] = [_cell(oc.loc[k]) if k in oc.index else None for k in kinds]
            row.append(Cell(int(oc["passed"].sum()), int(oc["runs"].sum()), _margin(oc["worst_margin"].min())))
            rows.append((f"{oracle} [{units}]" if units else oracle, row))
        return [*kinds, ALL_COLUMN], rows

    def comparison(self) -> tuple[list[str], list[tuple[str, list["Count | Cell | None"]]]]:
        """The navigators side by side: each one's `all` column of `grid`, rows in the order of
        the first navigator's table (then rows only later navigators have)."""
        navs = self.navigators
        columns: dict[str, dict[str, Count | Cell | None]] = {}
        labels: list[str] = []
        for nav in navs:
            _, rows = self.grid(nav)
            for label, values in rows:
                if label not in labels:
                    labels.append(label)
                columns.setdefault(label, {})[nav] = values[-1]
        return navs, [(label, [columns[label].get(nav) for nav in navs]) for label in labels]

    def render(self) -> str:
        """Markdown tables, one per navigator: `passed/runs (worst margin)` per cell."""
        out = []
        for nav in self.navigators:
            columns, rows = self.grid(nav)
            header = ["oracle [units]", *columns]
            body = [[label, *("·" if v is None else str(v) for v in values)] for label, values in rows]
            out.append(f"navigator {nav}\n\n" + _markdown(header, body))
        return "\n\n".join(out)


@dataclass(frozen=True)
class Count:
    """A run count of the matrix (runs, runs passing every oracle, collisions)."""

    n: int

    def __str__(self) -> str:
        return str(self.n)


@dataclass(frozen=True)
class Cell:
    """One oracle over some runs: how many it applied to, how many passed, the worst margin."""

    passed: int
    runs: int
    worst_margin: float | None

    @property
    def rate(self) -> float | None:
        return self.passed / self.runs if self.runs else None

    def __str__(self) -> str:
        worst = "" if self.worst_margin is None else f" ({self.worst_margin:+.2f})"
        return f"{self.passed}/{self.runs}{worst}"


def _margin(value) -> float | None:
    return None if pd.isna(value) else float(value)


def _cell(row: pd.Series) -> Cell:
    return Cell(int(row["passed"]), int(row["runs"]), _margin(row["worst_margin"]))


def _markdown(header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    line = lambda cells: "| " + " | ".join(c.ljust(w) for c, w in zip(cells, widths)) + " |"  # noqa: E731
    sep = "|" + "|".join("-" * (w + 2) if i == 0 else "-" * (w + 1) + ":" for i, w in enumerate(widths)) + "|"
    return "\n".join([line(header), sep, *(line(r) for r in rows)])


def compliance_matrix(summaries: Iterable[RunSummary]) -> ComplianceMatrix:
    cells: dict[tuple[str, str, str], list] = {}
    runs: dict[tuple[str, str], list] = {}
    for s in summaries:
        r = runs.setdefault((s.navigator, s.kind), [0, 0, 0, None])
        r[0] += 1
        r[1] += s.passed
        r[2] += s.collision
        if s.min_dist_nm is not None:
            r[3] = s.min_dist_nm if r[3] is None else min(r[3], s.min_dist_nm)
        for v in s.oracles:
            c = cells.setdefault((s.navigator, s.kind, v.name), [v.units, 0, 0, None])
            c[1] += 1
            c[2] += v.passed
            if v.margin is not None:
                c[3] = v.margin if c[3] is None else min(c[3], v.margin)
    cell_rows = [(nav, kind, oracle, units, n, p, n - p, m) for (nav, kind, oracle), (units, n, p, m) in cells.items()]
    run_rows = [(nav, kind, n, p, c, d) for (nav, kind), (n, p, c, d) in runs.items()]
    cell_df = pd.DataFrame(cell_rows, columns=CELL_COLUMNS).astype({"worst_margin": float})
    run_df = pd.DataFrame(run_rows, columns=COLLISION_COLUMNS).astype({"min_dist_nm": float})
    kind_rank = {k: i for i, k in enumerate(ALL_KINDS)}
    oracle_rank = {o.name.value: i for i, o in enumerate(default_oracles())}
    cell_df = cell_df.sort_values(
        ["navigator", "kind", "oracle"],
        key=lambda c: c.map(kind_rank) if c.name == "kind" else c.map(oracle_rank) if c.name == "oracle" else c,
        ignore_index=True)
    run_df = run_df.sort_values(["navigator", "kind"], key=lambda c: c.map(kind_rank) if c.name == "kind" else c,
                                ignore_index=True)
    return ComplianceMatrix(cell_df, run_df)
