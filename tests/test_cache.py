"""Where the compiled kernels are cached when fluidnav's folder cannot be written."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fluidnav._cache import ensure_cache_dir, fallback_dir


def _second_run(code: str) -> list[str]:
    """What ``code`` prints in a new process, split into words, on its second run: the first
    fills the kernel cache where it was cold."""
    run = [sys.executable, "-c", code]
    subprocess.run(run, capture_output=True, text=True, check=True)
    return subprocess.run(run, capture_output=True, text=True, check=True).stdout.split()


def test_numba_own_folders_are_used_when_writable() -> None:
    env = {"HOME": "/home/x"}
    assert ensure_cache_dir(env, writable=lambda p: True) is None
    assert "NUMBA_CACHE_DIR" not in env
    # the install is read-only but the user's cache folder is not: numba falls back there
    env = {"HOME": "/home/x"}
    seen: list[str] = []
    assert ensure_cache_dir(env, writable=lambda p: seen.append(p) or "/home/x" in p) is None
    assert seen[0].endswith("__pycache__") and seen[1] == "/home/x/.cache/numba"


def test_nowhere_writable_caches_in_the_temporary_folder(tmp_path: Path) -> None:
    env = {"HOME": "/nonexistent", "TMPDIR": str(tmp_path)}
    folder = ensure_cache_dir(env, writable=lambda p: False)
    assert folder == fallback_dir(env) == env["NUMBA_CACHE_DIR"]
    assert Path(folder).is_dir() and Path(folder).parent == tmp_path


def test_the_users_numba_cache_dir_wins() -> None:
    env = {"NUMBA_CACHE_DIR": "/mine"}
    assert ensure_cache_dir(env, writable=lambda p: False) is None
    assert env == {"NUMBA_CACHE_DIR": "/mine"}


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0
                    or shutil.which("runuser") is None,
                    reason="needs root and runuser to run as a user who cannot write here")
def test_a_user_who_cannot_write_the_install_gets_a_cache() -> None:
    import tempfile

    with tempfile.TemporaryDirectory(dir="/tmp") as tmp:  # pytest's tmp_path is root's only
        _run_as_nobody(Path(tmp))


def _run_as_nobody(tmp_path: Path) -> None:
    src = Path(__file__).resolve().parents[1] / "src"
    code = "import os, fluidnav; print(os.environ.get('NUMBA_CACHE_DIR', ''))"
    env = {"PATH": os.environ.get("PATH", ""), "HOME": "/nonexistent", "TMPDIR": str(tmp_path),
           "PYTHONPATH": str(src), "PYTHONDONTWRITEBYTECODE": "1"}
    tmp_path.chmod(0o777)
    for python in (sys.executable, "/usr/bin/python3"):  # one that user may run, >= 3.11
        proc = subprocess.run(["runuser", "-u", "nobody", "--", python, "-c", code], env=env,
                              capture_output=True, text=True, check=False)
        if proc.returncode == 0 or "Permission denied" not in proc.stderr + proc.stdout:
            break
    else:
        pytest.skip("no Python that the user nobody may run")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == str(tmp_path / "fluidnav-numba-cache-65534")


def test_a_kernel_compiled_against_an_old_callee_is_dropped(tmp_path: Path) -> None:
    """numba checks a cached kernel against its own file only: ``f`` in b.py keeps the old
    ``g`` of a.py compiled into it after a.py changes. drop_stale_kernels deletes the package's
    caches when any kernel's source changed, so ``f`` compiles again with the new ``g``."""
    import subprocess
    import sys

    from fluidnav._cache import drop_stale_kernels

    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from numba import njit\n\n\n@njit(cache=True)\n"
                              "def g():\n    return 1\n")
    (pkg / "b.py").write_text("from numba import njit\n\nfrom .a import g\n\n\n"
                              "@njit(cache=True)\ndef f():\n    return g()\n")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}

    def run(guard: bool) -> int:
        if guard:
            drop_stale_kernels(str(pkg))
        out = subprocess.run([sys.executable, "-c", "from pkg.b import f; print(f())"],
                             cwd=tmp_path, env=env, capture_output=True, text=True, check=True)
        return int(out.stdout)

    assert run(guard=True) == 1  # compiles and caches f with g inside
    (pkg / "a.py").write_text((pkg / "a.py").read_text().replace("return 1", "return 2"))
    assert run(guard=False) == 1  # numba alone: the stale f
    assert run(guard=True) == 2  # the guard drops it: f compiles again against the new g
    assert run(guard=True) == 2 and drop_stale_kernels(str(pkg)) == 0  # and then keeps it


