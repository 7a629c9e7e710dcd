"""The dashboard's server: static files, and one WebSocket per page that carries the live state out
at a bounded rate and the operator's commands in.

The page must never slow the pipeline. The pipeline's side is a :class:`StateSource` whose
``snapshot()`` returns a copy of the current state (cheap, under the pipeline's own lock); the
server takes one snapshot per tick, encodes it once, and hands it to every page through a
one-frame slot. A page acknowledges each state once it has drawn it (``{"type": "ack"}``), and
gets the next only then: a page that is slow or stalled finds its slot overwritten and only loses
frames, and no backlog builds up in the socket or the browser (replies to commands are not held
behind one).

Only this run's pages are heard (:mod:`hapsuit.dashboard.access`): a WebSocket is accepted from
the server's own origin with this run's token (from the URL ``hapsuit run`` prints, or the cookie
set from it); any other is refused before it is upgraded, logged and counted. The operator's page
commands; a viewer's (``viewers=True``) watches, and its one command is the e-stop.

State schema (server to page, ``{"type": "state", ...}``) and commands (page to server,
``{"type": "command", "name": ..., ...}``) are documented in ``spec/dashboard.md``.
"""

from __future__ import annotations

import asyncio
import json
import logging
import socket
import threading
from collections import Counter
from pathlib import Path
from typing import Protocol

from aiohttp import WSMsgType, web

from hapsuit.dashboard.access import OPERATOR, VIEWER, VIEWER_COMMANDS, Access, is_loopback
from hapsuit.robots.model import assets_dir as robot_assets_dir

log = logging.getLogger(__name__)

REPO_ROOT = Path(__file__).resolve().parents[3]  # the source tree: web/ lives beside python/
#: What a page sends once it has drawn a state (exactly this text).
ACK = '{"type":"ack"}'
COMMANDS = ("engage", "disengage", "toggle", "estop", "release_estop", "calibrate_start", "calibrate_retry",
            "recalibrate_n", "save_calibration", "load_calibration", "record_start", "record_stop")


class StateSource(Protocol):
    """What the dashboard needs of the live system."""

    def snapshot(self) -> dict:
        """A JSON-serialisable copy of the current state (spec/dashboard.md)."""

    def command(self, cmd: dict) -> dict:
        """Carries out one operator command; returns ``{"ok": bool, "message": str}``."""


class _Page:
    """One connected page: its socket, its role, and the one-frame slot its sender drains."""

    def __init__(self, ws: web.WebSocketResponse, role: str):
        self.ws = ws
        self.role = role
        self.frame: str | None = None
        self.ready = asyncio.Event()
        self.acked = asyncio.Event()
        self.acked.set()
        self.dropped = 0

    def offer(self, frame: str) -> None:
        if self.frame is not None:
            self.dropped += 1  # the page has not taken the previous frame yet: it is replaced
        self.frame = frame
        self.ready.set()

    async def drain(self) -> None:
        while not self.ws.closed:
            await self.acked.wait()
            await self.ready.wait()
            self.ready.clear()
            frame, self.frame = self.frame, None
            if frame is not None:
                self.acked.clear()
                await self.ws.send_str(frame)


