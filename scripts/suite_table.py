"""The standard suite's summary from the rows of several results databases.

`fluidnav bench run` writes the summary of the planners of ONE run. When the planners were
run into different databases (the README's table: `hybrid` in one run, the baselines in
another), this pools their rows: for each planner the configuration with the most rows in the
databases given, only the episodes of the first ``--episodes`` indices of each category and
dimension that EVERY planner has, and prints `summary.md`'s Markdown (or writes it).

Run: .venv/bin/python scripts/suite_table.py --db A.sqlite --db B.sqlite [--episodes 100]
     [--out summary.md]
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

from fluidnav.bench.standard import SuiteSpec, parse_id
from fluidnav.bench.store import Row, Store
from fluidnav.bench.summary import summarize, summary_markdown


def pooled(dbs: list[Path], episodes: int, version: str) -> list[Row]:
    """Each planner's rows (its most common configuration), on the episodes all share."""
    by_planner: dict[str, list[Row]] = {}
    for db in dbs:
        with Store(db) as store:
            rows = store.rows(version)
        for planner in sorted({r.key.planner for r in rows}):
            if planner in by_planner:
                raise SystemExit(f"{db}: planner {planner!r} is in two databases")
            mine = [r for r in rows if r.key.planner == planner]
            config = Counter(r.key.config for r in mine).most_common(1)[0][0]
            by_planner[planner] = [r for r in mine if r.key.config == config
                                   and parse_id(r.key.episode)[2] < episodes]
    shared = set.intersection(*({r.key.episode for r in rows} for rows in by_planner.values()))
    return [r for rows in by_planner.values() for r in rows if r.key.episode in shared]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--db", type=Path, action="append", required=True)
    ap.add_argument("--episodes", type=int, default=100, help="per category and dimension")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    rows = pooled(args.db, args.episodes, SuiteSpec().version)
    n = len({r.key.episode for r in rows})
    text = summary_markdown(summarize(rows), title=f"standard suite, {n} episodes per planner")
    if args.out is None:
        print(text)
    else:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
