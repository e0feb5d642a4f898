"""The errors hindsight raises on purpose: the C++ library's exceptions as Python ones.

Every message is the one line the command-line tool prints, e.g.::

    demo.json: scene "truck-0007": replans[3].executed = 120: must be in [0, 100) (the number of candidates)

A field error (``<source>: scene "<id>": <field> = <value>: <rule>``) is parsed
into the attributes of :class:`InvalidInput`, so that a program can tell which
field of its log broke which rule without parsing text itself.
"""

from __future__ import annotations

import re

__all__ = ["Error", "InvalidInput", "IoError", "Unavailable"]


class Error(Exception):
    """Base of every error hindsight raises on purpose."""


# <source>: [scene "<id>": ]<field> = <value and rule>, the house format of
# driving/log/deployment.h FieldErrorMessage. Neither the source nor the field holds
# ": " (paths and field paths do not).
_FIELD_ERROR = re.compile(
    r'(?P<source>(?:(?!: ).)+): (?:scene "(?P<scene>.*?)": )?'
    r"(?P<field>\S+) = (?P<rest>.*)",
    re.DOTALL,
)


def _split_value(rest: str) -> tuple[str, str | None]:
    """Splits "<value>: <rule>"; a quoted value may hold ': ' itself."""
    start = 0
    if rest.startswith('"'):
        i = 1
        while i < len(rest) and rest[i] != '"':
            i += 2 if rest[i] == "\\" else 1
        start = i + 1
    cut = rest.find(": ", start)
    if cut < 0:
        return rest, None
    return rest[:cut], rest[cut + 2 :]


class InvalidInput(Error, ValueError):
    """The content of a log, a score table or an argument breaks a rule.

    Attributes (None when the message is not a field error):
        message: the whole one-line message (also ``str(e)``).
        source:  where the input came from: a file ("demo.jsonl:4"), a store,
                 "<dict>" for Scene.from_dict.
        scene:   the scene id, when the message names one.
        field:   the field path as in the JSON, e.g. "replans[3].executed".
        value:   the offending value as the message quotes it, e.g. "120".
        rule:    the rule it breaks, e.g. "must be in [0, 2) (the number of candidates)".
    """

    def __init__(self, message: str = "", *args: object) -> None:
        super().__init__(message, *args)
        self.message = message
        self.source = self.scene = self.field = self.value = self.rule = None
        match = _FIELD_ERROR.fullmatch(message) if isinstance(message, str) else None
        if match:
            self.source = match["source"]
            self.scene = match["scene"]
            self.field = match["field"]
            self.value, self.rule = _split_value(match["rest"])

    def __str__(self) -> str:
        return str(self.message)


class IoError(Error, OSError):
    """A file or store could not be opened, read or written (an OSError)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class Unavailable(Error, RuntimeError):
    """A feature this build or installation cannot provide."""
