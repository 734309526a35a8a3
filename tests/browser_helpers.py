"""Shared helpers for the browser tests (tests/test_lab.py, tests/test_book.py): Debian's Chromium driven by
Playwright (never a downloaded browser), ipywidgets sliders dragged with the mouse, meshcat canvases measured.

On failure the tests write screenshots to ``build/lab_screenshots/`` (ignored by git); with
``PPTUTOR_LAB_SHOTS=1`` they also keep a picture of each widget and 3D view they looked at.
"""
from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import shutil
import time
from pathlib import Path

import pytest

from pptutor.paths import ROOT

SHOTS = ROOT / "build" / "lab_screenshots"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--no-first-run", "--disable-default-apps", "--disable-features=MediaRouter,OptimizationHints"]


def chromium() -> str | None:
    for path in (CHROMIUM, shutil.which("chromium") or "", shutil.which("chromium-browser") or ""):
        if path and Path(path).exists():
            return path
    return None


def need_browser() -> str:
    exe = chromium()
    missing = []
    if exe is None:
        missing.append("chromium (apt-get install chromium; .ci/run does)")
    try:
        import playwright.sync_api  # noqa: F401, PLC0415
    except ImportError:
        missing.append("the playwright package (pinned in environment.txt)")
    if missing:
        if os.environ.get("PPTUTOR_REQUIRE_CHROMIUM"):
            pytest.fail("needed here (PPTUTOR_REQUIRE_CHROMIUM is set) but missing: " + ", ".join(missing))
        pytest.skip("missing: " + ", ".join(missing))
    return exe


def drag_slider(page, widget, fraction: float) -> None:
    """Drag the handle of an ipywidgets slider (a locator of its ``.widget-slider``) to ``fraction`` of its track."""
    track = widget.locator(".noUi-base")
    track.scroll_into_view_if_needed()
    handle = widget.locator(".noUi-handle")
    hb, tb = handle.bounding_box(), track.bounding_box()
    y = hb["y"] + hb["height"] / 2
    page.mouse.move(hb["x"] + hb["width"] / 2, y)
    page.mouse.down()
    page.mouse.move(tb["x"] + fraction * tb["width"], y, steps=10)
    page.mouse.up()


def picture(element, selector: str = ".jp-OutputArea img") -> str:
    """Which picture ``element`` shows now: a short hash of the sources of its visible, loaded <img>s."""
    deadline = time.monotonic() + 30
    while True:
        srcs = element.evaluate("""(el, sel) => Array.from(el.querySelectorAll(sel))
            .filter(i => i.offsetParent !== null && i.complete && i.naturalWidth > 0).map(i => i.src)""", selector)
        if srcs or time.monotonic() > deadline:
            break
        time.sleep(0.25)
    assert srcs, "no picture is shown there"
    return hashlib.sha1("\n".join(srcs).encode()).hexdigest()[:12]


