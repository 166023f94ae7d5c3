"""Errors raised for bad input, and the one place input files are read and parsed.

Every InputError names the file, the field, what was expected and what came; what came is echoed
shortened (`ECHO_MAX_CHARS`), so a 10-million-character id or a whole parsed document never
floods the terminal. `InputErrors` carries every error of a validation pass (all files, all
fields), so one run reports everything that is wrong before anything is simulated.

Input files are read by `read_input_bytes` (regular files only, at most `MAX_INPUT_BYTES`: a FIFO
would block forever and /dev/zero would grow without end) and parsed by `parse_json` (duplicate
keys rejected) or `parse_toml`; both turn the parsers' own failures (deep nesting, integers too
long to convert) into InputErrors. `validation_errors` is the one translation of a pydantic
ValidationError into InputErrors, used by every pydantic-validated input.
"""

from __future__ import annotations

import json
import os
import stat
import tomllib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from pydantic import ValidationError

# Echoed inputs are cut to this many characters (repr), with the full length stated.
ECHO_MAX_CHARS = 120
# Messages passed through as Verbatim (a database's explanation) are cut at this length.
VERBATIM_MAX_CHARS = 2000
# The largest input file read: scenario files are a few kB, a 1,000-target situation ~1 MB.
MAX_INPUT_BYTES = 16 * 1024 * 1024
# Errors listed per validation pass; the rest are counted.
MAX_LISTED_ERRORS = 20


def echo(value: object) -> str:
    """repr(value), shortened to ECHO_MAX_CHARS with the full length said."""
    if isinstance(value, Unshortened):
        return repr(value)
    limit = VERBATIM_MAX_CHARS if isinstance(value, Verbatim) else ECHO_MAX_CHARS
    try:
        text = repr(value)
    except Exception:  # a repr that fails must not hide the error being reported
        text = f"<{type(value).__name__}>"
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text)} characters)"


class Unshortened:
    """A 'got' that its maker has already bounded (a navigator process's stderr tail, at most 4,000
    bytes) and that must be shown whole: echoed as its text, not cut at ECHO_MAX_CHARS."""

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text

    def __reduce__(self):
        return (Unshortened, (self.text,))


class InputError(ValueError):
    """Bad user input (scenario file, command line, JSON situation). Maps to exit code 2."""

    def __init__(self, source: str, field: str, expected: str, got: object):
        self.source = source
        self.field = field
        self.expected = expected
        self.got = got
        if got is RULE_BROKEN:
            super().__init__(f"{source}: field '{field}': {expected}")
        else:
            super().__init__(f"{source}: field '{field}': expected {expected}, got {echo(got)}")


class FieldsError(ValueError):
    """A broken cross-field rule, raised inside a pydantic model validator: `fields` are the
    names (relative to the model) the rule involves, so the message names them."""

    def __init__(self, fields: Iterable[str], message: str):
        self.fields = tuple(fields)
        super().__init__(message)


class _RuleBroken:
    def __repr__(self) -> str:
        return "a combination breaking the rule"


# `got` of an InputError whose `expected` states a broken rule (the message then says only that).
RULE_BROKEN = _RuleBroken()


class InputErrors(InputError):
    """Several input errors found in one validation pass (exit code 2); each keeps its own file
    and field. The message lists them one per line (at most MAX_LISTED_ERRORS)."""

    def __init__(self, errors: Iterable[InputError]):
        flat: list[InputError] = []
        for e in errors:
            flat.extend(e.errors if isinstance(e, InputErrors) else [e])
        if not flat:
            raise ValueError("InputErrors needs at least one error")
        self.errors = flat
        first = flat[0]
        ValueError.__init__(self, _listing(flat))
        self.source, self.field, self.expected, self.got = first.source, first.field, first.expected, first.got


