"""What the report knows of each navigator that ran: its provenance (spec, version, package,
params hash, from the stored runs plus the package that provides the spec now) and its declared
overlays (Navigator.overlays), so nothing navigator-specific is drawn for a navigator that does
not declare it."""

from __future__ import annotations

import json
from typing import Any

import pandas as pd

from harness.storage.runs import navigator_of, navigator_spec_of

__all__ = ["Navigators"]


class Navigators:
    """Resolves each stored navigator spec once (importing a plugin file or module, never
    running it); a spec that no longer loads is reported, not fatal: the runs are stored."""

    def __init__(self) -> None:
        self._resolved: dict[str, tuple[Any, str]] = {}

    def _resolve(self, spec: str) -> tuple[Any, str]:
        if spec not in self._resolved:
            from mvff.navigators.registry import NavigatorLoadError, describe, resolve_navigator

            try:
                self._resolved[spec] = (resolve_navigator(spec), describe(spec).source)
            except (NavigatorLoadError, KeyError, OSError, ImportError) as exc:
                self._resolved[spec] = (None, f"does not load here now: {exc}")
        return self._resolved[spec]

    def overlays(self, row: dict[str, Any]) -> tuple[str, ...]:
        cls, _ = self._resolve(navigator_spec_of(row))
        return tuple(getattr(cls, "overlays", ())) if cls is not None else ()

    def circle_nm(self, row: dict[str, Any]) -> float | None:
        """The collision-avoidance radius to draw for this run, only when its navigator declares
        the "ca_circle" overlay (the radius is the run's scenario's ca_radius_nm)."""
        if "ca_circle" not in self.overlays(row):
            return None
        nav = json.loads(row["scenario_json"]).get("own_ship", {}).get("navigator", {})
        radius = nav.get("ca_radius_nm")
        return float(radius) if isinstance(radius, (int, float)) else None

    def provenance(self, runs: pd.DataFrame) -> list[tuple[str, str, str, str, str, int]]:
        """(navigator, spec, version(s), package, params hash(es), runs) per navigator."""
        out: dict[str, dict[str, Any]] = {}
        for row in runs.to_dict("records"):
            name = navigator_of(row)
            entry = out.setdefault(name, {"specs": [], "versions": set(), "params": set(), "n": 0})
            spec = navigator_spec_of(row)
            if spec not in entry["specs"]:
                entry["specs"].append(spec)
            for key, field in (("versions", "navigator_version"), ("params", "navigator_params_hash")):
                value = row.get(field)
                if isinstance(value, str) and value:
                    entry[key].add(value)
            entry["n"] += 1
        rows = []
        for name, e in out.items():
            packages = "; ".join(self._resolve(spec)[1] for spec in e["specs"])
            rows.append((name, ", ".join(e["specs"]), ", ".join(sorted(e["versions"])) or "not stored",
                         packages, ", ".join(sorted(e["params"])) or "not stored", e["n"]))
        return rows
