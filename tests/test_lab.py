"""JupyterLab as a student meets it: a live kernel, widgets and 3D views, in Debian's Chromium, offline.

One JupyterLab server is started the way ``make lab`` starts it
(:func:`pptutor.book.lab.lab_command`, the course's settings installed, the
notebooks trusted) on a free localhost port, over a temporary copy of
``chapters/`` and ``exercises/`` (Lab saves notebooks; the repository's stay
untouched). Playwright drives ``/usr/bin/chromium`` headless with software
WebGL (SwiftShader); no browser is downloaded. The tests

* run every cell of chapter 01 from the Run menu and find no error output;
* run just the cells a widget or view needs (:func:`needed_cells`, a static
  guess from names defined and used; all cells above it if the guess falls
  short) and move a slider of each live widget (ch02 epsilon, ch03 attention
  level, ch04 grasp explorer) to see what it shows change;
* see the meshcat canvases of ch05 (stored and re-run) and ch06 (stored; its
  animation scrubbed) draw, measured as the share of canvas pixels that change
  when the scene's objects are hidden, and a live meshcat server view drawn
  from a kernel and stopped again;
* open an exercise, run its grade cell (score 0), paste the solutions into
  the marked cells, run all and see full marks in the score table;
* check that the course's settings are in force (no news pop-up, no update
  check, read-only extension manager) and that the browser asked nothing of
  any host but the Lab server;
* start ``make lab`` in a fresh network namespace (no network at all) as root
  and as uid 1000 (a user namespace).

On failure a screenshot and the server log go to ``build/lab_screenshots/``
(ignored by git). What each widget and view was seen to do is printed
(``pytest -s``) and written to ``build/lab_screenshots/seen_lab.json``.
"""
from __future__ import annotations

import ast
import builtins
import contextlib
import hashlib
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest

from browser_helpers import (Recorder, animation_moves, canvas_drawing, chromium_context, drag_slider, keep,
                             need_browser, picture, screenshot_on_failure)
from pptutor.book.lab import install_settings, is_root, lab_command, trust_notebooks
from pptutor.paths import ROOT

record = Recorder("seen_lab.json")

def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str, token: str, timeout: float = 5.0):
    req = urllib.request.Request(url, headers={"Authorization": f"token {token}"})
    with urllib.request.urlopen(req, timeout=timeout) as r:  # noqa: S310 - localhost only
        return r.status, r.read()


def _isolated_env(home: Path) -> dict[str, str]:
    """Environment for a Lab server that reads nothing of the user's own Jupyter setup."""
    env = dict(os.environ)
    for key, sub in [("JUPYTER_DATA_DIR", "data"), ("JUPYTER_CONFIG_DIR", "config"),
                     ("JUPYTER_RUNTIME_DIR", "runtime"), ("JUPYTERLAB_SETTINGS_DIR", "user-settings"),
                     ("JUPYTERLAB_WORKSPACES_DIR", "workspaces"), ("IPYTHONDIR", "ipython")]:
        env[key] = str(home / sub)
        (home / sub).mkdir(parents=True, exist_ok=True)
    env.pop("JUPYTER_CONFIG_PATH", None)
    env.pop("MPLBACKEND", None)
    env["PPTUTOR_ROOT"] = str(ROOT)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


class LabServer:
    """A JupyterLab server started as ``make lab`` starts it, over a scratch copy of the course."""

    def __init__(self, work: Path) -> None:
        self.work = work
        self.root = work / "course"
        for folder in ("chapters", "exercises"):
            shutil.copytree(ROOT / folder, self.root / folder)
        (self.root / "assets").symlink_to(ROOT / "assets")       # chapters read ../assets/results
        install_settings()
        self.env = _isolated_env(work / "jupyter")
        trust_notebooks(self.root, ("chapters", "exercises"), data_dir=self.env["JUPYTER_DATA_DIR"])
        self.port, self.token = _free_port(), os.urandom(16).hex()
        self.base = f"http://127.0.0.1:{self.port}"
        self.log_path = work / "lab.log"
        self.cmd = lab_command(self.root, port=self.port, token=self.token, open_browser=False)
        self._log = open(self.log_path, "w")
        self.proc = subprocess.Popen(self.cmd, env=self.env, cwd=self.root, stdout=self._log,
                                     stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + 120
        while True:
            try:
                if _get(f"{self.base}/api/status", self.token)[0] == 200:
                    break
            except OSError:
                pass
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"JupyterLab did not start:\n{self.log_tail()}")
            time.sleep(0.3)

    def url(self, path: str) -> str:
        return f"{self.base}/{path.lstrip('/')}?token={self.token}"

    def api(self, path: str):
        return json.loads(_get(f"{self.base}/{path.lstrip('/')}", self.token)[1] or b"null")

    def log_tail(self, n: int = 4000) -> str:
        self._log.flush()
        return self.log_path.read_text(errors="replace")[-n:]

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)       # Jupyter shuts its kernels down on SIGTERM
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                pass
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.proc.pid, signal.SIGKILL)    # anything the kernels left (meshcat servers)
        self.proc.wait(timeout=30)
        self._log.close()


