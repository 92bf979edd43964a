"""Where numba keeps fluidnav's compiled kernels, so that only the first run compiles them.

Numba caches a kernel (``cache=True``) in the ``__pycache__`` folder beside its source, or,
when that is not writable (a system-wide install, a read-only image), in the user's cache
folder (``~/.cache/numba``). When neither is writable it would silently compile every kernel
again in every process (a minute each time); :func:`ensure_cache_dir` then points numba at a
folder of the temporary directory instead (``NUMBA_CACHE_DIR``, which numba reads when the
kernels are defined). A ``NUMBA_CACHE_DIR`` set by the user always wins.

Numba checks a cached kernel against its own source file only: a kernel that calls a kernel of
another module keeps the callee's old code, compiled into it, when only the callee's file
changes (after a ``git pull``, a merge, or an edit in a development install). Its results then
depend on which kernels happened to be cached. :func:`drop_stale_kernels` keeps a digest of
every kernel-bearing source file beside the cache and, when any of them changed, deletes the
package's cached kernels so that all of them compile again, together.

This module imports nothing but :mod:`os` and :mod:`sys`: ``import fluidnav`` runs it.
"""

from __future__ import annotations

import hashlib
import os
import sys
from collections.abc import Callable, MutableMapping

__all__ = ["drop_stale_kernels", "ensure_cache_dir", "fallback_dir"]

PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))


def _writable(path: str) -> bool:
    """``path`` (or, when it does not exist yet, its nearest existing parent) is writable."""
    p = path
    while not os.path.exists(p):
        parent = os.path.dirname(p)
        if parent == p:
            return False
        p = parent
    return os.path.isdir(p) and os.access(p, os.W_OK | os.X_OK)


def _user_cache_dir(environ: MutableMapping[str, str]) -> str:
    """Numba's user-wide cache folder (appdirs' ``user_cache_dir``)."""
    home = environ.get("HOME", "~")
    if sys.platform == "darwin":
        return os.path.join(home, "Library", "Caches", "numba")
    if sys.platform.startswith("win"):
        return os.path.join(environ.get("LOCALAPPDATA", home), "numba", "Cache")
    return os.path.join(environ.get("XDG_CACHE_HOME") or os.path.join(home, ".cache"), "numba")


def fallback_dir(environ: MutableMapping[str, str]) -> str:
    """The folder used when neither numba's own places are writable."""
    tmp = environ.get("TMPDIR") or environ.get("TEMP") or "/tmp"
    uid = getattr(os, "getuid", lambda: 0)()
    return os.path.join(tmp, f"fluidnav-numba-cache-{uid}")


def ensure_cache_dir(
    environ: MutableMapping[str, str] | None = None, *, package_dir: str = PACKAGE_DIR,
    writable: Callable[[str], bool] = _writable,
) -> str | None:
    """Make sure numba can cache the kernels; returns the folder set, or None if none was.

    Parameters
    ----------
    environ : mapping, optional
        The environment to read and, when a folder must be chosen, to set
        ``NUMBA_CACHE_DIR`` in (default ``os.environ``).
    package_dir : str
        fluidnav's installed folder.
    writable : callable
        Whether a folder can be written (for tests).

    Examples
    --------
    >>> ensure_cache_dir({"HOME": "/h"}, writable=lambda p: True) is None  # numba's own do
    True
    >>> fallback_dir({"TMPDIR": "/tmp"}).startswith("/tmp/fluidnav-numba-cache-")
    True
    """
    env = os.environ if environ is None else environ
    if env.get("NUMBA_CACHE_DIR"):
        return None
    if writable(os.path.join(package_dir, "__pycache__")) or writable(_user_cache_dir(env)):
        return None
    folder = fallback_dir(env)
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
    except OSError:
        return None  # nowhere to write: numba compiles in every process, as it would anyway
    env["NUMBA_CACHE_DIR"] = folder
    if environ is None and "numba" in sys.modules:  # numba read its configuration already
        sys.modules["numba"].core.config.reload_config()
    return folder


STAMP = "kernel-sources.sha256"
_CACHE_SUFFIXES = (".nbi", ".nbc")


def _kernel_digest(package_dir: str) -> str:
    """SHA-256 over the path and text of every source file that defines a numba kernel."""
    h = hashlib.sha256()
    for root, dirs, files in os.walk(package_dir):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(files):
            if name.endswith(".py"):
                path = os.path.join(root, name)
                with open(path, "rb") as f:
                    data = f.read()
                if b"@njit" in data:
                    h.update(os.path.relpath(path, package_dir).encode() + b"\0" + data)
    return h.hexdigest()


def drop_stale_kernels(package_dir: str = PACKAGE_DIR) -> int:
    """Delete the package's cached kernels when a kernel's source changed since they were made.

    Returns how many cache files were deleted (0 also when the folder cannot be written, or
    when ``NUMBA_CACHE_DIR`` puts the cache elsewhere).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> pkg = Path(tempfile.mkdtemp())
    >>> _ = (pkg / "k.py").write_text("@njit(cache=True)\\ndef f(): pass\\n")
    >>> (pkg / "__pycache__").mkdir()
    >>> _ = (pkg / "__pycache__" / "k.f-1.py311.nbi").write_text("")
    >>> drop_stale_kernels(str(pkg)), drop_stale_kernels(str(pkg))  # no stamp: dropped, kept
    (1, 0)
    """
    cache = os.path.join(package_dir, "__pycache__")
    if os.environ.get("NUMBA_CACHE_DIR") or not _writable(cache):
        return 0
    stamp = os.path.join(cache, STAMP)
    digest = _kernel_digest(package_dir)
    try:
        with open(stamp) as f:
            if f.read().strip() == digest:
                return 0
    except OSError:
        pass
    dropped = 0
    for root, _dirs, files in os.walk(package_dir):
        for name in files:
            if name.endswith(_CACHE_SUFFIXES):
                try:
                    os.remove(os.path.join(root, name))
                    dropped += 1
                except OSError:
                    pass
    try:
        os.makedirs(cache, exist_ok=True)
        with open(stamp + ".tmp", "w") as f:
            f.write(digest + "\n")
        os.replace(stamp + ".tmp", stamp)
    except OSError:
        pass
    return dropped
