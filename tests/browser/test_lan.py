"""LAN mode: HTTPS with the generated CA, the one-time token, the Origin check."""

from __future__ import annotations

import asyncio
import re
import ssl
from pathlib import Path

import aiohttp
import pytest

from tests.browser.conftest import run_async, start_server, stop_server


@pytest.fixture(scope="module")
def lan(tmp_path_factory):
    home = tmp_path_factory.mktemp("studio_home")
    s = start_server("--lan", env={"STUDIO_HOME": str(home)}, scheme="https")
    text = "".join(s.output)
    token = re.search(r"\?token=([A-Za-z0-9_\-]+)", text).group(1)
    port = int(re.search(r"https://[^/\s]+:(\d+)/", text).group(1))
    yield s, token, port, Path(home) / "tls" / "ca.crt"
    stop_server(s)


def _ssl(ca: Path) -> ssl.SSLContext:
    ctx = ssl.create_default_context(cafile=str(ca))
    ctx.check_hostname = True
    return ctx


async def _wait_up(url: str, ctx: ssl.SSLContext) -> None:
    for _ in range(150):
        try:
            async with aiohttp.ClientSession() as s, s.get(url, ssl=ctx) as r:
                await r.read()
                return
        except aiohttp.ClientConnectorError:
            await asyncio.sleep(0.2)
    raise AssertionError(f"{url} never answered")


def _newest_code(s) -> str:
    """The pairing code the server printed when the last device signed in."""
    lines = [line for line in s.output if "a device signed in" in line]
    return re.search(r"\?token=([A-Za-z0-9_\-]+)", lines[-1]).group(1)


def test_https_token_and_origin(lan):
    _s, token, port, ca = lan
    base = f"https://127.0.0.1:{port}"
    ctx = _ssl(ca)

    async def go() -> None:
        await _wait_up(base + "/api/health", ctx)
        async with aiohttp.ClientSession() as plain:
            # the CA verifies the server; without the token the answer is 401
            async with plain.get(base + "/api/health", ssl=ctx) as r:
                assert r.status == 401
            # the CA itself is public (a headset fetches it before it can trust anything)
            async with plain.get(base + "/ca.crt", ssl=ctx) as r:
                assert r.status == 200 and b"BEGIN CERTIFICATE" in await r.read()
            # a client that does not trust the CA cannot even connect
            with pytest.raises(aiohttp.ClientConnectorCertificateError):
                async with plain.get(base + "/api/health", ssl=ssl.create_default_context()) as r:
                    pass
            # a wrong token is refused
            async with plain.get(base + "/?token=nope", ssl=ctx, allow_redirects=False) as r:
                assert r.status == 401
        jar = aiohttp.CookieJar(unsafe=True)
        async with aiohttp.ClientSession(cookie_jar=jar) as sess:
            async with sess.get(base + f"/api/health?token={token}", ssl=ctx, allow_redirects=False) as r:
                assert r.status == 302 and "token" not in r.headers["Location"]
            async with sess.get(base + "/api/health", ssl=ctx) as r:
                assert r.status == 200 and (await r.json())["ok"]
            # websockets: the right origin works, another origin is refused
            async with sess.ws_connect(base + "/ui/ws", ssl=ctx, origin=f"https://127.0.0.1:{port}") as ws:
                msg = await ws.receive(timeout=30)
                assert msg.type == aiohttp.WSMsgType.BINARY and msg.data[:4] == b"SF01"
            with pytest.raises(aiohttp.WSServerHandshakeError) as e:
                async with sess.ws_connect(base + "/ui/ws", ssl=ctx, origin="https://evil.example"):
                    pass
            assert e.value.status == 403
            with pytest.raises(aiohttp.WSServerHandshakeError) as e:
                async with sess.ws_connect(
                    base + "/", ssl=ctx, origin="https://evil.example"
                ):  # viser's socket
                    pass
            assert e.value.status == 403

    run_async(go())


def test_pairing_urls_work_once_and_odd_tokens_or_cookies_are_refused(lan):
    s, token, port, ca = lan
    base = f"https://127.0.0.1:{port}"
    ctx = _ssl(ca)

    async def status(sess: aiohttp.ClientSession, path: str, **kw) -> int:
        async with sess.get(base + path, ssl=ctx, allow_redirects=False, **kw) as r:
            await r.read()
            return r.status

    async def go() -> None:
        await _wait_up(base + "/api/health", ctx)
        async with aiohttp.ClientSession() as plain:
            await status(plain, f"/api/health?token={token}")  # spend it (if the test above did not)
        async with aiohttp.ClientSession() as plain:
            assert await status(plain, f"/api/health?token={token}") == 401  # one-time: spent
            for odd in ("%C3%A9" * 43, "%ED%A0%80", "%00", "%FF"):  # non-ASCII, a lone surrogate, bytes
                assert await status(plain, "/api/health?token=" + odd) == 401, odd
            for cookie in ("studio_token=\u00e9\u00e9", "studio_token=" + token, "studio_token="):
                assert await status(plain, "/api/health", headers={"Cookie": cookie}) == 401, cookie
        code = _newest_code(s)  # printed when the last device signed in
        jar = aiohttp.CookieJar(unsafe=True)
        async with aiohttp.ClientSession(cookie_jar=jar) as sess:
            assert await status(sess, f"/xr/?token={code}") == 302
            assert await status(sess, "/api/health") == 200
            # signed in, from a rebinding name, or a page of another site: still refused
            assert await status(sess, "/api/health", headers={"Host": f"evil.example:{port}"}) == 403
            async with sess.post(
                base + "/api/record",
                data=b'{"cmd": "start"}',
                ssl=ctx,
                headers={"Origin": "https://evil.example"},
            ) as r:
                assert r.status == 403 and (await r.json())["reason"] == "origin"
        async with aiohttp.ClientSession() as other:
            assert await status(other, f"/xr/?token={code}") == 401  # that code is spent too
        assert "Traceback" not in "".join(s.output)

    run_async(go())


def test_the_headset_panel_shows_a_fresh_code_once_its_code_is_spent(lan, browser):
    s, _token, port, ca = lan
    base = f"https://127.0.0.1:{port}"
    run_async(_wait_up(base + "/api/health", _ssl(ca)))
    if not any("a device signed in" in line for line in s.output):  # run alone: sign a device in
        run_async(_sign_in(base + f"/?token={_token}", _ssl(ca)))
    ctx = browser.new_context(viewport={"width": 1280, "height": 800}, ignore_https_errors=True)
    try:
        page = ctx.new_page()
        page.goto(f"{base}/?token={_newest_code(s)}")
        page.wait_for_function("document.getElementById('studio-client') !== null", timeout=60000)
        # dispatched in the page: a real click waits on a renderer a busy machine keeps slow
        page.get_by_text("Headset (LAN)").first.dispatch_event("click")
        shown = page.get_by_text("signs in one device, once").first
        shown.wait_for(timeout=20000)
        code = re.search(r"\?token=([A-Za-z0-9_\-]+)", shown.inner_text()).group(1)
        run_async(_sign_in(base + f"/xr/?token={code}", _ssl(ca)))  # the headset scans it
        page.wait_for_function(
            "(c) => [...document.querySelectorAll('*')].some((e) => e.childElementCount === 0 && "
            "e.textContent.includes('?token=') && !e.textContent.includes(c))",
            arg=code,
            timeout=20000,
        )
    finally:
        ctx.close()


async def _sign_in(url: str, ctx: ssl.SSLContext) -> None:
    async with aiohttp.ClientSession() as sess, sess.get(url, ssl=ctx, allow_redirects=False) as r:
        assert r.status == 302, r.status