def _listing(errors: list[InputError], limit: int | None = MAX_LISTED_ERRORS) -> str:
    """The errors one per line, at most `limit` of them (None: all), the rest counted."""
    shown = errors if limit is None else errors[:limit]
    lines = [str(e) for e in shown]
    if len(errors) > len(shown):
        lines.append(f"... and {len(errors) - len(shown)} more error(s) (`--max-errors all` lists every one)")
    if len(errors) > 1:
        lines.insert(0, f"{len(errors)} input errors:")
    return "\n  ".join(lines)


def error_listing(exc: InputError, limit: int | None = MAX_LISTED_ERRORS) -> str:
    """The message of an InputError, listing at most `limit` errors of an InputErrors (None: all)."""
    return _listing(exc.errors, limit) if isinstance(exc, InputErrors) else str(exc)


def raise_all(errors: list[InputError]) -> None:
    """Raise the collected errors: nothing when empty, the error itself when one, else InputErrors."""
    if len(errors) == 1 and not isinstance(errors[0], InputErrors):
        raise errors[0]
    if errors:
        raise InputErrors(errors)


def read_all(*readers):
    """The results of independent input readers (callables), every one of them called: their
    InputErrors are raised together, so a bad option file does not hide bad scenario files."""
    results, errors = [], []
    for reader in readers:
        try:
            results.append(reader())
        except InputError as exc:
            errors.append(exc)
            results.append(None)
    raise_all(errors)
    return results


# --- reading and parsing ----------------------------------------------------------------------


