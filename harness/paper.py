"""Reproduce the experiments of Lee, Kwon & Joh (2004): Simulations A, B and C, their figures
(in the style of the paper's Figs. 20, 21 and 23-30) and a summary table.

Scenario ids name the experiment: `paper-a-sNN` (Simulation A, mode number S = NN, Fig. 20),
`paper-b-<a..d>` (Simulation B, panel of Fig. 21), `paper-c-figNN` (Simulation C, Fig. NN).
Each simulation is simulated as its own batch(es): Sim A and B run 480 min, Sim C 150 min, and
one batch runs to the end of its longest scenario.

Outputs (all written by harness.atomic_files: temporary name in out_dir, fsync, os.replace):
fig20_simulation_a.png, fig21_simulation_b.png, figNN.png per Sim C case, summary.csv,
summary.md. A figure is written only when its simulation has at least one selected case.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields
from enum import Enum
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from harness.encounters import ClassificationConfig
from harness.metrics import TurnDirection, compute_metrics
from harness.trajectory_geometry import ca_circle_entry
from harness.oracles.config import OracleConfig, default_oracle_config
from harness.pipeline import classify_targets, simulate_with_counterfactual
from harness.plots import RunRef, figure_moving_obstacle, figure_simulation_a, figure_simulation_b
from harness.atomic_files import write_bytes_atomic
from mvff.errors import InputError
from mvff.scenario import Scenario
from mvff.scenario_io import load_scenario
from mvff.sim import SimContext, Trajectory, group_for_batching

__all__ = [
    "FIGURE_CAPTIONS",
    "PaperCase",
    "PaperResult",
    "Simulation",
    "SummaryRow",
    "expected_files",
    "load_paper_cases",
    "run_paper",
    "simulate_cases",
    "simulate_cases_with_counterfactuals",
    "summarise",
    "summary_csv",
    "summary_markdown",
]


class Simulation(str, Enum):
    A = "A"   # escape from the danger region with return modes S = 0..10 (Fig. 20)
    B = "B"   # static obstacles (Fig. 21 a-d)
    C = "C"   # moving obstacles (Figs. 23-30)


# The paper's captions, verbatim (Figs. 20, 21, 23-30).
FIGURE_CAPTIONS: dict[str, str] = {
    "fig20": "Fig. 20. Escaping from danger region with various return modes.",
    "fig21": "Fig. 21. Collision avoidance in the presence of a static obstacle.",
    "fig23": "Fig. 23. Avoiding an obstacle approaching from the front.",
    "fig24": "Fig. 24. Avoiding an obstacle approaching from the right front.",
    "fig25": "Fig. 25. Avoiding an obstacle approaching from the right.",
    "fig26": "Fig. 26. Avoiding an obstacle approaching from the back right.",
    "fig27": "Fig. 27. Avoiding an obstacle approaching from the back left.",
    "fig28": "Fig. 28. Avoiding an obstacle approaching from the left.",
    "fig29": "Fig. 29. Avoiding an obstacle approaching from the front left.",
    "fig30": "Fig. 30. Passing a moving vehicle.",
}
FIG20_FILE = "fig20_simulation_a.png"
FIG21_FILE = "fig21_simulation_b.png"
SUMMARY_CSV = "summary.csv"
SUMMARY_MD = "summary.md"

_ID_PATTERNS = (
    (Simulation.A, re.compile(r"^paper-a-s(\d{2})$")),
    (Simulation.B, re.compile(r"^paper-b-([a-d])$")),
    (Simulation.C, re.compile(r"^paper-c-(fig\d{2})$")),
)
_ID_EXPECTED = "an id paper-a-sNN, paper-b-<a..d> or paper-c-figNN"


@dataclass(frozen=True)
class PaperCase:
    """One scenario of the paper and where it appears: figure key and, for Sim B, its panel."""

    scenario: Scenario
    simulation: Simulation
    figure: str               # "fig20", "fig21" or "figNN"
    panel: str | None         # "a".."d" for Simulation B
    source: str

    @property
    def id(self) -> str:
        return self.scenario.id

    def panel_title(self) -> str:
        """Fig. 21's panel caption: the obstacle position in paper coordinates (X=east, Y=north)."""
        statics = [o for o in self.scenario.obstacles if o.kind.value == "static"]
        if not statics:
            return f"({self.panel}) No obstacle."
        o = statics[0]
        return f"({self.panel}) At ({o.east_nm:g}, {o.north_nm:g}) nm."