def _names(src: str) -> tuple[set[str], set[str], set[str]]:
    """(defined, used, mutated-by-call-or-store) top-level names of one cell's code."""
    defined, used, mutated = set(), set(), set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.Name):
            (defined if isinstance(node.ctx, (ast.Store, ast.Del)) else used).add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            defined.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            defined |= {(a.asname or a.name).split(".")[0] for a in node.names}
        target = None
        if isinstance(node, (ast.Subscript, ast.Attribute)) and isinstance(node.ctx, ast.Store):
            target = node.value                         # x[k] = v, x.a = v
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            target = node.func.value                    # x.update(...), x.append(...)
        while isinstance(target, (ast.Subscript, ast.Attribute)):
            target = target.value
        if isinstance(target, ast.Name):
            mutated.add(target.id)
    return defined, used, mutated


def needed_cells(cells, target: int) -> list[int]:
    """Indices of the code cells up to ``target`` that define (or change) what cell ``target`` uses, transitively.

    A static guess (assignments, imports, defs, ``x.method(...)`` and ``x[k] = v`` as changes to ``x``;
    imported modules are not "changed" by calls): good enough to run a widget's cell without its whole
    chapter; when the guess misses something, the cell errors and the caller falls back to all cells above.
    """
    code = [i for i, c in enumerate(cells) if c.cell_type == "code" and i <= target]
    info = {i: _names(cells[i].source) for i in code}
    modules = {n for i in code for node in ast.walk(ast.parse(cells[i].source))
               if isinstance(node, (ast.Import, ast.ImportFrom)) for n in
               ((a.asname or a.name).split(".")[0] for a in node.names)}
    skip = set(dir(builtins))
    need, chosen = info[target][1] - info[target][0] - skip, {target}
    for i in reversed(code[:-1]):
        defined, used, mutated = info[i]
        if need & (defined | (mutated - modules)):
            chosen.add(i)
            need |= used - defined - skip
    return sorted(chosen)


PANEL = ".jp-NotebookPanel:not(.lm-mod-hidden)"     # the notebook in the current tab


