"""Browser tests: a real `studio serve` in a subprocess and Debian's Chromium driven by Playwright."""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

CHROMIUM = os.environ.get("STUDIO_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    # WebGL stays on SwiftShader; the page's layers are composited in software, which on two
    # cores drew the studio page at 12-25 frames/s where SwiftShader's compositing drew 14
    "--disable-gpu-compositing",
]
ARTIFACTS = Path(__file__).resolve().parent.parent / "_artifacts"


def run_async(coro):
    """Run a coroutine to completion on its own thread (Playwright's sync API may own this one's loop)."""
    import asyncio
    import concurrent.futures

    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as ex:
        return ex.submit(asyncio.run, coro).result()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@dataclass
class Server:
    url: str
    proc: subprocess.Popen[str]
    output: list[str]

    def get(self, path: str) -> dict:
        with urllib.request.urlopen(self.url + path, timeout=10) as r:
            return json.loads(r.read())

    def post(self, path: str, body: dict, credential: str | None = None) -> dict:
        """POST JSON, as the API client ``credential`` proves (see :meth:`take_control`)."""
        headers = {"Content-Type": "application/json"}
        if credential is not None:
            headers["X-Studio-Credential"] = credential
        req = urllib.request.Request(self.url + path, json.dumps(body).encode(), headers, method="POST")
        with urllib.request.urlopen(req, timeout=30) as r:
            return json.loads(r.read())

    def take_control(self) -> str:
        """Take control as a new API client; returns its credential."""
        return self.post("api/control", {"cmd": "take"})["credential"]

    def wait(self, predicate, timeout: float = 20.0, what: str = "condition"):
        t_end = time.time() + timeout
        last = None
        while time.time() < t_end:
            try:
                last = predicate()
            except OSError as e:  # not listening yet, or a reload in progress
                last = e
            else:
                if last:
                    return last
            time.sleep(0.2)
        raise AssertionError(f"timed out waiting for {what}; last: {last!r}")


def start_server(
    *args: str, env: dict[str, str] | None = None, scheme: str = "http", small_feed: bool = True
) -> Server:
    port = free_port()
    exe = shutil.which("studio") or sys.executable
    cmd = ([exe] if exe.endswith("studio") else [exe, "-m", "studio.cli"]) + [
        "serve",
        "--port",
        str(port),
        "--width",
        "320",
        "--height",
        "240",
        "--render-rate",
        "15",
        *args,
    ]
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env={**os.environ, "MUJOCO_GL": "egl", **(env or {})},
        start_new_session=True,  # its own process group, so stop_server can kill what it started
    )
    output: list[str] = []
    host = "localhost"
    t_end = time.time() + 90
    assert proc.stdout is not None
    while time.time() < t_end:
        line = proc.stdout.readline()
        if not line:
            if proc.poll() is not None:
                raise RuntimeError("studio serve exited:\n" + "".join(output))
            continue
        output.append(line)
        m = re.search(r"open.*?: (https?://\S+)", line)
        if m:
            url = m.group(1).split("?")[0]
            host = url
            break
    else:
        proc.kill()
        raise RuntimeError("studio serve printed no URL:\n" + "".join(output))
    # keep draining its output so it never blocks on a full pipe
    import threading

    def drain() -> None:
        for line in proc.stdout:  # type: ignore[union-attr]
            output.append(line)

    threading.Thread(target=drain, daemon=True).start()
    return Server(host if scheme == "https" else f"http://127.0.0.1:{port}/", proc, output)


def stop_server(s: Server) -> None:
    import signal

    s.proc.terminate()
    try:
        s.proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        os.killpg(s.proc.pid, signal.SIGKILL)  # the server and anything it started
        s.proc.wait(timeout=5)


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    s = start_server()
    s.wait(lambda: s.get("api/health")["ok"], what="health")
    yield s
    stop_server(s)


#: Console errors and uncaught exceptions of every page the tests open, since the test began.
PAGE_ERRORS: list[str] = []


def _watch(ctx):
    """Collect every page error of a browser context (all its pages) into PAGE_ERRORS."""

    def on_console(msg) -> None:
        if msg.type == "error":
            where = msg.location or {}
            PAGE_ERRORS.append(
                f"console error at {where.get('url', '?')}:{where.get('lineNumber', '?')}: {msg.text}"
            )

    def on_error(err) -> None:
        PAGE_ERRORS.append(f"uncaught on {err.page.url if err.page else '?'}: {err.error.stack or err.error}")

    ctx.on("console", on_console)
    ctx.on("weberror", on_error)  # uncaught exceptions and unhandled rejections, every page
    return ctx


class _WatchedBrowser:
    """The browser, with every context it opens watched for page errors."""

    def __init__(self, browser) -> None:
        self._browser = browser

    def new_context(self, **kwargs):
        return _watch(self._browser.new_context(**kwargs))

    def new_page(self, **kwargs):
        return self.new_context(**kwargs).new_page()

    def __getattr__(self, name: str):
        return getattr(self._browser, name)


@pytest.fixture(scope="session")
def browser():
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no Chromium at {CHROMIUM} (bash .ci/run installs it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield _WatchedBrowser(b)
        b.close()


@pytest.fixture(autouse=True)
def no_page_errors() -> Iterator[None]:
    """Fail a test (at its teardown, once its pages are closed) if any page it opened logged a
    console error or threw: a page that breaks must not pass because the test looked elsewhere."""
    PAGE_ERRORS.clear()
    yield
    errors, PAGE_ERRORS[:] = list(PAGE_ERRORS), []
    if errors:
        shown = "\n".join(errors[:20]) + (f"\n... and {len(errors) - 20} more" if len(errors) > 20 else "")
        pytest.fail(f"{len(errors)} page error(s):\n{shown}", pytrace=False)


def open_page(browser, url: str, **context_args):
    ctx = browser.new_context(**({"viewport": {"width": 1280, "height": 800}} | context_args))
    page = ctx.new_page()
    page.goto(url)
    # the overlay's feed socket is linked to this page's viser client once the marker appears
    # polled, not once an animation frame: software WebGL on a busy machine draws one a second or less
    page.wait_for_function("document.getElementById('studio-client') !== null", timeout=60000, polling=250)
    return ctx, page


def feed_brightness(page, half: str | None = None) -> float:
    """Mean brightness (0..255) of the feed canvas, or of its left or right half."""
    return page.evaluate(
        """(half) => {
        const c = document.getElementById('sf-canvas');
        const x = half === 'right' ? c.width / 2 : 0, w = half ? c.width / 2 : c.width;
        const d = c.getContext('2d').getImageData(x, 0, w, c.height).data;
        let s = 0; for (let i = 0; i < d.length; i += 4) s += d[i] + d[i + 1] + d[i + 2];
        return s / (d.length / 4) / 3;
    }""",
        half,
    )
