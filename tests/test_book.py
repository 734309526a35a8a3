"""The static book: built offline from stored outputs, and rendered in a real browser.

`make test` builds the book first (from stored outputs, no execution); when
these tests run on their own they build it if it is missing.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from pptutor.book.build import ROOT, build_book, chapter_title

HTML = ROOT / "book" / "_build" / "html"
CHAPTERS = sorted((ROOT / "chapters").glob("[0-9][0-9]_*.ipynb"))
pytestmark = pytest.mark.xdist_group("book")


@pytest.fixture(scope="module")
def html() -> Path:
    index = HTML / "index.html"
    newest = max([p.stat().st_mtime for p in CHAPTERS] + [(ROOT / "book" / "_config.yml").stat().st_mtime])
    if not index.exists() or index.stat().st_mtime < newest:
        build_book()
    return HTML


def test_every_chapter_is_in_the_book_in_order(html):
    assert CHAPTERS, "no chapters found"
    index = (html / "intro.html").read_text() if (html / "intro.html").exists() else (html / "index.html").read_text()
    positions = []
    for nb in CHAPTERS:
        assert (html / "chapters" / f"{nb.stem}.html").exists(), nb.stem
        positions.append(index.find(f"chapters/{nb.stem}.html"))
    assert all(p >= 0 for p in positions) and positions == sorted(positions)


def test_front_page_credits_the_dissertation(html):
    text = (html / "intro.html").read_text()
    assert "Gualtieri" in text and "Northeastern" in text


_REMOTE = re.compile(r"""\b(src|href)=["']?(https?:)?//""", re.I)


def external_asset_tags(page_html: str) -> list[str]:
    """<script src> and stylesheet/preload <link href> tags that point off this machine."""
    bad = []
    for tag in re.findall(r"<(?:script|link)\b[^>]*>", page_html, flags=re.I):
        if not _REMOTE.search(tag):
            continue
        if tag.lower().startswith("<script") or re.search(r"rel=[\"']?(stylesheet|preload|modulepreload)", tag, re.I):
            bad.append(tag)
    return bad


def test_external_asset_detector_catches_cdn_tags():
    assert external_asset_tags('<script src="https://cdn.x/require.js"></script>')
    assert external_asset_tags("<link rel='stylesheet' href='//fonts.x/a.css'>")
    assert not external_asset_tags('<script src="_static/vendor/require.js"></script>')
    assert not external_asset_tags('<a href="https://example.org">x</a><link rel="canonical" href="https://a.b/">')


def test_no_page_loads_scripts_or_styles_from_the_network(html):
    offenders = []
    for page in html.rglob("*.html"):
        offenders += [f"{page.relative_to(html)}: {t[:120]}" for t in external_asset_tags(page.read_text(errors="ignore"))]
    assert not offenders, "\n".join(offenders[:10])