class Notebook:
    """A notebook open in a Lab tab, driven as a student would: menus, clicks, drags."""

    def __init__(self, page, lab: LabServer, rel: str) -> None:
        self.page, self.lab, self.rel, self.ran_all = page, lab, rel, False
        if page.locator(".jp-LabShell").count() and not page.locator(".jp-NotebookPanel").count():
            self.menu("File", "Open from Path…")            # Lab is open, nothing else in it: no reload
            page.locator(".jp-Dialog input").fill(rel)
            page.locator(".jp-Dialog .jp-mod-accept").click()
        else:
            workspace = "t" + hashlib.sha1(f"{rel}{time.time()}".encode()).hexdigest()[:8]   # a fresh layout
            page.goto(lab.url(f"lab/workspaces/{workspace}/tree/{rel}"))
        page.wait_for_selector(f"{PANEL} .jp-Notebook .jp-Cell", timeout=120_000)
        n_file = len(self.saved().cells)
        with contextlib.suppress(Exception):          # Lab attaches the cells of a long notebook in batches
            page.wait_for_function(f"() => document.querySelectorAll('{PANEL} .jp-Notebook .jp-Cell').length >= {n_file}",
                                   timeout=120_000)
        n_dom = page.locator(f"{PANEL} .jp-Notebook .jp-Cell").count()
        assert n_dom == n_file, f"{rel}: {n_dom} cells on screen, {n_file} in the file"
        self.wait_kernel_idle()

    # -- reading -------------------------------------------------------------------
    def saved(self):
        return nbformat.read(self.lab.root / self.rel, as_version=4)

    def cell(self, index: int):
        return self.page.locator(f"{PANEL} .jp-Notebook .jp-Cell").nth(index)

    def index_of(self, snippet: str) -> int:
        hits = [i for i, c in enumerate(self.saved().cells) if c.cell_type == "code" and snippet in c.source]
        assert hits, f"{self.rel}: no code cell contains {snippet!r}"
        return hits[0]

    def prompts(self) -> list[str]:
        return self.page.evaluate("""() => Array.from(document.querySelectorAll(
            '.jp-NotebookPanel:not(.lm-mod-hidden) .jp-CodeCell .jp-InputPrompt')).map(e => e.textContent.trim())""")

    def kernel_status(self) -> str:
        return " ".join(self.page.locator(".jp-StatusBar-TextItem").all_text_contents())

    def wait_kernel_idle(self, timeout: float = 120) -> None:
        self.page.wait_for_function("""() => Array.from(document.querySelectorAll('.jp-StatusBar-TextItem'))
            .some(e => /\\| Idle/.test(e.textContent))""", timeout=timeout * 1000)

    # -- acting --------------------------------------------------------------------
    def menu(self, top: str, item: str) -> None:
        self.page.locator(f".lm-MenuBar-itemLabel:text-is('{top}')").click()
        self.page.locator(f".lm-Menu-itemLabel:text-is('{item}')").click()

    def select(self, index: int) -> None:
        cell = self.cell(index)
        cell.scroll_into_view_if_needed()
        cell.locator(".jp-InputPrompt").click()

    def _wait_ran(self, code_index: int, timeout: float) -> None:
        """Wait until code cell number ``code_index`` (0-based among code cells) has run, or a run stopped."""
        deadline, quiet_since = time.monotonic() + timeout, None
        while time.monotonic() < deadline:
            p = self.prompts()
            busy = any("*" in x for x in p) or "| Idle" not in self.kernel_status()
            done = len(p) > code_index and p[code_index].strip("[]: ").isdigit()
            if not busy and done:
                return
            if not busy:                       # idle with the target not run: an error stopped the run
                quiet_since = quiet_since or time.monotonic()
                if time.monotonic() - quiet_since > 5:
                    return
            else:
                quiet_since = None
            time.sleep(0.25)
        raise AssertionError(f"{self.rel}: cells still running after {timeout:.0f} s: {self.prompts()}")

    def clear_outputs(self) -> None:
        self.menu("Edit", "Clear Outputs of All Cells")
        self.page.wait_for_function("""() => !Array.from(document.querySelectorAll(
            '.jp-NotebookPanel:not(.lm-mod-hidden) .jp-CodeCell .jp-InputPrompt')).some(e => /\\d/.test(e.textContent))""")

    def run_all(self, timeout: float = 300) -> float:
        """Edit > Clear Outputs, Run > Run All Cells; return the seconds until the last cell had run."""
        self.clear_outputs()
        n_code = sum(c.cell_type == "code" for c in self.saved().cells)
        t0 = time.monotonic()
        self.menu("Run", "Run All Cells")
        self._wait_ran(n_code - 1, timeout)
        self.ran_all = True
        return time.monotonic() - t0

    def run_through(self, index: int, timeout: float = 300) -> float:
        """Run only what cell ``index`` needs: Run > Run All Above Selected Cell, then the cell itself."""
        self.clear_outputs()
        cells = self.saved().cells
        code_index = sum(c.cell_type == "code" for c in cells[:index])
        t0 = time.monotonic()
        self.select(index)
        if code_index:
            self.menu("Run", "Run All Above Selected Cell")
            self._wait_ran(code_index - 1, timeout)
        self.select(index)
        self.menu("Run", "Run Selected Cell and Do not Advance")
        self._wait_ran(code_index, timeout)
        return time.monotonic() - t0

    def run_cells(self, indices: list[int], timeout: float = 300) -> float:
        """Run just these cells, in order: click each, Run > Run Selected Cell and Do not Advance."""
        self.clear_outputs()
        cells = self.saved().cells
        t0 = time.monotonic()
        for i in indices:
            self.select(i)
            self.menu("Run", "Run Selected Cell and Do not Advance")
            self._wait_ran(sum(c.cell_type == "code" for c in cells[:i]), timeout)
        return time.monotonic() - t0

    def run_needed(self, index: int) -> str:
        """Run only the cells cell ``index`` needs (:func:`needed_cells`); if that errors, all cells above it."""
        cells = self.saved().cells
        chosen = needed_cells(cells, index)
        seconds = self.run_cells(chosen)
        try:
            self.save_and_check()
            return f"ran cells {chosen} of {len(cells)} (the ones it needs) in {seconds:.1f} s"
        except AssertionError as exc:
            first = str(exc).splitlines()[1] if len(str(exc).splitlines()) > 1 else str(exc)
        seconds = self.run_through(index)
        self.save_and_check()
        return (f"cells {chosen} were not enough ({first.strip()}); ran all {index + 1} cells up to it "
                f"in {seconds:.1f} s")

    def save_and_check(self, allowed: tuple[str, ...] = ()) -> nbformat.NotebookNode:
        """File > Save; assert no code cell holds an error (but those named in ``allowed``) and Lab rendered all."""
        self.menu("File", "Save Notebook")
        self.page.wait_for_function("() => !document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden).jp-mod-dirty')"
                                    " && !document.querySelector('.lm-TabBar-tab.jp-mod-current.jp-mod-dirty')",
                                    timeout=60_000)
        nb = self.saved()
        errors = [f"cell {i}: {o.ename}: {o.evalue}" for i, c in enumerate(nb.cells) if c.cell_type == "code"
                  for o in c.outputs if o.output_type == "error" and o.ename not in allowed]
        assert not errors, f"{self.rel}: error output in Lab:\n" + "\n".join(errors)
        if self.ran_all:
            unrun = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and c.execution_count is None]
            assert not unrun, f"{self.rel}: Run All Cells left cells {unrun} unexecuted"
        shown = self.page.locator(".jp-NotebookPanel:not(.lm-mod-hidden) .jp-OutputArea").all_inner_texts()
        broken = [t[:200] for t in shown if "Error displaying widget" in t or "Error rendering output" in t]
        assert not broken, f"{self.rel}: outputs Lab could not render: {broken}"
        return nb

    def settle(self, index: int, quiet: float = 1.5, timeout: float = 60) -> None:
        """Wait until the kernel is idle and what cell ``index`` shows has not changed for ``quiet`` seconds
        (a dragged slider sends a burst of values; the kernel answers each in turn)."""
        cell, last, since = self.cell(index), None, time.monotonic()
        deadline = since + timeout
        while time.monotonic() < deadline:
            now = cell.evaluate("""el => [el.querySelector('.jp-OutputArea') ? el.querySelector('.jp-OutputArea').innerText : '',
                ...Array.from(el.querySelectorAll('.jp-OutputArea img')).map(i => i.src)].join('|')""")
            if now != last or "| Idle" not in self.kernel_status():
                last, since = now, time.monotonic()
            elif time.monotonic() - since >= quiet:
                return
            time.sleep(0.25)
        raise AssertionError(f"{self.rel}: cell {index} kept changing for {timeout:.0f} s")

    def type_into(self, index: int, text: str) -> None:
        """Replace the code in cell ``index`` by ``text``, as a paste into its editor would."""
        editor = self.cell(index).locator(".cm-content")
        editor.scroll_into_view_if_needed()
        editor.click()
        self.page.keyboard.press("Control+a")
        self.page.keyboard.insert_text(text)
        self.page.keyboard.press("Escape")

    def close(self) -> None:
        """File > Close and Shut Down Notebook (its kernel stops)."""
        self.menu("File", "Close and Shut Down Notebook…")
        with contextlib.suppress(Exception):
            self.page.locator(".jp-Dialog .jp-mod-accept").click(timeout=5000)
        self.page.wait_for_function("() => !document.querySelector('.jp-NotebookPanel')", timeout=30_000)


