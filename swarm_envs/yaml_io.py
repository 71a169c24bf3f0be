"""Reading YAML files as data: ``yaml.safe_load`` only, every failure one error naming file and line.

Every loader of the project (env configs, policy files, training configs) reads through
``read_yaml`` so that an unreadable file or a syntax error reads the same everywhere and
never escapes as a bare ``OSError`` or ``yaml.YAMLError``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml


def read_yaml(path: str | Path, error: type[Exception] = ValueError, what: str = "file") -> Any:
    """The parsed document of ``path`` (``None`` for an empty file); ``error`` on any failure.

    ``what`` names the file's role in the message ("config", "policy file", ...).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{path}: cannot read {what}: it does not exist") from None
    except OSError as err:
        raise error(f"{path}: cannot read {what} ({err.strerror or err})") from None
    except UnicodeDecodeError as err:
        raise error(f"{path}: {what} is not UTF-8 text ({err.reason} at byte {err.start})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}:" if mark is not None else ""
        raise error(f"{path}:{where} invalid YAML: {getattr(err, 'problem', None) or err}") from None


def read_yaml_mapping(path: str | Path, error: type[Exception] = ValueError, what: str = "file") -> dict:
    """``read_yaml`` for files that hold a mapping of fields: an empty file is ``{}``, any other
    document (a list, a scalar) is ``error`` naming the file."""
    data = read_yaml(path, error, what)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise error(f"{path}: {what} must be a mapping of fields, got {type(data).__name__}")
    return data
