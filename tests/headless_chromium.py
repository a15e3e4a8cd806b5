"""Load a page in headless Chromium and report its console errors and a screenshot.

Stdlib only: Chromium is started with ``--remote-debugging-pipe`` and driven over the
DevTools protocol on two pipes (its fd 3 reads commands, fd 4 writes replies and events;
messages are JSON, each ended by a NUL byte), so no websocket client is needed.

:func:`load_page` opens a file in a fresh page, waits for the load event and then for a
JavaScript condition (e.g. that a plotly figure has drawn), collects every console error on
the way, and takes a PNG screenshot. A console error is what DevTools shows in red:

* ``Runtime.exceptionThrown``: an uncaught exception or rejected promise;
* ``Runtime.consoleAPICalled`` of type ``error`` or ``assert``: ``console.error(...)``,
  a failed ``console.assert(...)``;
* ``Log.entryAdded`` of level ``error``: the browser's own errors (a script or image that
  fails to load, a refused request, a WebGL context that cannot be made).

WebGL without a GPU runs on SwiftShader, Chromium's software renderer: :data:`FLAGS`.

Run it as a script to check a page by hand::

    python tests/headless_chromium.py page.html [shot.png]
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: Headless Chromium with WebGL in software (SwiftShader through ANGLE): no GPU, no display,
#: no sandbox (the tests may run as root in a container), nothing from the network.
FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
    "--mute-audio",
    "--remote-debugging-pipe",
)

#: Browser executables looked for on PATH, in this order (Debian's package is ``chromium``).
NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """The path of a Chromium on PATH (``$CHROMIUM`` first, if set), or None."""
    env = os.environ.get("CHROMIUM")
    if env:
        return shutil.which(env)
    for name in NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


class BrowserError(RuntimeError):
    """Chromium could not be started, or it did not answer in time."""


@dataclass
class Page:
    """What :func:`load_page` saw: the console errors (one line each), every console message
    (``level: text``), whether the ``ready`` condition became true, and the screenshot."""

    errors: list[str] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)
    ready: bool = False
    png: bytes = b""
    probe: Any = None


class _Pipe:
    """The DevTools protocol over Chromium's ``--remote-debugging-pipe``."""

    def __init__(self, exe: str, width: int, height: int) -> None:
        self._profile = tempfile.mkdtemp(prefix="graspidx-chromium-")
        cmd_r, self._cmd_w = os.pipe()
        self._res_r, res_w = os.pipe()
        # A Python trampoline puts the pipes on fds 3 and 4, where Chromium looks for them,
        # and execs it; first they move above 9, so that neither is 3 or 4 already.
        high = []
        for fd in (cmd_r, res_w):
            high.append(fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10))
            os.close(fd)
        cmd_r, res_w = high
        trampoline = ("import os, sys; os.dup2(int(sys.argv[1]), 3); "
                      "os.dup2(int(sys.argv[2]), 4); os.execv(sys.argv[3], sys.argv[3:])")
        args = [exe, *FLAGS, f"--user-data-dir={self._profile}",
                f"--window-size={width},{height}", "about:blank"]
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", trampoline, str(cmd_r), str(res_w), *args],
                pass_fds=(cmd_r, res_w),
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            )
        except OSError as exc:
            os.close(self._cmd_w)
            os.close(self._res_r)
            shutil.rmtree(self._profile, ignore_errors=True)
            raise BrowserError(f"cannot start {exe}: {exc}") from exc
        finally:
            os.close(cmd_r)
            os.close(res_w)
        self._buf = b""
        self._next = 0
        self.events: list[dict[str, Any]] = []

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=5.0)
        except BrowserError:
            pass
        for fd in (self._cmd_w, self._res_r):
            try:
                os.close(fd)
            except OSError:
                pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        if self.proc.stderr is not None:
            self.proc.stderr.close()
        shutil.rmtree(self._profile, ignore_errors=True)

    def _read_message(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError("Chromium did not answer in time")
            ready, _, _ = select.select([self._res_r], [], [], left)
            if not ready:
                continue
            chunk = os.read(self._res_r, 1 << 20)
            if not chunk:
                err = b""
                if self.proc.stderr is not None and self.proc.poll() is not None:
                    err = self.proc.stderr.read()[-2000:]
                raise BrowserError("Chromium closed the DevTools pipe: "
                                   + err.decode(errors="replace"))
            self._buf += chunk
        raw, self._buf = self._buf.split(b"\0", 1)
        message: dict[str, Any] = json.loads(raw)
        return message

    def send(self, method: str, params: dict[str, Any] | None = None,
             session: str | None = None, timeout: float = 30.0) -> dict[str, Any]:
        """Send one command and wait for its reply (events on the way go to ``events``)."""
        self._next += 1
        ident = self._next
        msg: dict[str, Any] = {"id": ident, "method": method, "params": params or {}}
        if session is not None:
            msg["sessionId"] = session
        data = json.dumps(msg).encode() + b"\0"
        try:
            while data:
                data = data[os.write(self._cmd_w, data):]
        except OSError as exc:
            raise BrowserError(f"cannot write to Chromium: {exc}") from exc
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == ident:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                result: dict[str, Any] = reply.get("result", {})
                return result
            if "method" in reply:
                self.events.append(reply)

    def wait_event(self, method: str, session: str, timeout: float) -> bool:
        """Wait for an event (True) or the timeout (False)."""
        deadline = time.monotonic() + timeout
        seen = len(self.events)
        while True:
            for ev in self.events[seen:]:
                if ev.get("method") == method and ev.get("sessionId") == session:
                    return True
            seen = len(self.events)
            try:
                msg = self._read_message(deadline)
            except BrowserError:
                return False
            if "method" in msg:
                self.events.append(msg)


def _remote_text(obj: dict[str, Any]) -> str:
    if "value" in obj:
        return str(obj["value"])
    return str(obj.get("description", obj.get("type", "?")))


def _collect(events: list[dict[str, Any]], page: Page) -> None:
    for ev in events:
        method, p = ev.get("method"), ev.get("params", {})
        if method == "Runtime.exceptionThrown":
            det = p.get("exceptionDetails", {})
            exc = det.get("exception")
            text = _remote_text(exc) if exc else det.get("text", "exception")
            line = f"uncaught: {text} ({det.get('url', '')}:{det.get('lineNumber', '?')})"
            page.errors.append(line)
            page.messages.append("error: " + line)
        elif method == "Runtime.consoleAPICalled":
            kind = p.get("type", "log")
            text = " ".join(_remote_text(a) for a in p.get("args", []))
            page.messages.append(f"{kind}: {text}")
            if kind in ("error", "assert"):
                page.errors.append(f"console.{kind}: {text}")
        elif method == "Log.entryAdded":
            entry = p.get("entry", {})
            level, text = entry.get("level", "info"), entry.get("text", "")
            url = entry.get("url", "")
            page.messages.append(f"{level}: {text} {url}".rstrip())
            if level == "error":
                page.errors.append(f"log ({entry.get('source', '?')}): {text} {url}".rstrip())


def load_page(
    path: str | os.PathLike[str],
    *,
    ready: str = "true",
    probe: str | None = None,
    settle_ms: int = 500,
    offline: bool = True,
    width: int = 1000,
    height: int = 800,
    timeout: float = 60.0,
    chromium: str | None = None,
) -> Page:
    """Open ``path`` (a local file) in headless Chromium and return what it saw.

    With ``offline`` the page has no network (DevTools' network emulation): a page that
    fetches anything from the web logs a failed request, a console error. Waits for the load
    event, then until the JavaScript expression ``ready`` is true
    (polled; at most ``timeout`` seconds in all), then ``settle_ms`` more, two animation
    frames, evaluates the JavaScript expression ``probe`` (awaited if it is a promise; its
    value, returned by value, goes to ``Page.probe``) and takes a screenshot of the
    ``width`` x ``height`` viewport.

    Raises:
        BrowserError: no Chromium, or it failed to start or to answer.
    """
    exe = chromium or find_chromium()
    if exe is None:
        raise BrowserError("no Chromium on PATH (looked for " + ", ".join(NAMES) + ")")
    url = Path(path).resolve().as_uri()
    start = time.monotonic()
    pipe = _Pipe(exe, width, height)
    page = Page()
    try:
        target = pipe.send("Target.createTarget", {"url": "about:blank"}, timeout=timeout)
        attached = pipe.send("Target.attachToTarget",
                             {"targetId": target["targetId"], "flatten": True})
        sid = attached["sessionId"]
        for domain in ("Runtime", "Log", "Page", "Network"):
            pipe.send(f"{domain}.enable", session=sid)
        if offline:
            pipe.send("Network.emulateNetworkConditions",
                      {"offline": True, "latency": 0, "downloadThroughput": -1,
                       "uploadThroughput": -1}, session=sid)
        pipe.send("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
                  session=sid)
        pipe.events.clear()  # anything about:blank said
        pipe.send("Page.navigate", {"url": url}, session=sid)
        left = timeout - (time.monotonic() - start)
        pipe.wait_event("Page.loadEventFired", sid, max(left, 1.0))
        while time.monotonic() - start < timeout:
            out = pipe.send("Runtime.evaluate",
                            {"expression": f"Boolean({ready})", "returnByValue": True},
                            session=sid)
            if out.get("result", {}).get("value") is True:
                page.ready = True
                break
            time.sleep(0.1)
        settle = (f"new Promise(r => setTimeout(() => requestAnimationFrame(() => "
                  f"requestAnimationFrame(() => r(true))), {int(settle_ms)}))")
        pipe.send("Runtime.evaluate", {"expression": settle, "awaitPromise": True},
                  session=sid, timeout=timeout)
        if probe is not None:
            out = pipe.send("Runtime.evaluate", {"expression": probe, "returnByValue": True,
                                                 "awaitPromise": True},
                            session=sid, timeout=timeout)
            page.probe = out.get("result", {}).get("value")
        shot = pipe.send("Page.captureScreenshot", {"format": "png"}, session=sid,
                         timeout=timeout)
        page.png = base64.b64decode(shot["data"])
        # Errors may arrive until the end: drain what is queued.
        pipe.send("Runtime.evaluate", {"expression": "1"}, session=sid)
        _collect([e for e in pipe.events if e.get("sessionId") == sid], page)
    finally:
        pipe.close()
    return page


def pixel_std(png: bytes, rect: tuple[float, float, float, float] | None = None) -> float:
    """The standard deviation of the grey levels (0-255) of a PNG, within ``rect`` (``left,
    top, width, height`` in pixels; default the whole picture): 0 for a blank picture."""
    import io

    import numpy as np
    from PIL import Image  # matplotlib's own dependency

    grey = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)
    if rect is not None:
        left, top, width, height = (int(round(v)) for v in rect)
        grey = grey[max(top, 0):max(top + height, 0), max(left, 0):max(left + width, 0)]
    return float(grey.std()) if grey.size else 0.0


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__)
        return 2
    page = load_page(argv[0])
    for line in page.messages:
        print(line)
    print(f"ready {page.ready}, {len(page.errors)} console errors, "
          f"pixel std {pixel_std(page.png):.2f}")
    if len(argv) > 1:
        Path(argv[1]).write_bytes(page.png)
    return 1 if page.errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
