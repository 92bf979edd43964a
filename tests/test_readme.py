"""The README's Python examples run as written and print what the README says they print."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

from fluidnav.errors import FluidnavError

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
OPTIONAL = {"pandas", "gymnasium", "rosbags", "mcap", "mcap_ros2"}
"""Packages of optional extras (and of the test extra): an example that needs a missing one
is skipped, with the reason."""


def test_the_readme_has_examples() -> None:
    assert len(BLOCKS) >= 2


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs(index: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(BLOCKS[index], f"README.md block {index}", "exec"), {})  # noqa: S102
    except ModuleNotFoundError as exc:  # an example of an optional extra that is not installed
        if (exc.name or "").split(".")[0] in OPTIONAL:
            pytest.skip(f"the example needs {exc.name} (an optional extra)")
        raise
    except FluidnavError as exc:  # fluidnav's own word for a missing extra
        if "pip install 'fluidnav[" in str(exc):
            pytest.skip(str(exc))
        raise
    printed = out.getvalue().strip()
    assert printed, "every example prints its result"
    # where the README says what the example prints, it must be that
    text = README.read_text()
    after = text[text.index(BLOCKS[index]) + len(BLOCKS[index]):][:400]
    said = re.search(r"prints `([^`]+)`", after)
    if said:
        assert printed == said.group(1)
