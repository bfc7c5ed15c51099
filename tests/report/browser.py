"""Headless Chromium driven over the DevTools protocol on a pipe (no network port, no extra package).

``check_page(url)`` opens a page in a fresh browser with a fresh profile and returns what the report
tests check: the console and log errors (script errors, refused loads, CSP violations), every image's
state in the page (``complete`` and ``naturalWidth``), the bounding box of chosen elements, a
screenshot of the first screen and the page printed to PDF.

Chromium is started with the flags that make it run on this machine's closed network
(``--disable-background-networking`` etc.); messages are NUL-terminated JSON on fds 3 (to the browser)
and 4 (from it), as ``--remote-debugging-pipe`` defines.
"""
from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--remote-debugging-pipe")
VIEWPORT = (1280, 900)


def chromium() -> str | None:
    """The Chromium executable on PATH, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


@dataclass
class PageCheck:
    """What the browser saw."""

    errors: list = field(default_factory=list)      # console / log / exception entries of level error
    messages: list = field(default_factory=list)    # every log and console entry (text)
    images: list = field(default_factory=list)      # [{"complete": bool, "naturalWidth": int, "alt": str}]
    boxes: dict = field(default_factory=dict)       # selector -> {"top", "bottom", "left", "right"} or None
    viewport_height: int = 0
    screenshot_png: bytes = b""
    pdf: bytes = b""
    print_media_sections: int = 0                   # sections with break-before: page under print media
    page_rules: list = field(default_factory=list)  # the @page rules as the browser parsed them (cssText)


class _Pipe:
    def __init__(self, executable: str, profile: str):
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def wire():   # in the child, before exec: the protocol's fds 3 and 4
            os.dup2(to_browser_r, 3)
            os.dup2(from_browser_w, 4)

        self.proc = subprocess.Popen([executable, *FLAGS, f"--user-data-dir={profile}", "about:blank"],
                                     preexec_fn=wire, pass_fds=(3, 4), stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer = b""
        self._id = 0
        self.events = []

    def send(self, method: str, params=None, session=None, timeout: float = 60.0) -> dict:
        self._id += 1
        message = {"id": self._id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        reply = self.wait(lambda m: m.get("id") == self._id, timeout)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    def wait(self, predicate, timeout: float = 60.0) -> dict:
        import select
        deadline = time.monotonic() + timeout
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                message = json.loads(raw)
                if predicate(message):
                    return message
                self.events.append(message)
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer from the browser")
            ready, _, _ = select.select([self._from_browser], [], [], left)
            if ready:
                chunk = os.read(self._from_browser, 1 << 20)
                if not chunk:
                    raise RuntimeError("the browser closed the pipe")
                self._buffer += chunk

    def close(self):
        try:
            self.send("Browser.close", timeout=10)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)


IMAGES = ("JSON.stringify([...document.images].map(i => ({complete: i.complete, naturalWidth: i.naturalWidth, "
          "alt: i.alt})))")
BOX = """JSON.stringify(Object.fromEntries(%s.map(s => { const e = document.querySelector(s);
  if (!e) return [s, null]; const r = e.getBoundingClientRect();
  return [s, {top: r.top, bottom: r.bottom, left: r.left, right: r.right}]; })))"""


def check_page(url: str, selectors=(), executable: str | None = None, timeout: float = 90.0) -> PageCheck:
    """Load a page in headless Chromium and collect what the tests check (see the module docstring)."""
    executable = executable or chromium()
    if executable is None:
        raise FileNotFoundError("chromium not found")
    profile = tempfile.mkdtemp(prefix="report-chromium-")
    pipe = _Pipe(executable, profile)
    out = PageCheck()
    try:
        target = pipe.send("Target.createTarget", {"url": "about:blank"}, timeout=timeout)["targetId"]
        session = pipe.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page.enable", "Runtime.enable", "Log.enable"):
            pipe.send(domain, session=session)
        width, height = VIEWPORT
        pipe.send("Emulation.setDeviceMetricsOverride", {"width": width, "height": height, "deviceScaleFactor": 1,
                                                         "mobile": False}, session=session)
        pipe.send("Page.navigate", {"url": url}, session=session)
        pipe.wait(lambda m: m.get("method") == "Page.loadEventFired", timeout)

        def evaluate(expression):
            result = pipe.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                    "awaitPromise": True}, session=session)
            return json.loads(result["result"]["value"])

        evaluate("JSON.stringify(Promise.all([...document.images].map(i => i.decode().catch(() => null))).then"
                 "(() => 1))")
        out.images = evaluate(IMAGES)
        out.boxes = evaluate(BOX % json.dumps(list(selectors)))
        out.viewport_height = evaluate("JSON.stringify(window.innerHeight)")
        out.screenshot_png = base64.b64decode(pipe.send("Page.captureScreenshot", {"format": "png"},
                                                        session=session)["data"])
        pipe.send("Emulation.setEmulatedMedia", {"media": "print"}, session=session)
        out.print_media_sections = evaluate(
            "JSON.stringify([...document.querySelectorAll('section')].filter(s => "
            "getComputedStyle(s).breakBefore === 'page').length)")
        out.page_rules = evaluate(
            "JSON.stringify([...document.styleSheets].flatMap(s => [...s.cssRules]).filter(r => r instanceof "
            "CSSPageRule).map(r => r.cssText))")
        pipe.send("Emulation.setEmulatedMedia", {"media": ""}, session=session)
        out.pdf = base64.b64decode(pipe.send("Page.printToPDF", {"printBackground": True, "preferCSSPageSize": True},
                                             session=session, timeout=timeout)["data"])
    finally:
        pipe.close()
        shutil.rmtree(profile, ignore_errors=True)
    for event in pipe.events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Log.entryAdded":
            entry = params["entry"]
            out.messages.append(f"{entry.get('level')}: {entry.get('text')}")
            if entry.get("level") == "error":
                out.errors.append(entry.get("text"))
        elif method == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in params.get("args", []))
            out.messages.append(f"console.{params.get('type')}: {text}")
            if params.get("type") in ("error", "assert"):
                out.errors.append(text)
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            out.errors.append(details.get("exception", {}).get("description") or details.get("text"))
    return out
