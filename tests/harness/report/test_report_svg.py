"""Inline SVG from matplotlib: no URL, ids prefixed, references kept."""

from __future__ import annotations

import re

import pytest
from matplotlib.figure import Figure

from harness.report import figure_svg


def _figure() -> Figure:
    fig = Figure(figsize=(2, 2))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1], marker="o")
    ax.set_title("t")
    return fig


def test_inline_svg_is_url_free_and_prefixed():
    svg = figure_svg(_figure(), "fig1", title="a <title>")
    assert svg.startswith("<svg ") and svg.endswith("</svg>")
    assert not re.search(r"https?://|xmlns|<\?xml|DOCTYPE|xlink:", svg)
    ids = re.findall(r'\bid="([^"]+)"', svg)
    assert ids and all(i.startswith("fig1-") for i in ids)
    refs = re.findall(r'href="#([^"]+)"', svg) + re.findall(r"url\(#([^)]+)\)", svg)
    assert refs and set(refs) <= set(ids)
    assert "<title>a &lt;title&gt;</title>" in svg


def test_two_figures_share_no_id():
    a, b = figure_svg(_figure(), "a"), figure_svg(_figure(), "b")
    assert not set(re.findall(r'\bid="([^"]+)"', a)) & set(re.findall(r'\bid="([^"]+)"', b))


def test_same_figure_same_bytes():
    assert figure_svg(_figure(), "x") == figure_svg(_figure(), "x")


def test_prefix_must_be_an_xml_name():
    with pytest.raises(ValueError):
        figure_svg(_figure(), "1 bad")
