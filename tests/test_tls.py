"""LAN-mode TLS: the local CA, the server certificate, a real HTTPS round trip, tokens and QR codes."""

from __future__ import annotations

import datetime as dt
import http.client
import http.server
import ipaddress
import socket
import ssl
import stat
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import ifaddr
import numpy as np
import pytest
from cryptography import x509
from cryptography.x509.oid import ExtendedKeyUsageOID

from studio.errors import StudioError
from studio.server import network, onboarding, tls

NAMES = ["192.168.1.20", "10.0.0.7", "studio-box", "studio-box.local"]


def load(path: Path) -> x509.Certificate:
    return x509.load_pem_x509_certificate(path.read_bytes())


def sans(cert: x509.Certificate) -> tuple[set[str], set[str]]:
    ext = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    return {str(ip) for ip in ext.get_values_for_type(x509.IPAddress)}, set(
        ext.get_values_for_type(x509.DNSName)
    )


@pytest.fixture
def files(tmp_path: Path) -> tls.TLSFiles:
    return tls.ensure_certificates(NAMES, tmp_path)


# --------------------------------------------------------------------------------------------------
# Certificates on disk


def test_creates_ca_and_server_certificate(files: tls.TLSFiles, tmp_path: Path) -> None:
    for path in (files.ca_cert, files.ca_key, files.cert, files.key):
        assert path.is_file() and path.parent == tmp_path / "tls"
    ca, server = load(files.ca_cert), load(files.cert)
    assert ca.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    assert ca.extensions.get_extension_for_class(x509.KeyUsage).value.key_cert_sign
    assert "studio local CA" in ca.subject.rfc4514_string()
    assert (ca.not_valid_after_utc - ca.not_valid_before_utc).days >= 3649
    server.verify_directly_issued_by(ca)
    assert not server.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    assert server.extensions.get_extension_for_class(x509.KeyUsage).value.digital_signature
    eku = server.extensions.get_extension_for_class(x509.ExtendedKeyUsage).value
    assert ExtendedKeyUsageOID.SERVER_AUTH in eku


def test_server_certificate_names_and_validity(files: tls.TLSFiles) -> None:
    server = load(files.cert)
    ips, dns = sans(server)
    assert ips == {"192.168.1.20", "10.0.0.7", "127.0.0.1"}
    assert dns == {"studio-box", "studio-box.local", "localhost"}
    assert set(files.names) == ips | dns
    validity = server.not_valid_after_utc - server.not_valid_before_utc
    assert validity <= dt.timedelta(days=397)
    assert server.not_valid_before_utc <= dt.datetime.now(dt.timezone.utc) <= server.not_valid_after_utc


def test_keys_are_private(files: tls.TLSFiles) -> None:
    for key in (files.ca_key, files.key):
        assert stat.S_IMODE(key.stat().st_mode) == 0o600
    assert stat.S_IMODE(files.ca_cert.parent.stat().st_mode) & 0o077 == 0


def test_second_call_reuses_everything(files: tls.TLSFiles, tmp_path: Path) -> None:
    before = {p: p.read_bytes() for p in (files.ca_cert, files.ca_key, files.cert, files.key)}
    again = tls.ensure_certificates(list(reversed([*NAMES, "10.0.0.7"])), tmp_path)  # order, dups
    assert again == files
    assert {p: p.read_bytes() for p in before} == before


def test_new_names_reissue_server_but_keep_ca(files: tls.TLSFiles, tmp_path: Path) -> None:
    ca_bytes, ca_key_bytes, old_cert = (
        files.ca_cert.read_bytes(),
        files.ca_key.read_bytes(),
        files.cert.read_bytes(),
    )
    moved = tls.ensure_certificates(["192.168.1.99", "studio-box"], tmp_path)
    assert moved.ca_cert.read_bytes() == ca_bytes and moved.ca_key.read_bytes() == ca_key_bytes
    assert moved.cert.read_bytes() != old_cert
    ips, dns = sans(load(moved.cert))
    assert ips == {"192.168.1.99", "127.0.0.1"} and dns == {"studio-box", "localhost"}
    load(moved.cert).verify_directly_issued_by(load(moved.ca_cert))