def _case(scenario: Scenario, source: str) -> PaperCase:
    for sim, pattern in _ID_PATTERNS:
        match = pattern.match(scenario.id)
        if match:
            if sim is Simulation.A:
                return PaperCase(scenario, sim, "fig20", None, source)
            if sim is Simulation.B:
                return PaperCase(scenario, sim, "fig21", match.group(1), source)
            return PaperCase(scenario, sim, match.group(1), None, source)
    raise InputError(source, "id", _ID_EXPECTED, scenario.id)


def load_paper_cases(scenario_dir: Path, only: Iterable[str] | None = None) -> tuple[PaperCase, ...]:
    """Every `*.toml` of scenario_dir (sorted by id), or only the given ids."""
    scenario_dir = Path(scenario_dir)
    files = sorted(scenario_dir.glob("*.toml"))
    if not files:
        raise InputError(str(scenario_dir), "<dir>", "a directory with *.toml scenario files", "none")
    cases: dict[str, PaperCase] = {}
    for path in files:
        case = _case(load_scenario(path), str(path))
        if case.id in cases:
            raise InputError(str(path), "id", f"an id not used by {cases[case.id].source}", case.id)
        cases[case.id] = case
    if only is not None:
        wanted = list(dict.fromkeys(only))
        unknown = [i for i in wanted if i not in cases]
        if unknown:
            raise InputError("only", "id", f"ids of scenarios in {scenario_dir}", ", ".join(unknown))
        cases = {i: cases[i] for i in wanted}
    return tuple(sorted(cases.values(), key=lambda c: c.id))


def simulate_cases(cases: Sequence[PaperCase], ctx: SimContext) -> list[RunRef]:
    """Simulate each simulation's cases as batches; (trajectory, index) per case, in order."""
    return simulate_cases_with_counterfactuals(cases, ctx)[0]


def simulate_cases_with_counterfactuals(cases: Sequence[PaperCase], ctx: SimContext
                                        ) -> tuple[list[RunRef], list[Trajectory]]:
    """(refs, counterfactuals): as simulate_cases, each batch simulated with its no-avoidance
    runs (harness.pipeline.simulate_with_counterfactual); counterfactuals[k] is the
    counterfactual batch of refs[k]'s trajectory."""
    refs: list[tuple[RunRef, Trajectory] | None] = [None] * len(cases)
    for sim in Simulation:
        members = [k for k, c in enumerate(cases) if c.simulation is sim]
        if not members:
            continue
        scenarios = [cases[k].scenario for k in members]
        for group in group_for_batching(scenarios):
            traj, counterfactual = simulate_with_counterfactual([scenarios[g] for g in group], ctx)
            for pos, g in enumerate(group):
                refs[members[g]] = ((traj, pos), counterfactual)
    done = [r for r in refs if r is not None]
    return [r for r, _ in done], [c for _, c in done]


@dataclass(frozen=True)
class SummaryRow:
    """One scenario's measured outcome (harness.metrics). NaN min distance without obstacles."""

    id: str
    simulation: str
    min_dist_nm: float
    first_turn: str            # starboard / port / none: the earliest first action over targets
    goal_reached: bool
    final_time_min: float
    max_cross_track_nm: float
    collision: bool            # min distance <= OracleConfig.collision_dist_nm (0.1 nm)
    encounter: str             # encounter type(s) at t = 0 (harness.pipeline.classify_targets), ";"-joined
    entered_ca: bool           # some obstacle came inside the collision-avoidance circle
    colregs_score: float


