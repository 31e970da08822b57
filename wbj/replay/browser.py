"""A headless Chromium driven over its DevTools pipe, to check replays as a person sees them
and to take screenshots (``python -m wbj.replay.browser PAGE.html OUT.png``).

Standard library only: Chromium is started with ``--remote-debugging-pipe`` (commands on its
file descriptor 3, answers on 4, NUL-terminated JSON), so no port is opened and nothing is
downloaded. The browser is the system's (Debian's ``chromium``, :data:`CHROMIUM`), started with
a fresh profile and every flag that keeps it off the network.
"""

from __future__ import annotations

import base64
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["CHROMIUM", "Browser", "BrowserError", "find_chromium", "screenshot"]

CHROMIUM = "/usr/bin/chromium"  # Debian's package
FLAGS: tuple[str, ...] = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",  # WebGL on the CPU (no GPU here)
    "--use-angle=swiftshader",
    "--hide-scrollbars",
    "--mute-audio",
)


class BrowserError(RuntimeError):
    """The browser did not answer, or answered with an error."""


def find_chromium() -> str | None:
    """The path of a Chromium binary: :data:`CHROMIUM`, else ``chromium`` on the PATH."""
    if os.access(CHROMIUM, os.X_OK):
        return CHROMIUM
    return shutil.which("chromium") or shutil.which("chromium-browser")


