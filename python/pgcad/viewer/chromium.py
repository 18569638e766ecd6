"""Headless Chromium driven directly over its DevTools pipe: no Playwright, no extra package.

Chromium started with ``--remote-debugging-pipe`` reads DevTools protocol commands
(JSON, each ended by a NUL byte) on file descriptor 3 and writes replies and events on
descriptor 4. That is all :func:`pgcad.viewer.render` needs: open the viewer page, wait
until it says the model is drawn (``window.pgcadReady``), evaluate a snapshot. No
debugging port is opened, so no other process can reach the browser.
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time
from typing import Any

from pgcad.viewer._model import ViewerError

__all__ = ["HeadlessChromium"]


class HeadlessChromium:
    """One headless Chromium process and one page, driven over the DevTools pipe.

    Parameters
    ----------
    executable : str
        The browser (see :func:`pgcad.viewer.find_chromium`).
    args : sequence of str
        Extra command-line flags (e.g. :data:`pgcad.viewer.CHROMIUM_ARGS`).
    size : (int, int)
        Viewport width and height in CSS pixels (device scale factor 1).
    timeout : float
        Seconds to wait for the browser's start and for each command.

    Examples
    --------
    >>> with HeadlessChromium("/usr/bin/chromium", size=(320, 240)) as b:  # doctest: +SKIP
    ...     b.navigate("data:text/html,<p>hi</p>")
    ...     b.evaluate("document.body.textContent")
    'hi'
    """

    def __init__(
        self,
        executable: str,
        args: tuple[str, ...] | list[str] = (),
        *,
        size: tuple[int, int] = (1024, 768),
        timeout: float = 60.0,
    ) -> None:
        self.timeout = float(timeout)
        self._profile = tempfile.mkdtemp(prefix="pgcad-chromium-")
        self._replies: queue.Queue[dict[str, Any] | None] = queue.Queue()
        self._next_id = 0
        self._session: str | None = None
        w, h = (int(v) for v in size)
        cmd_r, cmd_w = os.pipe()  # we write commands, Chromium reads them on fd 3
        out_r, out_w = os.pipe()  # Chromium writes on fd 4, we read

        def to_fds_3_and_4() -> None:  # in the child, before exec
            os.dup2(cmd_r, 3)
            os.dup2(out_w, 4)

        try:
            self._proc = subprocess.Popen(
                [
                    executable,
                    "--headless",
                    "--remote-debugging-pipe",
                    f"--user-data-dir={self._profile}",
                    f"--window-size={w},{h}",
                    "--hide-scrollbars",
                    "--mute-audio",
                    *args,
                    "about:blank",
                ],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                pass_fds=(3, 4),
                preexec_fn=to_fds_3_and_4,
            )
        except OSError as exc:
            for fd in (cmd_r, cmd_w, out_r, out_w):
                os.close(fd)
            shutil.rmtree(self._profile, ignore_errors=True)
            raise ViewerError(f"could not start {executable}: {exc.strerror or exc}") from exc
        os.close(cmd_r)
        os.close(out_w)
        self._out = os.fdopen(cmd_w, "wb", buffering=0)
        self._in = os.fdopen(out_r, "rb", buffering=0)
        self._reader = threading.Thread(target=self._read_loop, name="pgcad-cdp", daemon=True)
        self._reader.start()
        try:
            target = self.send("Target.createTarget", url="about:blank")
            att = self.send("Target.attachToTarget", targetId=target["targetId"], flatten=True)
            self._session = att["sessionId"]
            self.resize((w, h))
            self.send("Page.enable")
        except BaseException:
            self.close()
            raise

    def _read_loop(self) -> None:
        buf = b""
        try:
            while True:
                chunk = self._in.read(1 << 16)
                if not chunk:
                    break
                buf += chunk
                while b"\0" in buf:
                    msg, buf = buf.split(b"\0", 1)
                    with contextlib.suppress(ValueError):
                        data = json.loads(msg)
                        if "id" in data:
                            self._replies.put(data)
        except OSError:
            pass
        self._replies.put(None)  # the browser is gone

    def send(self, method: str, **params: Any) -> dict[str, Any]:
        """Send one DevTools command (to the page once attached) and return its result.

        Raises
        ------
        ViewerError
            If the browser replies with an error, exits, or does not reply in time.

        Examples
        --------
        >>> from pgcad.viewer import CHROMIUM_ARGS, find_chromium
        >>> exe = find_chromium()  # the examples run where a Chromium is installed
        >>> if exe:
        ...     with HeadlessChromium(exe, CHROMIUM_ARGS) as b:
        ...         version = b.send("Browser.getVersion")
        ...         assert "Chrome" in version["product"] and version["protocolVersion"]
        """
        self._next_id += 1
        mid = self._next_id
        msg: dict[str, Any] = {"id": mid, "method": method, "params": params}
        if self._session is not None and not method.startswith(("Target.", "Browser.")):
            msg["sessionId"] = self._session
        try:
            self._out.write(json.dumps(msg).encode("utf-8") + b"\0")
        except OSError as exc:
            raise ViewerError(f"the browser is gone ({method}): {exc}") from exc
        deadline = time.monotonic() + self.timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise ViewerError(f"the browser did not answer {method} within {self.timeout} s")
            try:
                reply = self._replies.get(timeout=left)
            except queue.Empty:
                continue
            if reply is None:
                code = self._proc.poll()
                raise ViewerError(f"the browser exited during {method} (exit code {code})")
            if reply.get("id") != mid:
                continue
            if "error" in reply:
                raise ViewerError(f"{method}: {reply['error'].get('message', reply['error'])}")
            return dict(reply.get("result", {}))

    def resize(self, size: tuple[int, int]) -> None:
        """Set the viewport to ``(width, height)`` CSS pixels, device scale factor 1.

        Examples
        --------
        >>> from pgcad.viewer import CHROMIUM_ARGS, find_chromium
        >>> exe = find_chromium()  # the examples run where a Chromium is installed
        >>> if exe:
        ...     with HeadlessChromium(exe, CHROMIUM_ARGS, size=(320, 240)) as b:
        ...         b.resize((200, 100))
        ...         assert b.evaluate("[innerWidth, innerHeight]") == [200, 100]
        """
        w, h = (int(v) for v in size)
        self.send(
            "Emulation.setDeviceMetricsOverride",
            width=w,
            height=h,
            deviceScaleFactor=1,
            mobile=False,
        )

    def navigate(self, url: str) -> None:
        """Load ``url`` in the page (returns when the navigation has started).

        Examples
        --------
        >>> from pgcad.viewer import CHROMIUM_ARGS, find_chromium
        >>> exe = find_chromium()  # the examples run where a Chromium is installed
        >>> if exe:
        ...     with HeadlessChromium(exe, CHROMIUM_ARGS) as b:
        ...         b.navigate("data:text/html,<p>hi</p>")
        ...         b.wait_for("document.body && document.body.textContent")
        ...         assert b.evaluate("document.body.textContent") == "hi"
        """
        res = self.send("Page.navigate", url=url)
        if res.get("errorText"):
            raise ViewerError(f"could not load {url}: {res['errorText']}")

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (promises are awaited).

        Raises
        ------
        ViewerError
            If the expression throws.

        Examples
        --------
        >>> from pgcad.viewer import CHROMIUM_ARGS, find_chromium
        >>> exe = find_chromium()  # the examples run where a Chromium is installed
        >>> if exe:
        ...     with HeadlessChromium(exe, CHROMIUM_ARGS) as b:
        ...         assert b.evaluate("new Promise((ok) => setTimeout(() => ok(6 * 7), 10))") == 42
        """
        res = self.send(
            "Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True
        )
        if "exceptionDetails" in res:
            d = res["exceptionDetails"]
            text = (d.get("exception") or {}).get("description") or d.get("text", "error")
            raise ViewerError(f"JavaScript error: {str(text).splitlines()[0]}")
        return res.get("result", {}).get("value")

    def wait_for(self, expression: str, timeout: float | None = None) -> None:
        """Poll a JavaScript expression until it is truthy.

        Raises
        ------
        ViewerError
            If it is still falsy after ``timeout`` seconds (default: the browser's).

        Examples
        --------
        >>> from pgcad.viewer import CHROMIUM_ARGS, find_chromium
        >>> exe = find_chromium()  # the examples run where a Chromium is installed
        >>> if exe:
        ...     with HeadlessChromium(exe, CHROMIUM_ARGS) as b:
        ...         b.navigate("data:text/html,<script>setTimeout(() => done = true, 50)</script>")
        ...         b.wait_for("window.done === true", timeout=10)  # no error: it became true
        """
        limit = self.timeout if timeout is None else float(timeout)
        deadline = time.monotonic() + limit
        while not self.evaluate(f"!!({expression})"):
            if time.monotonic() > deadline:
                raise ViewerError(f"timed out after {limit} s waiting for {expression}")
            time.sleep(0.05)

    def close(self) -> None:
        """End the browser and remove its temporary profile.

        Examples
        --------
        >>> from pgcad.viewer import CHROMIUM_ARGS, find_chromium
        >>> exe = find_chromium()  # the examples run where a Chromium is installed
        >>> if exe:
        ...     b = HeadlessChromium(exe, CHROMIUM_ARGS)
        ...     b.close()  # ends the browser, removes its profile
        ...     b.close()  # again: nothing left to do
        """
        with contextlib.suppress(ViewerError, OSError):
            if self._proc.poll() is None:
                self._session = None
                self._out.write(json.dumps({"id": 0, "method": "Browser.close"}).encode() + b"\0")
        with contextlib.suppress(OSError):
            self._out.close()
        try:
            self._proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        with contextlib.suppress(OSError):
            self._in.close()
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> HeadlessChromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
