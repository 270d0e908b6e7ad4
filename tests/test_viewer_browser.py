"""The viewer's page in a real browser: Debian's chromium, headless, software WebGL (SwiftShader), no network.

The screenshot is taken through chromium's DevTools protocol (its websocket, with the websockets package viser
depends on) a few seconds of real time after the page has loaded: chromium's --screenshot with a virtual time
budget hung now and then while the page's websocket streamed.

.ci/run installs chromium when it is missing and sets WBQP_REQUIRE_BROWSER=1, so in CI a missing
browser fails these tests; elsewhere they skip, saying so.

With WBQP_DOCS_FIGURES=DIR the screenshots are also copied to DIR: docs/viewer.md shows the
ones of such a run (WBQP_DOCS_FIGURES=docs/figures python -m pytest tests/test_viewer_browser.py).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import wbqp
from tests.viewer_helpers import drag, tick, wait_for
from wbqp.viewer.live import LiveLoop
from wbqp.viewer.viewer import Viewer, free_port

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
if CHROMIUM is None:
    if os.environ.get("WBQP_REQUIRE_BROWSER") == "1":
        raise RuntimeError("WBQP_REQUIRE_BROWSER=1 but no chromium on PATH (.ci/run installs Debian's chromium)")
    pytest.skip("no chromium on PATH: apt-get install chromium (CI installs it and requires these tests)",
                allow_module_level=True)

SIZE = (1200, 800)  # pixels
DRAWN = 10.0  # the least standard deviation of a drawn page's centre [grey levels]; an empty one is white


def screenshot(url: str, path: Path, settle: float = 6.0, robot: bool = True) -> np.ndarray:
    """Load ``url`` in headless chromium and return a screenshot (h, w, 3) uint8 (also written to ``path``), taken
    through the DevTools protocol in real time: ``settle`` s after the page has loaded; for a page with a robot
    (``robot``), once its centre is drawn (software WebGL on a busy machine can take longer), at most 120 s."""
    import base64
    import json
    import time
    import urllib.request

    import imageio.v3 as iio
    from websockets.sync.client import connect

    port, profile = free_port(), path.with_suffix(".profile")
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--hide-scrollbars", "--no-first-run", "--disable-extensions",
           "--disable-background-networking", "--disable-sync", "--disable-default-apps",
           "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",  # no network beyond the page's own server
           f"--user-data-dir={profile}", f"--window-size={SIZE[0]},{SIZE[1]}", f"--remote-debugging-port={port}", url]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        def page():
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:
                    return next((t for t in json.load(r) if t.get("type") == "page" and t["url"].startswith(url)), None)
            except OSError:
                return None

        target = wait_for(page, timeout=60.0, what="chromium's DevTools endpoint")
        with connect(target["webSocketDebuggerUrl"], max_size=None, open_timeout=30) as ws:
            def call(i: int, method: str, **params) -> dict:
                ws.send(json.dumps({"id": i, "method": method, "params": params}))
                while True:
                    reply = json.loads(ws.recv(timeout=120))
                    if reply.get("id") == i:
                        assert "error" not in reply, reply
                        return reply["result"]

            call(0, "Emulation.setDeviceMetricsOverride", width=SIZE[0], height=SIZE[1], deviceScaleFactor=1,
                 mobile=False)  # the viewport itself, whatever the window's frame takes
            wait_for(lambda: call(1, "Runtime.evaluate", expression="document.readyState")["result"]["value"]
                     == "complete", timeout=60.0, what="the page to load")
            time.sleep(settle)  # the client connects, receives the scene and draws it (software WebGL)
            end, i = time.monotonic() + 120.0, 2
            while True:
                data = base64.b64decode(call(i, "Page.captureScreenshot", format="png")["data"])
                if not robot or centre(iio.imread(data)[..., :3]).std() > DRAWN or time.monotonic() > end:
                    break  # the checks below say whether it was drawn
                i += 1
                time.sleep(2.0)
        path.write_bytes(data)
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)
    image = iio.imread(path)[..., :3]
    assert image.shape == (SIZE[1], SIZE[0], 3)
    keep = os.environ.get("WBQP_DOCS_FIGURES")
    if keep:
        shutil.copy(path, Path(keep) / path.name)
    return image


def centre(image: np.ndarray) -> np.ndarray:
    """The middle 40 % × 50 % of an image (where the robot is; the panel is at the right edge)."""
    h, w = image.shape[:2]
    return image[int(0.25 * h): int(0.75 * h), int(0.3 * w): int(0.7 * w)].astype(float)


@pytest.fixture(scope="module")
def empty(tmp_path_factory) -> np.ndarray:
    """The page of a viser server with nothing in it: the empty scene."""
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        return centre(screenshot(f"http://127.0.0.1:{server.get_port()}", tmp_path_factory.mktemp("shots") / "empty.png",
                                 robot=False))
    finally:
        server.stop()


def _check_drawn(image: np.ndarray, empty: np.ndarray) -> None:
    c = centre(image)
    assert c.std() > DRAWN, f"the centre of the page is blank (std {c.std():.1f})"
    differs = np.abs(c - empty).max(axis=2) > 30.0
    assert differs.mean() > 0.02, f"only {differs.mean():.2%} of the centre differs from the empty scene"


def test_live_page_of_centauro_balance(empty, tmp_path):
    stack = wbqp.load_stack(Path(__file__).resolve().parents[1] / "tasks" / "centauro_balance.yaml")
    ctrl = wbqp.IKController(stack.robot, stack)
    with Viewer(stack.robot) as viewer:
        viewer.attach(ctrl)
        loop = LiveLoop(ctrl, viewer=viewer)
        loop.start()
        try:
            wait_for(lambda: viewer.panel.gizmos.get("pelvis") and "| com |" in viewer.panel.status.content,
                     what="the pelvis gizmo and the status table")
            image = screenshot(viewer.url, tmp_path / "viewer_live_centauro_balance.png")
        finally:
            stats = loop.stop()
    _check_drawn(image, empty)
    assert stats.ticks > 100


def test_page_after_a_hand_is_dragged_out_of_reach(empty, tmp_path):
    stack = wbqp.load_stack("centauro_reach")
    robot = stack.robot
    ctrl = wbqp.IKController(robot, stack)
    with Viewer(robot) as viewer:
        panel = viewer.attach(ctrl)
        q = tick(ctrl, viewer, robot.home(), 10)
        gizmo = wait_for(lambda: panel.gizmos.get("left_hand"), what="the left hand's gizmo")
        drag(viewer, gizmo, np.array(gizmo.position) + [0.8, 0.4, 0.3])
        wait_for(lambda: len(panel._pending) == 3, what="the drag")
        tick(ctrl, viewer, q, 2000)
        wait_for(lambda: "left_hand" in panel.status.content and "position 0 m" not in panel.status.content,
                 what="the table after the drag")
        image = screenshot(viewer.url, tmp_path / "viewer_reach_out_of_reach.png")
    _check_drawn(image, empty)


def test_page_of_a_urdf_robot_with_meshes(empty, tmp_path):
    stack = wbqp.load_stack("talos_balance")
    ctrl = wbqp.IKController(stack.robot, stack)
    with Viewer(stack.robot) as viewer:
        viewer.attach(ctrl)
        tick(ctrl, viewer, stack.robot.home(), 50)
        wait_for(lambda: "| com |" in viewer.panel.status.content, what="the status table")
        image = screenshot(viewer.url, tmp_path / "viewer_live_talos_balance.png")
    _check_drawn(image, empty)
