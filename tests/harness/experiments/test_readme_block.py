"""The README's generated blocks: replaced between their markers, refused without them."""

import pytest

from harness.experiments.readme_block import replace_block, write_block
from mvff.errors import InputError

START, END = "<!-- x:start -->", "<!-- x:end -->"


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
