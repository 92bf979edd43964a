"""What the package index and a citing user see: the long description, licence, citation,
changelog, version and extras."""

from __future__ import annotations

import contextlib
import importlib.metadata as md
import io
import re
import tomllib
from pathlib import Path

import pytest
import yaml

import fluidnav

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
PROJECT = PYPROJECT["project"]
LONG = ROOT / PROJECT["readme"]["file"]
PAPER = ("Dynamic Obstacle Avoidance Method for 2D Robot with Underwater Actuator in Velocity "
         "Vector Coordinate System")


def test_the_long_description_has_no_link_into_the_repository() -> None:
    text = LONG.read_text()
    assert PROJECT["readme"]["content-type"] == "text/markdown"
    assert "![" not in text, "pictures do not travel to the package index"
    for target in re.findall(r"\]\(([^)]*)\)", text):
        assert target.startswith(("https://", "http://")), target
    assert PAPER in " ".join(text.split())


@pytest.mark.parametrize("index", range(len(re.findall(r"```python\n", LONG.read_text()))))
def test_the_long_descriptions_example_prints_what_it_says(
    index: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    text = LONG.read_text()
    block = re.findall(r"```python\n(.*?)```", text, flags=re.S)[index]
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block, f"long description block {index}", "exec"), {})  # noqa: S102
    said = re.search(r"prints `([^`]+)`", text[text.index(block) + len(block):][:300])
    assert said and out.getvalue().strip() == said.group(1)


def test_licence_citation_and_changelog() -> None:
    assert "MIT License" in (ROOT / "LICENSE").read_text()
    assert PROJECT["license"] == "MIT" and PROJECT["license-files"] == ["LICENSE"]
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    assert "version" not in cff, "the version has one source: fluidnav/_version.py"
    paper = cff["references"][0]
    assert " ".join(paper["title"].split()) == PAPER and paper["authors"]
    assert PAPER in " ".join((ROOT / "README.md").read_text().split())
    assert "## [Unreleased]" in (ROOT / "CHANGELOG.md").read_text()


def test_one_version() -> None:
    assert PROJECT["dynamic"] == ["version"] and "version" not in PROJECT
    attr = PYPROJECT["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    assert attr == "fluidnav._version.__version__"
    assert md.version("fluidnav") == fluidnav.__version__


def test_classifiers_say_what_is_true() -> None:
    classifiers = PROJECT["classifiers"]
    assert "License :: OSI Approved :: MIT License" not in classifiers  # license = "MIT" says it
    versions = [c.rsplit(" ", 1)[-1] for c in classifiers
                if re.match(r"Programming Language :: Python :: 3\.\d+$", c)]
    assert versions and all(tuple(map(int, v.split("."))) >= (3, 11) for v in versions)
    assert PROJECT["requires-python"] == ">=3.11"


def _imported_modules() -> set[str]:
    names: set[str] = set()
    for path in (ROOT / "src" / "fluidnav").rglob("*.py"):
        for m in re.finditer(r"^\s*(?:from|import)\s+([A-Za-z_][\w]*)", path.read_text(),
                             flags=re.M):
            names.add(m.group(1))
        # a backend named to the library that loads it (xarray's engine="netcdf4")
        names.update(re.findall(r'engine="(\w+)"', path.read_text()))
    return names


@pytest.mark.parametrize("extra", sorted(set(PROJECT["optional-dependencies"]) - {"dev"}))
def test_every_extra_is_used_by_the_code(extra: str) -> None:
    """An extra installs packages that fluidnav's code imports (the dev tools aside)."""
    by_dist: dict[str, list[str]] = {}
    for module, dists in md.packages_distributions().items():
        for dist in dists:
            by_dist.setdefault(re.sub(r"[-_.]+", "-", dist).lower(), []).append(module)
    used = _imported_modules()
    reqs = PROJECT["optional-dependencies"][extra]
    assert reqs, f"[{extra}] installs nothing"
    for req in reqs:
        dist = re.sub(r"[-_.]+", "-", re.split(r"[\[<>=!~; ]", req)[0]).lower()
        modules = by_dist.get(dist)
        if modules is None:
            pytest.skip(f"{dist} is not installed here")
        lowered = {u.lower() for u in used}
        assert {m.lower() for m in modules} & lowered, (
            f"[{extra}]: no module of {dist} ({modules}) is imported")