def read_input_bytes(path: str | Path, expected: str, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular input file of at most max_bytes, or an InputError naming it.

    The file is opened without blocking and checked with fstat before anything is read, so a FIFO
    or a device behind the name is refused rather than waited on or read without end.
    """
    source = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise InputError(source, "<file>", expected, exc.strerror) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise InputError(source, "<file>", f"{expected} (a regular file)", _file_kind(info.st_mode))
        if info.st_size > max_bytes:
            raise InputError(source, "<file>", f"{expected} of at most {max_bytes} bytes",
                             f"{info.st_size} bytes")
        chunks, size = [], 0
        while chunk := os.read(fd, 1 << 20):
            size += len(chunk)
            if size > max_bytes:  # the file grew while being read
                raise InputError(source, "<file>", f"{expected} of at most {max_bytes} bytes",
                                 f"more than {max_bytes} bytes")
            chunks.append(chunk)
        return b"".join(chunks)
    except OSError as exc:
        raise InputError(source, "<file>", expected, exc.strerror) from None
    finally:
        os.close(fd)


def _file_kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _decode(raw: bytes, source: str, what: str) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(source, "<file>", f"{what} in UTF-8", f"{exc.reason} at byte {exc.start}") from None


class DuplicateKeyError(ValueError):
    """A JSON object names a key twice (strict_json_loads)."""

    def __init__(self, key: str):
        self.key = key
        super().__init__(f"duplicate key {key!r}")


class NonFiniteNumberError(ValueError):
    """A JSON text holds NaN, Infinity or -Infinity, which standard JSON has no number for (strict_json_loads)."""

    def __init__(self, name: str):
        self.name = name
        super().__init__(f"{name} is not a JSON number")


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise DuplicateKeyError(key)
        out[key] = value
    return out


def _no_constant(name: str) -> None:
    raise NonFiniteNumberError(name)


def strict_json_loads(text: str) -> Any:
    """The one strict JSON reader of mvff: `json.loads`, but a key named twice in an object is
    DuplicateKeyError and NaN/Infinity are NonFiniteNumberError (both ValueErrors); the parser's
    own failures (json.JSONDecodeError, RecursionError, ValueError) pass through."""
    return json.loads(text, object_pairs_hook=_unique_keys, parse_constant=_no_constant)


def parse_json(raw: bytes, source: str) -> Any:
    """JSON text to Python objects. Duplicate keys, NaN/Infinity literals, nesting too deep for
    the parser and integers too long to convert are InputErrors naming the file."""
    text = _decode(raw, source, "JSON")
    try:
        return strict_json_loads(text)
    except DuplicateKeyError as exc:
        raise InputError(source, exc.key, "each key once per JSON object (duplicate keys)", f"{exc.key!r} twice") from None
    except NonFiniteNumberError as exc:
        raise InputError(source, "<file>", "standard JSON numbers (no NaN or Infinity)", exc.name) from None
    except json.JSONDecodeError as exc:
        raise InputError(source, "<file>", "valid JSON", f"{exc.msg} at line {exc.lineno} column {exc.colno}") from None
    except RecursionError:
        raise InputError(source, "<file>", "JSON nested less deeply (the parser's recursion limit)", "deeper nesting") from None
    except ValueError as exc:  # e.g. an integer literal longer than Python's conversion limit
        raise InputError(source, "<file>", "valid JSON numbers", str(exc)) from None


def parse_toml(raw: bytes, source: str) -> dict[str, Any]:
    """TOML text to a dict, with the parser's failures (syntax, deep nesting, huge integers) as
    InputErrors naming the file."""
    text = _decode(raw, source, "TOML")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(source, "<file>", "valid TOML", str(exc)) from None
    except RecursionError:
        raise InputError(source, "<file>", "TOML nested less deeply (the parser's recursion limit)", "deeper nesting") from None
    except ValueError as exc:
        raise InputError(source, "<file>", "valid TOML numbers", str(exc)) from None


# --- pydantic ----------------------------------------------------------------------------------

_EXPECTED_BY_TYPE = {
    "extra_forbidden": "no such key (unknown field)",
    "missing": "a value (field is required)",
    "finite_number": "a finite number",
    "model_type": "a table / JSON object",
    "model_attributes_type": "a table / JSON object",
    "dict_type": "a table / JSON object",
    "list_type": "an array",
    "float_type": "a number (not a string or boolean)",
    "int_type": "an integer (not a float, string or boolean)",
    "string_type": "a string",
    "bool_type": "a boolean",
}


def field_path(loc: Iterable[object], prefix: str = "") -> str:
    path = ".".join(str(p) for p in loc)
    if prefix:
        path = f"{prefix}.{path}" if path else prefix
    return path or "<root>"


def validation_errors(source: str, exc: ValidationError, prefix: str = "") -> list[InputError]:
    """One InputError per pydantic error: field path, what was expected, what came (shortened).

    A cross-field error (raised by a model validator) is located at the model that raised it;
    its input, the whole model's data, is not echoed: the message names the fields.
    """
    out = []
    for err in exc.errors(include_url=False):
        kind = err["type"]
        field = field_path(err["loc"], prefix)
        expected = _EXPECTED_BY_TYPE.get(kind)
        if expected is None:
            msg = err["msg"]
            for lead in ("Value error, ", "Input should be "):
                msg = msg.removeprefix(lead)
            expected = msg[:1].lower() + msg[1:]
        got: object = err.get("input")
        if kind == "missing":
            got = "nothing"
        elif kind == "value_error":
            cause = (err.get("ctx") or {}).get("error")
            names = getattr(cause, "fields", ())
            if names:
                base = field_path(err["loc"], prefix)
                field = ", ".join(n if base == "<root>" else f"{base}.{n}" for n in names)
            got = RULE_BROKEN
        elif isinstance(got, dict):
            got = Verbatim(f"a table with keys {echo(sorted(map(str, got)))}")
        out.append(InputError(source, field, expected, got))
    return out


class Verbatim:
    """A 'got' that prints as plain words, not as a repr."""

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text


def raise_validation(source: str, exc: ValidationError, prefix: str = "") -> None:
    raise_all(validation_errors(source, exc, prefix))


def validate_model(model: Any, data: Any, source: str, context: Any = None) -> Any:
    """`model.model_validate(data, context=context)`, its errors translated (raise_validation) to InputErrors."""
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        raise_validation(source, exc)
    raise AssertionError("unreachable")
