"""The one exception type for bad user input, carrying the field it concerns."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input from outside (file, JSON, upload); `field` names where, when known.

    The message is one line meant for the user: the CLI prints it, the server returns it
    as ``{"error": message, "field": field}`` with a 4xx status.
    """

    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.field = field

    def __str__(self) -> str:
        return f"{self.field}: {self.message}" if self.field else self.message


class UnavailableError(RuntimeError):
    """Something this machine lacks (e.g. headless EGL for the GL tiers); one line for the user."""