# -- settings and network ----------------------------------------------------------------
def step_course_settings_are_in_force_on_the_server(lab, page):
    def effective(plugin: str) -> dict:              # schema defaults as overridden, then the user's own settings
        got = lab.api(f"lab/api/settings/{plugin}")
        return {k: v.get("default") for k, v in got["schema"]["properties"].items()} | got.get("settings", {})

    note = effective("@jupyterlab/apputils-extension:notification")
    assert note["fetchNews"] == "false" and note["checkForUpdates"] is False, note
    ext = effective("@jupyterlab/extensionmanager-extension:plugin")
    assert ext["enabled"] is False, ext
    assert lab.api("lab/api/news") == {"news": []}
    assert lab.api("lab/api/update") in ({"notification": None}, None, {})
    log = lab.log_tail(20000)
    assert "Extension Manager is 'readonly'" in log, log[-2000:]
    assert ("--allow-root" in lab.cmd) == is_root()
    assert any(a == "--ServerApp.ip=127.0.0.1" for a in lab.cmd)


def step_lab_opens_without_news_popup(lab, page):
    with screenshot_on_failure(page, "lab_opens", lab.log_tail):
        page.goto(lab.url("lab/tree/chapters"))
        page.wait_for_selector(".jp-DirListing-item", timeout=120_000)
        time.sleep(4)                          # the news question, when asked, pops up within a second or two
        toasts = page.locator(".Toastify__toast").all_inner_texts()
        assert not [t for t in toasts if "news" in t.lower() or "update" in t.lower()], toasts
        names = page.locator(".jp-DirListing-itemText").all_inner_texts()
        assert any(n.startswith("04_") for n in names), names


# -- a whole chapter, and the live widgets ------------------------------------------------
def step_chapter_01_runs_all_cells_without_errors(lab, page):
    """What a student does first: open chapter 01, Run > Run All Cells, read every output."""
    with screenshot_on_failure(page, "ch01_run_all", lab.log_tail):
        nb = Notebook(page, lab, "chapters/01_the_problem.ipynb")
        seconds = nb.run_all()
        saved = nb.save_and_check()
        n_code = sum(c.cell_type == "code" for c in saved.cells)
        n_out = sum(bool(c.outputs) for c in saved.cells if c.cell_type == "code")
        record("ch01 run all (Run menu)", f"{n_code} code cells ran in {seconds:.1f} s, {n_out} with output, "
               f"no error output, every output rendered")
        nb.close()


