"""The browser viewer (viser) and the videos (MuJoCo's renderer): ``pip install "wbqp[view]"``.

* :class:`Viewer` — a robot in the browser: ``display(q)``, ``show_target``, ``show_polygon``,
  ``show_points``, ``show_com``; ``attach(controller)`` adds the targets' gizmos, the status
  table and per-term controls (:mod:`wbqp.viewer.panel`);
* :class:`LiveLoop` and :func:`serve` — ``wbqp view STACK`` (:mod:`wbqp.viewer.live`);
* :class:`Replay` — ``wbqp view RESULTS_DIR``, a recorded run (:mod:`wbqp.viewer.replay`);
* :func:`write_video` — ``wbqp run FILE --video run.mp4`` (:mod:`wbqp.viewer.video`).

See docs/viewer.md.
"""

from __future__ import annotations

from ..errors import MissingDependency


def require(*modules: str) -> None:
    """Raise :class:`wbqp.errors.MissingDependency`, naming the extra, if any of ``modules`` is not installed."""
    import importlib.util

    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        raise MissingDependency(f"the viewer needs {' and '.join(map(repr, missing))}, not installed: "
                                "pip install \"wbqp[view]\"")


def __getattr__(name: str):
    if name in ("Viewer", "free_port"):
        require("viser")
        from . import viewer

        return getattr(viewer, name)
    if name in ("LiveLoop", "LoopStats", "serve"):
        require("viser")
        from . import live

        return getattr(live, name)
    if name == "Replay":
        require("viser")
        from .replay import Replay

        return Replay
    if name == "write_video":
        require("imageio_ffmpeg", "imageio")
        from .video import write_video

        return write_video
    raise AttributeError(f"module 'wbqp.viewer' has no attribute {name!r}")


__all__ = ["LiveLoop", "LoopStats", "Replay", "Viewer", "free_port", "serve", "write_video"]
