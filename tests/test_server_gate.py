"""Who may act and from where, without a server: the gate, this server's own names, the bind
check, LAN pairing, typed commands."""

from __future__ import annotations

import pytest

from studio.errors import InputError, StudioError
from studio.server.commands import RecordCommand, parse
from studio.server.control import MAX_API_ACTORS, Action, Control, Refused
from studio.server.origin import OwnNames, bind_host
from studio.server.pairing import Pairing


# -- the gate -------------------------------------------------------------------------------
def test_only_the_holder_acts_and_anyone_known_may_take_control() -> None:
    c = Control()
    a, b = c.issue("ui", "browser {n}", 3), c.issue("xr", "headset {n}")
    assert (a.key, a.label, b.key) == ("ui:3", "browser 3", "xr:0")
    assert c.claim_if_free(a) and not c.claim_if_free(b)
    c.allow(a, Action.RECORD)
    with pytest.raises(Refused) as e:
        c.allow(b, Action.RECORD)
    assert e.value.reason == "not_in_control" and "browser 3 controls" in str(e.value)
    for who in (b, None):  # a watcher, and a request that proves nobody
        for action in Action:
            if action is not Action.TAKE:
                assert not c.may(who, action), (who, action)
    c.take(b)
    assert c.is_holder(b) and not c.may(a, Action.LOOK) and c.may(b, Action.LOOK)
    assert c.refused.as_dict()["record"] == {"not_in_control": 3}


def test_nobody_takes_control_without_an_identity_and_none_can_be_made_up() -> None:
    c = Control()
    with pytest.raises(Refused):
        c.take(None)
    real = c.issue("ui", "browser {n}", 0)
    c.take(real)
    from dataclasses import replace

    forged = replace(real, credential="guessed")  # same key, not issued: refused
    with pytest.raises(Refused) as e:
        c.allow(forged, Action.RECORD)
    assert e.value.reason == "unknown_actor"


def test_credentials_prove_who_and_stop_working_when_the_client_leaves() -> None:
    c = Control()
    a, b = c.issue("ui", "browser {n}", 0), c.issue("ui", "browser {n}", 1)
    assert c.actor(a.credential) is a and c.actor(b.credential) is b
    for bad in (None, "", "ui:0", "0", a.credential[:-1], "é" * 20, "\ud800", "\x00"):
        assert c.actor(bad) is None, bad
    c.take(a)
    c.forget(a)
    assert c.actor(a.credential) is None and c.holder is None
    with pytest.raises(Refused):
        c.allow(a, Action.LOOK)


def test_hand_over_goes_only_from_the_holder_to_a_known_client() -> None:
    c = Control()
    a, b = c.issue("api", "API {n}"), c.issue("xr", "headset {n}")
    c.take(a)
    with pytest.raises(Refused):
        c.hand_over(b, a.key)  # a watcher cannot move control around
    with pytest.raises(Refused) as e:
        c.hand_over(a, "xr:99")
    assert e.value.reason == "unknown_actor"
    c.hand_over(a, b.key)
    assert c.is_holder(b)


def test_api_clients_are_bounded_and_the_holder_is_kept() -> None:
    c = Control()
    first = c.issue("api", "API {n}")
    c.take(first)
    others = [c.issue("api", "API {n}") for _ in range(3 * MAX_API_ACTORS)]
    assert c.actor(first.credential) is first  # holds control: kept
    assert c.actor(others[0].credential) is None and c.actor(others[-1].credential) is others[-1]


def test_commands_are_typed_at_the_edge() -> None:
    assert parse(RecordCommand, "discard") is RecordCommand.DISCARD
    with pytest.raises(InputError, match=r"^command: unknown record command 'START'; commands: status"):
        parse(RecordCommand, "START")


# -- from where -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "host", ["localhost:8012", "127.0.0.1:8012", "[::1]:8012", "LOCALHOST", "localhost.:9000"]
)
def test_loopback_names_are_ours(host: str) -> None:
    assert OwnNames.of("127.0.0.1").host_ok(host)


@pytest.mark.parametrize(
    "host",
    [None, "", "evil.example", "evil.example:8012", "127.0.0.2:8012", "localhost@evil.example",
     "evil.example@localhost", "localhost:port", "localhost/x", "[::1", "0.0.0.0:8012"],
)  # fmt: skip
def test_other_hosts_are_refused(host: str | None) -> None:
    assert not OwnNames.of("0.0.0.0").host_ok(host)


def test_lan_names_are_ours_too() -> None:
    names = OwnNames.of("0.0.0.0", ["192.168.1.20", "studio-box", "studio-box.local"])
    assert names.host_ok("192.168.1.20:8012") and names.host_ok("Studio-Box.local:8012")
    assert not names.host_ok("192.168.1.21:8012")


def test_origin_must_be_this_servers_own() -> None:
    n = OwnNames.of("127.0.0.1")
    assert n.origin_ok("http://localhost:8012", "http", "localhost:8012")
    assert n.origin_ok("http://[::1]:8012", "http", "[::1]:8012")
    for origin, host in [
        ("http://evil.example", "localhost:8012"),
        ("http://localhost:8013", "localhost:8012"),  # another local service's page
        ("https://localhost:8012", "localhost:8012"),
        ("null", "localhost:8012"),
        ("http://127.0.0.1:8012", "localhost:8012"),  # another origin of the same machine
        ("file://", "localhost:8012"),
    ]:
        assert not n.origin_ok(origin, "http", host), origin


def test_state_changing_requests_need_our_origin_and_every_request_our_host() -> None:
    n = OwnNames.of("127.0.0.1")
    ours = {"Host": "localhost:8012"}
    evil = {"Host": "localhost:8012", "Origin": "http://evil.example"}
    assert n.refuse("GET", "http", ours) is None
    assert n.refuse("POST", "http", ours) is None  # curl, scripts: no Origin
    assert n.refuse("POST", "http", evil) == "origin"
    assert n.refuse("GET", "http", {**evil, "Upgrade": "websocket"}) == "origin"
    assert n.refuse("GET", "http", evil) is None  # a read: the browser keeps the answer from the page
    assert n.refuse("GET", "http", {"Host": "evil.example:8012"}) == "host"


@pytest.mark.parametrize("host", ["0.0.0.0", "::", "192.168.1.20", "my-laptop"])
def test_binding_beyond_loopback_needs_lan(host: str) -> None:
    with pytest.raises(StudioError, match="--lan"):
        bind_host(host, lan=False)
    assert bind_host(host, lan=True) == host


def test_loopback_binds_as_asked() -> None:
    assert [bind_host(h, False) for h in ("127.0.0.1", "::1", "localhost")] == [
        "127.0.0.1",
        "::1",
        "localhost",
    ]
    assert bind_host("127.0.0.1", lan=True) == "0.0.0.0"


# -- LAN pairing ----------------------------------------------------------------------------
def test_a_pairing_code_works_once_and_the_session_it_opens_stays() -> None:
    p = Pairing()
    spent: list[str] = []
    p.on_redeem(spent.append)
    code = p.code()
    session = p.redeem(code)
    assert session is not None and session != code and spent == [code]
    assert p.redeem(code) is None  # one-time
    assert p.signed_in(session) and not p.signed_in(code)


@pytest.mark.parametrize("bad", [None, "", "x", "é", "\ud800", "\u00e9" * 43, "a\x00b"])
def test_wrong_codes_and_cookies_just_fail(bad: str | None) -> None:
    p = Pairing()
    p.code()
    assert not p.signed_in(bad)
    if bad is not None:
        assert p.redeem(bad) is None