class Dashboard:
    """Serves the page on ``host:port`` (loopback unless told otherwise) and streams ``source``;
    ``viewers``: also accept read-only pages, by a second token (:attr:`viewer_url`)."""

    def __init__(self, source: StateSource, host: str = "127.0.0.1", port: int = 8080,
                 rate_hz: float = 30.0, web_dir: Path | None = None, assets_dir: Path | None = None,
                 viewers: bool = False):
        if not 1.0 <= rate_hz <= 60.0:
            raise ValueError(f"dashboard rate {rate_hz} Hz: expected 1 to 60 Hz")
        self.source = source
        self.host, self.port = host, port
        self.access = Access(host, viewers=viewers)
        self.period_s = 1.0 / rate_hz
        self.web_dir = Path(web_dir) if web_dir else REPO_ROOT / "web"
        self.assets_dir = Path(assets_dir) if assets_dir else robot_assets_dir()
        vendor = self.web_dir / "node_modules"
        if not (vendor / "three" / "build" / "three.module.js").exists():
            raise FileNotFoundError(f"{vendor}: the page's libraries are not installed (run `make web`)")
        self.pages: set[_Page] = set()
        self.frames_sent = 0
        #: Refused page loads and sockets, by reason: "origin" (not this server's page), "secret".
        self.refused: Counter[str] = Counter()
        self._runner: web.AppRunner | None = None
        self._ticker: asyncio.Task | None = None

    def _app(self) -> web.Application:
        app = web.Application()
        app.router.add_get("/", self._index)
        app.router.add_get("/config.json", self._config)
        app.router.add_get("/ws", self._socket)
        app.router.add_static("/src", self.web_dir / "src")
        app.router.add_get("/style.css", self._style)
        app.router.add_static("/vendor/three", self.web_dir / "node_modules" / "three")
        app.router.add_static("/vendor/urdf-loader", self.web_dir / "node_modules" / "urdf-loader")
        app.router.add_static("/assets", self.assets_dir)
        return app

    @property
    def cookie_name(self) -> str:
        """One cookie per port: a browser sends a host's cookies to all its ports."""
        return f"hapsuit_token_{self.port}"

    def _presented(self, request: web.Request) -> str | None:
        """The token a request presents: in its URL (``?token=``), else its cookie."""
        token = request.query.get("token")
        return token if token is not None else request.cookies.get(self.cookie_name)

    def _refuse(self, request: web.Request, reason: str, why: str) -> web.Response:
        self.refused[reason] += 1
        log.warning("dashboard: refused %s %s from %s: %s", request.method, request.path, request.remote, why)
        return web.Response(status=403, text=f"hapsuit dashboard: refused: {why}\n")

    async def _index(self, request: web.Request) -> web.StreamResponse:
        """The page, for this run's token (in the URL: kept as an HttpOnly, SameSite=Strict cookie
        for its socket and reloads) or its cookie; nothing else is given it."""
        token = request.query.get("token")
        if self.access.role(self._presented(request)) is None:
            return self._refuse(request, "secret", "no token or a wrong one: open the URL `hapsuit run --dashboard` "
                                "printed (it carries this run's token)")
        page = web.FileResponse(self.web_dir / "index.html", headers={
            "Cache-Control": "no-store", "Referrer-Policy": "no-referrer", "X-Frame-Options": "DENY",
            "Content-Security-Policy": "frame-ancestors 'none'"})
        if token is not None:
            page.set_cookie(self.cookie_name, token, httponly=True, samesite="Strict", path="/")
        return page

    async def _style(self, _request: web.Request) -> web.FileResponse:
        return web.FileResponse(self.web_dir / "style.css")

    async def _config(self, _request: web.Request) -> web.Response:
        meshes = sorted(p.stem for p in (self.assets_dir / "robots" / "baxter" / "meshes").glob("*.STL"))
        return web.json_response({"urdf_url": "/assets/robots/baxter/baxter.urdf",
                                  "mesh_url": "/assets/robots/baxter/meshes", "meshes": meshes})

    async def _socket(self, request: web.Request) -> web.StreamResponse:
        why = self.access.origin_refusal(request.headers.get("Origin"), request.headers.get("Host"), self.port)
        if why is not None:
            return self._refuse(request, "origin", why)
        role = self.access.role(self._presented(request))
        if role is None:
            return self._refuse(request, "secret", "no token or a wrong one")
        ws = web.WebSocketResponse(heartbeat=10.0)
        await ws.prepare(request)
        page = _Page(ws, role)
        self.pages.add(page)  # counted from here; its first frame goes out after the hello
        sender = None
        try:
            await ws.send_str(json.dumps({"type": "hello", "role": role}))
            sender = asyncio.ensure_future(page.drain())
            async for msg in ws:
                if msg.type != WSMsgType.TEXT:
                    continue
                if msg.data == ACK:
                    page.acked.set()
                else:
                    await ws.send_str(json.dumps(self._command(msg.data, role)))
        finally:
            self.pages.discard(page)
            if sender:
                sender.cancel()
        return ws

    def _command(self, text: str, role: str) -> dict:
        try:
            cmd = json.loads(text)
        except json.JSONDecodeError as e:
            return {"type": "reply", "ok": False, "changed": False, "message": f"not JSON: {e}"}
        name = cmd.get("name") if isinstance(cmd, dict) else None
        if not isinstance(cmd, dict) or cmd.get("type") != "command" or name not in COMMANDS:
            return {"type": "reply", "ok": False, "changed": False, "name": name,
                    "message": f"unknown command {name!r}; expected one of {', '.join(COMMANDS)}"}
        if role != OPERATOR and name not in VIEWER_COMMANDS:
            return {"type": "reply", "ok": False, "changed": False, "name": name,
                    "message": f"this page only watches: {name} is the operator's (a viewer may give the e-stop)"}
        try:
            reply = self.source.command(cmd)
        except Exception as e:  # a failing command must not take the page's connection down
            log.exception("dashboard command %s failed", name)
            reply = {"ok": False, "changed": False, "message": str(e)}
        return {"type": "reply", "name": name, **reply}

    def _access_state(self) -> dict:
        """Who watches, and how many were refused: shown on the operator's page."""
        roles = Counter(p.role for p in self.pages)
        return {"pages": {OPERATOR: roles[OPERATOR], VIEWER: roles[VIEWER]}, "refused": dict(self.refused)}

    async def _tick(self) -> None:
        loop = asyncio.get_running_loop()
        next_t = loop.time()
        while True:
            if self.pages:
                frame = json.dumps({"type": "state", **self.source.snapshot(), "dashboard": self._access_state()})
                for page in list(self.pages):
                    page.offer(frame)
                self.frames_sent += 1
            next_t += self.period_s
            await asyncio.sleep(max(0.0, next_t - loop.time()))

    async def start(self) -> None:
        self._runner = web.AppRunner(self._app(), access_log=None)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.host, self.port)
        await site.start()
        if self.port == 0:  # an ephemeral port was asked for: report the one given
            self.port = site._server.sockets[0].getsockname()[1]
        self._ticker = asyncio.ensure_future(self._tick())

    async def stop(self) -> None:
        if self._ticker:
            self._ticker.cancel()
        for page in list(self.pages):
            await page.ws.close()
        if self._runner:
            await self._runner.cleanup()

    def _base_url(self) -> str:
        name = socket.gethostname() if self.access.wildcard else self.host
        return f"http://{f'[{name}]' if ':' in name else name}:{self.port}/"

    @property
    def url(self) -> str:
        """The operator's URL: it carries this run's token."""
        return f"{self._base_url()}?token={self.access.operator_token}"

    @property
    def viewer_url(self) -> str | None:
        """A viewer's URL (watch, e-stop only), None unless viewers are allowed."""
        token = self.access.viewer_token
        return f"{self._base_url()}?token={token}" if token else None

    def banner(self) -> list[str]:
        """What ``hapsuit run`` prints at start: the URLs, and what listening off loopback means."""
        lines = [f"dashboard: {self.url}  (this run's token: only pages opened from this URL command)"]
        if self.viewer_url:
            lines.append(f"dashboard viewers (watch, e-stop only): {self.viewer_url}")
        if not is_loopback(self.host):
            lines.append(f"dashboard: listening on {self.host or 'every address'}, off loopback: reachable from the "
                         "network, and only with the token; plain HTTP carries the token unencrypted (prefer "
                         f"loopback and an SSH tunnel: ssh -L {self.port}:127.0.0.1:{self.port} THIS_HOST)")
        return lines

    def start_in_thread(self) -> "DashboardThread":
        """Runs the server on its own thread and event loop (for a synchronous caller)."""
        return DashboardThread(self)


class DashboardThread:
    """A dashboard served from a background thread; ``stop()`` ends it."""

    def __init__(self, dashboard: Dashboard):
        self.dashboard = dashboard
        self.loop = asyncio.new_event_loop()
        started = threading.Event()
        self.error: BaseException | None = None

        def run() -> None:
            asyncio.set_event_loop(self.loop)
            try:
                self.loop.run_until_complete(dashboard.start())
            except BaseException as e:  # reported to the caller below
                self.error = e
                started.set()
                return
            started.set()
            self.loop.run_forever()

        self.thread = threading.Thread(target=run, name="hapsuit-dashboard", daemon=True)
        self.thread.start()
        started.wait(10.0)
        if self.error:
            raise self.error

    def stop(self) -> None:
        fut = asyncio.run_coroutine_threadsafe(self.dashboard.stop(), self.loop)
        fut.result(10.0)
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(10.0)