def test_expiring_server_certificate_is_renewed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real_now = tls._now()
    monkeypatch.setattr(tls, "_now", lambda: real_now - dt.timedelta(days=380))
    old = tls.ensure_certificates(NAMES, tmp_path)
    old_cert, ca_bytes = old.cert.read_bytes(), old.ca_cert.read_bytes()
    assert load(old.cert).not_valid_after_utc - real_now < dt.timedelta(days=30)
    monkeypatch.setattr(tls, "_now", lambda: real_now)
    new = tls.ensure_certificates(NAMES, tmp_path)
    assert new.cert.read_bytes() != old_cert and new.ca_cert.read_bytes() == ca_bytes
    assert load(new.cert).not_valid_after_utc - real_now > dt.timedelta(days=360)


def test_damaged_server_files_are_replaced(files: tls.TLSFiles, tmp_path: Path) -> None:
    files.key.write_text("not a key")
    tls.ensure_certificates(NAMES, tmp_path)
    assert files.key.read_text().startswith("-----BEGIN PRIVATE KEY-----")
    files.cert.unlink()
    tls.ensure_certificates(NAMES, tmp_path)
    assert files.cert.is_file()


def test_half_missing_ca_is_an_error_not_a_silent_new_ca(files: tls.TLSFiles, tmp_path: Path) -> None:
    files.ca_key.unlink()
    with pytest.raises(tls.TLSError, match="incomplete") as info:
        tls.ensure_certificates(NAMES, tmp_path)
    assert isinstance(info.value, StudioError)
    assert not files.ca_key.exists()


@pytest.mark.parametrize("bad", ["has space", "-leading", "a..b", "", "x" * 64])
def test_invalid_names_are_rejected(tmp_path: Path, bad: str) -> None:
    with pytest.raises(tls.TLSError, match="invalid certificate name"):
        tls.ensure_certificates([bad], tmp_path)


def test_name_forms_are_normalised(tmp_path: Path) -> None:
    files = tls.ensure_certificates(["Studio-Box.", "[fd00::2]", "::ffff:192.168.1.5"], tmp_path)
    ips, dns = sans(load(files.cert))
    assert ips == {"fd00::2", "192.168.1.5", "127.0.0.1"} and dns == {"studio-box", "localhost"}
    with pytest.raises(tls.TLSError, match="sequence"):
        tls.ensure_certificates("192.168.1.5", tmp_path)


def test_config_dir(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("STUDIO_HOME", str(tmp_path / "home"))
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    assert tls.config_dir() == tmp_path / "home"
    monkeypatch.delenv("STUDIO_HOME")
    assert tls.config_dir() == tmp_path / "xdg" / "studio"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "user"))
    if sys.platform.startswith("linux"):
        assert tls.config_dir() == tmp_path / "user" / ".config" / "studio"


def test_default_directory_is_config_dir(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("STUDIO_HOME", str(tmp_path))
    assert tls.ensure_certificates([]).ca_cert == tmp_path / "tls" / "ca.crt"


# --------------------------------------------------------------------------------------------------
# A real HTTPS round trip


class Hello(http.server.BaseHTTPRequestHandler):
    def do_GET(self) -> None:
        body = b"hello over tls"
        self.send_response(200)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, format: str, *args: object) -> None:
        pass


class TLSServer(http.server.ThreadingHTTPServer):
    """Accepts plain TCP and does the TLS handshake in the handler thread (a failed handshake
    must not stall the accept loop)."""

    daemon_threads = True
    context: ssl.SSLContext

    def finish_request(self, request: socket.socket, client_address: object) -> None:  # type: ignore[override]
        try:
            with self.context.wrap_socket(request, server_side=True) as tls_socket:
                Hello(tls_socket, client_address, self)
        except (ssl.SSLError, OSError):
            pass


@pytest.fixture
def https_port(files: tls.TLSFiles) -> Iterator[int]:
    server = TLSServer(("127.0.0.1", 0), Hello)
    server.context = tls.ssl_context(files)
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    try:
        yield server.server_address[1]
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)


def get(port: int, context: ssl.SSLContext) -> bytes:
    """GET / from https://127.0.0.1:<port> with a real HTTPS client."""
    conn = http.client.HTTPSConnection("127.0.0.1", port, context=context, timeout=5)
    try:
        conn.request("GET", "/")
        response = conn.getresponse()
        assert response.status == 200
        return response.read()
    finally:
        conn.close()


def handshake(port: int, context: ssl.SSLContext, server_hostname: str) -> None:
    """Connect to 127.0.0.1:<port> but verify the certificate against ``server_hostname``."""
    with (
        socket.create_connection(("127.0.0.1", port), timeout=5) as raw,
        context.wrap_socket(raw, server_hostname=server_hostname),
    ):
        pass


