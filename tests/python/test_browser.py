"""The interactive HTML views (``view --html``, fly's ``flight.html``) in a real browser.

Headless Chromium (Debian's ``chromium``; scripts/test.sh installs it through
``setup.sh --with-browser``) opens each file from ``file://`` and is driven over the Chrome
DevTools Protocol through ``--remote-debugging-pipe`` (file descriptors 3 and 4, messages
ending in NUL): no port, no websocket library. A test fails on any JavaScript console error or
uncaught exception and on any request that leaves the file (the views must work offline);
it checks that the 3-D scene rendered (enough non-background pixels in its screenshot) and
steps the flight's animation to its last frame. Without Chromium the browser tests are skipped
with a message; the checks of the HTML itself run anyway.
"""

from __future__ import annotations

import base64
import io
import json
import os
import pathlib
import re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Optional

import numpy as np
import pytest

from test_check import COLLIDING_START, LIMIT_START, write_tunnel

ROOT = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"
CHROMIUM = os.environ.get("TETHERPLAN_CHROMIUM", "/usr/bin/chromium")
#: Seconds a browser call may take before the test fails (swiftshader renders WebGL on the CPU,
#: slowly on a loaded machine); the browser is killed then, never left hanging.
BROWSER_TIMEOUT_S = 120
#: A directory to save each page's screenshot into (README's docs/images/viewer_*.png).
SCREENSHOTS = os.environ.get("TETHERPLAN_SCREENSHOTS")
#: CSS pixels; swiftshader's time grows with them (a 1400 × 860 page takes twice as long as
#: 1000 × 640), so the screenshots alone are taken larger.
VIEWPORT = {"width": 1000, "height": 640} if SCREENSHOTS else {"width": 800, "height": 520}
#: A pixel is background when every channel is within this of white (the scene's axis
#: background, #f4f6fa, and its grid lines are).
BACKGROUND_TOLERANCE = 40
#: The least share of the 3-D scene's pixels that must be drawn: the obstacles and floor cover
#: far more (about 40 %); a scene whose WebGL failed has none.
MIN_DRAWN_SHARE = 0.05


def run_cli(*args):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "python") + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "tetherplan.cli", *map(str, args)], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=600)


# ---- the files -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    """A flight directory of the tunnel ('fly'), with its flight.html."""
    out = tmp_path_factory.mktemp("flight") / "tunnel"
    done = run_cli("fly", TUNNEL, "--out", out)
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture(scope="module")
def view_html(flown):
    out = flown.parent / "view.html"
    done = run_cli("view", TUNNEL, flown / "path.json", "--html", out)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    return out


def cli(capsys, *args):
    """``tetherplan ARGS`` in this process (no interpreter and plotly start-up per run):
    (exit status, stdout, stderr)."""
    from tetherplan.cli import main

    try:
        status = main([str(arg) for arg in args])
    except SystemExit as exit:  # argparse's errors
        status = exit.code
    out, err = capsys.readouterr()
    return status, out, err


def test_fly_writes_flight_html_unless_no_html(flown, tmp_path, capsys):
    assert (flown / "flight.html").stat().st_size > 0
    status, _, err = cli(capsys, "fly", TUNNEL, "--out", tmp_path / "b", "--path",
                         flown / "path.json", "--no-html")
    assert status == 0, err
    assert (tmp_path / "b" / "sim.csv").exists() and not (tmp_path / "b" / "flight.html").exists()


@pytest.mark.parametrize("name", ["view.html", "flight.html"])
def test_html_is_self_contained(flown, view_html, name):
    html = (flown / name if name == "flight.html" else view_html).read_text()
    assert "Plotly.newPlot" in html
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=", html), "fetches a resource"
    # Frames bounded: the file stays small.
    assert html.count('"name":"') < 1000 and len(html) < 8e6, len(html)


