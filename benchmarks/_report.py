"""Shared by the benchmarks: Markdown tables, the machine a run was made on, and the dated report file."""

from __future__ import annotations

import datetime
import os
import platform
import sys
from importlib import metadata
from pathlib import Path

#: Distribution names whose versions a benchmark report quotes (those installed).
PACKAGES = ("numpy", "pin", "placo", "pin-pink", "mink", "daqp", "qpsolvers", "proxsuite", "osqp", "mujoco", "wbqp")


def write_report(lines: list[str], out: Path, stem: str, echo: bool = True) -> Path:
    """Print ``lines`` (unless ``echo`` is false) and write them to ``out/<stem>_<date>.md``; return the path."""
    text = "\n".join(lines)
    if echo:
        print(text)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{stem}_{datetime.date.today()}.md"
    path.write_text(text + "\n")
    if echo:
        print(f"written to {path}")
    return path


def markdown_table(header: list[str], rows: list[list[str]], align: str | None = None) -> list[str]:
    """A Markdown table as lines; ``align`` has one character per column, ``l`` or ``r`` (default: first l, rest r)."""
    align = align or "l" + "r" * (len(header) - 1)
    rule = ["---" if a == "l" else "---:" for a in align]
    return ["| " + " | ".join(cells) + " |" for cells in (header, rule, *rows)]


def cpu_model() -> str:
    """The CPU's model name from ``/proc/cpuinfo`` (else ``platform.processor()``)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info() -> dict[str, str]:
    """The machine and software a benchmark ran on: CPU, cores, OS, Python and the :data:`PACKAGES` versions."""
    info = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "cpu": cpu_model(),
            "cores": str(os.cpu_count()), "os": platform.platform(), "python": sys.version.split()[0]}
    for name in PACKAGES:
        try:
            info[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            info[name] = "not installed"
    return info
