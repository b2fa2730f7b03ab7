"""The ``sonoscreen`` console command (typer + rich).

Each subcommand lives in its own module of this package and registers itself on ``app``;
heavy imports (numba kernels, scipy) happen inside the command functions so that
``sonoscreen --help`` stays fast. Every subcommand has ``--json``.

Exit codes: 0 success, 1 a file-system error (disk full, permission lost mid-run), 2 a usage
error or bad input (one line naming the option or field), 3 a run that failed (DEM
instability), 130 interrupted (Ctrl-C), 70 an internal error (a bug: please report it).
"""

from __future__ import annotations

import importlib
import os
import sys

import typer

from sonoscreen.cli.output import print_error
from sonoscreen.errors import InputError

#: Exit code of an unexpected exception (``EX_SOFTWARE`` of sysexits.h).
EXIT_INTERNAL = 70
#: Exit code of a file-system error outside the program's control.
EXIT_OS = 1
#: Set to a non-empty value to see the traceback of an internal error.
DEBUG_ENV = "SONOSCREEN_DEBUG"

app = typer.Typer(
    name="sonoscreen",
    help="Ultrasound-assisted fine wet screening of crushed ore.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    # plain click help: flags shown as flags (not '<bool>'), usage errors as one 'Error:' line
    rich_markup_mode=None,
    context_settings={"show_default": True},
)


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import version

        typer.echo(f"sonoscreen {version('sonoscreen')}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False,
        "--version",
        callback=_version,
        is_eager=True,
        help="Print the version and exit.",
        show_default=False,
    ),
) -> None:
    """Ultrasound-assisted fine wet screening of crushed ore."""


#: Modules of this package that define subcommands (each imports ``app`` and decorates).
COMMAND_MODULES = [
    "materials_cmd",
    "hertz_cmd",
    "attenuation_cmd",
    "transducer_cmd",
    "balance_cmd",
    "dem_cmd",
    "screen_cmd",
    "bubble_cmd",
    "cavitation_cmd",
    "run_cmd",
    "sweep_cmd",
    "report_cmd",
]

for _name in COMMAND_MODULES:
    importlib.import_module(f"sonoscreen.cli.{_name}")


def main() -> None:
    """Entry point: run the app; every failure ends in one clear message and a non-zero exit.

    Usage errors are typer's (usage line, exit 2), ``typer.Exit(n)`` exits ``n``, Ctrl-C
    exits 130 (typer's standalone mode). An ``InputError`` prints its one line and exits 2.
    """
    try:
        app(prog_name="sonoscreen")
    except InputError as exc:
        print_error(str(exc))
        sys.exit(2)
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        print_error(f"{where}{exc.strerror or exc}")
        sys.exit(EXIT_OS)
    except Exception as exc:
        if _interrupted(exc):  # Ctrl-C inside a C extension's import: "initialization failed"
            sys.stderr.write("\nAborted!\n")
            sys.exit(130)
        if os.environ.get(DEBUG_ENV):
            raise
        print_error(
            f"{type(exc).__name__}: {exc} (a bug in sonoscreen; rerun with {DEBUG_ENV}=1 "
            "for the traceback and please report it)",
            label="internal error",
        )
        sys.exit(EXIT_INTERNAL)


def _interrupted(exc: BaseException) -> bool:
    """Whether a KeyboardInterrupt caused ``exc`` (a Ctrl-C while numpy or numba load turns
    into their ``ImportError``)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False
