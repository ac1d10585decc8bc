"""Running a DVC stage script: user-caused failures end in one clear message and exit 2."""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable

from oodil.config.settings import ExecutorError, ParamsError
from oodil.data.demos import DataError

DEBUG_VARIABLE = "OODIL_DEBUG"


def _terminate(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


def run_stage(main: Callable[[], None]) -> None:
    """Run a stage; user-caused failures print one clear message and exit with status 2.

    SIGTERM becomes SystemExit, so a stage stopped with ``kill`` removes its temporary
    outputs as an interrupted one does."""
    signal.signal(signal.SIGTERM, _terminate)
    status = run_reporting_errors(lambda: main() or 0)
    if status:
        sys.exit(status)


USER_ERRORS = (DataError, ParamsError, ValueError, KeyError, OSError, ExecutorError,
               MemoryError)


def user_error_message(exc: BaseException) -> str:
    """The one line a user-caused failure prints (``error: ...``)."""
    if isinstance(exc, KeyError):
        return (f"a key is missing: {exc} (a setting of params.yaml or a field of a file the "
                f"stage read; {DEBUG_VARIABLE}=1 shows the traceback)")
    if isinstance(exc, OSError) and not isinstance(exc, FileNotFoundError) and exc.strerror:
        where = f"{exc.filename}: " if exc.filename else ""
        return f"{where}{exc.strerror}"
    if isinstance(exc, MemoryError):
        return (f"out of memory ({exc or 'an allocation failed'}); a file may claim more than "
                f"it holds, or the OODIL_LIMIT_* limits were raised too far")
    return str(exc)


def run_reporting_errors(main: Callable[[], int]) -> int:
    """``main()``'s status; a user-caused failure prints one ``error:`` line and gives 2
    (``OODIL_DEBUG=1`` re-raises it, traceback and all). The CLI and every stage use it."""
    try:
        return int(main())
    except USER_ERRORS as exc:
        if debugging():
            raise
        print(f"error: {user_error_message(exc)}", file=sys.stderr)
        return 2


def debugging() -> bool:
    """``OODIL_DEBUG=1``: user-caused failures show their traceback too."""
    return os.environ.get(DEBUG_VARIABLE, "") not in ("", "0")