def step_chapter_04_grasp_explorer_responds(lab, page):
    with screenshot_on_failure(page, "ch04_grasp_explorer", lab.log_tail):
        nb = Notebook(page, lab, "chapters/04_antipodal_2d.ipynb")
        idx = nb.index_of("grasp_explorer(")
        ran = nb.run_needed(idx)
        cell = nb.cell(idx)
        sliders = cell.locator(".widget-slider")
        assert sliders.count() == 2, "grasp explorer: expected two sliders (friction cone, grasp angle)"
        names = [t.strip() for t in sliders.locator(".widget-label").all_inner_texts()]
        text = cell.locator(".widget-html-content").first
        before_text, before_img = text.inner_text(), picture(cell)
        drag_slider(page, sliders.nth(1), 0.9)             # the grasp angle far from the normals
        nb.settle(idx)
        after_text, after_img = text.inner_text(), picture(cell)
        angle = cell.locator(".widget-readout").nth(1).inner_text()
        assert after_img != before_img, "the grasp picture did not change when the angle moved"
        assert "antipodal: True" in before_text and "antipodal: False" in after_text, (before_text, after_text)
        drag_slider(page, sliders.nth(0), 1.0)             # the friction cone to its widest
        nb.settle(idx)
        assert picture(cell) != after_img, "the grasp picture did not change when the cone moved"
        cone_text = text.inner_text()
        cone = [float(re.search(r"cone half-angle ([\d.]+)", t).group(1)) for t in (after_text, cone_text)]
        assert cone[1] > cone[0], (after_text, cone_text)
        sizes = cell.evaluate("el => Array.from(el.querySelectorAll('.jp-OutputArea img')).map(i => [i.naturalWidth, i.clientWidth])")
        assert sizes and all(shown <= natural + 2 for natural, shown in sizes), f"picture stretched: {sizes}"
        keep(cell.locator(".jp-OutputArea"), "ch04_grasp_explorer")
        record("ch04 grasp explorer", f"{ran}; sliders {names}; '{names[1]}' dragged to {angle}: '{before_text}' -> "
               f"'{after_text}', picture redrawn; '{names[0]}' dragged to its maximum: '{cone_text}', picture "
               f"redrawn; picture shown at its own size {sizes[0][0]} px")
        nb.close()


def step_chapter_02_epsilon_slider_changes_caption_and_picture(lab, page):
    with screenshot_on_failure(page, "ch02_epsilon", lab.log_tail):
        nb = Notebook(page, lab, "chapters/02_mdps_tabular_rl.ipynb")
        idx = nb.index_of("epsilon_widget(")
        ran = nb.run_needed(idx)
        cell = nb.cell(idx)

        def shown() -> str:                     # the caption the Stack shows (the others are display: none)
            return " ".join(cell.evaluate("""el => Array.from(el.querySelectorAll('.widget-html-content'))
                .filter(e => e.offsetParent !== null).map(e => e.innerText.trim())"""))

        before, before_img = shown(), picture(cell)
        drag_slider(page, cell.locator(".widget-slider").first, 1.0)
        nb.settle(idx)
        after = shown()
        after_img = picture(cell)
        readout = cell.locator(".widget-readout").first.inner_text()
        keep(cell.locator(".jp-OutputArea"), "ch02_epsilon")
        assert before.startswith("epsilon = 0.00") and after.startswith("epsilon = 1.00"), (before, after)
        assert after_img != before_img, "the visit picture did not change with epsilon"
        record("ch02 epsilon slider", f"{ran}; slider "
               f"dragged to {readout}: '{before}' -> '{after}', visit-count picture swapped")
        nb.close()


def step_chapter_03_attention_slider_redraws_the_level(lab, page):
    with screenshot_on_failure(page, "ch03_attention", lab.log_tail):
        nb = Notebook(page, lab, "chapters/03_pegs_on_disks_hsa.ipynb")
        idx = nb.index_of("attention_widget(")
        ran = nb.run_needed(idx)
        cell = nb.cell(idx)
        slider = cell.locator(".widget-slider").first
        levels = int(float(slider.locator(".noUi-handle").get_attribute("aria-valuemax") or "nan"))
        before_img, before_level = picture(cell), cell.locator(".widget-readout").first.inner_text()
        drag_slider(page, slider, 1.0)
        nb.settle(idx)                                      # the kernel redraws the figure into the Output widget
        after_level = cell.locator(".widget-readout").first.inner_text()
        after_img = picture(cell)
        keep(cell.locator(".jp-OutputArea"), "ch03_attention")
        assert after_level != before_level and after_img != before_img, (before_level, after_level)
        record("ch03 attention slider", f"{ran}; level "
               f"{before_level} -> {after_level} (of {levels}): the kernel redrew the 3D attention picture")
        nb.close()


# -- 3D views --------------------------------------------------------------------------------
def step_chapter_05_meshcat_views_draw(lab, page):
    with screenshot_on_failure(page, "ch05_meshcat", lab.log_tail):
        nb = Notebook(page, lab, "chapters/05_seeing_in_3d.ipynb")
        idx = nb.index_of("display_static(")
        stored = canvas_drawing(nb.cell(idx).locator("iframe").first)
        assert stored["webgl"] and stored["drawn_fraction"] > 0.02, stored
        ran = nb.run_needed(idx)
        live = canvas_drawing(nb.cell(idx).locator("iframe").first)
        keep(nb.cell(idx).locator("iframe").first, "ch05_meshcat")
        assert live["webgl"] and live["points"] >= 1 and live["meshes"] >= 1, live
        assert live["drawn_fraction"] > 0.02 and live["colours"] > 20, live
        record("ch05 first meshcat view", f"stored output on opening: {stored}; {ran}: {live}")
        nb.close()


