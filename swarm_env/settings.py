"""A config as plain data for its digest, and the mark that keeps stored runs' digests valid."""

from __future__ import annotations

import dataclasses
from typing import Any

ADDED_LATER = {"added_later": True}
"""Metadata of a field added after runs were stored, whose default keeps what those runs did:
:func:`settings` leaves it out while it holds its default, so the runs' config digests still match."""


def settings(value: Any) -> Any:
    """A config as plain data for hashing: ``dataclasses.asdict``, less the fields added later that hold
    their defaults (:data:`ADDED_LATER`)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {
            f.name: settings(getattr(value, f.name))
            for f in dataclasses.fields(value)
            if not f.metadata.get("added_later") or getattr(value, f.name) != f.default
        }
    if isinstance(value, list | tuple):
        return type(value)(settings(item) for item in value)
    if isinstance(value, dict):
        return {key: settings(item) for key, item in value.items()}
    return value
