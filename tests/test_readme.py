"""The README's Python examples run as written and print what the README says they print."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_examples() -> None:
    assert len(BLOCKS) >= 2


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs(index: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(BLOCKS[index], f"README.md block {index}", "exec"), {})  # noqa: S102
    printed = out.getvalue().strip()
    assert printed, "every example prints its result"
    # where the README says what the example prints, it must be that
    text = README.read_text()
    after = text[text.index(BLOCKS[index]) + len(BLOCKS[index]):][:400]
    said = re.search(r"prints `([^`]+)`", after)
    if said:
        assert printed == said.group(1)