def test_vendored_assets_exist(html):
    for rel in ("vendor/require.js", "vendor/mathjax/tex-chtml.js", "vendor/html-manager/embed-amd.js"):
        assert (html / "_static" / rel).is_file(), rel


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def dump_dom(url: str) -> str:
    exe = _chromium()
    with tempfile.TemporaryDirectory() as profile:
        proc = subprocess.run(
            [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-quic", "--no-first-run", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}", "--virtual-time-budget=20000", "--dump-dom", url],
            capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


@pytest.fixture(scope="module")
def browser():
    if _chromium() is None:
        if os.environ.get("PPTUTOR_REQUIRE_CHROMIUM"):
            pytest.fail("chromium is required here (PPTUTOR_REQUIRE_CHROMIUM is set) but not installed")
        pytest.skip("chromium is not installed: apt-get install chromium (.ci/run does)")
    return dump_dom


def test_index_renders_in_a_browser(html, browser):
    dom = browser((html / "index.html").as_uri())
    assert "Gualtieri" in dom
    for nb in CHAPTERS:
        assert chapter_title(nb).split("·")[-1].strip()[:20] in dom


def test_chapter_page_shows_title_rendered_math_and_a_figure(html, browser):
    first = CHAPTERS[0]
    dom = browser((html / "chapters" / f"{first.stem}.html").as_uri())
    assert chapter_title(first).split("·")[-1].strip() in dom
    assert "<mjx-container" in dom, "MathJax did not render any math (is it vendored and loading?)"
    assert re.search(r"<img[^>]+src=\"[^\"]*_images/[^\"]+\.png\"", dom), "no figure on the page"


def test_stored_widgets_render_from_the_vendored_widget_manager(html, browser):
    import nbformat

    with_widgets = [nb for nb in CHAPTERS if nbformat.read(nb, as_version=4).metadata.get("widgets")]
    if not with_widgets:
        pytest.skip("no chapter stores widget state")
    dom = browser((html / "chapters" / f"{with_widgets[0].stem}.html").as_uri())
    assert re.search(r'class="[^"]*\bjupyter-widgets\b', dom), "no widget was rendered in the static page"


def test_no_page_has_a_download_button(html):
    """`use_download_button: false` must reach the theme (Jupyter Book 1.x drops it from `html:`)."""
    pages = [p for p in html.rglob("*.html") if "_static" not in p.parts]
    assert pages
    offenders = [str(p.relative_to(html)) for p in pages
                 if re.search(r"dropdown-download-buttons|btn-download-", p.read_text(errors="ignore"))]
    assert not offenders, offenders[:10]


# -- the book's interactive parts in a driven browser (Playwright + Debian's chromium) -------------------
def _chapter(stem_prefix: str) -> Path:
    hits = [nb for nb in CHAPTERS if nb.stem.startswith(stem_prefix)]
    if not hits:
        pytest.skip(f"no chapter {stem_prefix}_*")
    return hits[0]


@pytest.fixture(scope="module")
def book_browser(html):
    from browser_helpers import chromium_context, need_browser  # noqa: PLC0415

    need_browser()
    requests: list[str] = []
    with tempfile.TemporaryDirectory() as profile, chromium_context(Path(profile), requests) as ctx:
        ctx.requests = requests
        yield ctx


def _open(ctx, html: Path, nb: Path):
    page = ctx.pages[0] if ctx.pages else ctx.new_page()
    page.set_default_timeout(60_000)
    page.goto((html / "chapters" / f"{nb.stem}.html").as_uri())
    page.wait_for_load_state("load")
    return page


def _output_of(page, snippet: str):
    """The rendered cell (source + output) of the first code cell whose source contains ``snippet``."""
    cell = page.locator("div.cell").filter(has=page.locator("div.cell_input", has_text=snippet)).first
    cell.wait_for()
    return cell


def test_book_epsilon_slider_works_without_a_kernel(html, book_browser):
    from browser_helpers import Recorder, drag_slider, picture, screenshot_on_failure  # noqa: PLC0415

    page = _open(book_browser, html, _chapter("02"))
    with screenshot_on_failure(page, "book_ch02_epsilon"):
        cell = _output_of(page, "epsilon_widget(")
        slider = cell.locator(".widget-slider").first
        slider.wait_for(timeout=60_000)

        def shown() -> str:
            return " ".join(cell.evaluate("""el => Array.from(el.querySelectorAll('.widget-html-content'))
                .filter(e => e.offsetParent !== null).map(e => e.innerText.trim())"""))

        before, before_img = shown(), picture(cell, "img")
        drag_slider(page, slider, 1.0)
        deadline = time.monotonic() + 20
        while shown() == before and time.monotonic() < deadline:
            time.sleep(0.25)
        after, after_img = shown(), picture(cell, "img")
        assert before.startswith("epsilon = 0.00") and after.startswith("epsilon = 1.00"), (before, after)
        assert after_img != before_img
        Recorder("seen_book.json")("book ch02 epsilon slider", f"no kernel: '{before}' -> '{after}', picture swapped")


def test_book_kernel_widgets_show_their_stored_picture(html, book_browser):
    """The attention slider (ch03) and grasp explorer (ch04) redraw in Python: the book shows their stored state."""
    from browser_helpers import Recorder, drag_slider, picture, screenshot_on_failure  # noqa: PLC0415

    record = Recorder("seen_book.json")
    for prefix, snippet in (("03", "attention_widget("), ("04", "grasp_explorer(")):
        page = _open(book_browser, html, _chapter(prefix))
        with screenshot_on_failure(page, f"book_ch{prefix}_widget"):
            cell = _output_of(page, snippet)
            cell.locator(".widget-slider").first.wait_for(timeout=60_000)
            before = picture(cell, "img")               # a picture is shown (the stored one)
            drag_slider(page, cell.locator(".widget-slider").last, 1.0)
            time.sleep(1.0)
            same = picture(cell, "img") == before
            record(f"book ch{prefix} {snippet.rstrip('(')}", "stored picture shown; dragging a slider "
                   + ("leaves it as it is (needs a live kernel: open the chapter in JupyterLab)" if same
                      else "changes it"))


def test_book_meshcat_views_draw(html, book_browser):
    from browser_helpers import Recorder, animation_moves, canvas_drawing, screenshot_on_failure  # noqa: PLC0415

    record = Recorder("seen_book.json")
    for prefix, snippet in (("05", "display_static("), ("06", "episode_animation("), ("09", "plan_animation(")):
        page = _open(book_browser, html, _chapter(prefix))
        with screenshot_on_failure(page, f"book_ch{prefix}_meshcat"):
            iframe = _output_of(page, snippet).locator("iframe").first
            drawn = canvas_drawing(iframe)
            assert drawn["webgl"] and drawn["meshes"] + drawn["points"] >= 1 and drawn["drawn_fraction"] > 0.02, drawn
            if prefix in ("06", "09"):                 # recorded plans: the arm moves as the page plays
                drawn.update(animation_moves(iframe))
                assert drawn["moved_fraction"] > 0.002, drawn
            record(f"book ch{prefix} meshcat view", str(drawn))


def test_book_pages_ask_nothing_of_the_network(html, book_browser):
    for prefix, what in (("02", ".widget-slider"), ("05", "iframe")):   # a widget page and a meshcat page
        page = _open(book_browser, html, _chapter(prefix))
        page.locator(what).first.wait_for(timeout=60_000)
        time.sleep(2.0)                                # what the page loads after rendering, it asks for by now
    assert book_browser.requests
    off = sorted({u[:100] for u in book_browser.requests if not u.startswith(("file:", "data:", "blob:", "about:"))})
    assert not off, off
