"""Load cached kernels without setting up numba's compiler (0.3-0.5 s at every start).

Before it loads a kernel from its cache, numba refreshes its CPU target: it imports some forty
modules of lowering and typing rules (``numba.np.arraymath``, ``numba.typed`` ...) and installs
their registries, which only compiling needs. A kernel read from the cache is machine code
already; what running it needs is numba's runtime (``NRT_*``, which that refresh starts first)
and the C helpers the target registers when it is created. :func:`install` puts a finder
before Python's own that, when ``numba.core.caching`` is imported, makes its cache start the
runtime and load, and leaves the refresh to the compiler: numba's compiler refreshes the target
itself before it compiles anything (``CompilerBase.__init__``), so a kernel missing from the
cache, or a new signature, compiles as before. The finder is :mod:`fluidnav._importhook`'s.

Numba's reader of a cached library (``CPUCodeLibrary._unserialize``) also parses the LLVM
bitcode kept beside the machine code, for linking the kernel into one compiled later, and walks
it for the names the library defines, which tell its execution engine what it can look up:
about 10 ms a kernel, most of the loading. The machine code names them too, in its symbol
table. Where the machine code is ELF (Linux), :func:`patch` makes the reader take the names
from there (:func:`elf_defined_symbols`, the same set: ``tests/test_cache.py`` compares them for
every kernel) and parse the bitcode only when something links the kernel into a new one.
And numba imports the modules of its own implementations a kernel has inlined
(``numba.np.arrayobj`` ...) to rebuild their environments, which nopython code never reads:
:func:`patch_environments` rebuilds them without (60 ms at the first kernel).

The changes apply only where numba's code is the one this was written against (the loader
refreshes the target, then loads under its I/O guard; the reader and the rebuilder are the ones
above); any other numba is left as it is. Like :mod:`fluidnav._importhook`, this module imports
nothing but :mod:`sys` and :mod:`importlib` (and :mod:`struct` when it reads a symbol table).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from types import ModuleType
from typing import Any

from . import _importhook

__all__ = ["elf_defined_symbols", "install", "patch", "patch_environments", "patch_reader"]

TARGET = "numba.core.caching"
EXPECTED_NAMES = {"refresh", "_guard_against_spurious_io_errors", "_load_overload"}
"""What numba's ``Cache.load_overload`` calls, and all it calls, where this applies."""
EXPECTED_READER_NAMES = {
    "ValueError", "_codegen", "_engine", "_final_module", "_finalize_final_module",
    "_load_defined_symbols", "_set_compiled_object", "_shared_module", "create_library",
    "enable_object_caching", "isinstance", "ll", "parse_bitcode"}
"""What numba's ``CPUCodeLibrary._unserialize`` names, where :func:`patch_reader` applies."""
EXPECTED_ENV_NAMES = {"Environment", "__dict__", "_memo", "consts", "env_name", "import_module",
                      "importlib", "lookup_environment"}
"""What numba's ``environment._rebuild_env`` names, where :func:`patch_environments` applies."""
_ELF64_LE = b"\x7fELF\x02\x01"
_LAZY_CLASSES: dict[type, type] = {}


def _load_overload(self: Any, sig: Any, target_context: Any) -> Any:
    """``Cache.load_overload`` with the runtime started instead of the whole target."""
    from numba.core.runtime import rtsys

    rtsys.initialize(target_context)  # the first thing numba's refresh does
    with self._guard_against_spurious_io_errors():
        return self._load_overload(sig, target_context)


def patch(caching: ModuleType) -> bool:
    """Make ``caching.Cache`` load without the refresh, if its loader is the expected one,
    and then the reader and the rebuilder as well (:func:`patch_reader`,
    :func:`patch_environments`, each where it is the expected one); returns whether the
    loader was patched."""
    cache = getattr(caching, "Cache", None)
    code = getattr(getattr(cache, "load_overload", None), "__code__", None)
    if code is None or set(code.co_names) != EXPECTED_NAMES:
        return False
    cache.load_overload = _load_overload  # type: ignore[union-attr]
    patch_reader(sys.modules.get("numba.core.codegen"))
    patch_environments(sys.modules.get("numba.core.environment"))
    return True


