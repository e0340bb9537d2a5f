"""Errors meant for people: each names the file, the key path, the value and what is allowed.

Every part of a message is bounded, so no input (a 400-digit integer, a megabyte-long string,
an alias-expanded list, a path of 4000 characters) makes a message longer than a few lines of a
terminal, and every part is shown on one line (control characters escaped).
"""

from __future__ import annotations

# Lengths of each part of a message, in characters (design choice: a value shown whole up to
# about one terminal line; the whole message at most about five).
VALUE_CHARS = 80
KEY_CHARS = 120
FILE_CHARS = 200
MESSAGE_CHARS = 600


def shorten(text: str, limit: int) -> str:
    """``text`` on one line and at most ``limit`` characters: control characters escaped, the
    middle cut out (a path's start and its file name both stay readable)."""
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))
    if len(text) <= limit:
        return text
    keep = max(limit - 5, 2)
    return f"{text[:keep - keep // 3]} … {text[len(text) - keep // 3:]}"


def show_value(value: object, limit: int = VALUE_CHARS) -> str:
    """A value as a message quotes it: numbers as written (5, not 5.0), other values by repr,
    cut to ``limit`` characters. Safe on any parsed YAML value: an integer too long to print
    (Python refuses str() past 4300 digits), nesting deeper than repr recurses, a list that
    aliases itself."""
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, int):
        digits = len(str(abs(value))) if value.bit_length() < 4000 else int(value.bit_length() * 0.30103) + 1
        if digits > limit // 2:
            return f"an integer of about {digits} digits"
        return repr(value)
    if isinstance(value, float):
        return f"{value:g}"
    return shorten(_repr(value, limit, depth=0, seen=set()), limit)


def _repr(value: object, budget: int, depth: int, seen: set) -> str:
    """repr() that stops after about ``budget`` characters and four levels of nesting."""
    if isinstance(value, (list, tuple, dict)):
        if id(value) in seen or depth >= 4:
            return "[...]" if not isinstance(value, dict) else "{...}"
        seen = seen | {id(value)}
        items = value.items() if isinstance(value, dict) else value
        out, used = [], 2
        for item in items:
            if used > budget:
                out.append("...")
                break
            if isinstance(value, dict):
                k, v = item
                text = f"{_repr(k, budget - used, depth + 1, seen)}: {_repr(v, budget - used, depth + 1, seen)}"
            else:
                text = _repr(item, budget - used, depth + 1, seen)
            out.append(text)
            used += len(text) + 2
        brackets = "{}" if isinstance(value, dict) else "()" if isinstance(value, tuple) else "[]"
        return brackets[0] + ", ".join(out) + brackets[1]
    if isinstance(value, str):
        return shorten(repr(value), max(budget, 8))
    if isinstance(value, float):
        return repr(value)  # inside a list as Python shows it: [60.0, 30.0]
    if isinstance(value, (int, bool)) or value is None:
        return show_value(value, max(budget, 8))
    return shorten(repr(value), max(budget, 8))


class RimcadError(Exception):
    """Base class; the CLI turns these into a message and an exit code, never a traceback."""

    exit_code = 1


class InputError(RimcadError):
    """Bad input: unreadable or invalid parameters, an impossible hand, bad arguments (exit 2).
    ``value_chars`` bounds the value shown: a path given as the value is shown as long as a
    file name is (FILE_CHARS)."""

    exit_code = 2

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None,
                 value: object = None, allowed: str | None = None, value_chars: int = VALUE_CHARS):
        self.file, self.key, self.value, self.allowed = file, key, value, allowed
        self.message = message
        parts = []
        if file:
            parts.append(shorten(str(file), FILE_CHARS))
        if key:
            parts.append(f"key '{shorten(key, KEY_CHARS)}'")
        head = ": ".join(parts)
        text = shorten(message, MESSAGE_CHARS)
        text = f"{head}: {text}" if head else text
        if value is not None:
            text += f" (got {show_value(value, value_chars)})"
        if allowed:
            text += f"; allowed: {shorten(allowed, MESSAGE_CHARS)}"
        super().__init__(text)


class OutputError(RimcadError):
    """The build could not write its output (a full disk, an I/O error) once it had started:
    exit 1, since the input was good; the previous output is left as it was."""

    exit_code = 1


class CheckFailed(RimcadError):
    """A validity or simulation check failed (exit 1)."""

    exit_code = 1
