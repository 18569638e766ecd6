"""A local, offline HTTP server for the viewer page and one model.

It binds to 127.0.0.1 only, serves nothing but the page, the bundled
``viewer.js``, the model and the buffers and images the model names inside its own
folder (:func:`pgcad.viewer._model.referenced_files`; never the rest of that folder),
and rejects requests whose ``Host`` header is not the loopback address it listens on.
"""

from __future__ import annotations

import mimetypes
import os
import posixpath
import shutil
import sys
import tempfile
import threading
import urllib.parse
import webbrowser
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from pgcad.viewer._model import STATIC_DIR, Model, ViewerError, prepare_model, referenced_files
from pgcad.viewer._page import camera_config, page_html

__all__ = ["HOST", "ViewerServer", "serve"]

#: The only address the viewer server listens on.
HOST = "127.0.0.1"

_TYPES = {
    ".glb": "model/gltf-binary",
    ".gltf": "model/gltf+json",
    ".bin": "application/octet-stream",
    ".js": "text/javascript; charset=utf-8",
    ".png": "image/png",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
    ".webp": "image/webp",
    ".ktx2": "image/ktx2",
}


class _Handler(BaseHTTPRequestHandler):
    server: _Server
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:
        if self.server.verbose:
            super().log_message(format, *args)

    def _send(self, status: int, body: bytes, ctype: str = "text/plain; charset=utf-8") -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _host_ok(self) -> bool:
        port = self.server.server_address[1]
        host = (self.headers.get("Host") or "").lower()
        return host in {f"127.0.0.1:{port}", f"localhost:{port}", "127.0.0.1", "localhost"}

    def do_HEAD(self) -> None:
        self.do_GET()

    def do_GET(self) -> None:
        if not self._host_ok():
            self._send(HTTPStatus.FORBIDDEN, b"forbidden host\n")
            return
        path = urllib.parse.unquote(urllib.parse.urlsplit(self.path).path)
        srv = self.server
        if path in ("/", "/index.html"):
            self._send(HTTPStatus.OK, srv.page.encode("utf-8"), "text/html; charset=utf-8")
        elif path == "/viewer.js":
            self._file(STATIC_DIR / "viewer.js")
        elif path.startswith("/model/"):
            self._file(srv.model_file(path[len("/model/") :]))
        elif path == "/favicon.ico":
            self._send(HTTPStatus.NO_CONTENT, b"")
        else:
            self._send(HTTPStatus.NOT_FOUND, b"not found\n")

    def _file(self, file: Path | None) -> None:
        if file is None or not file.is_file():
            self._send(HTTPStatus.NOT_FOUND, b"not found\n")
            return
        ctype = _TYPES.get(file.suffix.lower()) or (
            mimetypes.guess_type(file.name)[0] or "application/octet-stream"
        )
        self._send(HTTPStatus.OK, file.read_bytes(), ctype)


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = False

    def __init__(self, port: int, model: Model, page: str, verbose: bool) -> None:
        self.model = model
        self.files = referenced_files(model.path)
        self.page = page
        self.verbose = verbose
        super().__init__((HOST, port), _Handler)

    def model_file(self, rel: str) -> Path | None:
        """The model, or a file it references, named ``rel`` (a URL path below the model's
        folder); None for anything else."""
        return self.files.get(posixpath.normpath(rel)) if rel else None


