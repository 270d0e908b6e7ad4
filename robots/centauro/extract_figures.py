"""Seed ``robot.yaml`` from the figures of a CENTAURO URDF/SRDF pair.

This is how the project's parameter table was first written: it reads the
numbers (masses, centres of mass, inertias, joint origins, axes and limits,
the SRDF ``home`` posture) and writes them in the project's own table format.
Geometry, materials and every other part of the source files are ignored; the
project's collision shapes, servo gains and conventions are its own and are
kept from the existing ``robot.yaml`` when it exists.

Usage::

    python robots/centauro/extract_figures.py ../shared/reference/centauro > robot.yaml.new

The table it writes is then reviewed by hand; ``tests/test_description.py``
checks the emitted models against the reference whenever ``../shared`` exists.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from pathlib import Path


def _floats(text: str | None, default: str) -> list[float]:
    return [float(v) for v in (text or default).split()]


def extract(folder: Path) -> tuple[list[dict], list[dict], dict[str, float]]:
    root = ET.parse(folder / "centauro.urdf").getroot()
    links = []
    for link in root.findall("link"):
        entry: dict = {"name": link.get("name")}
        inertial = link.find("inertial")
        if inertial is not None:
            origin = inertial.find("origin")
            entry["mass"] = float(inertial.find("mass").get("value"))
            entry["com"] = _floats(origin.get("xyz") if origin is not None else None, "0 0 0")
            rpy = _floats(origin.get("rpy") if origin is not None else None, "0 0 0")
            if any(rpy):
                raise ValueError(f"link {entry['name']}: rotated inertial frames are not supported")
            i = inertial.find("inertia")
            entry["inertia"] = [float(i.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")]
        links.append(entry)
    joints = []
    for joint in root.findall("joint"):
        origin = joint.find("origin")
        entry = {
            "name": joint.get("name"),
            "type": joint.get("type"),
            "parent": joint.find("parent").get("link"),
            "child": joint.find("child").get("link"),
            "xyz": _floats(origin.get("xyz") if origin is not None else None, "0 0 0"),
            "rpy": _floats(origin.get("rpy") if origin is not None else None, "0 0 0"),
        }
        if entry["type"] != "fixed":
            axis = joint.find("axis")
            entry["axis"] = _floats(axis.get("xyz") if axis is not None else None, "1 0 0")
            limit = joint.find("limit")
            if limit is not None:
                if entry["type"] == "revolute":
                    entry["lower"] = float(limit.get("lower"))
                    entry["upper"] = float(limit.get("upper"))
                entry["effort"] = float(limit.get("effort"))
                entry["velocity"] = float(limit.get("velocity"))
        joints.append(entry)
    srdf = ET.parse(folder / "centauro.srdf").getroot()
    home = {}
    for state in srdf.findall("group_state"):
        if state.get("name") == "home":
            for j in state.findall("joint"):
                home[j.get("name")] = float(j.get("value"))
    return links, joints, home


def _fmt(v) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, float):
        text = repr(v)
        mantissa, _, exponent = text.partition("e")
        if exponent and "." not in mantissa:  # YAML 1.1 reads 1e-07 as a string
            text = f"{mantissa}.0e{exponent}"
        return text
    return str(v)


def main() -> None:
    folder = Path(sys.argv[1])
    links, joints, home = extract(folder)
    joint_names = {j["name"] for j in joints}
    out = ["links:"]
    for link in links:
        out.append("  - {" + ", ".join(f"{k}: {_fmt(v)}" for k, v in link.items()) + "}")
    out.append("joints:")
    for joint in joints:
        out.append("  - {" + ", ".join(f"{k}: {_fmt(v)}" for k, v in joint.items()) + "}")
    out.append("home:")
    for name in sorted(home):
        if name in joint_names and next(j for j in joints if j["name"] == name)["type"] != "fixed":
            out.append(f"  {name}: {_fmt(home[name])}")
    print("\n".join(out))


if __name__ == "__main__":
    main()