def step_chapter_06_episode_animation_draws_and_moves(lab, page):
    """The stored view (as ``display_static`` made it; a rerun makes the same HTML) in the opened chapter."""
    with screenshot_on_failure(page, "ch06_meshcat", lab.log_tail):
        nb = Notebook(page, lab, "chapters/06_ur5_pick_and_place.ipynb")
        idx = nb.index_of("episode_animation(")
        iframe = nb.cell(idx).locator("iframe").first
        drawn = canvas_drawing(iframe)
        assert drawn["webgl"] and drawn["meshes"] >= 2 and drawn["drawn_fraction"] > 0.02, drawn
        moved = animation_moves(iframe)
        assert moved["duration_s"] > 0 and moved["moved_fraction"] > 0.002, moved
        keep(iframe, "ch06_meshcat")
        record("ch06 episode animation", f"stored output on opening the chapter: {drawn}; scrubbed from the first "
               f"frame to the middle: {moved}")
        nb.close()


LIVE_VIEWER_CELLS = [
    "import numpy as np\nfrom pptutor.viz.meshcat_view import cloud_scene\n"
    "rng = np.random.default_rng(0)\npts = rng.normal(size=(2000, 3)) * [0.05, 0.05, 0.02]\n"
    "viewer = cloud_scene(pts, np.clip(pts * 8 + 0.5, 0, 1), point_size=0.01).show(height=360)\nviewer",
    "proc = viewer.server_proc\nviewer.close()\nprint('server stopped:', proc.poll() is not None)",
]


def step_live_meshcat_viewer_draws_from_the_kernel(lab, page):
    path = lab.root / "chapters" / "zz_live_meshcat.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in LIVE_VIEWER_CELLS],
                                            metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                                     "language": "python"}}), path)
    with screenshot_on_failure(page, "live_meshcat", lab.log_tail):
        nb = Notebook(page, lab, "chapters/zz_live_meshcat.ipynb")
        nb.run_through(0)
        iframe = nb.cell(0).locator("iframe").first
        src = iframe.get_attribute("src") or ""
        assert src.startswith(("http://127.0.0.1:", "http://localhost:")), src
        drawn = canvas_drawing(iframe)
        keep(iframe, "live_meshcat")
        assert drawn["points"] >= 1 and drawn["drawn_fraction"] > 0.005, drawn
        nb.select(1)
        nb.menu("Run", "Run Selected Cell and Do not Advance")
        nb.cell(1).locator(".jp-OutputArea-output").filter(has_text="server stopped").wait_for(timeout=30_000)
        stopped = nb.cell(1).locator(".jp-OutputArea-output").inner_text()
        assert "server stopped: True" in stopped, stopped
        record("live meshcat viewer (MeshcatScene.show)", f"iframe {src.split('?')[0]} drew {drawn}; close(): {stopped}")
        nb.close()


# -- exercises ----------------------------------------------------------------------------
def step_exercise_scores_zero_blank_and_full_marks_once_filled_in(lab, page):
    rel = "exercises/01_the_problem.ipynb"
    solution = nbformat.read(ROOT / "solutions" / Path(rel).name, as_version=4)
    with screenshot_on_failure(page, "exercise_grade", lab.log_tail):
        nb = Notebook(page, lab, rel)
        blank = nb.saved()
        idx = nb.index_of("grade_here(")
        nb.run_through(idx)                      # the demo cells stop at NotImplementedError; the grade cell runs
        first = nb.save_and_check(allowed=("NotImplementedError",))
        table0 = "".join(o.get("text", "") for o in first.cells[idx].outputs)
        assert re.search(r"score: 0/\d+", table0), table0
        todo = [i for i, (a, b) in enumerate(zip(blank.cells, solution.cells))
                if a.cell_type == "code" and a.source != b.source]
        assert todo and len(blank.cells) == len(solution.cells), "exercise and solution cells do not line up"
        for i in todo:                           # the student fills in the marked functions
            nb.type_into(i, solution.cells[i].source)
        seconds = nb.run_all()
        filled = nb.save_and_check()
        assert all(filled.cells[i].source == solution.cells[i].source for i in todo), "typed code differs"
        table = "".join(o.get("text", "") for o in filled.cells[idx].outputs)
        got = re.search(r"score: (\d+)/(\d+)", table)
        assert got and got.group(1) == got.group(2) and int(got.group(2)) > 0, table
        record("exercise 01 grade cell", f"blank: {table0.strip().splitlines()[-1]}; after filling in {len(todo)} "
               f"functions and Run All ({seconds:.1f} s):\n{table.strip()}")
        nb.close()


def check_browser_asked_nothing_of_any_other_host(lab, requests: list[str]) -> None:
    assert requests, "no requests were recorded"
    local = (lab.base, lab.base.replace("http", "ws", 1), "http://127.0.0.1:", "ws://127.0.0.1:", "data:", "blob:",
             "about:", "chrome-extension:")
    off = sorted({u.split("?")[0] for u in requests if not u.startswith(local)})
    assert not off, off
    record("network", f"{len(requests)} browser requests, all to 127.0.0.1 (or data:/blob:)")


