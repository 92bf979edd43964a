"""What the first run after installing costs: numba compiling the kernels (issue 14).

Compiles everything ``fluidnav compile`` compiles into an empty cache folder (a fresh
``NUMBA_CACHE_DIR``), recording numba's compile events: which kernels, how many
specialisations (one per argument-type signature), and the CPU seconds of each (its own time,
without the kernels it calls). Then runs ``fluidnav demo`` twice against that cache, as the
first and a later run after installing would. Takes minutes; not part of ``make bench``.

Run: .venv/bin/python benchmarks/first_run.py
"""

from __future__ import annotations

import collections
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXE = Path(sys.executable).with_name("fluidnav")

_PROBE = r"""
import json, sys, time
from numba.core import event
records, stack = [], []
class L(event.Listener):
    def on_start(self, ev):
        stack.append(time.process_time())
    def on_end(self, ev):
        c0 = stack.pop()
        f = ev.data["dispatcher"].py_func
        records.append([f"{f.__module__}.{f.__qualname__}", str(ev.data["args"]),
                        time.process_time() - c0, len(stack)])
event.register("numba:compile", L())
from fluidnav.warmup import compile_kernels
c0 = time.process_time()
compile_kernels()
json.dump({"records": records, "cpu": time.process_time() - c0}, open(sys.argv[1], "w"))
"""


def _own_times(records: list[list]) -> list[float]:
    """Each compile's CPU time less that of the compiles it started (they end before it)."""
    own, pending = [], []
    for _name, _args, cpu, depth in records:
        child = 0.0
        while pending and pending[-1][0] > depth:
            d, c = pending.pop()
            child += c if d == depth + 1 else 0.0
        own.append(cpu - child)
        pending.append((depth, cpu))
    return own


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "cache")}
        out = Path(tmp) / "compile.json"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", _PROBE, str(out)], check=True, env=env)
        wall = time.perf_counter() - t0
        data = json.loads(out.read_text())
        recs = data["records"]
        own = _own_times(recs)
        mine = [(r, o) for r, o in zip(recs, own, strict=True) if r[0].startswith("fluidnav")]
        per = collections.defaultdict(lambda: [0, 0.0])
        for r, o in mine:
            per[r[0]][0] += 1
            per[r[0]][1] += o
        print(f"cold compile (fluidnav compile): {wall:.0f} s wall, {data['cpu']:.0f} s CPU; "
              f"{len(per)} fluidnav kernels in {len(mine)} specialisations "
              f"({sum(o for _, o in mine):.0f} s CPU of their own), {len(recs) - len(mine)} "
              f"numba helpers ({sum(own) - sum(o for _, o in mine):.0f} s)")
        for name, (n, cpu) in sorted(per.items(), key=lambda x: -x[1][1])[:12]:
            print(f"  {cpu:6.1f} s  x{n}  {name.removeprefix('fluidnav.')}")
        for label in ("first fluidnav demo (cache filled by the above)", "second fluidnav demo"):
            with tempfile.TemporaryDirectory() as where:
                c0 = os.times()
                t0 = time.perf_counter()
                subprocess.run([str(EXE), "demo"], check=True, env=env, cwd=where,
                               capture_output=True)
                c1 = os.times()
                cpu = (c1.children_user - c0.children_user) + (c1.children_system
                                                                - c0.children_system)
                print(f"{label}: {time.perf_counter() - t0:.1f} s wall, {cpu:.1f} s CPU")


if __name__ == "__main__":
    main()
