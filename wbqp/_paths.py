"""Where robot descriptions and stack files are looked up by name.

Robots: the directories in the ``WBQP_ROBOTS_PATH`` environment variable
(``os.pathsep``-separated), then the project's ``robots/`` folder (a source
checkout or an editable install), then the copy installed with the package.
Stack files: likewise ``WBQP_STACKS_PATH``, the project's ``tasks/``, then the
installed copy.
Files inside ROS-style packages (``package://NAME/path``, in URDFs, SRDFs and their meshes):
:func:`resolve_package_uri`, against :func:`package_dirs`.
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


# ---------------------------------------------------------------------- package:// URIs
PACKAGE_SCHEME = "package://"


def _site_dirs() -> list[Path]:
    """The interpreter's site-packages directories (system, user and venv), existing only, in order."""
    import site
    import sys
    import sysconfig

    found: list[str] = []
    try:
        found += site.getsitepackages()
    except AttributeError:  # pragma: no cover (old virtualenv's site module)
        pass
    found += [sysconfig.get_paths()[k] for k in ("purelib", "platlib")]
    found += [p for p in sys.path if p.endswith("site-packages")]
    try:
        found.append(site.getusersitepackages())
    except AttributeError:  # pragma: no cover
        pass
    out: list[Path] = []
    for p in found:
        d = Path(p)
        if d.is_dir() and d not in out:
            out.append(d)
    return out


def package_dirs(extra=()) -> list[Path]:
    """Where ``package://NAME/...`` is looked up, in priority order (existing directories only).

    1. ``extra`` (what the caller passes, e.g. ``load_robot(..., package_dirs=[...])``);
    2. each entry of ``ROS_PACKAGE_PATH`` (``os.pathsep``-separated): a directory that holds
       packages (``ENTRY/NAME``) or is one (its last component is ``NAME``);
    3. ``share/`` of each entry of ``AMENT_PREFIX_PATH`` (ROS 2: ``ENTRY/share/NAME``);
    4. ``cmeel.prefix/share/`` of each site-packages directory: where pip-installed cmeel
       packages (``example-robot-data``, ``pinocchio``…) put their data.
    """
    dirs = [Path(p) for p in extra]
    dirs += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    dirs += [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    dirs += [d / "cmeel.prefix" / "share" for d in _site_dirs()]
    out: list[Path] = []
    for d in dirs:
        if d.is_dir() and d not in out:
            out.append(d)
    return out


def is_package_uri(text) -> bool:
    """Whether ``text`` (a str) is a ``package://`` URI."""
    return isinstance(text, str) and text.startswith(PACKAGE_SCHEME)


def resolve_package_uri(uri: str, extra_dirs=(), *, must_exist: bool = True) -> Path:
    """The file that ``package://NAME/REST`` names: ``DIR/NAME/REST`` for the first of
    :func:`package_dirs` ``(extra_dirs)`` that holds package ``NAME``.

    A path without the scheme is returned as a :class:`~pathlib.Path`, unchanged. Errors
    (:class:`wbqp.DescriptionError`): no package name; an unknown package (the message lists
    the directories searched and how to add one); with ``must_exist``, a package found but
    without ``REST`` (the message names the file looked for).
    """
    from .errors import DescriptionError, _cut, name_list

    if not is_package_uri(uri):
        return Path(uri)
    name, _, rest = uri[len(PACKAGE_SCHEME):].partition("/")
    if not name or name in (".", ".."):
        raise DescriptionError(_cut(uri, 160), "a package URI is package://NAME/path/in/the/package")
    searched = package_dirs(extra_dirs)
    for d in searched:
        if (d / name).is_dir():
            root = d / name
        elif d.name == name:
            root = d  # a ROS_PACKAGE_PATH entry that is the package itself
        else:
            continue
        path = root / rest if rest else root
        if must_exist and not path.exists():
            raise DescriptionError(_cut(uri, 160), f"package {name!r} is at {root}, but it has no {rest!r} ({path})")
        return path
    raise DescriptionError(_cut(uri, 160), f"unknown package {name!r}; searched (in order): "
                           f"{name_list([str(d) for d in searched], 8) or '<no directory>'}; add the directory that holds "
                           f"{name}/ to ROS_PACKAGE_PATH (or pip install the package that ships it)")