STEPS = [step_course_settings_are_in_force_on_the_server, step_lab_opens_without_news_popup,
         step_chapter_01_runs_all_cells_without_errors, step_chapter_04_grasp_explorer_responds,
         step_chapter_02_epsilon_slider_changes_caption_and_picture, step_chapter_03_attention_slider_redraws_the_level,
         step_chapter_05_meshcat_views_draw, step_chapter_06_episode_animation_draws_and_moves,
         step_live_meshcat_viewer_draws_from_the_kernel, step_exercise_scores_zero_blank_and_full_marks_once_filled_in]


def test_a_student_session_in_jupyterlab():
    """One Lab server and one browser for all the steps above, in order; every step runs, and the failures
    of all of them are reported together (each has left a screenshot and the server log in build/lab_screenshots/).

    One test rather than one per step: pytest-xdist 3.8's ``xdist_group`` has no effect under pytest 9
    (it renames ``item._nodeid``, which pytest 9 no longer reads), so module fixtures would start a Lab
    server on each worker.
    """
    need_browser()
    work = Path(tempfile.mkdtemp(prefix="pptutor-lab-"))
    requests: list[str] = []
    failures, timings = [], {}
    lab = LabServer(work)
    try:
        with chromium_context(work / "chromium-profile", requests) as ctx:
            page = ctx.pages[0] if ctx.pages else ctx.new_page()
            page.set_default_timeout(60_000)
            page.on("dialog", lambda d: d.accept())       # e.g. "leave the page?" after a failed step
            for step in STEPS:
                t0 = time.monotonic()
                try:
                    step(lab, page)
                except Exception as exc:  # noqa: BLE001 - listed below; the next step starts afresh
                    failures.append(f"{step.__name__}: {type(exc).__name__}: {str(exc)[:3000]}")
                timings[step.__name__.removeprefix("step_")] = round(time.monotonic() - t0, 1)
            try:
                check_browser_asked_nothing_of_any_other_host(lab, requests)
            except AssertionError as exc:
                failures.append(f"network: {exc}")
    finally:
        lab.stop()
        shutil.rmtree(work, ignore_errors=True)
    record("seconds per step (wall, this machine)", timings)
    assert not failures, "\n\n".join(failures)


# -- make lab with no network, as root and as an unprivileged user ---------------------------
PROBE = r"""
import json, os, subprocess, sys, time, urllib.request
cmd, port, log = sys.argv[1:4]
proc = subprocess.Popen(cmd, shell=True, stdout=open(log, "w"), stderr=subprocess.STDOUT, start_new_session=True)
status, deadline = None, time.monotonic() + 120
while time.monotonic() < deadline and proc.poll() is None:
    text = open(log).read()
    if "token=" in text:
        token = text.split("token=")[1].split()[0]
        try:
            status = urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}", timeout=3).status
            break
        except OSError:
            pass
    time.sleep(0.5)
try:
    net = urllib.request.urlopen("http://pypi.org/", timeout=3).status
except OSError as e:
    net = f"unreachable ({type(e).__name__})"
alive = proc.poll() is None
if alive:
    os.killpg(proc.pid, 15)
    proc.wait(30)
print(json.dumps({"status": status, "alive": alive, "internet": net, "uid": os.getuid()}))
"""


def _make_lab_offline(user: str | None) -> dict:
    port = _free_port()
    home = Path(tempfile.mkdtemp(prefix=f"pptutor-make-lab-{user or 'root'}-"))   # readable by that user
    log = home / "lab.log"
    script = home / "probe.py"
    script.write_text(PROBE)
    os.chmod(home, 0o777)
    env = dict(os.environ, HOME=str(home), JUPYTER_RUNTIME_DIR=str(home / "runtime"),
               JUPYTER_DATA_DIR=str(home / "data"), JUPYTER_CONFIG_DIR=str(home / "config"),
               IPYTHONDIR=str(home / "ipython"), JUPYTERLAB_SETTINGS_DIR=str(home / "settings"),
               JUPYTERLAB_WORKSPACES_DIR=str(home / "workspaces"), BROWSER="true")
    env.pop("MAKEFLAGS", None)
    env.pop("MFLAGS", None)
    # -o: never remake the venv here (its recipe starts with rm -rf .venv, and pip has no network in here)
    make = f"make -s -C {ROOT} -o .venv/.installed lab LAB_ARGS='--no-browser --port {port}'"
    probe = f"{sys.executable} {script} \"{make}\" {port} {log}"
    # a normal user: uid 1000 in a user namespace. The venv's interpreter may live where only root can read
    # (pyenv under /root), so the files are still reached with root's rights; Jupyter and `make lab` see uid 1000.
    drop = "unshare --user --map-user=1000 --map-group=1000 " if user else ""
    shell = f"ip link set lo up && {drop}{probe}"
    proc = subprocess.run(["unshare", "--net", "sh", "-c", shell], env=env, capture_output=True, text=True,
                          timeout=240)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    result["log"] = log.read_text(errors="replace")
    shutil.rmtree(home, ignore_errors=True)
    return result