class Browser:
    """One headless Chromium and one page in it (a context manager).

    ``console_errors`` collects every console error, uncaught exception and error log entry of
    the page, as text."""

    def __init__(self, width: int = 960, height: int = 640, binary: str | None = None,
                 timeout: float = 60.0) -> None:  # fmt: skip
        exe = binary or find_chromium()
        if exe is None:
            raise BrowserError("no Chromium binary found (apt-get install chromium)")
        self.timeout = float(timeout)
        self.width, self.height = int(width), int(height)
        self.console_errors: list[str] = []
        self.requests: list[str] = []  # every URL the page asked for
        self._profile = tempfile.mkdtemp(prefix="wbj-chromium-")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def _fds() -> None:  # in the child: the pipe ends as fds 3 and 4
            a, b = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        args = [exe, *FLAGS, f"--user-data-dir={self._profile}", "--remote-debugging-pipe",
                f"--window-size={self.width},{self.height}", "about:blank"]  # fmt: skip
        self._proc = subprocess.Popen(
            args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            preexec_fn=_fds, pass_fds=(3, 4),
        )  # fmt: skip
        os.close(to_child_r)
        os.close(from_child_w)
        self._next_id = 0
        self._answers: dict[int, dict] = {}
        self._events: list[dict] = []
        self._cond = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        try:
            target = self._call("Target.createTarget", {"url": "about:blank"})["targetId"]
            self._session = self._call(
                "Target.attachToTarget", {"targetId": target, "flatten": True}
            )["sessionId"]
            for domain in ("Page", "Runtime", "Log", "Network"):
                self.send(f"{domain}.enable")
            self.send("Emulation.setDeviceMetricsOverride", {"width": self.width,
                      "height": self.height, "deviceScaleFactor": 1, "mobile": False})  # fmt: skip
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ the pipe
    def _read(self) -> None:
        buf = b""
        while True:
            try:
                chunk = os.read(self._from_child, 1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cond:
                    self._answers[-1] = {"error": {"message": "the browser closed its pipe"}}
                    self._cond.notify_all()
                return
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                msg = json.loads(raw)
                with self._cond:
                    if "id" in msg:
                        self._answers[msg["id"]] = msg
                    else:
                        self._events.append(msg)
                        self._note(msg)
                    self._cond.notify_all()

    def _note(self, msg: dict) -> None:
        method, params = msg.get("method"), msg.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in params["args"])
            self.console_errors.append(f"console.{params['type']}: {text}")
        elif method == "Runtime.exceptionThrown":
            d = params.get("exceptionDetails", {})
            text = d.get("exception", {}).get("description") or d.get("text", "")
            self.console_errors.append(f"exception: {text}")
        elif method == "Network.requestWillBeSent":
            self.requests.append(params.get("request", {}).get("url", ""))
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            self.console_errors.append(f"log: {params['entry'].get('text', '')}")

    def _call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        with self._cond:
            self._next_id += 1
            ident = self._next_id
        msg: dict[str, Any] = {"id": ident, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_child, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        with self._cond:
            while ident not in self._answers and -1 not in self._answers:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise BrowserError(f"{method}: no answer in {self.timeout:g} s")
                self._cond.wait(left)
            answer = self._answers.pop(ident, None) or self._answers[-1]
        if "error" in answer:
            raise BrowserError(f"{method}: {answer['error'].get('message')}")
        return answer.get("result", {})

    def send(self, method: str, params: dict | None = None) -> dict:
        """One DevTools command to the page; returns its result."""
        return self._call(method, params, self._session)

    # ------------------------------------------------------------------ the page
    def open(self, path: str | os.PathLike[str], ready: str = "true") -> None:
        """Load the local file ``path`` and wait until its load event, then until the
        JavaScript expression ``ready`` is true."""
        with self._cond:
            self._events.clear()
        self.send("Page.navigate", {"url": Path(path).resolve().as_uri()})
        self._wait_event("Page.loadEventFired")
        self.wait_for(ready)

    def _wait_event(self, method: str) -> None:
        deadline = time.monotonic() + self.timeout
        with self._cond:
            while not any(e.get("method") == method for e in self._events):
                left = deadline - time.monotonic()
                if left <= 0:
                    raise BrowserError(f"no {method} in {self.timeout:g} s")
                self._cond.wait(left)

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (promises awaited)."""
        res = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                             "awaitPromise": True})  # fmt: skip
        if "exceptionDetails" in res:
            d = res["exceptionDetails"]
            raise BrowserError(d.get("exception", {}).get("description") or d.get("text"))
        return res.get("result", {}).get("value")

    def wait_for(self, expression: str) -> None:
        """Wait until the JavaScript ``expression`` is truthy."""
        deadline = time.monotonic() + self.timeout
        while not self.evaluate(f"!!({expression})"):
            if time.monotonic() > deadline:
                raise BrowserError(f"{expression!r} not true in {self.timeout:g} s")
            time.sleep(0.05)

    def settle(self, frames: int = 3) -> None:
        """Let the page draw ``frames`` animation frames."""
        self.evaluate(
            f"new Promise(function (done) {{ var n = {int(frames)}; (function f() {{"
            " if (n-- <= 0) { done(true); } else { requestAnimationFrame(f); } })(); })"
        )

    def screenshot(self) -> np.ndarray:
        """(H, W, 3) uint8 the page as drawn now."""
        from PIL import Image

        data = self.send("Page.captureScreenshot", {"format": "png"})["data"]
        image = Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB")
        return np.asarray(image)

    def close(self) -> None:
        """End the browser and remove its profile."""
        proc = getattr(self, "_proc", None)
        if proc is not None and proc.poll() is None:
            try:
                self._call("Browser.close")
            except BrowserError:
                pass
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for fd in (getattr(self, "_to_child", None), getattr(self, "_from_child", None)):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def screenshot(page: str | os.PathLike[str], out: str | os.PathLike[str], t: float | None = None,
               size: Sequence[int] = (960, 640)) -> Path:  # fmt: skip
    """Open the replay ``page``, go to time ``t`` [s] (default: its middle), save a PNG."""
    from PIL import Image

    with Browser(*size) as browser:
        browser.open(page, "window.wbjReplay && window.wbjReplay.ready")
        when = browser.evaluate("wbjReplay.duration") / 2 if t is None else t
        browser.evaluate(f"wbjReplay.seek({float(when)})")
        browser.settle()
        image = browser.screenshot()
    target = Path(out)
    Image.fromarray(image).save(target)
    return target


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        print("usage: python -m wbj.replay.browser PAGE.html OUT.png [T_SECONDS]", file=sys.stderr)
        raise SystemExit(2)
    print(screenshot(sys.argv[1], sys.argv[2], float(sys.argv[3]) if len(sys.argv) == 4 else None))
