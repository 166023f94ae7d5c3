"""mvff's benchmark suite: fuzzy inference against simpful and scikit-fuzzy, simulator throughput,
and the end-to-end campaign. Run `python -m benchmarks [--quick] [--only PART]` from the
repository root; every number of its table is measured in that run."""

from benchmarks.campaign import run_campaign_section
from benchmarks.config import BenchConfig, CampaignConfig, FuzzyConfig, SimCase, SimulatorConfig
from benchmarks.fuzzy import run_fuzzy
from benchmarks.results import Engine, Measure, Row, Section, machine_info, markdown_table
from benchmarks.simulator import run_simulator

__all__ = [
    "BenchConfig", "CampaignConfig", "Engine", "FuzzyConfig", "Measure", "Row", "Section", "SimCase",
    "SimulatorConfig", "machine_info", "markdown_table", "run_campaign_section", "run_fuzzy", "run_simulator",
]