def test_view_needs_an_output_and_accepts_both(flown, tmp_path, capsys):
    status, _, err = cli(capsys, "view", TUNNEL, flown / "path.json")
    assert status == 2 and "--png, --html or both" in err
    status, _, err = cli(capsys, "view", TUNNEL, flown, "--png", tmp_path / "v.png", "--html",
                         tmp_path / "v.html")
    assert status == 0, err
    assert (tmp_path / "v.png").read_bytes()[:4] == b"\x89PNG"
    assert "Plotly.addFrames" in (tmp_path / "v.html").read_text()  # a flight: animated


def test_view_warns_of_a_path_planned_for_another_scenario(flown, tmp_path, capsys):
    data = json.loads((flown / "path.json").read_text())
    data["scenario"] = "sag_gap"
    (tmp_path / "path.json").write_text(json.dumps(data))
    status, _, err = cli(capsys, "view", TUNNEL, tmp_path / "path.json", "--html",
                         tmp_path / "v.html")
    assert status == 0, err
    note = "path planned for scenario 'sag_gap', not 'tunnel'"
    assert note in err and "warning" in err
    title = re.search(r"<title>(.*?)</title>", (tmp_path / "v.html").read_text())[1]
    assert title.startswith("tunnel") and f"warning: {note}".replace("'", "&#x27;") in title
    del data["scenario"]  # a path file from before the key: no warning
    (tmp_path / "path.json").write_text(json.dumps(data))
    status, _, err = cli(capsys, "view", TUNNEL, tmp_path / "path.json", "--html",
                         tmp_path / "v.html")
    assert status == 0 and err == "", err


@pytest.mark.parametrize("start, rule", [(LIMIT_START, "distance_above_max"),
                                         (COLLIDING_START, "collision")])
def test_scene_figure_marks_an_invalid_start(tmp_path, start, rule):
    import tetherplan as tp
    from tetherplan import html_view

    assert [t.name for t in html_view.scene_figure(tp.Scene.load(TUNNEL)).data
            if "invalid" in t.name] == []
    scene = tp.Scene.load(write_tunnel(tmp_path, start=start))
    marks = [t for t in html_view.scene_figure(scene).data if "invalid" in t.name]
    assert [t.name for t in marks] == [f"start invalid: {rule}"]
    assert np.allclose([marks[0].x[0], marks[0].y[0], marks[0].z[0]], scene.start[:3])


# ---- the browser ---------------------------------------------------------------------------

class Browser:
    """Headless Chromium driven over the DevTools protocol on a pipe."""

    def __init__(self, extra_args=()):
        self.profile = tempfile.mkdtemp(prefix="tetherplan-chromium-")
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def descriptors_3_and_4():  # the pipe the protocol expects: it reads 3, writes 4
            read, write = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(read, 3)
            os.dup2(write, 4)

        args = [CHROMIUM, "--headless", "--remote-debugging-pipe",
                f"--user-data-dir={self.profile}", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", "--enable-unsafe-swiftshader",
                "--use-angle=swiftshader", "--hide-scrollbars", "--mute-audio",
                f"--window-size={VIEWPORT['width']},{VIEWPORT['height']}"]
        args += list(extra_args)
        if os.geteuid() == 0:
            args.append("--no-sandbox")  # Chromium refuses to run as root with its sandbox
        self.process = subprocess.Popen(args, close_fds=False, preexec_fn=descriptors_3_and_4,
                                        start_new_session=True, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer, self._next_id, self.events = b"", 0, []

    def call(self, method: str, params=None, session=None, timeout=BROWSER_TIMEOUT_S) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        reply = self._receive(self._next_id, time.monotonic() + timeout, method)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply["result"]

    def _receive(self, wanted: int, deadline: float, method: str) -> dict:
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                message = json.loads(raw)
                if message.get("id") == wanted:
                    return message
                self.events.append(message)
            ready, _, _ = select.select([self._from_browser], [], [],
                                        max(0.0, deadline - time.monotonic()))
            if not ready:
                raise TimeoutError(f"chromium did not answer {method} in {BROWSER_TIMEOUT_S} s")
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError(f"chromium exited during {method} "
                                   f"(status {self.process.poll()})")
            self._buffer += chunk

    def open(self, file: pathlib.Path) -> "Page":
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target,
                                                      "flatten": True})["sessionId"]
        page = Page(self, session)
        page.call("Emulation.setDeviceMetricsOverride", {**VIEWPORT, "deviceScaleFactor": 1,
                                                         "mobile": False})
        for domain in ("Runtime", "Log", "Page", "Network"):
            page.call(f"{domain}.enable")
        page.call("Page.navigate", {"url": file.resolve().as_uri()})
        return page

    def close(self) -> None:
        try:
            if self.process.poll() is None:
                os.write(self._to_browser, json.dumps(
                    {"id": 0, "method": "Browser.close", "params": {}}).encode() + b"\0")
                self.process.wait(10)
        except (OSError, subprocess.TimeoutExpired):
            pass
        finally:
            if self.process.poll() is None:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
            os.close(self._to_browser)
            os.close(self._from_browser)
            shutil.rmtree(self.profile, ignore_errors=True)


