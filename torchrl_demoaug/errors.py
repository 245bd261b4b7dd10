"""How the scripts report a user's mistake: one line that names what is wrong and the fix.

The library raises ValueError / FileNotFoundError / ... with messages written for the user
(the key, file or argument and what to do); a traceback of 4-25 lines in front of them
hides that line. ``DEMOAUG_TRACEBACK=1`` (or Hydra's ``HYDRA_FULL_ERROR=1``) shows it again.
"""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

USER_ERRORS = (ValueError, FileNotFoundError, FileExistsError, NotADirectoryError, KeyError, RuntimeError)
TRACEBACK_VARIABLES = ("DEMOAUG_TRACEBACK", "HYDRA_FULL_ERROR")


def error_line(error: BaseException) -> str:
    """``error`` as the one line a script prints (a KeyError's message without its quotes)."""
    message = error.args[0] if isinstance(error, KeyError) and error.args else str(error)
    return f"{Path(sys.argv[0]).name}: error: {message}"


def one_line_errors(main):
    """Wrap a script's ``main`` so that a user-facing error ends it with ``error_line`` and exit code 2."""
    @functools.wraps(main)
    def wrapper(*args, **kwargs):
        try:
            return main(*args, **kwargs)
        except USER_ERRORS as error:
            if any(os.environ.get(name) for name in TRACEBACK_VARIABLES):
                raise
            print(error_line(error), file=sys.stderr)
            raise SystemExit(2) from None
    return wrapper
