"""Where robot descriptions and stack files are looked up by name.

Robots: the directories in the ``WBQP_ROBOTS_PATH`` environment variable
(``os.pathsep``-separated), then the project's ``robots/`` folder (a source
checkout or an editable install), then the copy installed with the package.
Stack files: likewise ``WBQP_STACKS_PATH``, the project's ``tasks/``, then the
installed copy.
"""

from __future__ import annotations

import os
from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def _search_dirs(env: str, project: str, installed: str) -> list[Path]:
    """The directories of ``$env``, then the project's folder, then the installed copy (existing only)."""
    dirs = [Path(p) for p in os.environ.get(env, "").split(os.pathsep) if p]
    dirs += [_PACKAGE_DIR.parent / project, _PACKAGE_DIR / installed]
    return [d for d in dirs if d.is_dir()]


def robots_dirs() -> list[Path]:
    """Directories searched for ``<name>/robot.yaml``, in priority order."""
    return _search_dirs("WBQP_ROBOTS_PATH", "robots", "_robots")


def available_robots() -> list[str]:
    """Names of the robots that :func:`wbqp.load_robot` finds by name."""
    names: list[str] = []
    for d in robots_dirs():
        for sub in sorted(d.iterdir()):
            if (sub / "robot.yaml").is_file() and sub.name not in names:
                names.append(sub.name)
    return names


def find_robot(name: str) -> Path | None:
    """The ``robot.yaml`` of the robot called ``name``, or None."""
    for d in robots_dirs():
        f = d / name / "robot.yaml"
        if f.is_file():
            return f
    return None


def stacks_dirs() -> list[Path]:
    """Directories searched for ``<name>.yaml`` stack files, in priority order."""
    return _search_dirs("WBQP_STACKS_PATH", "tasks", "_stacks")


def _is_scenario(path: Path) -> bool:
    """A scenario file (``scenario:`` at the top level) rather than a stack file."""
    return any(line.startswith("scenario:") for line in path.read_text().splitlines())


def available_stacks(scenarios: bool = False) -> list[str]:
    """Names of the stack files (or, with ``scenarios``, the scenario files) found by name in ``tasks/``."""
    names: list[str] = []
    for d in stacks_dirs():
        for f in sorted(d.glob("*.yaml")):
            if f.stem not in names and _is_scenario(f) == scenarios:
                names.append(f.stem)
    return names


def find_stack(name: str) -> Path | None:
    """The stack file called ``name`` (without ``.yaml``), or None."""
    for d in stacks_dirs():
        f = d / f"{name}.yaml"
        if f.is_file():
            return f
    return None