def test_loading_a_kernel_does_not_import_scipy_linalg() -> None:
    # numba's target set-up asks whether np.dot has a BLAS by importing scipy.linalg (0.2-0.5 s);
    # fluidnav._blas answers it from scipy's presence: the same answer, and np.dot still works
    code = (
        "import sys, numpy as np, fluidnav as fn\n"
        "from numba import njit\n"
        "obs = fn.ObstacleSet.from_obstacles([fn.sphere((20.0, 1.0, 5.0), 3.0)])\n"
        "u = fn.ubar([0.0, 0.0, 5.0], [50.0, 0.0, 5.0], obs, fn.FlowParams())\n"
        "import numba.np.arraymath as am\n"
        "print(am._HAVE_BLAS, 'scipy.linalg' in sys.modules)\n"
        "f = njit(lambda a: np.dot(a, a))\n"
        "print(f(np.arange(3.0)), 'scipy.linalg' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["True", "False", "5.0", "True"]


def test_a_cached_kernel_loads_without_numbas_compiler_set_up() -> None:
    # fluidnav._quickload: a kernel read from the cache runs without the ~40 modules of
    # lowering rules numba's target refresh imports; a new kernel still compiles (the compiler
    # refreshes the target itself), and both give numba's answers
    code = (
        "import sys, numpy as np, fluidnav as fn\n"
        "obs = fn.ObstacleSet.from_obstacles([fn.sphere((20.0, 1.0, 5.0), 3.0)])\n"
        "u = fn.ubar([0.0, 0.0, 5.0], [50.0, 0.0, 5.0], obs, fn.FlowParams())\n"
        "u2 = fn.ubar([0.0, 0.0, 5.0], [50.0, 0.0, 5.0], obs, fn.FlowParams())\n"
        "print('numba.np.arraymath' in sys.modules, 'numba.np.npyimpl' in sys.modules,\n"
        "      bool(np.all(u == u2)))\n"
        "from numba import njit\n"
        "f = njit(lambda a: np.sum(np.sort(a) * 2.0))\n"
        "print(f(np.array([3.0, 1.0, 2.0])), 'numba.np.arraymath' in sys.modules)\n"
    )
    out = _second_run(code)
    assert out == ["False", "False", "True", "12.0", "True"]


def test_the_loader_is_left_alone_where_numba_differs() -> None:
    import types

    from fluidnav._quickload import patch

    class Cache:
        def load_overload(self, sig: object, target_context: object) -> object:
            return target_context  # not the loader this was written against

    own = Cache.load_overload
    assert not patch(types.SimpleNamespace(Cache=Cache))
    assert Cache.load_overload is own


def test_the_names_read_from_the_machine_code_are_those_numba_reads_from_the_bitcode() -> None:
    # fluidnav._quickload.patch_reader: a cached library's defined names come from its ELF
    # symbol table instead of its parsed bitcode; for every kernel fluidnav compiles, the same set
    code = (
        "import numba.core.caching\n"  # fluidnav's reader is in place once this is imported
        "import llvmlite.binding as ll, numba.core.codegen as cg\n"
        "from fluidnav._quickload import elf_defined_symbols\n"
        "from fluidnav.warmup import compile_kernels\n"
        "lazy = cg.CPUCodeLibrary._unserialize.__func__\n"
        "seen = []\n"
        "def check(cls, codegen, state):\n"
        "    name, kind, data = state\n"
        "    mod = ll.parse_bitcode(data[1])\n"
        "    want = {g.name for gs in (mod.functions, mod.global_variables) for g in gs\n"
        "            if not g.is_declaration}\n"
        "    seen.append(kind == 'object' and elf_defined_symbols(data[0]) == want)\n"
        "    return lazy(cls, codegen, state)\n"
        "cg.CPUCodeLibrary._unserialize = classmethod(check)\n"
        "compile_kernels()\n"
        "print(len(seen), all(seen), lazy.__module__)\n"
    )
    count, same, reader = _second_run(code)
    assert reader == "fluidnav._quickload"  # the patched reader is the one that ran
    assert int(count) >= 20 and same == "True"  # 24 libraries on numba 0.68


def test_a_kernel_read_without_its_bitcode_still_links_into_a_new_one() -> None:
    # the bitcode of a cached kernel is parsed when a kernel compiled later calls it
    code = (
        "import numpy as np\n"
        "from numba import njit\n"
        "from fluidnav.guidance import commit_heading\n"
        "a = commit_heading(np.zeros(1), 0.5, 0.0, 1.0)\n"
        "lib = commit_heading.overloads[commit_heading.signatures[0]].library\n"
        "print('_linking_bitcode' in lib.__dict__)\n"
        "@njit\n"
        "def plus_one(side, psi_d):\n"
        "    return commit_heading(side, 0.5, 0.0, psi_d) + 1.0\n"
        "print(plus_one(np.zeros(1), 1.0) == a + 1.0, '_linking_bitcode' in lib.__dict__)\n"
    )
    out = _second_run(code)
    assert out == ["True", "True", "False"]  # unparsed when read; parsed, and right, when linked


def test_the_reader_is_left_alone_where_numba_differs() -> None:
    import types

    from fluidnav._quickload import elf_defined_symbols, patch_reader

    class CPUCodeLibrary:
        @classmethod
        def _unserialize(cls, codegen: object, state: object) -> object:
            return state  # not the reader this was written against

    own = CPUCodeLibrary.__dict__["_unserialize"]
    assert not patch_reader(types.SimpleNamespace(CPUCodeLibrary=CPUCodeLibrary))
    assert not patch_reader(None)
    assert CPUCodeLibrary.__dict__["_unserialize"] is own
    assert elf_defined_symbols(b"\x7fELF\x01\x01 an ELF32 file") is None  # numba's reader then


def test_a_cached_kernel_loads_without_numbas_own_implementation_modules() -> None:
    # fluidnav._quickload.patch_environments: the environments of numba's implementations
    # compiled into a kernel (np.empty, np.interp ...) are rebuilt without importing
    # numba.np.arrayobj and the like (60 ms); they keep their module's name, so a kernel that
    # links them still caches, and a new kernel compiles and runs as before
    code = (
        "import sys, numpy as np, fluidnav as fn\n"
        "from numba.core.environment import Environment\n"
        "res = fn.run_episode(fn.load_scenario('harbour').scenario)\n"
        "names = ('numba.np.arrayobj', 'numba.np.npyimpl', 'numba.cpython.charseq')\n"
        "print(res.status, [n for n in names if n in sys.modules])\n"
        "stubs = [e for e in list(Environment._memo.values())\n"
        "         if e.globals.get('__name__') == 'numba.np.arrayobj']\n"
        "print(len(stubs) > 0, all(e.__reduce__()[1][0] == 'numba.np.arrayobj' for e in stubs))\n"
        "from numba import njit\n"
        "f = njit(lambda n: np.interp(np.arange(float(n)), np.array([0.0, 9.0]),\n"
        "                             np.array([1.0, 10.0])).sum())\n"
        "again = fn.run_episode(fn.load_scenario('harbour').scenario)\n"
        "print(f(4), 'numba.np.arrayobj' in sys.modules,\n"
        "      bool(np.array_equal(again.position, res.position)))\n"
    )
    out = _second_run(code)
    assert out == ["reached", "[]", "True", "True", "10.0", "True", "True"]


def test_the_environments_are_left_alone_where_numba_differs() -> None:
    import types

    from fluidnav._quickload import patch_environments

    def _rebuild_env(modname: str, consts: list[object], env_name: str) -> object:
        return modname  # not the rebuilder this was written against

    module = types.SimpleNamespace(_rebuild_env=_rebuild_env)
    assert not patch_environments(module)  # type: ignore[arg-type]
    assert not patch_environments(None)
    assert module._rebuild_env is _rebuild_env