class Page:
    def __init__(self, browser: Browser, session: str):
        self.browser, self.session = browser, session

    def call(self, method: str, params=None) -> dict:
        return self.browser.call(method, params, self.session)

    def evaluate(self, expression: str):
        """The value of a JavaScript expression (a promise is awaited)."""
        result = self.call("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                                "returnByValue": True})
        if "exceptionDetails" in result:
            raise AssertionError(f"JavaScript failed: {result['exceptionDetails']}")
        return result["result"].get("value")

    def events(self) -> list:
        return [e for e in self.browser.events if e.get("sessionId") == self.session]

    def errors(self) -> list:
        """Console errors, uncaught exceptions and error log entries, as text."""
        found = []
        for event in self.events():
            method, params = event["method"], event.get("params", {})
            if method == "Runtime.consoleAPICalled" and params["type"] in ("error", "assert"):
                found.append("console: " + " ".join(str(a.get("value", a.get("description")))
                                                   for a in params["args"]))
            elif method == "Runtime.exceptionThrown":
                details = params["exceptionDetails"]
                found.append("exception: " + details.get("exception", {}).get(
                    "description", details.get("text", "")))
            elif method == "Log.entryAdded" and params["entry"]["level"] == "error":
                found.append(f"log ({params['entry']['source']}): {params['entry']['text']}")
        return found

    def requests(self) -> list:
        return [e["params"]["request"]["url"] for e in self.events()
                if e["method"] == "Network.requestWillBeSent"]

    def screenshot(self, clip: Optional[dict] = None) -> np.ndarray:
        """The pixels (H, W, 3) uint8 of ``clip`` (CSS pixels: x, y, width, height), else of
        the whole viewport."""
        from PIL import Image

        params = {"format": "png"}
        if clip is not None:
            params["clip"] = {**clip, "scale": 1}
        shot = self.call("Page.captureScreenshot", params)
        image = Image.open(io.BytesIO(base64.b64decode(shot["data"]))).convert("RGB")
        return np.asarray(image)

    def save_screenshot(self, name: str) -> None:
        """With TETHERPLAN_SCREENSHOTS set, the viewport as a small palette PNG there."""
        if not SCREENSHOTS:
            return
        from PIL import Image

        image = Image.fromarray(self.screenshot()).quantize(colors=256)
        image.save(pathlib.Path(SCREENSHOTS) / name, optimize=True)


@pytest.fixture(scope="module")
def browser():
    if not os.access(CHROMIUM, os.X_OK):
        pytest.skip(f"browser tests skipped: no Chromium at {CHROMIUM} (Debian package "
                    "'chromium'; scripts/test.sh installs it with setup.sh --with-browser)")
    instance = Browser()
    yield instance
    instance.close()


#: Resolves once the plot is drawn: its 3-D scene has a WebGL context and, for an animation,
#: its frames are added; then two animation frames so that the canvas holds the picture.
WAIT_FOR_PLOT = """new Promise((resolve, reject) => {
  const started = Date.now();
  (function poll() {
    const gd = document.querySelector('.js-plotly-plot');
    const scene = gd && gd._fullLayout && gd._fullLayout.scene && gd._fullLayout.scene._scene;
    const framesWanted = %s;
    const frames = gd && gd._transitionData ? gd._transitionData._frames.length : 0;
    if (scene && scene.glplot && (!framesWanted || frames > 0)) {
      requestAnimationFrame(() => requestAnimationFrame(() => {
        const box = scene.container.getBoundingClientRect();
        resolve({x: box.x, y: box.y, width: box.width, height: box.height, frames: frames});
      }));
    } else if (Date.now() - started > %d) {
      reject(new Error('the plot was not drawn'));
    } else {
      setTimeout(poll, 50);
    }
  })();
})"""

#: Steps the animation to a frame (-1: the last), then reads back the UAV markers and the slider.
ANIMATE_TO = """(async () => {
  const gd = document.querySelector('.js-plotly-plot');
  const frames = gd._transitionData._frames;
  const last = frames.at(%d).name;
  await Plotly.animate(gd, [last], {mode: 'immediate', frame: {duration: 0, redraw: true},
                                    transition: {duration: 0}});
  const uavs = gd.data.find(trace => trace.name === 'UAVs');
  return {last: last, frames: frames.length, x: Array.from(uavs.x), y: Array.from(uavs.y),
          z: Array.from(uavs.z), slider: gd._fullLayout.sliders[0].active};
})()"""


#: Clicks the yaw plot at the time of a frame, then waits for the slider to show that frame.
CLICK_AT = """new Promise((resolve, reject) => {
  const gd = document.querySelector('.js-plotly-plot');
  const index = %d, frame = gd._transitionData._frames[index];
  gd.emit('plotly_click', {points: [{x: Number(frame.name) + 0.001,
                                     xaxis: gd._fullLayout.xaxis}]});
  const started = Date.now();
  (function poll() {
    const active = gd._fullLayout.sliders[0].active;
    if (active === index) resolve(active);
    else if (Date.now() - started > 20000) resolve(active);
    else setTimeout(poll, 50);
  })();
})"""


def open_and_check(browser: Browser, file: pathlib.Path, animated: bool) -> Page:
    """Opens ``file``, waits for the plot, checks that the 3-D scene is drawn, that no error
    was logged and that nothing but the file itself was requested."""
    page = browser.open(file)
    box = page.evaluate(WAIT_FOR_PLOT % ("true" if animated else "false",
                                         1000 * BROWSER_TIMEOUT_S))
    pixels = page.screenshot({key: box[key] for key in ("x", "y", "width", "height")})
    drawn = (np.abs(pixels.astype(int) - 255) > BACKGROUND_TOLERANCE).any(axis=2).mean()
    assert drawn >= MIN_DRAWN_SHARE, f"{file.name}: only {drawn:.1%} of the scene drawn"
    assert page.errors() == [], page.errors()
    assert page.requests() == [file.resolve().as_uri()], page.requests()
    return page


def test_view_html_renders_without_errors(browser, view_html):
    open_and_check(browser, view_html, animated=False).save_screenshot("viewer_path.png")


def test_flight_html_renders_and_animates_to_the_last_frame(browser, flown):
    page = open_and_check(browser, flown / "flight.html", animated=True)
    state = page.evaluate(ANIMATE_TO % -1)
    assert page.errors() == [], page.errors()
    sim = np.genfromtxt(flown / "sim.csv", delimiter=",", names=True)
    last = sim[-1]
    assert state["last"] == f"{last['t']:.2f}" and 2 <= state["frames"] <= 200, state
    assert state["slider"] == state["frames"] - 1, state
    expected = [[last["x1"], last["x2"]], [last["y1"], last["y2"]], [last["z1"], last["z2"]]]
    assert np.allclose([state["x"], state["y"], state["z"]], expected, atol=1e-9), state
    # A click on a time plot shows the frame nearest its time (the README's screenshot).
    middle = state["frames"] // 2
    assert page.evaluate(CLICK_AT % middle) == middle
    page.save_screenshot("viewer_flight.png")
