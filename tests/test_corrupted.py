"""200 corrupted scenario files, generated from a seed: every one is exit 2 and one line.

``fluidnav validate`` checks all of them in-process; ``fluidnav run`` checks a sample through a
real subprocess (the console script), so start-up and the last-resort handler are covered too.
"""

from __future__ import annotations

import copy
import functools
import json
import os
import random
import subprocess
import sys
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from fluidnav import cli
from fluidnav.scenarios import as_run_dict, load_builtin

SEED = 20240611
N_FILES = 200
N_RUN = 20

Case = tuple[str, str, bytes]  # (kind, suffix, content)


@functools.cache
def _valid() -> dict[str, Any]:
    d = as_run_dict(load_builtin("harbour").model)
    d["obstacles"].append({"shape": "superquadric", "id": "blob", "center_m": [120, -30, 25],
                           "semi_axes_m": [4, 4, 4], "exponents": [1, 1, 3]})
    return d


def _base() -> dict[str, Any]:
    """A valid scenario with every key present (nulls included) and every 3-D shape."""
    return copy.deepcopy(_valid())


def _leaves(node: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    if isinstance(node, dict):
        return [p for k, v in node.items() for p in _leaves(v, (*path, k))]
    if isinstance(node, list) and node:
        return [p for i, v in enumerate(node) for p in _leaves(v, (*path, i))]
    return [path]


def _mappings(node: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [path] if isinstance(node, dict) else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _mappings(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _mappings(v, (*path, i))
    return out


def _get(d: Any, path: tuple[Any, ...]) -> Any:
    for p in path:
        d = d[p]
    return d


def _set(d: Any, path: tuple[Any, ...], value: Any) -> None:
    _get(d, path[:-1])[path[-1]] = value


def _dump(d: Any, rng: random.Random) -> tuple[str, bytes]:
    if rng.random() < 0.25:
        return ".json", json.dumps(d).encode()
    return ".yaml", yaml.safe_dump(d, sort_keys=False).encode()


# -- the corruptions (each always makes the file invalid) -----------------------------------------


def wrong_type(rng: random.Random) -> Case:
    d = _base()
    path = rng.choice(_leaves(d))
    v = _get(d, path)
    if isinstance(v, bool) or v is None:
        new: Any = rng.choice(["yes", "1", {"a": 1}])
    elif isinstance(v, int | float):
        new = rng.choice([str(v), "ten", [v], {"value": v}])
    elif isinstance(v, str):
        new = rng.choice([5, 1.5, [v], {"v": v}])
    else:
        new = "x"
    _set(d, path, new)
    return ("wrong type", *_dump(d, rng))


REQUIRED = [
    ("schema_version",), ("start",), ("goal",), ("start", "position_m"), ("goal", "position_m"),
    ("obstacles", 0, "shape"), ("obstacles", 0, "half_extents_m"), ("obstacles", 1, "radius_m"),
    ("obstacles", 1, "height_m"), ("obstacles", 4, "radius_m"), ("obstacles", 5, "height_m"),
    ("obstacles", 6, "semi_axes_m"), ("obstacles", 7, "exponents"), ("obstacles", 2, "center_m"),
]


def missing_key(rng: random.Random) -> Case:
    d = _base()
    path = rng.choice(REQUIRED)
    del _get(d, path[:-1])[path[-1]]
    if path == ("obstacles", 6, "semi_axes_m") and rng.random() < 0.5:
        del d["obstacles"][6]["trajectory"]  # no centre and no trajectory either
    return ("missing key", *_dump(d, rng))


SIZES = [
    ("obstacles", 0, "half_extents_m", 1), ("obstacles", 1, "radius_m"),
    ("obstacles", 2, "height_m"), ("obstacles", 4, "radius_m"), ("obstacles", 5, "radius_m"),
    ("obstacles", 6, "semi_axes_m", 2), ("obstacles", 7, "semi_axes_m", 0),
    ("vehicle", "speed_mps"), ("t_max_s",), ("dt_s",), ("sensor", "range_m"),
    ("goal", "tolerance_m"), ("vehicle", "max_yaw_rate_dps"),
]


def negative_size(rng: random.Random) -> Case:
    d = _base()
    _set(d, rng.choice(SIZES), rng.choice([-1, -0.5, 0, -1e3, -8]))
    return ("negative size", *_dump(d, rng))


def _numeric_leaves(d: Any) -> list[tuple[Any, ...]]:
    return [p for p in _leaves(d)
            if isinstance(_get(d, p), int | float) and not isinstance(_get(d, p), bool)]


def not_finite(rng: random.Random) -> Case:
    d = _base()
    _set(d, rng.choice(_numeric_leaves(d)), rng.choice([float("nan"), float("inf"),
                                                        float("-inf")]))
    return ("nan or inf", *_dump(d, rng))


def huge_number(rng: random.Random) -> Case:
    d = _base()
    value = rng.choice([1e8, -1e9, 1e300, 3.5e12, 10**400, -(10**25)])
    _set(d, rng.choice(_numeric_leaves(d)), value)
    return ("huge number", ".yaml", yaml.safe_dump(d, sort_keys=False).encode())


def unknown_shape(rng: random.Random) -> Case:
    d = _base()
    k = rng.randrange(len(d["obstacles"]))
    d["obstacles"][k]["shape"] = rng.choice(["blob", "torus", "Sphere", "", "sphere ", "box", 3])
    return ("unknown shape", *_dump(d, rng))


def unknown_key(rng: random.Random) -> Case:
    d = _base()
    path = rng.choice(_mappings(d))
    _get(d, path)[rng.choice(["colour", "radius", "speed", "Name", "x", "obstacle",
                              "safety_margin"])] = 1
    return ("unknown key", *_dump(d, rng))


def empty(rng: random.Random) -> Case:
    return ("empty", ".yaml", rng.choice([b"", b"\n", b"   \n\t\n", b"# a comment only\n",
                                          b"---\n", b"null\n", b"~"]))


def garbage(rng: random.Random) -> Case:
    n = rng.randrange(1, 400)
    data = bytes(rng.randrange(256) for _ in range(n))
    return ("binary garbage", rng.choice([".yaml", ".json", ".bin"]),
            rng.choice([data, b"\x89PNG\r\n\x1a\n" + data, b"\x00" * n, data + b"\xff"]))


def _breaks_yaml(text: str) -> bool:
    try:
        yaml.safe_load(text)
    except yaml.YAMLError:
        return True
    return False


BREAKS: list[Callable[[str], str]] = [
    lambda s: s + " ]",
    lambda s: s.replace(":", ": :", 1),
    lambda s: "\t" + s,
    lambda s: s + " {",
    lambda s: "  - " + s + ": [1, 2",
    lambda s: s.replace(":", "", 1) + ": x: y",
    lambda s: s + ' "unterminated',
    lambda s: "@" + s,
    lambda s: "  " + s,
]


def invalid_yaml(rng: random.Random) -> Case:
    text = yaml.safe_dump(_base(), sort_keys=False)
    lines = text.splitlines()
    while True:  # until the text really is not YAML (most breaks are, at most lines)
        k = rng.randrange(1, len(lines))
        broken = [*lines[:k], rng.choice(BREAKS)(lines[k]), *lines[k + 1:]]
        out = "\n".join(broken) + "\n"
        if _breaks_yaml(out):
            return ("invalid YAML", ".yaml", out.encode())


def not_a_mapping(rng: random.Random) -> Case:
    text = rng.choice(["- 1\n- 2\n", "42\n", "hello\n", "[1, 2, 3]\n", "true\n",
                       "- schema_version: 1\n", "'a string'\n", "3.5\n"])
    return ("not a mapping", rng.choice([".yaml", ".json"]) if text[0] in "[4t3" else ".yaml",
            text.encode())


def wrong_dims(rng: random.Random) -> Case:
    d = _base()
    change = rng.choice([
        lambda: d.update(dims=rng.choice([4, 1, 0, -3, 2.5, "3"])),
        lambda: d.update(dims=2),
        lambda: d["start"].update(position_m=[0, 0, 8, 1]),
        lambda: d["goal"].update(position_m=[140]),
        lambda: d["obstacles"][4].update(center_m=[112, 14]),
        lambda: d.update(waypoints_m=[[10, 10]]),
        lambda: d.update(current_mps=[0.1, 0.2]),
        lambda: d["obstacles"].append({"shape": "circle", "center_m": [10, 50], "radius_m": 2}),
        lambda: d["obstacles"][6]["trajectory"][0].pop(),
    ])
    change()
    return ("wrong dims", *_dump(d, rng))


def trailing_junk(rng: random.Random) -> Case:
    d = _base()
    if rng.random() < 0.4:
        return ("trailing junk", ".json",
                (json.dumps(d) + rng.choice([" x", "}", "\n{}", ",", "]"])).encode())
    text = yaml.safe_dump(d, sort_keys=False)
    while True:
        junk = rng.choice(["}\n", "]]\n", "---\nname: again\n", "... junk\n", "--- [1]\n",
                           "- dangling\n", "key without colon\n"])
        if _breaks_yaml(text + junk):
            return ("trailing junk", ".yaml", (text + junk).encode())


def not_utf8(rng: random.Random) -> Case:
    d = _base()
    d["description"] = "Caf\u00e9 du port, \u00e0 l'\u00e9cluse"
    text = yaml.safe_dump(d, sort_keys=False, allow_unicode=True)
    enc = rng.choice(["latin-1", "utf-16", "cp1252"])
    return ("not UTF-8", ".yaml", text.encode(enc))


def semantic(rng: random.Random) -> Case:
    d = _base()
    change = rng.choice([
        lambda: d["start"].update(position_m=[112, 14, 13]),            # inside the rock
        lambda: d["goal"].update(position_m=[45, -5, 5]),               # inside the pier
        lambda: d.update(depth_limits_m=[40, 2]),
        lambda: d.update(depth_limits_m=[10, 40]),                      # start above it
        lambda: d["obstacles"][1].update(id="pier"),
        lambda: d["vehicle"].update(model="remus100", max_rpm=0),
        lambda: d.update(schema_version=rng.choice([0, 2, 99])),
        lambda: d["obstacles"][6].update(velocity_mps=[1, 0, 0]),
        lambda: d["obstacles"][6].update(trajectory=[[5, 0, 0, 6], [1, 9, 9, 6]]),
        lambda: d.update(dt_plan_s=0.01),
        lambda: d.update(name="../../etc"),
        lambda: d["planner"].update(tau=0),
        lambda: d["planner"]["rolling"].update(sigma0_bounds=[3, 1]),
        lambda: d["start"].update(pitch_deg=60),
    ])
    change()
    return ("semantic", *_dump(d, rng))


def duplicate_key(rng: random.Random) -> Case:
    text = yaml.safe_dump(_base(), sort_keys=False)
    key = rng.choice(["dims: 3\n", "seed: 1\n", "name: twice\n"])
    return ("duplicate key", ".yaml", (key + text).encode())


GENERATORS: list[Callable[[random.Random], Case]] = [
    wrong_type, missing_key, negative_size, not_finite, huge_number, unknown_shape, unknown_key,
    empty, garbage, invalid_yaml, not_a_mapping, wrong_dims, trailing_junk, not_utf8, semantic,
    duplicate_key,
]


def generate(seed: int = SEED, n: int = N_FILES) -> list[Case]:
    """``n`` corrupted files, every kind about equally often, reproducible from ``seed``."""
    rng = random.Random(seed)
    return [GENERATORS[i % len(GENERATORS)](rng) for i in range(n)]


CASES = generate()


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[str, Path]]:
    d = tmp_path_factory.mktemp("corrupted")
    out = []
    for i, (kind, suffix, content) in enumerate(CASES):
        p = d / f"case{i:03d}{suffix}"
        p.write_bytes(content)
        out.append((kind, p))
    return out


def test_the_corpus_is_reproducible_and_varied() -> None:
    assert generate() == CASES
    assert len(CASES) == N_FILES
    kinds = {k for k, _, _ in CASES}
    assert len(kinds) == len(GENERATORS)
    # some kinds have only a few forms (an empty file is one of a handful of blank strings,
    # a file that is not UTF-8 one of two encodings): every kind varies, most files differ
    for kind in kinds:
        assert len({c for k, _, c in CASES if k == kind}) >= 2, kind
    assert len({c for _, _, c in CASES}) > 0.7 * N_FILES


def _check(kind: str, path: Path, code: int, stdout: str, stderr: str) -> None:
    where = f"{kind} {path.name}: {stderr!r}"
    assert code == 2, where
    lines = stderr.splitlines()
    assert len(lines) == 1, where
    assert lines[0].startswith("error: "), where
    assert "Traceback" not in stdout + stderr, where
    assert stdout == "", where


def test_validate_rejects_every_corrupted_file(corpus: list[tuple[str, Path]]) -> None:
    runner = CliRunner()
    for kind, path in corpus:
        res = runner.invoke(cli.app, ["validate", str(path)])
        assert res.exception is None or isinstance(res.exception, SystemExit), (
            kind, path.name, res.exception)
        _check(kind, path, res.exit_code, res.stdout, res.stderr)


def _fluidnav() -> list[str]:
    script = Path(sys.executable).with_name("fluidnav")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "from fluidnav.cli import main; main()"]


def test_run_rejects_a_sample_in_a_subprocess(
    corpus: list[tuple[str, Path]], tmp_path: Path
) -> None:
    kinds = len(GENERATORS)  # every kind once, then the rest from the second round
    picks = list(range(kinds)) + [kinds + 1 + 2 * j for j in range(N_RUN - kinds)]
    sample = [corpus[i] for i in picks]
    assert len({kind for kind, _ in sample}) == kinds
    env = {k: v for k, v in os.environ.items() if k != "FLUIDNAV_DEBUG"}

    def run(item: tuple[str, Path]) -> tuple[str, Path, subprocess.CompletedProcess[str]]:
        kind, path = item
        out = tmp_path / f"out-{path.stem}"
        proc = subprocess.run(
            [*_fluidnav(), "run", str(path), "--out", str(out)], capture_output=True, text=True,
            errors="replace", cwd=tmp_path, env=env, timeout=120, check=False,
        )
        assert not out.exists(), f"{kind} {path.name}: wrote {out}"
        return kind, path, proc

    with ThreadPoolExecutor(max_workers=min(8, os.cpu_count() or 2)) as pool:
        results = list(pool.map(run, sample))
    assert len(results) == N_RUN
    for kind, path, proc in results:
        _check(kind, path, proc.returncode, proc.stdout, proc.stderr)
