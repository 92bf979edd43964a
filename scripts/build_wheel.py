"""Build the wheel with the numba kernels compiled ahead, for the machine that builds it.

    python scripts/build_wheel.py            # make wheel; writes dist/fluidnav-<v>-py3-none-any.whl

A plain wheel makes the first run after ``pip install`` compile every kernel (one to four
minutes on a 2-core machine). This script builds the plain wheel, unpacks it, runs
``fluidnav.warmup.compile_kernels`` against the unpacked package (so numba writes its cache,
``__pycache__/*.nbi`` and ``*.nbc``, beside the modules, where it looks for it once installed)
and packs the wheel again with those files in its RECORD.

Numba uses such a cache only with the same numba version, the same Python and the same kind of
CPU (the cache records them; elsewhere it compiles once, as without it, and caches beside the
package or in the user's cache folder), and only while the installed package's folder is
writable. The script prints what the cache was built for.
"""

from __future__ import annotations

import base64
import csv
import hashlib
import io
import os
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CACHE_SUFFIXES = (".nbi", ".nbc", ".sha256")  # the kernels, and the digest of their sources


def _record_hash(data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=")
    return f"sha256={digest.decode()}"


def _plain_wheel(out: Path) -> Path:
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "--quiet",
                    "-w", str(out)], check=True)
    (wheel,) = out.glob("fluidnav-*.whl")
    return wheel


def _compile_into(tree: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(PYTHONPATH=str(tree), PYTHONDONTWRITEBYTECODE="1")
    code = ("import fluidnav, sys; assert fluidnav.__file__.startswith(sys.argv[1]), "
            "fluidnav.__file__\nfrom fluidnav.warmup import compile_kernels; compile_kernels()")
    subprocess.run([sys.executable, "-c", code, str(tree)], check=True, env=env, cwd=tree)


def _repack(plain: Path, tree: Path, dest: Path) -> list[str]:
    """``plain`` plus every cache file under ``tree``, with RECORD rewritten; returns them."""
    added = sorted(str(p.relative_to(tree)) for p in tree.rglob("*")
                   if p.suffix in CACHE_SUFFIXES and p.is_file())
    with zipfile.ZipFile(plain) as zin:
        names = zin.namelist()
        (record_name,) = [n for n in names if n.endswith(".dist-info/RECORD")]
        rows = list(csv.reader(io.StringIO(zin.read(record_name).decode())))
        with zipfile.ZipFile(dest, "w", compression=zipfile.ZIP_DEFLATED) as zout:
            for name in names:
                if name != record_name:
                    zout.writestr(zin.getinfo(name), zin.read(name))
            rows = [r for r in rows if r and r[0] != record_name]
            for name in added:
                data = (tree / name).read_bytes()
                zout.writestr(name, data)
                rows.append([name, _record_hash(data), str(len(data))])
            rows.append([record_name, "", ""])
            text = io.StringIO()
            csv.writer(text, lineterminator="\n").writerows(rows)
            zout.writestr(record_name, text.getvalue())
    return added


def main() -> None:
    dist = ROOT / "dist"
    dist.mkdir(exist_ok=True)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        plain = _plain_wheel(Path(tmp) / "plain")
        tree = Path(tmp) / "tree"
        with zipfile.ZipFile(plain) as z:
            z.extractall(tree)
        print(f"built {plain.name}; compiling the kernels into it...", flush=True)
        _compile_into(tree)
        dest = dist / plain.name
        added = _repack(plain, tree, dest)
    size = sum(1 for _ in added)
    import llvmlite.binding as llvm
    import numba

    print(f"wrote {dest.relative_to(ROOT)} ({dest.stat().st_size / 1e6:.1f} MB) with {size} "
          f"cache files of the compiled kernels, for numba {numba.__version__}, Python "
          f"{sys.version_info.major}.{sys.version_info.minor} and the CPU "
          f"{llvm.get_host_cpu_name()!r}, in {time.perf_counter() - t0:.0f} s")
    shutil.rmtree(ROOT / "build", ignore_errors=True)


if __name__ == "__main__":
    main()