def summarise(cases: Sequence[PaperCase], refs: Sequence[RunRef],
              counterfactuals: Sequence[Trajectory] | None = None,
              oracles: OracleConfig | None = None) -> tuple[SummaryRow, ...]:
    """Measure every case; metrics are computed once per simulated batch. counterfactuals[k]:
    the no-avoidance batch of refs[k] (simulate_cases_with_counterfactuals); without them,
    alterations are measured against the course held when the risk began.

    The encounter is the pipeline's, classified at t = 0 (`mvff run` reports and judges the
    same scenario by the same types)."""
    measured = {}
    for k, (traj, _) in enumerate(refs):
        if id(traj) not in measured:
            types = classify_targets(traj, ClassificationConfig())
            cf = counterfactuals[k] if counterfactuals is not None else None
            measured[id(traj)] = (compute_metrics(traj, types, oracles, counterfactual=cf), types,
                                  ca_circle_entry(traj)[0])
    rows = []
    for case, (traj, i) in zip(cases, refs):
        met, types, ca_entered = measured[id(traj)]
        run = met.per_run
        present = traj.target_present[i]
        turn = TurnDirection.NONE.value
        if present.any():
            t_act = np.where(present, met.per_target["t_first_action_min"][i], np.nan)
            if np.isfinite(t_act).any():
                turn = str(met.per_target["first_turn"][i, int(np.nanargmin(t_act))])
        entered = bool(np.any(ca_entered[i] & present)) if present.size else False
        rows.append(SummaryRow(
            id=case.id,
            simulation=case.simulation.value,
            min_dist_nm=float(run["min_dist_nm"][i]),
            first_turn=turn,
            goal_reached=bool(run["goal_reached"][i]),
            final_time_min=float(run["final_time_min"][i]),
            max_cross_track_nm=float(run["max_cross_track_nm"][i]),
            collision=bool(run["collision"][i]),
            encounter=";".join(str(t) for t, p in zip(types[i], present) if p),
            entered_ca=entered,
            colregs_score=float(run["colregs_score"][i]),
        ))
    return tuple(rows)


SUMMARY_COLUMNS = tuple(f.name for f in fields(SummaryRow))


def _csv_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.4f}"
    return str(value)


