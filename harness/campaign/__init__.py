"""Campaigns: many deterministic generated encounters per navigator, run on any backend,
judged into a compliance matrix (and optionally stored). See runner.py for identity and resume."""

from harness.campaign.generate import (
    ALL_KINDS,
    MULTI_KIND,
    generate_encounter,
    generate_encounters,
    generate_scenarios,
)
from harness.campaign.matrix import ComplianceMatrix, compliance_matrix
from harness.campaign.runner import (
    DEFAULT_BATCH_SIZE,
    PROFILE_COUNTS,
    CampaignConfig,
    CampaignResult,
    Profile,
    UnitResult,
    WorkUnit,
    default_workers,
    run_campaign,
    run_unit,
)
from harness.campaign.summary import OracleVerdict, RunSummary

__all__ = [
    "ALL_KINDS",
    "DEFAULT_BATCH_SIZE",
    "MULTI_KIND",
    "PROFILE_COUNTS",
    "CampaignConfig",
    "CampaignResult",
    "ComplianceMatrix",
    "OracleVerdict",
    "Profile",
    "RunSummary",
    "UnitResult",
    "WorkUnit",
    "compliance_matrix",
    "default_workers",
    "generate_encounter",
    "generate_encounters",
    "generate_scenarios",
    "run_campaign",
    "run_unit",
]
