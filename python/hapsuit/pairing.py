"""Suit pairing: making, storing and reading a suit's pre-shared key (spec/protocol.md, "Pairing").

A suit's key is 32 random bytes from the operating system. Only packets tagged under it are heard
(the MAC is computed in the Rust core, ``hapsuit_proto``). It lives in
``$XDG_CONFIG_HOME/hapsuit/suits/NAME.key`` (default ``~/.config/hapsuit/suits/``), mode 0600, as
one line of 64 hex digits; it is written to a temporary file in the same folder and then linked
or renamed into place, so a key file is never half-written and never silently replaced.
"""

from __future__ import annotations

import os
import re
import secrets
import tempfile
from pathlib import Path

from hapsuit import _core

KEY_LEN = 32
_SUIT_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


class PairingError(ValueError):
    """A suit could not be paired, or its key not read; the message says which file and why."""


def suits_dir() -> Path:
    """The folder of the suit keys: ``$XDG_CONFIG_HOME/hapsuit/suits``, else ``~/.config/...``."""
    config_home = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(config_home) / "hapsuit" / "suits"


def key_path(suit: str) -> Path:
    """Where suit ``suit``'s key is kept. Names are letters, digits, ``_``, ``.``, ``-`` (≤ 64)."""
    if not _SUIT_NAME.fullmatch(suit):
        raise PairingError(
            f"bad suit name {suit!r}: expected 1 to 64 letters, digits, '_', '.' or '-', "
            "starting with a letter or digit")
    return suits_dir() / f"{suit}.key"


def new_key() -> bytes:
    """32 bytes from the operating system's cryptographic random source."""
    return secrets.token_bytes(KEY_LEN)


def write_key(path: Path, key: bytes, *, force: bool = False) -> None:
    """Writes ``key`` to ``path`` (mode 0600) atomically; refuses to replace a key unless ``force``."""
    if len(key) != KEY_LEN:
        raise PairingError(f"a suit key is {KEY_LEN} bytes, got {len(key)}")
    path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    tmp = Path(tmp_name)
    try:
        os.fchmod(fd, 0o600)
        with os.fdopen(fd, "w", encoding="ascii") as f:
            f.write(key.hex() + "\n")
            f.flush()
            os.fsync(f.fileno())
        if force:
            os.replace(tmp, path)
        else:
            try:
                os.link(tmp, path)  # fails if a key is there: never replaced by accident
            except FileExistsError:
                raise PairingError(f"{path}: a key is already there (use --force to replace it)") from None
    finally:
        tmp.unlink(missing_ok=True)
    dir_fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


def read_key(path: Path) -> bytes:
    """The key in a key file, parsed by the Rust core (the one reader of the format)."""
    try:
        text = path.read_text(encoding="ascii")
    except FileNotFoundError:
        raise PairingError(f"{path}: no key (pair the suit first: hapsuit pair --suit NAME)") from None
    except (OSError, UnicodeDecodeError) as e:
        raise PairingError(f"{path}: cannot read the key: {e}") from None
    try:
        return _core.parse_suit_key(text)
    except ValueError as e:
        raise PairingError(f"{path}: {e}") from None


def load_key(suit: str) -> bytes:
    """Suit ``suit``'s key, from its key file."""
    return read_key(key_path(suit))


def key_as_c(key: bytes) -> str:
    """The key as a C initialiser, for the firmware's configuration."""
    return "{ " + ", ".join(f"0x{b:02x}" for b in key) + " }"