@pytest.mark.parametrize("user", [None, "uid1000"], ids=["root", "normal-user"])
def test_make_lab_starts_without_network(user):
    if not is_root() or shutil.which("unshare") is None or shutil.which("ip") is None:
        if os.environ.get("PPTUTOR_REQUIRE_CHROMIUM"):
            pytest.fail("this check needs root and unshare (util-linux), as CI has")
        pytest.skip("needs root (for a network namespace and to switch users)")
    r = _make_lab_offline(user)
    assert r["status"] == 200 and r["alive"], r["log"][-3000:]
    assert str(r["internet"]).startswith("unreachable"), r
    assert "http://127.0.0.1:" in r["log"] and "token=" in r["log"], r["log"][-3000:]
    assert ("Running as root is not recommended" not in r["log"]), r["log"][-3000:]
    assert r["uid"] == (0 if user is None else 1000)
    record(f"make lab offline as {user or 'root'}", f"served /api/status 200 on 127.0.0.1 with a token, "
           f"uid {r['uid']}, internet {r['internet']}")


# -- the launcher itself, without a browser -----------------------------------------------------
def test_lab_command_binds_localhost_keeps_a_token_and_allows_root_only_for_root(monkeypatch):
    import pptutor.book.lab as lab_mod  # noqa: PLC0415

    for root in (True, False):
        monkeypatch.setattr(lab_mod, "is_root", lambda root=root: root)
        cmd = lab_mod.lab_command(ROOT, port=8890, token="abc")
        assert ("--allow-root" in cmd) is root
        assert "--ServerApp.ip=127.0.0.1" in cmd and "--IdentityProvider.token=abc" in cmd
        assert "--LabApp.extension_manager=readonly" in cmd and "--LabApp.news_url=None" in cmd
        assert f"--ServerApp.root_dir={ROOT.resolve()}" in cmd and "--ServerApp.port=8890" in cmd
    assert not any(a.startswith("--IdentityProvider.token") for a in lab_mod.lab_command())   # Jupyter makes one
    for bad in (0, 70000, True, "8888"):
        with pytest.raises(ValueError, match="port"):
            lab_mod.lab_command(port=bad)
    with pytest.raises(ValueError, match="token"):
        lab_mod.lab_command(token="")


def test_install_settings_writes_both_files_keeps_other_keys_and_is_idempotent(tmp_path):
    server = tmp_path / "etc" / "jupyter" / "jupyter_lab_config.json"
    server.parent.mkdir(parents=True)
    server.write_text(json.dumps({"LabApp": {"collaborative": False}, "ServerApp": {"port": 9999}}))
    overrides, written = install_settings(tmp_path)
    assert written == server
    got = json.loads(server.read_text())
    assert got["ServerApp"] == {"port": 9999} and got["LabApp"]["collaborative"] is False
    assert got["LabApp"]["extension_manager"] == "readonly" and got["LabApp"]["news_url"] is None
    assert overrides == tmp_path / "share/jupyter/lab/settings/overrides.d/pptutor.json"
    over = json.loads(overrides.read_text())
    assert over["@jupyterlab/apputils-extension:notification"] == {"fetchNews": "false", "checkForUpdates": False}
    stamp = (overrides.stat().st_mtime_ns, server.stat().st_mtime_ns)
    time.sleep(0.01)
    install_settings(tmp_path)
    assert (overrides.stat().st_mtime_ns, server.stat().st_mtime_ns) == stamp


def test_trust_notebooks_signs_them_for_that_data_dir(tmp_path):
    from nbformat.sign import NotebookNotary  # noqa: PLC0415

    (tmp_path / "chapters").mkdir()
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1", outputs=[
        nbformat.v4.new_output("display_data", data={"text/html": "<b>x</b>"})])])
    nbformat.write(nb, tmp_path / "chapters" / "a.ipynb")
    (tmp_path / "data").mkdir()
    before = NotebookNotary(data_dir=str(tmp_path / "data")).check_signature(nb)
    assert trust_notebooks(tmp_path, ("chapters", "exercises"), data_dir=tmp_path / "data") == 1
    after = NotebookNotary(data_dir=str(tmp_path / "data"))
    assert not before and after.check_signature(nbformat.read(tmp_path / "chapters" / "a.ipynb", as_version=4))


def test_needed_cells_follows_definitions_and_changes():
    src = ["# a title", "import numpy as np\nimport matplotlib.pyplot as plt", "a = 1", "b = 2",
           "c = [a]", "c.append(3)\nplt.plot([b])", "fig, ax = plt.subplots()\nax.plot(c)", "d = {}\nd['k'] = b",
           "print(np.sum(c), d)"]
    cells = [nbformat.v4.new_markdown_cell(src[0])] + [nbformat.v4.new_code_cell(x) for x in src[1:]]
    # c is made in 4 and changed in 5 (which reads b from 3); d needs b; plt calls do not count as changes
    assert needed_cells(cells, 8) == [1, 2, 3, 4, 5, 7, 8]
    assert needed_cells(cells, 6) == [1, 2, 3, 4, 5, 6]              # 5 changes c and reads b
    assert needed_cells(cells, 1) == [1]
