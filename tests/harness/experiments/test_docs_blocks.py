"""Every generated block in the docs names a generator that exists, writes the page it sits in,
and carries its stamp: command, commit, date and machine. Pages a report command writes whole
carry the same stamp. A measured-looking table outside a block fails, unless the allow-list
below names it with a reason."""

import re
import sys
from pathlib import Path

import pytest

from harness.experiments.docs_blocks import GENERATORS, QUICK, REPORTS, STORED, generator, main, target_of
from harness.experiments.readme_block import STAMP_PATTERN, marker_command

ROOT = Path(__file__).resolve().parents[3]
PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").glob("*.md")])
START = re.compile(r"^<!-- (?P<name>[a-z0-9-]+):start(?P<rest>.*)-->$", re.M)

# A table is measured-looking when a cell holds a number with a unit of time or size (`12.5 s`,
# `3 MiB`), or a column headed by such a unit or a rate (`CPU s`, `evals/s`) holds numbers.
UNIT = r"(?:CPU s|CPU ms|s|ms|us|µs|MiB|MB|KiB|KB|kB|GiB|GB|bytes|B)"
MEASURED_CELL = re.compile(r"\d(?:[\d,]*\d)?(?:\.\d+)?\s?" + UNIT + r"(?![\w/])")
MEASURED_HEAD = re.compile(r"\b(?:CPU s|wall s|CPU ms|ms|s per \w+|MiB|MB|KiB|GB|GiB)\b|\w/s\b|per (?:CPU )?s(?:econd)?\b")
NUMBER = re.compile(r"^\**[\d,.]+\s*(?:[x×%])?\**$")

# (page, the table's header row) -> why the table is not a measurement to generate.
REFERENCE_TABLES = {
    ("navigators.md", "| parameter | value | source |"):
        "MVFF's parameters (durations of the method, from the paper), not measurements",
    ("sbmpc.md", "| parameter | value | source |"):
        "SB-MPC's parameters (its horizon and step, from the published method), not measurements",
    ("recorded_tracks.md", "| input | what happens |"):
        "the error each bad input gets; the sizes are limits of the reader, not measurements",
    ("reliability.md", "| # | What went wrong | Fix | Test |"):
        "a record of the defects issue 25 found and the tests that now pin them; the sizes and "
        "seconds quote the failures' own messages and the deadline's default",
}


def blocks(pages=None) -> list[tuple[Path, str, str, str]]:
    """(page, name, start line, body) of every generated block of every page."""
    found = []
    for page in PAGES if pages is None else pages:
        text = page.read_text(encoding="utf-8")
        for match in START.finditer(text):
            end = f"<!-- {match['name']}:end -->"
            body = text[match.end():text.find(end, match.end())] if end in text[match.end():] else None
            found.append((page, match["name"], match.group(0), body))
    return found


def _cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def loose_tables(text: str) -> list[tuple[int, str, list[str]]]:
    """(line, header row, data rows) of every markdown table outside generated blocks and code fences."""
    lines, found, i = text.split("\n"), [], 0
    end, fenced = None, False
    while i < len(lines):
        line = lines[i]
        fenced = fenced != line.startswith("```")
        start = START.match(line)
        if start:
            end = f"<!-- {start['name']}:end -->"
        elif end is not None and line.strip() == end:
            end = None
        if (end is None and not fenced and line.lstrip().startswith("|") and i + 1 < len(lines)
                and re.match(r"^\s*\|[\s:|-]+\|\s*$", lines[i + 1])):
            j = i + 2
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                j += 1
            found.append((i + 1, line.strip(), lines[i + 2:j]))
            i = j
            continue
        i += 1
    return found


def measured(header: str, rows: list[str]) -> str | None:
    """Why a table looks measured (None: it does not)."""
    for row in rows:
        for cell in _cells(row):
            if MEASURED_CELL.search(cell):
                return f"cell {cell!r}"
    for k, head in enumerate(_cells(header)):
        values = [_cells(r)[k] for r in rows if len(_cells(r)) > k]
        if MEASURED_HEAD.search(head) and any(NUMBER.match(v) for v in values):
            return f"column {head!r} holds numbers"
    return None


def measured_tables(pages) -> list[tuple[str, str, int, str]]:
    """(page name, header, line, why) of every measured-looking table outside a block, report
    pages (written whole by a stamped command) left out."""
    reports = {Path(p).name for p in REPORTS}
    return [(page.name, header, line, why) for page in pages if page.name not in reports
            for line, header, rows in loose_tables(page.read_text(encoding="utf-8"))
            if (why := measured(header, rows)) is not None]


