"""The ``fluidnav`` command line: a thin shell that parses, calls the library and maps errors.

Every error a user can cause (a bad scenario file, a directory that would be overwritten, a
missing optional package) is one line ``error: ...`` on stderr and exit code 2, never a
traceback. An unexpected exception (a bug) is one line too, with exit code 1; set
``FLUIDNAV_DEBUG=1`` to see its traceback. Heavy modules (pydantic models, the simulator,
matplotlib) are imported inside the commands, so ``fluidnav --help`` stays fast.
"""

from __future__ import annotations

import atexit
import functools
import gc
import importlib
import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer

# typer vendors click since 0.20 (pyproject asks for it): its exceptions, not click's (a
# separately installed click, which dask brings, has classes of the same names that typer does
# not raise)
from typer._click.exceptions import BadParameter, UsageError

from ..errors import FluidnavError

__all__ = ["app", "main", "CliError", "ScenarioArg", "RunDirArg", "Progress", "progress"]

EXIT_BAD_INPUT = 2
EXIT_BUG = 1
DEBUG_ENV = "FLUIDNAV_DEBUG"

app = typer.Typer(
    name="fluidnav",
    help="Dynamic obstacle avoidance for AUVs: run scenarios, check files, draw the results.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)

F = TypeVar("F", bound=Callable[..., Any])


class CliError(FluidnavError):
    """A problem the command line reports in one line (exit 2)."""


# -- errors --------------------------------------------------------------------------------------


def _debug() -> bool:
    return os.environ.get(DEBUG_ENV, "") not in ("", "0")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _err(message: str) -> None:
    sys.stderr.write(f"error: {_one_line(message)}\n")
    sys.stderr.flush()


def _warn(message: str) -> None:
    sys.stderr.write(f"warning: {_one_line(message)}\n")
    sys.stderr.flush()


def _is_user_error(exc: BaseException) -> bool:
    """Errors caused by what the user gave: messages to show, not bugs."""
    if isinstance(exc, FluidnavError | OSError | UnicodeError):
        return True
    module = type(exc).__module__ or ""
    return module.startswith(("pydantic", "yaml"))


def _message(exc: BaseException) -> str:
    if isinstance(exc, OSError) and not isinstance(exc, FluidnavError):
        where = f"{exc.filename}: " if exc.filename else ""
        return f"{where}{exc.strerror or exc}"
    if type(exc).__module__.startswith("pydantic") and hasattr(exc, "errors"):
        from ..scenarios.messages import format_validation_error

        return format_validation_error(exc)  # type: ignore[arg-type]
    return str(exc) or type(exc).__name__


def _guard(func: F) -> F:
    """Run a command: user errors -> one line and exit 2; bugs -> one line and exit 1."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except (typer.Exit, typer.Abort):
            raise
        except KeyboardInterrupt:
            _err("interrupted")
            raise typer.Exit(130) from None
        except Exception as exc:
            if _debug():
                raise
            if _is_user_error(exc):
                _err(_message(exc))
                raise typer.Exit(EXIT_BAD_INPUT) from None
            if exc.__class__.__module__.startswith("typer"):
                raise
            _err(f"internal error: {type(exc).__name__}: {exc} (this is a bug; set "
                 f"{DEBUG_ENV}=1 for the traceback)")
            raise typer.Exit(EXIT_BUG) from None

    return wrapper  # type: ignore[return-value]


# -- helpers -------------------------------------------------------------------------------------


def _viz(module: str) -> Any:
    """``fluidnav.viz.<module>``, or a one-line error when it (or matplotlib) is missing."""
    try:
        return importlib.import_module(f"fluidnav.viz.{module}")
    except ModuleNotFoundError as exc:
        missing = exc.name or module
        if missing.startswith("fluidnav"):
            raise CliError(f"pictures: {missing} is not available in this version") from None
        raise CliError(
            f"pictures need the package {missing!r}: pip install 'fluidnav[viz]'"
        ) from None


def _runner() -> Callable[..., Any]:
    try:
        from ..sim.episode import run_episode
    except ModuleNotFoundError as exc:
        if (exc.name or "").startswith("fluidnav"):
            raise CliError(f"the episode runner is not available ({exc.name} is missing)") from None
        raise
    return run_episode


# -- progress --------------------------------------------------------------------------------

COMPILING = "compiling the kernels, first run only"


class _CompileWatch:
    """Numba's compilations while a command runs (its event API; a cache hit is no event).

    ``on_change(compiling)`` is called when the first kernel of a batch starts compiling and
    when the last one ends; ``count`` and ``seconds`` add up what was compiled.
    """

    def __init__(self, on_change: Callable[[bool], None]) -> None:
        self.on_change = on_change
        self.count = 0
        self.seconds = 0.0
        self._depth = 0
        self._t0 = 0.0
        self._listener: Any = None

    def __enter__(self) -> _CompileWatch:
        try:
            from numba.core import event
        except ImportError:  # pragma: no cover - numba is a dependency
            return self
        watch = self

        class Listener(event.Listener):
            def on_start(self, ev: Any) -> None:
                watch._start()

            def on_end(self, ev: Any) -> None:
                watch._end()

        self._listener = Listener()
        event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._listener is not None:
            from numba.core import event

            event.unregister("numba:compile", self._listener)
            self._listener = None

    def _start(self) -> None:
        self._depth += 1
        if self._depth == 1:
            self._t0 = time.perf_counter()
            self.on_change(True)

    def _end(self) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.count += 1
            self.seconds += time.perf_counter() - self._t0
            self.on_change(False)


class Progress:
    """What a long command is doing, on stderr.

    On a terminal: a bar with what is being done, the amount done of ``total`` (in ``unit``),
    the time elapsed and the time left; while numba compiles a kernel (the first run after
    installing) it says so. Elsewhere (a pipe, a log, a test) only the compile notice is
    written, once, so that output stays clean. Call it with a fraction (as
    :func:`fluidnav.sim.episode.run_episode` does), or use :meth:`advance` and :meth:`phase`.
    """

    def __init__(self, label: str, total: float, unit: str, bar: Any) -> None:
        self.label = label
        self.total = float(total)
        self.unit = unit
        self._bar = bar
        self._task: Any = None
        self._done = 0.0
        self._noted = False
        self.compiled: _CompileWatch | None = None  # what numba compiled meanwhile
        if bar is not None:
            self._task = bar.add_task(label, total=self.total or None, unit=unit)

    def __call__(self, fraction: float) -> None:
        """Set the amount done to ``fraction`` of the total."""
        self.update(min(max(float(fraction), 0.0), 1.0) * self.total)

    def update(self, done: float) -> None:
        """Set the amount done (in ``unit``)."""
        self._done = float(done)
        if self._bar is not None:
            self._bar.update(self._task, completed=self._done)

    def advance(self, n: float = 1.0) -> None:
        """Add ``n`` to the amount done."""
        self.update(self._done + n)

    def phase(self, text: str, total: float = 0.0, unit: str = "") -> None:
        """Say what is being done now (``drawing trajectory.png``), with a new total (0: no
        end known) in a new unit."""
        self.label = text
        self.total, self._done, self.unit = float(total), 0.0, unit
        if self._bar is not None:
            self._bar.update(self._task, description=text, total=self.total or None,
                             completed=0.0, unit=unit)

    def _compiling(self, now: bool) -> None:
        if self._bar is not None:
            text = f"{COMPILING} ({self.label})" if now else self.label
            self._bar.update(self._task, description=text)
        elif now and not self._noted:
            self._noted = True
            sys.stderr.write(f"fluidnav: {COMPILING} (they are cached for the next runs)...\n")
            sys.stderr.flush()


def _is_terminal() -> bool:
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(callable(isatty) and isatty())


@contextmanager
def progress(label: str, *, total: float = 1.0, unit: str = "",
             notice: bool = True) -> Iterator[Progress]:
    """A :class:`Progress` on stderr for the duration of the block.

    Parameters
    ----------
    label : str
        What is done (``simulating harbour``).
    total : float
        The amount to do, in ``unit`` (0: unknown, a bar without an end).
    unit : str
        ``s``, ``episodes``, ``frames``; empty for a percentage.
    notice : bool
        Say when numba compiles (off for ``fluidnav compile``, which does nothing else).
    """
    if not _is_terminal():
        p = Progress(label, total, unit, None)
        with _CompileWatch(p._compiling if notice else lambda now: None) as watch:
            p.compiled = watch
            yield p
        if watch.count and notice:
            n = watch.count
            sys.stderr.write(f"fluidnav: compiled {n} kernel{'' if n == 1 else 's'} in "
                             f"{watch.seconds:.0f} s\n")
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        ProgressColumn,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as Bar
    from rich.text import Text

    class Amount(ProgressColumn):
        def render(self, task: Any) -> Text:
            unit = task.fields.get("unit", "")
            if task.total is None:
                return Text(f"{task.completed:.0f} {unit}" if unit else "")
            if unit:
                return Text(f"{task.completed:.0f}/{task.total:.0f} {unit}")
            return Text(f"{task.percentage:>3.0f}%")

    with Bar(
        SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), Amount(),
        TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn(),
        console=Console(stderr=True), transient=True,
    ) as bar:
        p = Progress(label, total, unit, bar)
        with _CompileWatch(p._compiling if notice else lambda now: None) as watch:
            p.compiled = watch
            yield p


def _version(value: bool) -> None:
    if value:
        from .._version import __version__

        typer.echo(f"fluidnav {__version__}")
        raise typer.Exit()


def _picture(what: str, draw: Callable[[], Any]) -> list[Path]:
    """Draw one picture after a run; a failure is a warning (the run itself is written)."""
    try:
        out = draw()
    except Exception as exc:
        if _debug():
            raise
        _warn(f"{what} not drawn: {_message(exc)}")
        return []
    if isinstance(out, list | tuple):
        return [Path(p) for p in out]
    return [Path(out)]


# -- arguments shared by the commands ------------------------------------------------------------


ScenarioArg = Annotated[
    str,
    typer.Argument(
        help="A scenario file (YAML or JSON) or the name of a built-in (`fluidnav scenarios`).",
        show_default=False,
    ),
]
RunDirArg = Annotated[
    Path, typer.Argument(help="A run directory written by `fluidnav run`.", show_default=False)
]


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """Dynamic obstacle avoidance for AUVs: run scenarios, check files, draw the results."""


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``fluidnav`` console script (exits with the command's code)."""
    args = sys.argv[1:] if argv is None else list(argv)
    args = args or ["--help"]  # a bare ``fluidnav`` shows the commands
    try:
        code = app(args=args, prog_name="fluidnav", standalone_mode=False)
    except SystemExit:
        raise
    except UsageError as exc:  # a bad option or argument: one line
        _err(_usage_line(exc, args))
        sys.exit(EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        _err("interrupted")
        sys.exit(130)
    except Exception as exc:
        if _debug():
            raise
        if _is_user_error(exc):
            _err(_message(exc))
            sys.exit(EXIT_BAD_INPUT)
        _err(f"internal error: {type(exc).__name__}: {exc} (this is a bug; set {DEBUG_ENV}=1 "
             "for the traceback)")
        sys.exit(EXIT_BUG)
    sys.exit(code if isinstance(code, int) else 0)


def console() -> None:
    """The ``fluidnav`` console script: :func:`main`, then out of the process at once.

    Python's own exit runs the ``atexit`` handlers, then takes the interpreter down module by
    module; with numba's compiled code loaded that takes 0.2 to 0.3 s, longer than many a
    command. Here the handlers run (so temporary directories, worker pools and the like are
    cleaned up as usual), the output is flushed, and the process ends with the command's exit
    code. :func:`main` itself is what tests and other programs call.
    """
    try:
        main()
        code: object = 0
    except SystemExit as exc:
        code = exc.code
    if code is None:
        status = 0
    elif isinstance(code, int):
        status = code
    else:  # what Python prints for ``sys.exit("message")``
        print(code, file=sys.stderr)
        status = 1
    gc.collect()  # what nothing refers to any more is finalised (and its buffers flushed)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe (``| head``): nothing more to say
            status = status or 120
    os._exit(status)


def _usage_line(exc: UsageError, args: list[str]) -> str:
    """``--dims: Input should be less than or equal to 3, got 4`` (the value from ``args``)."""
    msg = exc.format_message()
    param = getattr(exc, "param", None)
    if isinstance(exc, BadParameter) and param is not None:
        for opt in getattr(param, "opts", []):
            for i, a in enumerate(args):
                if a == opt and i + 1 < len(args):
                    return f"{msg}, got {args[i + 1]}"
                if a.startswith(opt + "="):
                    return f"{msg}, got {a[len(opt) + 1:]}"
    return msg


if __name__ == "__main__":  # pragma: no cover
    main()