def summary_csv(rows: Sequence[SummaryRow]) -> str:
    """CSV with a header of SUMMARY_COLUMNS; empty field = not applicable (no obstacle)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(SUMMARY_COLUMNS)
    for row in rows:
        writer.writerow([_csv_value(getattr(row, c)) for c in SUMMARY_COLUMNS])
    return out.getvalue()


_MD_HEADERS = {
    "id": "id", "simulation": "sim", "min_dist_nm": "min dist (nm)", "first_turn": "first turn",
    "goal_reached": "goal reached", "final_time_min": "final time (min)",
    "max_cross_track_nm": "max cross-track (nm)", "collision": "collision",
    "encounter": "encounter (t = 0)", "entered_ca": "entered CA circle",
    "colregs_score": "COLREG score",
}
_MD_FORMATS = {"min_dist_nm": "{:.3f}", "final_time_min": "{:.1f}", "max_cross_track_nm": "{:.2f}",
               "colregs_score": "{:.2f}"}


def _md_value(name: str, value: object) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "-" if math.isnan(value) else _MD_FORMATS.get(name, "{:g}").format(value)
    return str(value) or "-"


def summary_markdown(rows: Sequence[SummaryRow]) -> str:
    head = "| " + " | ".join(_MD_HEADERS[c] for c in SUMMARY_COLUMNS) + " |"
    rule = "|" + "|".join("---" for _ in SUMMARY_COLUMNS) + "|"
    body = ["| " + " | ".join(_md_value(c, getattr(r, c)) for c in SUMMARY_COLUMNS) + " |" for r in rows]
    cfg = default_oracle_config()
    note = ("Measured with the reconstructed MVFF navigator (harness.paper). Collision: minimum "
            f"distance <= {cfg.collision_dist_nm:g} nm. First turn: direction of the first course "
            f"alteration > {cfg.action_detect_deg:g} deg against the same scenario run without "
            "avoidance (track keeping alone), from when the encounter first posed a risk to the "
            "closest approach (harness.metrics). Encounter: the COLREG situation at t = 0, as "
            "`mvff run` and the stored runs classify it (a static obstacle off the initial course "
            "is no-risk). Entered CA circle: the obstacle came inside the navigator's "
            "collision-avoidance circle.")
    return "\n".join(["# Paper experiments: summary", "", note, "", head, rule, *body, ""])


def _png_bytes(fig: Figure) -> bytes:
    FigureCanvasAgg(fig)   # Agg, whatever backend pyplot may be configured with
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=130)
    return buf.getvalue()


def expected_files(cases: Sequence[PaperCase]) -> tuple[str, ...]:
    """File names run_paper writes for these cases."""
    names = []
    if any(c.simulation is Simulation.A for c in cases):
        names.append(FIG20_FILE)
    if any(c.simulation is Simulation.B for c in cases):
        names.append(FIG21_FILE)
    names += sorted(f"{c.figure}.png" for c in cases if c.simulation is Simulation.C)
    return tuple(names) + (SUMMARY_CSV, SUMMARY_MD)


@dataclass(frozen=True)
class PaperResult:
    out_dir: Path
    files: tuple[Path, ...]          # every file written, figures first
    rows: tuple[SummaryRow, ...]     # the summary, one row per case (sorted by id)
    trajectories: tuple[Trajectory, ...] = ()  # the simulated batches, for storing the runs
    counterfactuals: tuple[Trajectory, ...] = ()  # their no-avoidance runs, one batch each


def run_paper(out_dir: Path, *, scenario_dir: Path, only: Iterable[str] | None = None,
              ctx: SimContext | None = None) -> PaperResult:
    """Load, simulate and measure the paper's scenarios; write figures and the summary."""
    cases = load_paper_cases(scenario_dir, only)
    refs, counterfactuals = simulate_cases_with_counterfactuals(cases, ctx or SimContext.default())
    rows = summarise(cases, refs, counterfactuals)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)

    figures: list[tuple[str, Figure]] = []
    sim_a = [r for c, r in zip(cases, refs) if c.simulation is Simulation.A]
    if sim_a:
        figures.append((FIG20_FILE, figure_simulation_a(sim_a, caption=FIGURE_CAPTIONS["fig20"])))
    sim_b = [(r[0], r[1], c.panel_title()) for c, r in zip(cases, refs) if c.simulation is Simulation.B]
    if sim_b:
        sim_b.sort(key=lambda p: p[2])
        figures.append((FIG21_FILE, figure_simulation_b(sim_b, caption=FIGURE_CAPTIONS["fig21"])))
    for case, (traj, i) in zip(cases, refs):
        if case.simulation is Simulation.C:
            caption = FIGURE_CAPTIONS.get(case.figure, case.scenario.title or case.id)
            figures.append((f"{case.figure}.png", figure_moving_obstacle(traj, i, caption=caption)))

    written = []
    for name, fig in figures:
        path = out_dir / name
        write_bytes_atomic(path, _png_bytes(fig))
        written.append(path)
    for name, text in ((SUMMARY_CSV, summary_csv(rows)), (SUMMARY_MD, summary_markdown(rows))):
        path = out_dir / name
        write_bytes_atomic(path, text.encode("utf-8"))
        written.append(path)
    batches = {id(traj): (traj, cf) for (traj, _), cf in zip(refs, counterfactuals)}
    return PaperResult(out_dir=out_dir, files=tuple(written), rows=rows,
                       trajectories=tuple(t for t, _ in batches.values()),
                       counterfactuals=tuple(c for _, c in batches.values()))