def test_https_round_trip_with_the_ca(files: tls.TLSFiles, https_port: int) -> None:
    client = ssl.create_default_context(cafile=str(files.ca_cert))
    assert client.check_hostname and client.verify_mode == ssl.CERT_REQUIRED
    assert get(https_port, client) == b"hello over tls"
    handshake(https_port, client, "localhost")


def test_system_trust_store_rejects_the_server(https_port: int) -> None:
    with pytest.raises(ssl.SSLCertVerificationError):
        get(https_port, ssl.create_default_context())


def test_name_not_in_certificate_is_rejected(files: tls.TLSFiles, https_port: int) -> None:
    client = ssl.create_default_context(cafile=str(files.ca_cert))
    with pytest.raises(ssl.SSLCertVerificationError, match="mismatch"):
        handshake(https_port, client, "example.com")


def test_ssl_context_reports_unloadable_files(files: tls.TLSFiles, tmp_path: Path) -> None:
    broken = tls.TLSFiles(files.ca_cert, files.ca_key, files.cert, tmp_path / "missing.key")
    with pytest.raises(tls.TLSError):
        tls.ssl_context(broken)


# --------------------------------------------------------------------------------------------------
# Addresses, tokens, QR codes, instructions


def test_lan_addresses_are_clean_and_sorted() -> None:
    for ipv6 in (False, True):
        found = network.lan_addresses(ipv6=ipv6)
        parsed = [ipaddress.ip_address(a) for a in found]
        assert len(set(found)) == len(found)
        assert parsed == sorted(parsed, key=lambda ip: (ip.version, int(ip)))
        assert not any(ip.is_loopback or ip.is_link_local for ip in parsed)
        assert ipv6 or all(ip.version == 4 for ip in parsed)
    assert network.lan_addresses() == network.lan_addresses()


