"""Where the CLI may write: no surprises.

An output path is accepted when it is ``-`` (stdout), a new file in an existing directory,
or an existing file that is already an output of the same kind (a JSON document, a PNG image,
a TOML file written by ``impswitch``). Anything else -- a directory, a symbolic link, or a
file that is not such an output (a scenario, a source file, ...) -- is refused with a one-line
error unless ``--overwrite`` is given.
"""

from __future__ import annotations

import json
from pathlib import Path

from .errors import OutputError

__all__ = ["OutputError", "check_output_file", "check_output_dir"]

_PNG = b"\x89PNG\r\n\x1a\n"


def _is_output(path: Path, kind: str) -> bool:
    try:
        head = path.read_bytes()[:4096] if kind != "json" else path.read_bytes()
    except OSError:
        return False
    if kind == "png":
        return path.suffix.lower() == ".png" and head.startswith(_PNG)
    if kind == "json":
        if path.suffix.lower() != ".json":
            return False
        try:
            return isinstance(json.loads(head.decode("utf-8")), dict)
        except (UnicodeDecodeError, json.JSONDecodeError):
            return False
    if kind == "toml":
        return path.suffix.lower() == ".toml" and head.startswith(b"# impswitch ")
    return False


def check_output_file(option: str, value: str | None, kind: str, *, overwrite: bool = False) -> None:
    """Raise :class:`OutputError` unless ``value`` is a safe place for an output of ``kind``
    (``"json"``, ``"png"`` or ``"toml"``)."""
    if value is None or value == "-":
        return
    path = Path(value).expanduser()
    if path.is_symlink() and not overwrite:
        raise OutputError(f"{option}: expected a regular file path, got the symbolic link '{value}' "
                          f"(use --overwrite to write through it)")
    if path.is_dir():
        raise OutputError(f"{option}: expected a file path, got the directory '{value}'")
    if not path.resolve().parent.is_dir():
        raise OutputError(f"{option}: expected a path in an existing directory, got '{value}'")
    if path.exists() and not overwrite and not _is_output(path, kind):
        raise OutputError(f"{option}: expected a new file or an earlier {kind.upper()} output, got the existing "
                          f"file '{value}' (use --overwrite to replace it)")


def check_output_dir(option: str, value: str, *, overwrite: bool = False) -> Path:
    """Raise :class:`OutputError` unless ``value`` is an existing directory or a new one in an
    existing parent (outputs are then written there under their own names)."""
    path = Path(value).expanduser()
    if path.is_symlink() and not overwrite:
        raise OutputError(f"{option}: expected a directory, got the symbolic link '{value}' "
                          f"(use --overwrite to write through it)")
    if path.exists() and not path.is_dir():
        raise OutputError(f"{option}: expected a directory, got the file '{value}'")
    if not path.exists() and not path.resolve().parent.is_dir():
        raise OutputError(f"{option}: expected a directory whose parent exists, got '{value}'")
    return path