def patch_environments(environment: ModuleType | None) -> bool:
    """Make numba rebuild a cached kernel's environments without importing numba's own
    modules of lowering rules they name, if its rebuilder is the expected one; returns whether
    it did.

    Each function compiled into a kernel keeps an environment: its module's globals, which
    only object-mode code reads, and its constant objects. The ones of numba's own
    implementations (``np.empty``, ``np.interp`` ...) name ``numba.np.arrayobj`` and the
    like, which numba imports to rebuild them: 60 ms at the first kernel loaded. Such an
    environment with no constants is rebuilt with its module's name alone while that module is
    not imported; numba's implementations compile in nopython mode, which never reads it.
    """
    rebuild: Any = getattr(environment, "_rebuild_env", None)
    code = getattr(rebuild, "__code__", None)
    if code is None or set(code.co_names) != EXPECTED_ENV_NAMES:
        return False
    env_class, lookup = environment.Environment, environment.lookup_environment  # type: ignore[union-attr]

    def _rebuild_env(modname: Any, consts: Any, env_name: Any) -> Any:
        if (consts or not isinstance(modname, str) or not modname.startswith("numba.")
                or modname in sys.modules):
            return rebuild(modname, consts, env_name)
        env = lookup(env_name)
        if env is None:
            env = env_class({"__name__": modname})
            env.env_name = env_name
            env_class._memo[env_name] = env
        return env

    environment._rebuild_env = _rebuild_env  # type: ignore[union-attr]
    return True


def elf_defined_symbols(obj: bytes) -> set[str] | None:
    """The names an ELF64 little-endian object file defines (its symbols that are neither
    undefined, nor a section's or the source file's), or None for any other format.

    Examples
    --------
    >>> elf_defined_symbols(b"MZ not an ELF file") is None
    True
    """
    if obj[:6] != _ELF64_LE:
        return None
    import struct

    (shoff,) = struct.unpack_from("<Q", obj, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", obj, 0x3A)
    names: set[str] = set()
    for i in range(shnum):
        head = struct.unpack_from("<IIQQQQIIQQ", obj, shoff + i * shentsize)
        if head[1] != 2:  # SHT_SYMTAB
            continue
        offset, size, link, entsize = head[4], head[5], head[6], head[9]
        (strings,) = struct.unpack_from("<Q", obj, shoff + link * shentsize + 0x18)
        for k in range(offset + entsize, offset + size, entsize):  # entry 0: the null symbol
            name, info, _, section = struct.unpack_from("<IBBH", obj, k)
            if name and section != 0 and info & 0xF not in (3, 4):  # STT_SECTION, STT_FILE
                start = strings + name
                names.add(obj[start:obj.index(b"\0", start)].decode())
    return names


def _lazy_class(base: type) -> type:
    """``base`` whose ``_shared_module`` (the module for linking) is parsed on first use."""
    if base not in _LAZY_CLASSES:
        def shared(self: Any) -> Any:
            own = self.__dict__
            bitcode = own.pop("_linking_bitcode", None)
            if bitcode is not None:  # numba links under its compiler lock: once, in one thread
                import llvmlite.binding as ll

                own["_shared_module"] = ll.parse_bitcode(bitcode)
            return own.get("_shared_module")

        def set_shared(self: Any, module: Any) -> None:
            self.__dict__["_shared_module"] = module

        _LAZY_CLASSES[base] = type(base.__name__, (base,), {
            "__module__": base.__module__, "__doc__": base.__doc__,
            "_shared_module": property(shared, set_shared)})
    return _LAZY_CLASSES[base]


def patch_reader(codegen: ModuleType | None) -> bool:
    """Make ``codegen.CPUCodeLibrary`` read a cached library without parsing its bitcode,
    if its reader is the expected one; returns whether it did."""
    library = getattr(codegen, "CPUCodeLibrary", None)
    reader: Any = getattr(getattr(library, "_unserialize", None), "__func__", None)
    code = getattr(reader, "__code__", None)
    symbols = getattr(getattr(getattr(codegen, "JitEngine", None), "_load_defined_symbols",
                              None), "__code__", None)
    if (library is None or code is None or set(code.co_names) != EXPECTED_READER_NAMES
            or symbols is None or "_defined_symbols" not in symbols.co_names):
        return False

    def _unserialize(cls: Any, codegen: Any, state: Any) -> Any:
        name, kind, data = state
        names = elf_defined_symbols(data[0]) if kind == "object" else None
        if names is None:
            return reader(cls, codegen, state)
        self = codegen.create_library(name)
        assert isinstance(self, cls)
        self.__class__ = _lazy_class(type(self))
        self._linking_bitcode = data[1]
        self.enable_object_caching()
        self._set_compiled_object(data[0])
        self._finalize_final_module()
        self._codegen._engine._defined_symbols |= names
        return self

    library._unserialize = classmethod(_unserialize)
    return True


def _patched_once_run(run: Callable[[], None], module: ModuleType) -> None:
    """numba's cache module run, then patched."""
    run()
    patch(module)


def install() -> bool:
    """Put the finder in place; returns whether it did (numba's cache already imported: it
    is patched at once, and False).

    Examples
    --------
    >>> install()  # ``import fluidnav`` has put it in place already
    False
    """
    if TARGET in sys.modules:
        patch(sys.modules[TARGET])
        return False
    return _importhook.install(TARGET, _patched_once_run)