def test_address_cleaning(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    raw = ["10.0.0.2", "127.0.0.1", "192.168.1.5", "10.0.0.2", "169.254.3.3", "0.0.0.0", "bogus"]
    raw += ["::1", "fe80::1%eth0", "2001:db8::5", "::ffff:10.0.0.9"]
    assert network._clean(raw, ipv6=True) == ["10.0.0.2", "10.0.0.9", "192.168.1.5", "2001:db8::5"]
    assert network._clean(raw, ipv6=False) == ["10.0.0.2", "10.0.0.9", "192.168.1.5"]
    # the interfaces as ifaddr gives them (IPv4 as text, IPv6 as (address, flowinfo, scope))
    adapters = [
        ifaddr.Adapter("lo", "lo", [ifaddr.IP("127.0.0.1", 8, "lo"), ifaddr.IP(("::1", 0, 0), 128, "lo")]),
        ifaddr.Adapter(
            "eth0",
            "eth0",
            [
                ifaddr.IP("192.168.1.9", 24, "eth0"),
                ifaddr.IP(("fd00::2", 0, 0), 64, "eth0"),
                ifaddr.IP(("fe80::1", 0, 2), 64, "eth0"),
            ],
        ),
    ]
    monkeypatch.setattr(network.ifaddr, "get_adapters", lambda: adapters)
    assert network.lan_addresses() == ["192.168.1.9"]
    assert network.lan_addresses(ipv6=True) == ["192.168.1.9", "fd00::2"]
    monkeypatch.setattr(network.ifaddr, "get_adapters", lambda: adapters[:1])
    monkeypatch.setattr(network, "_from_hostname", lambda: ["192.168.7.7", "127.0.1.1"])
    assert network.lan_addresses() == ["192.168.7.7"]  # hostname fallback only when interfaces give none


def test_default_names_make_a_valid_certificate(tmp_path: Path) -> None:
    names = network.default_names()
    assert names and names[: len(network.lan_addresses())] == network.lan_addresses()
    tls.ensure_certificates(names, tmp_path)


def test_tokens() -> None:
    tokens = {tls.new_token() for _ in range(200)}
    assert len(tokens) == 200
    for token in tokens:
        assert len(token) >= 43  # 32 bytes, URL-safe base64, no padding
        assert set(token) <= set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_")
    token = tokens.pop()
    assert tls.token_matches(token, token)
    assert not tls.token_matches(token[:-1], token) and not tls.token_matches(None, token)
    for odd in ("é" * 43, "\ud800", "\x00", ""):  # non-ASCII, a lone surrogate: no match, no error
        assert not tls.token_matches(odd, token)


def test_the_ca_vouches_only_for_this_machine_and_private_addresses(files: tls.TLSFiles) -> None:
    nc = load(files.ca_cert).extensions.get_extension_for_class(x509.NameConstraints)
    assert nc.critical and nc.value.excluded_subtrees is None
    permitted = nc.value.permitted_subtrees
    nets = [g.value for g in permitted if isinstance(g, x509.IPAddress)]
    dns = {g.value for g in permitted if isinstance(g, x509.DNSName)}
    assert dns == {"localhost", "studio-box", "studio-box.local"}
    for ip in ("127.0.0.1", "192.168.1.20", "192.168.77.3", "10.1.2.3", "172.20.0.1", "::1", "fd00::2"):
        assert any(ipaddress.ip_address(ip) in n for n in nets), ip
    for ip in ("8.8.8.8", "1.1.1.1", "2001:4860::8888"):
        assert not any(ipaddress.ip_address(ip) in n for n in nets), ip
    assert files.constrained and files.uncovered == ()


def test_a_public_address_at_creation_is_covered_exactly(tmp_path: Path) -> None:
    files = tls.ensure_certificates(["203.0.113.7", "studio-box"], tmp_path)
    nc = load(files.ca_cert).extensions.get_extension_for_class(x509.NameConstraints).value
    assert ipaddress.ip_network("203.0.113.7/32") in [g.value for g in nc.permitted_subtrees]
    assert "203.0.113.7" in files.names


def test_names_the_ca_does_not_cover_are_left_out_and_reported(files: tls.TLSFiles, tmp_path: Path) -> None:
    moved = tls.ensure_certificates(["192.168.5.5", "203.0.113.9", "other-box", "studio-box"], tmp_path)
    ips, dns = sans(load(moved.cert))
    assert ips == {"192.168.5.5", "127.0.0.1"} and dns == {"studio-box", "localhost"}
    assert set(moved.uncovered) == {"203.0.113.9", "other-box"}


def test_qr_image_is_black_and_white_with_quiet_zone() -> None:
    url = "https://192.168.1.20:8443/xr/?token=" + tls.new_token()
    image = onboarding.qr_image(url, scale=4)
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    height, width, _ = image.shape
    assert height == width and height % 4 == 0 and height >= 29 * 4
    assert set(np.unique(image)) == {0, 255}
    assert np.array_equal(image[..., 0], image[..., 2])
    dark = (image[..., 0] == 0).mean()
    assert 0.2 < dark < 0.6
    assert (image[: 4 * 4] == 255).all() and (image[:, -4 * 4 :] == 255).all()  # 4 modules of white
    modules = height // 4
    assert onboarding.qr_image(url, scale=1).shape == (modules, modules, 3)
    with pytest.raises(tls.TLSError):
        onboarding.qr_image(url, scale=0)


def test_qr_image_decodes_back() -> None:
    cv2 = pytest.importorskip("cv2")
    # a fixed token: OpenCV's detector misreads about 4 % of random codes, which is its limit,
    # not the image's (phones read them), and a test must not flake on it
    url = "https://192.168.1.20:8443/xr/?token=Xq3vH0w2m9pL7cT1bN5eR8yK4uJ6aD0sF2gZ1hV3jW4"
    text, _, _ = cv2.QRCodeDetector().detectAndDecode(onboarding.qr_image(url))
    assert text == url


def test_qr_ascii() -> None:
    art = onboarding.qr_ascii("https://192.168.1.20:8443/xr/?token=abc")
    lines = art.splitlines()
    assert len(lines) > 10 and all(len(line) == len(lines[0]) for line in lines)
    assert len(lines) < len(lines[0])  # two modules per row: compact
    assert set(art) <= set("█▀▄ \xa0\n")  # qrcode draws light cells as no-break spaces
    with pytest.raises(tls.TLSError):
        onboarding.qr_ascii("")


def test_trust_instructions(files: tls.TLSFiles) -> None:
    text = onboarding.trust_instructions("https://192.168.1.20:8443/xr/?token=t0k", files.ca_cert, 8443)
    assert "https://192.168.1.20:8443/ca.crt" in text
    assert "VPN & Device Management" in text and "Certificate Trust Settings" in text
    assert "https://192.168.1.20:8443/xr/?token=t0k" in text
    assert "adb reverse tcp:8443 tcp:8443" in text
    assert "http://localhost:8443/xr/?token=t0k" in text
    assert str(files.ca_cert) in text
    assert tls.certificate_fingerprint(files.ca_cert) in text
    other = onboarding.trust_instructions("https://[fd00::2]:9000/", files.ca_cert, 9000, http_port=8080)
    assert "https://[fd00::2]:9000/ca.crt" in other
    assert "adb reverse tcp:8080 tcp:8080" in other and "http://localhost:8080/xr/" in other
