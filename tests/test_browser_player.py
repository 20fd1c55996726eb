"""The player notebook in a real browser: Voila serves notebooks/09_player.ipynb (its cells up to the widget, so
the timing and export cells after it do not lengthen the test) on 127.0.0.1, headless Chromium
(Debian's, driven by playwright) checks that the widgets render, that Play advances the frame shown, that scrubbing
changes the pressure image and the bodies, and that a parameter change updates the timeline. Screenshots go to the
test's temporary folder (printed). Skips with the reason where no browser, Voila or playwright is installed.

Widgets break on the JavaScript side, where the Python tests of tests/test_viz_player.py cannot see.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from footsee.paths import PROJECT_ROOT

pytestmark = pytest.mark.slow

NOTEBOOK = PROJECT_ROOT / "notebooks" / "09_player.ipynb"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]
#: Seconds allowed for Voila to run the notebook and the widgets to appear.
RENDER_TIMEOUT = 420
#: Seconds allowed for the kernel to answer one interaction.
STEP_TIMEOUT = 60


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def browser_page(tmp_path_factory):
    exe = _chromium()
    if exe is None:
        pytest.skip("no Chromium here (Debian's chromium package; `make` installs it where apt-get can)")
    pw = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (the test extra)")
    pytest.importorskip("voila", reason="voila is not installed (the test extra)")
    tmp = tmp_path_factory.mktemp("browser")
    nb = json.loads(NOTEBOOK.read_text())
    upto = next(n for n, c in enumerate(nb["cells"]) if c["cell_type"] == "code" and "player.widget()" in "".join(c["source"]))
    nb["cells"] = nb["cells"][:upto + 1]
    served = tmp / NOTEBOOK.name  # the notebook reads nothing relative to its folder
    served.write_text(json.dumps(nb))
    port = _free_port()
    env = dict(os.environ, PYVISTA_JUPYTER_BACKEND="static", MPLBACKEND="Agg",
               VTK_DEFAULT_OPENGL_WINDOW=os.environ.get("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow"))
    log = open(tmp / "voila.log", "w")
    server = subprocess.Popen(
        [sys.executable, "-m", "voila", str(served), "--no-browser", f"--port={port}", "--Voila.ip=127.0.0.1",
         f"--VoilaConfiguration.http_keep_alive_timeout={RENDER_TIMEOUT}"],
        cwd=tmp, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(url + "voila/static/", timeout=2)
                break
            except urllib.error.HTTPError:  # any answer means the server is up
                break
            except Exception:
                if server.poll() is not None or time.monotonic() > deadline:
                    pytest.fail(f"voila did not start; see {tmp / 'voila.log'}")
                time.sleep(0.5)
        with pw.sync_playwright() as p:
            ctx = p.chromium.launch_persistent_context(str(tmp / "profile"), executable_path=exe, headless=True,
                                                       args=CHROMIUM_FLAGS, viewport={"width": 1400, "height": 1100})
            try:
                page = ctx.new_page()
                page.set_default_timeout(STEP_TIMEOUT * 1000)
                page.goto(url, timeout=RENDER_TIMEOUT * 1000, wait_until="commit")
                page.wait_for_selector(".widget-play", timeout=RENDER_TIMEOUT * 1000)
                yield page, tmp
            finally:
                ctx.close()
    finally:
        server.terminate()
        try:
            server.wait(20)
        except subprocess.TimeoutExpired:
            server.kill()
        log.close()


def _frame_shown(page) -> int:
    text = page.locator(".widget-html").filter(has_text="pad frame").first.inner_text()
    return int(re.search(r"pad frame (\d+)", text).group(1))


def _img_src(page, n: int) -> str:
    return page.locator(".widget-image").nth(n).get_attribute("src")


def _wait_change(fn, before, timeout=STEP_TIMEOUT):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        now = fn()
        if now != before:
            return now
        time.sleep(0.25)
    return fn()


def test_widgets_render(browser_page):
    page, tmp = browser_page
    assert page.locator(".widget-play").count() == 1
    assert page.locator(".widget-slider").count() >= 4  # scrub, threshold, k, l
    # pad, colour bar, bodies, timeline: four images with content
    page.wait_for_function("document.querySelectorAll('.widget-image').length >= 4 && "
                           "[...document.querySelectorAll('.widget-image')].slice(0, 4).every(i => i.naturalWidth > 50)")
    page.screenshot(path=str(tmp / "player_rendered.png"), full_page=True)
    print(f"screenshots in {tmp}")


def test_play_advances_the_frame_shown(browser_page):
    page, tmp = browser_page
    before = _frame_shown(page)
    buttons = page.locator(".widget-play button")
    buttons.nth(0).click()  # play
    after = _wait_change(lambda: _frame_shown(page), before)
    time.sleep(1.0)
    buttons.nth(1).click()  # pause
    assert after != before
    assert _frame_shown(page) > before
    page.screenshot(path=str(tmp / "player_after_play.png"), full_page=True)


def _set_slider(page, description: str, value) -> None:
    box = page.locator(".widget-slider").filter(has=page.locator(f"label:text-is('{description}')")).first
    readout = box.locator(".widget-readout")
    readout.click()
    page.keyboard.press("Control+A")
    page.keyboard.type(str(value))
    page.keyboard.press("Enter")


def test_scrubbing_changes_the_pressure_and_the_bodies(browser_page):
    page, tmp = browser_page
    pad0, bodies0 = _img_src(page, 0), _img_src(page, 2)
    target = _frame_shown(page) + 40
    _set_slider(page, "pad frame", target)
    _wait_change(lambda: _frame_shown(page), target - 40)
    assert _frame_shown(page) == target
    assert _wait_change(lambda: _img_src(page, 0), pad0) != pad0
    assert _wait_change(lambda: _img_src(page, 2), bodies0) != bodies0
    page.screenshot(path=str(tmp / "player_scrubbed.png"), full_page=True)


def test_a_parameter_change_updates_the_timeline(browser_page):
    page, tmp = browser_page
    timeline0 = _img_src(page, 3)
    status = page.locator(".widget-label").filter(has_text="threshold=").first
    status0 = status.inner_text()
    _set_slider(page, "threshold", 400)
    assert _wait_change(lambda: status.inner_text(), status0) != status0
    assert "threshold=400" in status.inner_text()
    assert _wait_change(lambda: _img_src(page, 3), timeline0) != timeline0
    page.screenshot(path=str(tmp / "player_new_threshold.png"), full_page=True)
