"""Errors raised for bad input: each names the file, the field, what was expected and what came."""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """Bad user input (scenario file, command line, JSON situation). Maps to exit code 2."""

    def __init__(self, source: str, field: str, expected: str, got: object):
        self.source = source
        self.field = field
        self.expected = expected
        self.got = got
        super().__init__(f"{source}: field '{field}': expected {expected}, got {got!r}")


def read_input_bytes(path: str | Path, expected: str) -> bytes:
    """The bytes of an input file, or an InputError naming it (`expected`: what it should be)."""
    try:
        return Path(path).read_bytes()
    except OSError as exc:
        raise InputError(str(path), "<file>", expected, exc.strerror) from None
