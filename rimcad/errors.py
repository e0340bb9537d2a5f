"""Errors meant for people: each names the file, the key path, the value and what is allowed."""

from __future__ import annotations


class RimcadError(Exception):
    """Base class; the CLI turns these into a message and an exit code, never a traceback."""

    exit_code = 1


class InputError(RimcadError):
    """Bad input: unreadable or invalid parameters, an impossible hand, bad arguments (exit 2)."""

    exit_code = 2

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None,
                 value: object = None, allowed: str | None = None):
        self.file, self.key, self.value, self.allowed = file, key, value, allowed
        parts = []
        if file:
            parts.append(str(file))
        if key:
            parts.append(f"key '{key}'")
        head = ": ".join(parts)
        text = f"{head}: {message}" if head else message
        if value is not None:
            shown = f"{value:g}" if isinstance(value, float) else repr(value)
            text += f" (got {shown})"
        if allowed:
            text += f"; allowed: {allowed}"
        super().__init__(text)


class CheckFailed(RimcadError):
    """A validity or simulation check failed (exit 1)."""

    exit_code = 1
