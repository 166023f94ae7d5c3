"""Every generated block in the docs names a generator that exists, writes the page it sits in,
and carries its stamp: command, commit, date and machine."""

import re
import sys
from pathlib import Path

import pytest

from harness.experiments.docs_blocks import GENERATORS, generator, main, target_of
from harness.experiments.readme_block import STAMP_PATTERN, marker_command

ROOT = Path(__file__).resolve().parents[3]
PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").glob("*.md")])
START = re.compile(r"^<!-- (?P<name>[a-z0-9-]+):start(?P<rest>.*)-->$", re.M)


def blocks() -> list[tuple[Path, str, str, str]]:
    """(page, name, start line, body) of every generated block of every page."""
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for match in START.finditer(text):
            end = f"<!-- {match['name']}:end -->"
            body = text[match.end():text.find(end, match.end())] if end in text[match.end():] else None
            found.append((page, match["name"], match.group(0), body))
    return found


def test_the_docs_have_generated_blocks():
    names = {name for _, name, _, _ in blocks()}
    assert names == set(GENERATORS)


@pytest.mark.parametrize("page, name, start, body", blocks(), ids=lambda v: v if isinstance(v, str) else None)
def test_each_block_names_an_existing_generator_of_its_own_page_and_is_stamped(page, name, start, body):
    assert name in GENERATORS, f"{page.name}: block {name!r} names no generator of harness.experiments.docs_blocks"
    module = generator(name)
    assert module.START == start and callable(module.main)
    assert marker_command(start) == f"python -m {GENERATORS[name]} --write {target_of(module)}"
    assert (ROOT / target_of(module)) == page, "the generator writes another page"
    assert body is not None, f"{page.name}: block {name!r} has no end marker"
    stamp = STAMP_PATTERN.search(body)
    assert stamp is not None, f"{page.name}: block {name!r} carries no stamp line"
    assert stamp["command"].startswith(f"python -m {GENERATORS[name]} ")
    assert stamp["commit"] and stamp["date"] and stamp["machine"]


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
