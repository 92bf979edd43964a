"""Print a digest of every built-in's trajectory under each method, and of some encounters.

Run it before and after a change that should move no trajectory and compare the outputs
(``diff``): a line that differs names the scenario and method whose trajectory moved.

    python scripts/trajectory_digests.py > before.txt
    ... change ...
    python scripts/trajectory_digests.py > after.txt && diff before.txt after.txt

The digest covers the motion: time, position, attitude, rates, speed and mode of every sample,
and the guidance targets; not the clearance or columns a change may add beside them. Every
number is hashed at 12 significant digits (``%.12g``, -0 as 0), the precision the run files
keep, so the digests do not depend on how the CSV writer prints a float: they are the same
for files written with ``repr`` (before fluidnav rounded its output) and rounded ones.
"""

from __future__ import annotations

import hashlib
import sys
from concurrent.futures import ProcessPoolExecutor

from fluidnav.bench.suite import with_method
from fluidnav.runs import guidance_csv, trajectory_csv
from fluidnav.scenarios import builtin_names, load_scenario
from fluidnav.scenarios.generate import moving_encounters
from fluidnav.sim.episode import run_episode

METHODS = ("ifds", "ifds+rolling", "hybrid")


def _jobs() -> list[tuple[str, str, object]]:
    jobs: list[tuple[str, str, object]] = []
    for name in builtin_names():
        sc = load_scenario(name).scenario
        for m in METHODS:
            jobs.append((name, m, sc))
    for dims, rocks, count in ((3, 0, 12), (2, 0, 6), (3, 4, 6)):
        for k, sc in enumerate(moving_encounters(7, count, dims=dims, rocks=rocks)):
            jobs.append((f"encounter-d{dims}-r{rocks}-{k}", "hybrid", sc))
    return jobs


def _field(text: str) -> str:
    """A number at 12 significant digits (-0 as 0); anything else as it is."""
    try:
        return "%.12g" % (float(text) + 0.0)
    except ValueError:
        return text


def _rows(csv_text: str, columns: int | None = None) -> list[str]:
    return [",".join(_field(f) for f in line.split(",")[:columns])
            for line in csv_text.splitlines()]


def _digest(job: tuple[str, str, object]) -> str:
    name, method, sc = job
    res = run_episode(with_method(sc, method))  # type: ignore[arg-type]
    rows = _rows(trajectory_csv(res), 10)
    guidance = "".join(line + "\n" for line in _rows(guidance_csv(res)))
    h = hashlib.sha256(("\n".join(rows) + guidance).encode()).hexdigest()[:16]
    return f"{name:28s} {method:14s} {res.status:9s} {len(res):6d} {h}"


def main() -> None:
    workers = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for line in pool.map(_digest, _jobs()):
            print(line, flush=True)


if __name__ == "__main__":
    main()
