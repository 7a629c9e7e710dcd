"""The ``hapsuit`` sub-commands, one module each."""

from rich.console import Console
from rich.markup import escape


def print_error(console: Console, message: str) -> None:
    """A command's error line in red, as written: not wrapped (a path or a quoted name stays
    whole when a log or a test reads it) and not read as markup (``[m]`` in a message stays)."""
    console.print(f"[red]{escape(message)}[/red]", soft_wrap=True)
