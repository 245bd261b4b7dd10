"""The WebXR teleop page's server: static page, one WebSocket for controller messages in and scenes out.

One ``websockets`` server on one port serves ``/`` (the page, needs
``?token=``), the page's script and style, and ``/ws?token=`` (the
socket). It runs its asyncio loop in a background thread; the recorder's
loop reads ``poll()`` and calls ``publish()`` from the main thread.

Security: it binds to 127.0.0.1 unless told otherwise. Any other address is
served over HTTPS only (tls.py; WebXR needs a secure context there). Every
session draws a new token (``secrets``) that the page URL carries; a request
for the page or the socket without it gets 403. Messages above the
WebSocket's frame limit close that connection (the page reconnects); every
other message goes to the recorder, which drops and counts malformed ones.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import queue
import secrets
import socket
import threading
from dataclasses import dataclass
from http import HTTPStatus
from importlib import resources
from urllib.parse import parse_qs, urlsplit

from websockets.asyncio.server import ServerConnection, broadcast, serve
from websockets.datastructures import Headers
from websockets.exceptions import ConnectionClosed
from websockets.http11 import Request, Response

from torchrl_demoaug.teleop import tls
from torchrl_demoaug.teleop.messages import MAX_MESSAGE_BYTES

# Frames above this close the connection inside websockets; smaller oversized ones reach the recorder's counters.
MAX_FRAME_BYTES = 8 * MAX_MESSAGE_BYTES
STATIC_FILES = {"/app.js": "text/javascript", "/style.css": "text/css"}
PAGE = "index.html"


@dataclass
class ServerStats:
    connections: int = 0
    refused: int = 0  # page or socket requests with a wrong or missing token
    ignored: int = 0  # messages from a connection that is not the controlling one


def lan_address() -> str:
    """This machine's address on its default route (no packet is sent)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(("10.255.255.255", 1))
            return probe.getsockname()[0]
        except OSError:
            return "127.0.0.1"


def encode(message: dict) -> str:
    """A message to the page as JSON text, without the spaces json.dumps puts after separators."""
    return json.dumps(message, separators=(",", ":"))


def _static(name: str) -> bytes:
    return resources.files("torchrl_demoaug.teleop").joinpath("web", name).read_bytes()


def _response(status: HTTPStatus, body: bytes, content_type: str) -> Response:
    headers = Headers(
        {
            "Content-Type": content_type,
            "Content-Length": str(len(body)),
            "Cache-Control": "no-store",
            "X-Content-Type-Options": "nosniff",
            # Nothing but this server's own files and socket: the page loads nothing from elsewhere.
            "Content-Security-Policy": "default-src 'self'; connect-src 'self' ws: wss:; img-src 'self' data:",
        }
    )
    return Response(status.value, status.phrase, headers, body)


