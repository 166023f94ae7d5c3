"""The pieces the docs generators share: the --quick command line and its stamp, quoting a
measuring command's output, `make docs-quick`'s sizes, and the oracle validity breakdown."""

from __future__ import annotations

import types

import pytest

from harness.campaign import OracleVerdict, RunSummary
from harness.campaign.validity import oracle_validity
from harness.experiments import docs_blocks
from harness.experiments.oracle_validity_table import by_kind
from harness.experiments.readme_block import STAMP_PATTERN, captured, run_quick_cli

START = "<!-- fake:start (python -m fake.module --write page.md) -->"
END = "<!-- fake:end -->"


def _page(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(f"# page\n\n{START}\nold\n{END}\n\ntail\n", encoding="utf-8")
    return page


def test_run_quick_cli_writes_the_block_and_its_stamp_names_quick(tmp_path):
    page = _page(tmp_path)
    seen = []

    def build(quick, workers):
        seen.append((quick, workers))
        return f"{START}\n\n| a | b |\n|---|---|\n| 1 | 2 |\n{END}"

    assert run_quick_cli(["--quick", "--write", str(page)], description="d", build=build, start=START, end=END,
                         quick_help="small") == 0
    text = page.read_text(encoding="utf-8")
    stamp = STAMP_PATTERN.search(text)
    assert seen == [(True, 1)]
    assert stamp["command"] == "python -m fake.module --quick --workers 1 --write page.md"
    assert "old" not in text and "| 1 | 2 |" in text and text.endswith(f"{END}\n\ntail\n")
    assert run_quick_cli(["--write", str(page)], description="d", build=build, start=START, end=END,
                         quick_help="small") == 0
    assert STAMP_PATTERN.search(page.read_text(encoding="utf-8"))["command"] == \
        "python -m fake.module --workers 1 --write page.md"


def test_run_quick_cli_refuses_a_page_without_markers(tmp_path, capsys):
    page = tmp_path / "page.md"
    page.write_text("no markers\n", encoding="utf-8")
    assert run_quick_cli(["--write", str(page)], description="d", build=lambda q, w: f"{START}\n{END}",
                         start=START, end=END, quick_help="small") == 2
    assert "markers" in capsys.readouterr().err and page.read_text(encoding="utf-8") == "no markers\n"


def test_captured_quotes_the_output_and_a_failed_comparison_is_an_error():
    def ok(argv):
        print("line one")
        print(f"argv {argv}")
        return 0

    def differs(argv):
        print("summaries identical: False")
        return 1

    assert captured(ok, ["--rounds", "1"]) == ["line one", "argv ['--rounds', '1']"]
    with pytest.raises(RuntimeError, match="exited 1: summaries identical: False"):
        captured(differs, [])


def test_make_docs_quick_passes_each_generator_its_quick_size(monkeypatch):
    calls = {}

    def fake(name):
        module = types.SimpleNamespace(START=f"<!-- {name}:start (python -m x --write docs/{name}.md) -->")
        module.main = lambda argv: calls.setdefault(name, argv) and 0
        return module

    monkeypatch.setattr(docs_blocks, "generator", fake)
    assert docs_blocks.main(["--only", "benchmarks", "--only", "oracle-validity", "--only", "compliance-matrix",
                             "--quick"]) == 0
    assert calls == {"benchmarks": ["--quick", "--workers", "1", "--write", "docs/benchmarks.md"],
                     "oracle-validity": ["--count", "300", "--workers", "1", "--write", "docs/oracle-validity.md"],
                     "compliance-matrix": ["--workers", "1", "--write", "docs/compliance-matrix.md"]}
    calls.clear()
    assert docs_blocks.main(["--only", "benchmarks"]) == 0
    assert calls == {"benchmarks": ["--workers", "1", "--write", "docs/benchmarks.md"]}


def _run(i, nav, kind, passed):
    verdict = OracleVerdict(name="stand-on-course", passed=passed, margin=1.0 if passed else -1.0, units="deg",
                            t_min=1.0, target="t1")
    return RunSummary(index=i, navigator=nav, run_id=f"r{i}-{nav}", scenario_id=f"s{i}", kind=kind, encounter=kind,
                      passed=passed, collision=False, min_dist_nm=1.0, colregs_score=0.5, oracles=(verdict,))


def test_by_kind_names_the_kinds_where_the_navigator_passes_too_few():
    runs = ([_run(i, "sbmpc", "crossing-stand-on", i < 1) for i in range(4)]
            + [_run(i, "sbmpc", "overtaking-stand-on", True) for i in range(4, 8)]
            + [_run(i, "mvff", "crossing-stand-on", True) for i in range(8)])
    table = oracle_validity(runs, ("mvff", "sbmpc"))
    assert by_kind(runs, "sbmpc", table)[2:] == ["| stand-on-course | 5/8 (62.5%) | crossing-stand-on 1/4 |"]
    assert by_kind(runs, "mvff", table)[2:] == []        # passes every run: no row


def test_the_realism_blocks_share_one_table_layout(monkeypatch):
    from harness.experiments import colregs_realism, realism_matrix

    def fake(nav, label, realism, count, workers):
        return f"| {nav} | {label} |", (f"| {nav} | {label} (targets) |" if label.startswith("reactive") else None)

    monkeypatch.setattr(realism_matrix, "measure", fake)
    for module, own_rows, first_column in ((realism_matrix, 10, "navigator (own ship and targets)"),
                                           (colregs_realism, 6, "own ship")):
        text = module.build(70, 1)
        assert text.startswith(module.START + "\n") and text.endswith("\n" + module.END)
        own, target = [t for t in text.split("\n\n") if t.startswith("| ")]
        assert len(own.splitlines()) == 2 + own_rows and own.splitlines()[0].endswith("| campaign, wall time |")
        assert target.splitlines()[0].startswith(f"| {first_column} | realism | target runs |")
        assert all(line.endswith("(targets) |") for line in target.splitlines()[2:])
