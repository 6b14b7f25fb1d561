"""The one error type of the recipe package: one line, pointing at file, line and key."""

from __future__ import annotations

from blendgen.errors import UserError


def format_path(path) -> str:
    """('drones', 1, 'flight', 'speed') -> 'drones[1].flight.speed'; () -> '(top level)'."""
    out = ""
    for part in path:
        if isinstance(part, int) and not isinstance(part, bool):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "(top level)"


def short_repr(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class RecipeError(UserError):
    """A recipe (or a file it references) is invalid.

    ``str()`` is one line: ``<file>:<line>: <key.path>: <message>``; the line and the key path are
    left out when unknown. ``note`` (e.g. which recipe referenced a trajectory file) is appended
    in parentheses.
    """

    def __init__(self, message: str, file=None, line: int | None = None, keypath=None,
                 note: str | None = None):
        super().__init__(message)
        self.message = " ".join(str(message).splitlines())  # never more than one line
        self.file = None if file is None else str(file)
        self.line = line
        self.keypath = None if keypath is None else tuple(keypath)
        self.note = note

    def __reduce__(self):  # keeps file, line and key path through pickling (multiprocessing)
        return (type(self), (self.message, self.file, self.line, self.keypath, self.note))

    def __str__(self) -> str:
        where = self.file or "<recipe>"
        if self.line is not None:
            where += f":{self.line}"
        text = f"{where}: "
        if self.keypath is not None:
            text += f"{format_path(self.keypath)}: "
        text += self.message
        if self.note:
            text += f" ({self.note})"
        return text
