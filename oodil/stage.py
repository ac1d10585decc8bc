"""Running a DVC stage script: user-caused failures end in one clear message and exit 2."""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable

from oodil.data.demos import DataError
from oodil.settings import ExecutorError, ParamsError

DEBUG_VARIABLE = "OODIL_DEBUG"


def _terminate(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


def run_stage(main: Callable[[], None]) -> None:
    """Run a stage; user-caused failures print one clear message and exit with status 2.

    SIGTERM becomes SystemExit, so a stage stopped with ``kill`` removes its temporary
    outputs as an interrupted one does."""
    signal.signal(signal.SIGTERM, _terminate)
    try:
        main()
    except (DataError, ParamsError, ValueError, FileNotFoundError, ExecutorError) as exc:
        if debugging():
            raise
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except KeyError as exc:
        if debugging():
            raise
        print(f"error: a key is missing: {exc} (a setting of params.yaml or a field of a file "
              f"the stage read; {DEBUG_VARIABLE}=1 shows the traceback)", file=sys.stderr)
        sys.exit(2)


def debugging() -> bool:
    """``OODIL_DEBUG=1``: user-caused failures show their traceback too."""
    return os.environ.get(DEBUG_VARIABLE, "") not in ("", "0")