class WebXRServer:
    """Serves the page; queues the controlling page's messages; streams scenes to every open page.

    ``accept_input=False`` makes it a viewer only (the keyboard or SpaceMouse
    drives, the page shows the sim). The newest connection is the
    controlling one: a page reloaded in the headset takes over at once.
    """

    name = "webxr"

    def __init__(self, hello: dict, host: str = "127.0.0.1", port: int = 8765, accept_input: bool = True):
        self.hello = {**hello, "accept_input": accept_input}
        self.host = host
        self.port = port
        self.accept_input = accept_input
        self.token = secrets.token_urlsafe(16)
        self.stats = ServerStats()
        self.scheme = "https" if tls.needs_tls(host) else "http"
        self.certificate = None
        self._ssl = None
        if self.scheme == "https":
            self._ssl, self.certificate = tls.server_context(self.public_host)
        self._inbox: queue.SimpleQueue = queue.SimpleQueue()
        self._clients: set[ServerConnection] = set()  # touched in the server thread only
        self._controller: ServerConnection | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        self._thread: threading.Thread | None = None
        self._started = threading.Event()
        self._error: BaseException | None = None

    # -- main thread --------------------------------------------------------------
    def start(self) -> WebXRServer:
        self._thread = threading.Thread(target=self._run, name="webxr-server", daemon=True)
        self._thread.start()
        self._started.wait(timeout=30)
        if self._error is not None:
            raise RuntimeError(f"the teleop server could not listen on {self.host}:{self.port}: {self._error}")
        if not self._started.is_set():
            raise RuntimeError("the teleop server did not start within 30 s")
        return self

    @property
    def public_host(self) -> str:
        """The address the headset uses: this machine's LAN address when bound to all interfaces."""
        return lan_address() if self.host in ("0.0.0.0", "::") else self.host

    @property
    def url(self) -> str:
        """The page's address, token included: what the user opens in the headset."""
        shown = self.public_host
        shown = f"[{shown}]" if ":" in shown else shown
        return f"{self.scheme}://{shown}:{self.port}/?token={self.token}"

    def poll(self) -> list[str | bytes]:
        messages = []
        while True:
            try:
                messages.append(self._inbox.get_nowait())
            except queue.Empty:
                return messages

    def publish(self, scene: dict) -> None:
        if self._loop is not None:
            try:
                self._loop.call_soon_threadsafe(self._broadcast, encode(scene))
            except RuntimeError:  # the loop has closed: the server is shutting down, nobody is watching
                pass

    @property
    def closed(self) -> bool:
        return False

    def close(self) -> None:
        if self._loop is not None and self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        if self._thread is not None:
            self._thread.join(timeout=10)

    # -- server thread ------------------------------------------------------------
    def _broadcast(self, text: str) -> None:
        broadcast(self._clients, text)  # skips closing connections; never waits for a slow one

    def _run(self) -> None:
        try:
            asyncio.run(self._serve())
        except (OSError, ValueError) as error:  # the port is taken, the certificate is unusable: start() reports it
            self._error = error
            self._started.set()

    async def _serve(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._stop = asyncio.Event()
        async with serve(
            self._handle,
            self.host,
            self.port,
            process_request=self._process_request,
            ssl=self._ssl,
            max_size=MAX_FRAME_BYTES,
            close_timeout=2,  # a client that does not close its end does not hold up the shutdown
            server_header=None,
        ) as server:
            self.port = server.sockets[0].getsockname()[1]  # the real one when port 0 asked for a free port
            self._started.set()
            await self._stop.wait()

    def _token_ok(self, request: Request) -> bool:
        given = parse_qs(urlsplit(request.path).query).get("token", [""])[0]
        return hmac.compare_digest(given.encode(), self.token.encode())

    def _process_request(self, connection: ServerConnection, request: Request) -> Response | None:
        path = urlsplit(request.path).path
        if path in STATIC_FILES:
            return _response(HTTPStatus.OK, _static(path[1:]), STATIC_FILES[path])
        if path not in ("/", "/index.html", "/ws"):
            return _response(HTTPStatus.NOT_FOUND, b"not found\n", "text/plain")
        if not self._token_ok(request):
            self.stats.refused += 1
            return _response(
                HTTPStatus.FORBIDDEN, b"wrong or missing token: open the URL the recorder printed\n", "text/plain"
            )
        if path == "/ws":
            return None  # go on with the WebSocket handshake
        return _response(HTTPStatus.OK, _static(PAGE), "text/html; charset=utf-8")

    async def _handle(self, connection: ServerConnection) -> None:
        self.stats.connections += 1
        self._clients.add(connection)
        self._controller = connection
        try:
            await connection.send(encode(self.hello))
            async for message in connection:
                if self.accept_input and connection is self._controller:
                    self._inbox.put(message)
                else:
                    self.stats.ignored += 1
        except ConnectionClosed:  # the page went away, or sent a frame above MAX_FRAME_BYTES
            pass
        finally:
            self._clients.discard(connection)
