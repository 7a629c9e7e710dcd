"""The ``hapsuit`` sub-commands, one module each, printing through the one :data:`console`."""

import signal
import sys

from rich.console import Console
from rich.markup import escape

#: Off a terminal (a pipe, a log, a test's capture) the CLI's lines are this wide, so that report
#: tables keep their columns whole; on a terminal, the terminal's width.
OFF_TERMINAL_WIDTH = 160
#: The CLI's console (stdout; it follows ``sys.stdout`` when that is replaced): every command
#: prints through it, its errors with :func:`print_error`.
console = Console(width=None if sys.stdout.isatty() else OFF_TERMINAL_WIDTH)
#: Its twin on stderr, for a command whose errors go there (``hapsuit eval broad``).
error_console = Console(stderr=True)


def print_error(console: Console, message: str) -> None:
    """A command's error line in red, as written: not wrapped (a path or a quoted name stays
    whole when a log or a test reads it) and not read as markup (``[m]`` in a message stays)."""
    console.print(f"[red]{escape(message)}[/red]", soft_wrap=True)


def _stop_as_ctrl_c(signum, frame) -> None:
    raise KeyboardInterrupt


def end_on_sigterm_as_on_ctrl_c() -> None:
    """SIGTERM (``kill``, a service manager, a CI runner, the fault matrix) ends the command as
    Ctrl-C does: whatever it does on KeyboardInterrupt (a robot held, a recording or a truth file
    finished) it does then too. A process started in the background by a shell without job
    control has SIGINT ignored, so SIGTERM is how such a run is ended."""
    signal.signal(signal.SIGTERM, _stop_as_ctrl_c)
