"""What a night runs. Every default is documented here and in `mvff nightly --help`."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from harness.campaign import PROFILE_COUNTS, Profile
from harness.campaign.runner import enum_value
from harness.nightly.baseline import DEFAULT_BASELINE_PATH
from harness.resources import scenarios_root
from harness.storage.schema import PATH_TOKEN_PATTERN
from harness.storage.store import McapSelection
from harness.oracles.config import OracleConfig, oracle_profile_option
from mvff.errors import InputError
from mvff.navigators.registry import resolve_navigator

__all__ = ["DEFAULT_OUT_ROOT", "DEFAULT_SEED", "NightlyConfig", "new_night_id"]

# Nights accumulate under one root, one directory per night: the history the report trends.
DEFAULT_OUT_ROOT = Path("reports/nightly")
# The campaign's own default seed (harness.campaign.CampaignConfig): a fixed seed makes every
# night generate the same encounters, so they compare with the baseline run for run.
DEFAULT_SEED = 0


def new_night_id(now: datetime | None = None) -> str:
    """UTC timestamp `YYYYMMDDTHHMMSSZ`: sorts by time as text."""
    return (now or datetime.now(timezone.utc)).strftime("%Y%m%dT%H%M%SZ")


@dataclass(frozen=True)
class NightlyConfig:
    """out_root: DEFAULT_OUT_ROOT; the night goes to out_root/<night_id>.
    scenarios_root: the suites installed with the package (harness.resources.scenarios_root(), the
        repository's scenarios/), whatever the working directory; each subdirectory with *.toml
        files is a suite.
    baseline: None = DEFAULT_BASELINE_PATH if it exists (no baseline otherwise); a path given
        explicitly must exist.
    profile: `ci` or `nightly`, the generated campaign's size (harness.campaign.PROFILE_COUNTS).
    seed: DEFAULT_SEED, the generated campaign's seed.
    campaign_count: None = the profile's count; 0 = no generated campaign.
    navigator: None = each scenario's own navigator (mvff for the generated campaign); else
        every run uses this one (to measure another navigator against the baseline).
    workers: the generated campaign's worker processes (None = its default, harness.campaign).
    suite_mcap: MOST_SEVERE: each chunk of a suite records its most severe run (every suite
        run recorded was 29 MB a night, the paper's long runs 22 MB of it).
    mcap: MOST_SEVERE: the generated campaign records its 10 most severe runs (collisions rank
        first), where `mvff campaign` records every collision besides (CampaignConfig.mcap):
        every collision of a night is 24 to 330 MB a navigator (docs/recordings.md) against the
        20 MB night of issue 23. The night prints how many collisions it left unrecorded and the
        `mvff record` command that records them; any stored run is recorded later that way.
    progress: tqdm bars with ETA on stderr.
    night_id: None = new_night_id() (a suffix -1, -2... if that directory exists).
    command_line: recorded in the manifest and the report's provenance.
    oracles_file: None = the default oracle profile; else a profile TOML (read and validated
        here, before anything runs) that judges every run of the night.
    oracles: the profile itself (None = read from oracles_file, or the default profile).
    """

    out_root: Path = DEFAULT_OUT_ROOT
    scenarios_root: Path = field(default_factory=scenarios_root)
    baseline: Path | None = None
    profile: Profile = Profile.NIGHTLY
    seed: int = DEFAULT_SEED
    campaign_count: int | None = None
    navigator: str | None = None     # a navigator spec (mvff.navigators.registry)
    workers: int | None = None
    suite_mcap: McapSelection = McapSelection.MOST_SEVERE
    mcap: McapSelection = McapSelection.MOST_SEVERE
    progress: bool = True
    night_id: str | None = None
    command_line: str = "mvff nightly"
    oracles_file: Path | None = None
    oracles: OracleConfig | None = None
    # Witness labels on the night's failed runs (harness.witness): "failures", "all" or "none"
    # (the library's default; `mvff nightly` labels failures unless told --witness none), at most
    # witness_sample runs per navigator (None = all).
    witness: str = "none"
    witness_sample: int | None = 100

    def __post_init__(self) -> None:
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731  (frozen)
        set_("out_root", Path(self.out_root))
        set_("scenarios_root", Path(self.scenarios_root))
        if self.baseline is not None:
            set_("baseline", Path(self.baseline))
        set_("profile", Profile(getattr(self.profile, "value", self.profile)))
        if self.navigator is not None:
            spec = getattr(self.navigator, "value", self.navigator)
            resolve_navigator(spec)      # NavigatorLoadError (exit 2) lists what is available
            set_("navigator", spec)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError("nightly", "seed", "an integer >= 0", self.seed)
        count = self.campaign_count
        if count is not None and (isinstance(count, bool) or not isinstance(count, int) or count < 0):
            raise InputError("nightly", "campaign_count", "an integer >= 0", count)
        for name in ("suite_mcap", "mcap"):
            set_(name, enum_value(McapSelection, getattr(self, name), name, "nightly"))
        if self.witness not in ("failures", "all", "none"):
            raise InputError("nightly", "witness", "one of failures, all, none", self.witness)
        ws = self.witness_sample
        if ws is not None and (isinstance(ws, bool) or not isinstance(ws, int) or ws < 1):
            raise InputError("nightly", "witness_sample", "a positive integer or None (all)", ws)
        if self.oracles_file is not None:
            set_("oracles_file", Path(self.oracles_file))
        if self.oracles is None:
            set_("oracles", oracle_profile_option(self.oracles_file))
        if self.night_id is not None and not PATH_TOKEN_PATTERN.match(self.night_id):
            raise InputError("nightly", "night_id", "letters, digits, '.', '_' or '-'", self.night_id)

    @property
    def n_generated(self) -> int:
        return PROFILE_COUNTS[self.profile] if self.campaign_count is None else self.campaign_count

    @property
    def baseline_path(self) -> Path:
        return self.baseline if self.baseline is not None else DEFAULT_BASELINE_PATH

    @property
    def baseline_required(self) -> bool:
        return self.baseline is not None
