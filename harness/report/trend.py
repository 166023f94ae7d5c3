"""Each oracle's pass rate over the nights under one root, per navigator (the night manifests'
`oracle_rates`; nights written before them are left out of these plots, not zero)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from harness.nightly.manifest import HistoryEntry
from harness.plots import plain_text
from harness.report.svg import figure_svg

__all__ = ["oracle_trend_svgs"]


def oracle_trend_svgs(history: Sequence[HistoryEntry]) -> list[str]:
    """One figure per navigator: pass rate (%) of each oracle per night, oldest left."""
    nights = [h for h in history if h.manifest is not None and h.manifest.oracle_rates]
    if len(nights) < 2:
        return []
    navigators: list[str] = []
    for h in nights:
        for r in h.manifest.oracle_rates:
            if r.navigator not in navigators:
                navigators.append(r.navigator)
    x = np.arange(len(nights))
    out = []
    for n, nav in enumerate(navigators):
        oracles = sorted({r.oracle for h in nights for r in h.manifest.oracle_rates if r.navigator == nav})
        fig = Figure(figsize=(7.2, 3.0), layout="constrained")
        ax = fig.add_subplot()
        colors = [f"C{i % 10}" for i in range(len(oracles))]
        for i, oracle in enumerate(oracles):
            y = []
            for h in nights:
                rate = next((r for r in h.manifest.oracle_rates if r.navigator == nav and r.oracle == oracle), None)
                y.append(np.nan if rate is None or not rate.runs else 100.0 * rate.passed / rate.runs)
            ax.plot(x, y, marker="o", markersize=3, linewidth=1.0, color=colors[i],
                    linestyle="-" if i < 10 else "--", label=plain_text(oracle))
        ax.set_xticks(x, [h.night_id[:8] + "\n" + h.night_id[9:15] if len(h.night_id) >= 15 else h.night_id
                          for h in nights], fontsize=6)
        ax.set_ylim(-3, 103)
        ax.set_ylabel("pass rate (%)")
        ax.set_title(f"navigator {plain_text(nav)}: pass rate of each oracle per night", fontsize=9)
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5))
        out.append(figure_svg(fig, f"trend{n}", title=f"oracle trend of {nav}"))
    return out
