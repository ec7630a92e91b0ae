"""Config overrides from the command line: ``--set key=value`` and ``--set section.field=value``.

A value is read as a TOML value when it parses as one (``0.4``, ``true``,
``[1, 2]``, ``"text"``, ``[{device = "gps", count = 2}]``) and as a bare
string otherwise (``push``). The result is the keyword arguments of
``ScenarioConfig.with_overrides``, so every field is validated, and named
in the error, exactly as in ``swarm_env.make``.
"""

from __future__ import annotations

import tomllib
from typing import Any

from swarm_env.errors import ConfigError


def parse_value(text: str) -> Any:
    """``text`` as a TOML value, or as itself when it is not one."""
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        return text


def parse_sets(assignments: list[str]) -> dict[str, Any]:
    """``["radio.range=0.4", "max_time=60"]`` as ``{"radio": {"range": 0.4}, "max_time": 60}``."""
    overrides: dict[str, Any] = {}
    for assignment in assignments:
        key, equals, text = assignment.partition("=")
        parts = key.strip().split(".")
        if not equals or not all(parts) or len(parts) > 2:
            raise ConfigError("--set", assignment, "KEY=VALUE or SECTION.FIELD=VALUE, e.g. radio.range=0.4")
        value = parse_value(text.strip())
        if len(parts) == 1:
            overrides[parts[0]] = value
            continue
        section, name = parts
        current = overrides.setdefault(section, {})
        if not isinstance(current, dict):
            raise ConfigError("--set", assignment, f"either {section}=... or {section}.FIELD=..., not both")
        current[name] = value
    return overrides


def merge(base: dict[str, Any], extra: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``extra`` laid over it, section dicts merged field by field."""
    merged = dict(base)
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = {**merged[key], **value}
        else:
            merged[key] = value
    return merged
