"""The README's generated blocks: replaced between their markers, refused without them."""

import pytest

from harness.experiments.readme_block import replace_block, write_block
from mvff.errors import InputError

START, END = "<!-- x:start (python -m x --write README.md) -->", "<!-- x:end -->"


def test_only_the_marked_block_is_replaced(tmp_path):
    path = tmp_path / "README.md"
    path.write_text(f"intro\n{START}\nold table\n{END}\noutro\n", encoding="utf-8")
    write_block(path, f"{START}\nnew table\n{END}", START, END)
    assert path.read_text(encoding="utf-8") == f"intro\n{START}\nnew table\n{END}\noutro\n"
    assert [p.name for p in tmp_path.iterdir()] == ["README.md"]


@pytest.mark.parametrize("text", ["no markers", f"{START}\n{END}\n{START}\n{END}", f"{START} only"])
def test_missing_or_repeated_markers_are_an_error_naming_the_file(text):
    with pytest.raises(InputError, match="README.md"):
        replace_block(text, "x", START, END, "README.md")


def test_the_command_line_prints_or_writes_the_block_and_exits_2_without_markers(tmp_path, capsys):
    from harness.experiments.readme_block import run_cli

    def build(count, workers):
        return f"{START}\ncount {count}, workers {workers}\n{END}"

    kwargs = dict(description="x", build=build, start=START, end=END, default_count=7, count_help="n")
    assert run_cli([], **kwargs) == 0
    assert "count 7, workers 2" in capsys.readouterr().out
    readme = tmp_path / "README.md"
    readme.write_text(f"{START}\n{END}\n", encoding="utf-8")
    assert run_cli(["--count", "3", "--write", str(readme)], **kwargs) == 0
    assert "count 3, workers 2" in readme.read_text(encoding="utf-8")
    plain = tmp_path / "plain.md"
    plain.write_text("no markers\n", encoding="utf-8")
    assert run_cli(["--write", str(plain)], **kwargs) == 2
    assert "plain.md" in capsys.readouterr().err and plain.read_text(encoding="utf-8") == "no markers\n"