def _canvas_pixels(frame):
    from PIL import Image  # noqa: PLC0415 - matplotlib's dependency

    frame.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    img = Image.open(io.BytesIO(frame.locator("canvas").first.screenshot())).convert("RGB")
    small = img.resize((max(1, img.width // 4), max(1, img.height // 4)))
    return [small.getpixel((x, y)) for y in range(small.height) for x in range(small.width)]


def canvas_drawing(iframe) -> dict:
    """What a meshcat iframe draws: visible objects in its three.js scene, and the share of the canvas
    (on screen, 1/4 resolution) that changes by more than 24/255 when the scene's objects are hidden."""
    iframe.scroll_into_view_if_needed()
    frame = iframe.element_handle().content_frame()
    frame.wait_for_selector("canvas", timeout=60_000)
    frame.wait_for_function("() => typeof viewer !== 'undefined' && viewer.scene_tree !== undefined", timeout=60_000)
    scene = frame.evaluate("""() => { const n = {meshes: 0, points: 0, lines: 0};
        viewer.scene_tree.find(["meshcat"]).object.traverse(o => { if (!o.visible) return;
            if (o.isPoints) n.points += 1; else if (o.isLineSegments || o.isLine) n.lines += 1;
            else if (o.isMesh) n.meshes += 1; });
        const gl = viewer.renderer.getContext(); n.webgl = gl ? gl.getParameter(gl.VERSION) : null;
        const c = viewer.renderer.domElement; n.canvas = [c.width, c.height]; return n; }""")
    shown = _canvas_pixels(frame)
    frame.evaluate("() => { viewer.scene_tree.find(['meshcat']).object.visible = false; viewer.set_dirty(); }")
    empty = _canvas_pixels(frame)
    frame.evaluate("() => { viewer.scene_tree.find(['meshcat']).object.visible = true; viewer.set_dirty(); }")
    changed = sum(max(abs(a - b) for a, b in zip(p, q)) > 24 for p, q in zip(shown, empty))
    scene["drawn_fraction"] = round(changed / max(len(shown), 1), 3)
    scene["colours"] = len(set(shown))
    return scene


def keep(locator, name: str) -> None:
    """With PPTUTOR_LAB_SHOTS=1, save a screenshot of ``locator`` as build/lab_screenshots/seen_<name>.png."""
    if os.environ.get("PPTUTOR_LAB_SHOTS"):
        SHOTS.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(Exception):
            locator.screenshot(path=str(SHOTS / f"seen_{name}.png"))


def animation_moves(iframe) -> dict:
    """Scrub a meshcat animation: share of the canvas that differs between its first frame and its middle."""
    frame = iframe.element_handle().content_frame()
    duration = frame.evaluate("() => viewer.animator.duration")
    frame.evaluate("() => { viewer.animator.pause(); viewer.animator.seek(0); }")
    first = _canvas_pixels(frame)
    frame.evaluate("d => viewer.animator.seek(d / 2)", duration)
    middle = _canvas_pixels(frame)
    changed = sum(max(abs(a - b) for a, b in zip(p, q)) > 24 for p, q in zip(first, middle))
    return {"duration_s": round(float(duration), 2), "moved_fraction": round(changed / max(len(first), 1), 3)}


class Recorder:
    """Notes of what each widget and view was seen to do: printed (``pytest -s``) and kept in a JSON file."""

    def __init__(self, filename: str) -> None:
        self.path, self.seen = SHOTS / filename, {}

    def __call__(self, key: str, value) -> None:
        self.seen[key] = value
        print(f"\n[seen in the browser] {key}: {value}")
        SHOTS.mkdir(parents=True, exist_ok=True)
        merged = {}
        with contextlib.suppress(OSError, ValueError):     # another xdist worker may have written its own notes
            merged = json.loads(self.path.read_text())
        merged.update(self.seen)
        self.path.write_text(json.dumps(merged, indent=2) + "\n")


@contextlib.contextmanager
def screenshot_on_failure(page, name: str, log=None):
    """Save a full-page screenshot (and ``log()``'s text, if given) to build/lab_screenshots/ when the block fails."""
    try:
        yield
    except BaseException:
        SHOTS.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(Exception):
            page.screenshot(path=str(SHOTS / f"{name}.png"), full_page=True)
        if log is not None:
            with contextlib.suppress(Exception):
                (SHOTS / f"{name}.log").write_text(log())
        raise


@contextlib.contextmanager
def chromium_context(profile: Path, requests: list[str] | None = None):
    """A headless Chromium (persistent profile in ``profile``) with software WebGL; URLs asked for go to ``requests``."""
    from playwright.sync_api import sync_playwright  # noqa: PLC0415

    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(str(profile), executable_path=chromium(), headless=True,
                                                   args=CHROMIUM_ARGS, viewport={"width": 1400, "height": 1000})
        if requests is not None:
            ctx.on("request", lambda r: requests.append(r.url))
            ctx.on("page", lambda pg: pg.on("websocket", lambda ws: requests.append(ws.url)))
            for pg in ctx.pages:
                pg.on("websocket", lambda ws: requests.append(ws.url))
        try:
            yield ctx
        finally:
            ctx.close()