def test_the_docs_have_generated_blocks():
    names = {name for _, name, _, _ in blocks()}
    assert names == set(GENERATORS) | set(STORED)
    assert set(QUICK) <= set(GENERATORS)


@pytest.mark.parametrize("page, name, start, body", blocks(), ids=lambda v: v if isinstance(v, str) else None)
def test_each_block_names_an_existing_generator_of_its_own_page_and_is_stamped(page, name, start, body):
    assert name in GENERATORS or name in STORED, \
        f"{page.name}: block {name!r} names no generator of harness.experiments.docs_blocks"
    assert body is not None, f"{page.name}: block {name!r} has no end marker"
    stamp = STAMP_PATTERN.search(body)
    assert stamp is not None, f"{page.name}: block {name!r} carries no stamp line"
    assert stamp["commit"] and stamp["date"] and stamp["machine"]
    if name in GENERATORS:
        module = generator(name)
        assert module.START == start and callable(module.main)
        assert marker_command(start) == f"python -m {GENERATORS[name]} --write {target_of(module)}"
        assert (ROOT / target_of(module)) == page, "the generator writes another page"
        # the block's own generator, or one that declares it writes this block too (ALSO_WRITES)
        writers = [GENERATORS[name]] + [GENERATORS[g] for g in GENERATORS
                                        if name in getattr(generator(g), "ALSO_WRITES", ())]
        assert any(stamp["command"].startswith(f"python -m {w} ") for w in writers), (stamp["command"], writers)
    else:
        module = __import__(STORED[name], fromlist=["main"])
        assert callable(module.main)
        command = marker_command(start)
        assert command.startswith(f"python -m {STORED[name]} ")
        assert (ROOT / command.rpartition("--write ")[2].strip()) == page, "the block names another page"
        assert stamp["command"].startswith(f"python -m {STORED[name]} ")


@pytest.mark.parametrize("page, module", sorted(REPORTS.items()))
def test_each_report_page_carries_the_stamp_of_its_command(page, module):
    stamp = STAMP_PATTERN.search((ROOT / page).read_text(encoding="utf-8"))
    assert stamp is not None, f"{page}: no stamp line"
    assert stamp["command"] == f"python -m {module}" or stamp["command"].startswith(f"python -m {module} ")
    assert stamp["commit"] and stamp["date"] and stamp["machine"]
    assert callable(__import__(module, fromlist=["main"]).main)


def test_no_measured_table_lives_outside_a_generated_block():
    allowed = set(REFERENCE_TABLES)
    found = measured_tables(PAGES)
    loose = [f"{page}:{line}: {header[:80]} ({why})" for page, header, line, why in found
             if (page, header) not in allowed]
    assert not loose, "measured tables outside a generated block (generate them, or allow-list a reference table):\n" \
                      + "\n".join(loose)
    unused = allowed - {(page, header) for page, header, _, _ in found}
    assert not unused, f"allow-list entries that match no measured-looking table any more: {sorted(unused)}"


def test_a_pasted_timing_table_is_caught_and_a_generated_one_is_not(tmp_path):
    page = tmp_path / "x.md"
    table = "| case | CPU s |\n|---|---:|\n| one | 1.25 |\n"
    page.write_text("# x\n\n" + table + "\n<!-- a:start (python -m m --write x.md) -->\n" + table
                    + "<!-- a:end -->\n\n| rule | text |\n|---|---|\n| 8(d) | at a safe distance |\n"
                    "\n```\n| in | code, 3 s |\n|---|---|\n```\n", encoding="utf-8")
    assert [(line, why) for _, _, line, why in measured_tables([page])] == [(3, "column 'CPU s' holds numbers")]
    page.write_text("| step | time |\n|---|---|\n| search | 12.5 s |\n", encoding="utf-8")
    assert [why for *_, why in measured_tables([page])] == ["cell '12.5 s'"]


def test_a_block_naming_no_generator_is_found(tmp_path, monkeypatch):
    page = tmp_path / "x.md"
    page.write_text("<!-- made-up:start (python -m harness.experiments.made_up --write x.md) -->\n"
                    "<!-- made-up:end -->\n", encoding="utf-8")
    monkeypatch.setattr(sys.modules[__name__], "PAGES", [page])
    assert [(n, n in GENERATORS) for _, n, _, _ in blocks()] == [("made-up", False)]


def test_make_docs_lists_every_generator(capsys):
    assert main(["--list"]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in listed] == list(GENERATORS)
