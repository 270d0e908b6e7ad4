"""Helpers of the viewer tests: drive a viewer's page as a browser would, without one."""

from __future__ import annotations

import asyncio
import time

import numpy as np


def drag(viewer, handle, position, wxyz=(1.0, 0.0, 0.0, 0.0)) -> None:
    """Move a transform gizmo as a drag in the page does: the client's update message, handled by viser's server."""
    from viser import _messages

    server = viewer.server._websock_server
    for phase, cls in (("start", _messages.TransformControlsDragStartMessage),
                       ("update", _messages.TransformControlsUpdateMessage),
                       ("end", _messages.TransformControlsDragEndMessage)):
        fields = {"name": handle.name}
        if phase == "update":
            fields.update(wxyz=tuple(float(x) for x in wxyz), position=tuple(float(x) for x in position))
        asyncio.run(server._handle_incoming_message(0, cls(**fields)))


def wait_for(predicate, timeout: float = 10.0, what: str = "a condition"):
    """Poll ``predicate`` until it returns a true value (returned) or fail after ``timeout`` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.01)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def tick(ctrl, viewer, q: np.ndarray, n: int) -> np.ndarray:
    """``n`` ticks of ``ctrl`` from ``q``, each followed by ``viewer.update``; returns the last q."""
    for _ in range(n):
        _, q = ctrl.step(q)
        viewer.update(q)
    return q


def circle_run(root, *, radius: float, period: float, duration: float, modes=("kinematic", "with_centralised")):
    """A short CoM circle of centauro_balance [m, s] in ``modes``, written to ``root``/results; returns (result, out)."""
    import yaml

    from wbqp.scenarios import run_scenario

    path = root / "circle.yaml"
    path.write_text(yaml.safe_dump({"scenario": "com_circle", "stack": "centauro_balance", "radius": radius,
                                    "period": period, "duration": duration, "modes": list(modes)}))
    return run_scenario(path, out=root / "results"), root / "results"