class ViewerServer:
    """The viewer of one model on ``http://127.0.0.1:PORT/``.

    Parameters
    ----------
    path : str or PathLike
        A ``.glb``/``.gltf`` file, or a file that :func:`pgcad.io.read` reads
        (converted to a temporary ``.glb`` first).
    port : int
        Port to listen on; 0 (the default) picks a free one.
    camera : sequence or dict, optional
        Initial camera ``(azimuth, elevation, distance-factor)``, degrees; the
        default is ``(45, 30, 1)``.
    color_by : str, optional
        Label key to colour the shapes by at start.
    verbose : bool
        Log each request to standard error.

    Examples
    --------
    >>> with ViewerServer("model.glb") as server:  # doctest: +SKIP
    ...     print(server.url)
    http://127.0.0.1:41877/
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        port: int = 0,
        camera: Any = None,
        color_by: str | None = None,
        verbose: bool = False,
    ) -> None:
        self._tmp: str | None = None
        source = Path(path)
        if source.suffix.lower() not in (".glb", ".gltf"):
            self._tmp = tempfile.mkdtemp(prefix="pgcad-view-")
        try:
            self.model = prepare_model(source, self._tmp)
            config: dict[str, Any] = {
                "modelUrl": "model/" + urllib.parse.quote(self.model.path.name),
                "camera": camera_config(camera),
                "colorBy": color_by or "material",
            }
            page = page_html(config, script_src="viewer.js", title=f"{source.name} — pgcad")
            if not (STATIC_DIR / "viewer.js").is_file():
                raise ViewerError("the bundled viewer.js is missing: run `bash viewer/build.sh`")
            self._httpd = _Server(port, self.model, page, verbose)
        except BaseException:
            self._cleanup()
            raise
        self._thread: threading.Thread | None = None

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self._httpd.server_address[1])

    @property
    def address(self) -> tuple[str, int]:
        """The ``(host, port)`` the server is bound to (host is always 127.0.0.1)."""
        host, port = self._httpd.server_address[:2]
        return str(host), int(port)

    @property
    def url(self) -> str:
        """The viewer page's URL."""
        return f"http://{HOST}:{self.port}/"

    def start(self) -> ViewerServer:
        """Serve in a background thread and return ``self``.

        Examples
        --------
        >>> import tempfile, urllib.request, pgcad, pgcad.io
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> glb = pgcad.io.write(Path(tempfile.mkdtemp()) / "tri.glb", pgcad.ShapeList([f]))
        >>> server = ViewerServer(glb).start()
        >>> with urllib.request.urlopen(server.url) as page:
        ...     page.status, b"PGCAD_CONFIG" in page.read()
        (200, True)
        >>> server.stop()
        """
        if self._thread is None:
            self._thread = threading.Thread(
                target=self._httpd.serve_forever, name="pgcad-viewer", daemon=True
            )
            self._thread.start()
        return self

    def serve_forever(self) -> None:
        """Serve in this thread until interrupted (Ctrl-C), then clean up.

        Examples
        --------
        >>> ViewerServer("model.glb").serve_forever()  # blocks until Ctrl-C  # doctest: +SKIP
        """
        try:
            self._httpd.serve_forever()
        finally:
            self.stop()

    def stop(self) -> None:
        """Stop serving and remove any converted model.

        Examples
        --------
        >>> import tempfile, pgcad, pgcad.io
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> src = pgcad.io.write(Path(tempfile.mkdtemp()) / "tri.city.json", pgcad.ShapeList([f]))
        >>> server = ViewerServer(src).start()  # converted to a temporary GLB
        >>> converted = server.model.path
        >>> server.stop()
        >>> converted.exists()
        False
        """
        if self._thread is not None:
            self._httpd.shutdown()
            self._thread.join(timeout=5)
            self._thread = None
        self._httpd.server_close()
        self._cleanup()

    def _cleanup(self) -> None:
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def __enter__(self) -> ViewerServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def serve(
    path: str | os.PathLike[str],
    *,
    port: int = 0,
    open_browser: bool = True,
    camera: Any = None,
    color_by: str | None = None,
    verbose: bool = False,
) -> None:
    """Show a model in the browser: serve it on 127.0.0.1 until Ctrl-C.

    This is ``pgcad view PATH``.

    Parameters
    ----------
    path : str or PathLike
        A ``.glb``/``.gltf`` file, or any file :func:`pgcad.io.read` reads.
    port : int
        Port to listen on; 0 (the default) picks a free one.
    open_browser : bool
        Open the page with :mod:`webbrowser`.
    camera : sequence or dict, optional
        Initial camera ``(azimuth, elevation, distance-factor)``.
    color_by : str, optional
        Label key to colour by at start.
    verbose : bool
        Log each request.

    Raises
    ------
    ViewerError
        If the model cannot be found or converted.
    OSError
        If the port is taken.

    Examples
    --------
    >>> serve("city.city.json", color_by="kind")  # blocks until Ctrl-C  # doctest: +SKIP
    pgcad viewer: http://127.0.0.1:...
    """
    server = ViewerServer(path, port=port, camera=camera, color_by=color_by, verbose=verbose)
    # From here on a signal (Ctrl-C, or SIGTERM unwinding through pgcad.cli) may arrive at
    # any point, also just after the URL is printed: the converted model is removed then too.
    try:
        print(f"pgcad viewer: {server.url}  (model {server.model.source.name}; Ctrl-C to stop)")
        sys.stdout.flush()
        if open_browser:
            threading.Timer(0.2, webbrowser.open, args=(server.url,)).start()
        server.serve_forever()
    except KeyboardInterrupt:
        print("\npgcad viewer: stopped")
    finally:
        server.stop()
