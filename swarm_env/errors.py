"""The one exception type that configuration and input checks raise."""

from __future__ import annotations

from typing import Any


class ConfigError(ValueError):
    """A value that the simulator cannot accept.

    The message always names the field, the offending value and what is
    allowed, so that a bad scenario fails at construction rather than as a
    confusing error (or a silent clamp) deep inside a step.
    """

    def __init__(self, field: str, value: Any, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}={value!r} is not allowed: {allowed}")


class ActionError(ConfigError):
    """An action (or a seed, or a step call) that the simulator cannot accept at this point.

    Raised at the API boundary, before the step changes any state, with the
    agent or array entry named; a :class:`ConfigError`, so one ``except``
    catches both.
    """
