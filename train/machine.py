"""What machine a figure came from, for a model card or a benchmark's results row."""

from __future__ import annotations

import os
import platform
from pathlib import Path


def machine() -> str:
    """This machine's processor model and core count."""
    model = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        names = [line.split(":", 1)[1].strip() for line in cpuinfo.read_text().splitlines()
                 if line.startswith("model name")]
        model = names[0] if names else model
    return f"{model}, {os.cpu_count()} cores"
