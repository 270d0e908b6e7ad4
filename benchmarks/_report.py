"""Shared by the benchmarks: print a Markdown report and write it, dated, under ``out``."""

from __future__ import annotations

import datetime
from pathlib import Path


def write_report(lines: list[str], out: Path, stem: str) -> Path:
    """Print ``lines`` and write them to ``out/<stem>_<date>.md``; return the path."""
    text = "\n".join(lines)
    print(text)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{stem}_{datetime.date.today()}.md"
    path.write_text(text + "\n")
    print(f"written to {path}")
    return path
