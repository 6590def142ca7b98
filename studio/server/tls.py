"""HTTPS for LAN mode: a local CA, a server certificate for this machine, pairing tokens.

WebXR only runs in a secure context, so ``studio serve --lan`` serves HTTPS. The studio creates, once,
a small local certificate authority (CA) under ``config_dir()/tls``; the user installs and trusts its
certificate on the headset one time. The server certificate is signed by that CA and names this
machine's LAN addresses and hostname; it is reissued whenever those change or it nears expiry, while
the CA stays the same, so the headset keeps trusting the server.

Files under ``<directory>/tls`` (all PEM):

- ``ca.crt``: the CA certificate, the one file the user installs on the headset (not secret);
- ``ca.key``: the CA private key (mode 0600; never leaves this machine);
- ``server.crt`` / ``server.key``: the server certificate and its private key (key mode 0600).

This machine's names come from :mod:`studio.server.network`; the QR codes and the steps to trust
the CA on each headset from :mod:`studio.server.onboarding`.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import hmac
import ipaddress
import os
import secrets
import socket
import ssl
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import platformdirs
from cryptography import x509
from cryptography.exceptions import InvalidSignature
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

from studio.errors import StudioError
from studio.server import network

CA_VALIDITY = dt.timedelta(days=3650)
"""Validity of the local CA certificate (10 years)."""

SERVER_VALIDITY = dt.timedelta(days=397)
"""Validity of the server certificate, notBefore to notAfter. Apple platforms reject TLS server
certificates valid for more than 398 days, so this stays below that limit."""

RENEW_BEFORE = dt.timedelta(days=30)
"""The server certificate is reissued when it expires within this time."""

CLOCK_SKEW = dt.timedelta(hours=1)
"""notBefore is back-dated by this much so a headset whose clock runs slightly behind accepts it."""

ALWAYS_NAMES = ("localhost", "127.0.0.1")
"""Names every server certificate holds besides the ones asked for."""

CA_MIME = "application/x-x509-ca-cert"
"""Content-Type to serve ``ca.crt`` with (``/ca.crt``) so that Safari offers to install it."""

TOKEN_BYTES = 32
"""Random bytes in a pairing token (256 bits)."""

CA_NETWORKS = (
    "127.0.0.0/8",
    "10.0.0.0/8",
    "172.16.0.0/12",
    "192.168.0.0/16",
    "100.64.0.0/10",
    "::1/128",
    "fc00::/7",
)
"""Addresses the local CA may vouch for besides the ones it was made for: loopback, the private
ranges, shared address space (Tailscale) and IPv6 unique-local. A laptop's LAN address changes with
the network, and the CA must stay good for it; no public site can be impersonated with it."""


class TLSError(StudioError):
    """TLS material is unusable (half-missing CA, unreadable files) or a name/argument is invalid."""


@dataclass(frozen=True)
class TLSFiles:
    """Where the certificates and keys of one TLS directory are.

    Attributes:
        ca_cert: the CA certificate (PEM); install and trust this on the headset.
        ca_key: the CA private key (PEM, mode 0600).
        cert: the server certificate (PEM), signed by the CA.
        key: the server private key (PEM, mode 0600).
        names: the server certificate's subject alternative names, IPs first, sorted.
        uncovered: names asked for that the CA's name constraints leave out (not in the
            certificate: a CA made elsewhere, or before a new hostname or public address).
        constrained: whether the CA has name constraints (one made before they existed has not).
    """

    ca_cert: Path
    ca_key: Path
    cert: Path
    key: Path
    names: tuple[str, ...] = ()
    uncovered: tuple[str, ...] = ()
    constrained: bool = True


# --------------------------------------------------------------------------------------------------
# Locations and addresses


def config_dir() -> Path:
    """The studio's per-user configuration folder (not created here).

    Returns:
        ``$STUDIO_HOME`` if set, else the platform's (platformdirs): ``$XDG_CONFIG_HOME/studio`` or
        ``~/.config/studio`` on Linux, ``~/Library/Application Support/studio`` on macOS.
    """
    home = os.environ.get("STUDIO_HOME")
    if home:
        return Path(home).expanduser()
    return Path(platformdirs.user_config_dir("studio", appauthor=False))


# --------------------------------------------------------------------------------------------------
# Certificates


def _now() -> dt.datetime:
    """The current time, UTC (a function so tests can move the clock)."""
    return dt.datetime.now(dt.timezone.utc)


def _valid_dns(name: str) -> bool:
    """A DNS name (:func:`network.valid_dns`), or a wildcard one (``*.example.lan``)."""
    return network.valid_dns(name[2:] if name.startswith("*.") else name)


def _parse_name(name: str) -> x509.IPAddress | x509.DNSName:
    """One SAN entry from a name: an IP literal becomes an IPAddress, anything else a DNSName."""
    text = name.strip()
    if text.startswith("[") and text.endswith("]"):
        text = text[1:-1]
    try:
        ip = ipaddress.ip_address(text.split("%", 1)[0])
    except ValueError:
        pass
    else:
        if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
            ip = ip.ipv4_mapped
        return x509.IPAddress(ip)
    dns = text.rstrip(".").lower()
    try:
        dns = dns.encode("idna").decode("ascii")
    except UnicodeError as exc:
        raise TLSError(f"invalid certificate name {name!r}: not an IP address or DNS name") from exc
    if not dns or not _valid_dns(dns):
        raise TLSError(
            f"invalid certificate name {name!r}: expected an IP address (192.168.1.20, fd00::2) "
            "or a DNS name (letters, digits and hyphens, dot-separated)"
        )
    return x509.DNSName(dns)


def _san_key(entry: x509.GeneralName) -> tuple[int, int, str]:
    if isinstance(entry, x509.IPAddress):
        ip = entry.value
        assert isinstance(ip, (ipaddress.IPv4Address, ipaddress.IPv6Address))
        return (0, ip.version, f"{int(ip):039d}")
    return (1, 0, str(entry.value))


def _wanted_sans(names: Sequence[str]) -> list[x509.IPAddress | x509.DNSName]:
    if isinstance(names, str):
        raise TLSError(f"names must be a sequence of names, not the string {names!r}")
    entries = {_parse_name(n) for n in (*ALWAYS_NAMES, *names)}
    return sorted(entries, key=_san_key)


def _san_text(entry: x509.GeneralName) -> str:
    return str(entry.value)


def _hostname() -> str:
    try:
        return socket.gethostname() or "localhost"
    except OSError:
        return "localhost"


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``folder/.lock`` (POSIX; no-op elsewhere) so that two studios
    starting at once do not both write a CA."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - non-POSIX
        yield
        return
    fd = os.open(folder / ".lock", os.O_RDWR | os.O_CREAT, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def _write(path: Path, data: bytes, mode: int) -> None:
    """Write ``data`` to ``path`` atomically (temp file + rename) with permission bits ``mode``."""
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, mode)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, mode)  # os.open's mode is filtered by the umask
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def _key_pem(key: ec.EllipticCurvePrivateKey) -> bytes:
    return key.private_bytes(
        serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()
    )


def _load_key(path: Path) -> ec.EllipticCurvePrivateKey:
    key = serialization.load_pem_private_key(path.read_bytes(), password=None)
    if not isinstance(key, ec.EllipticCurvePrivateKey):
        raise TLSError(f"{path}: expected an EC private key, found {type(key).__name__}")
    return key


def _same_public_key(cert: x509.Certificate, key: ec.EllipticCurvePrivateKey) -> bool:
    fmt = (serialization.Encoding.DER, serialization.PublicFormat.SubjectPublicKeyInfo)
    return cert.public_key().public_bytes(*fmt) == key.public_key().public_bytes(*fmt)


def _name_constraints(sans: Sequence[x509.IPAddress | x509.DNSName]) -> x509.NameConstraints:
    """What the CA may sign for: `CA_NETWORKS`, the addresses and the DNS names it was made for."""
    nets: set[ipaddress.IPv4Network | ipaddress.IPv6Network] = {ipaddress.ip_network(n) for n in CA_NETWORKS}
    dns = set()
    for entry in sans:
        if isinstance(entry, x509.IPAddress):
            ip = entry.value
            assert isinstance(ip, (ipaddress.IPv4Address, ipaddress.IPv6Address))
            if not any(ip in net for net in nets):
                nets.add(ipaddress.ip_network(ip))
        else:
            dns.add(entry.value)
    ordered = sorted(nets, key=lambda n: (n.version, int(n.network_address), n.prefixlen))
    permitted: list[x509.GeneralName] = [x509.IPAddress(n) for n in ordered]
    permitted += [x509.DNSName(d) for d in sorted(dns)]
    return x509.NameConstraints(permitted_subtrees=permitted, excluded_subtrees=None)


def _constraints(ca: x509.Certificate) -> x509.NameConstraints | None:
    try:
        return ca.extensions.get_extension_for_class(x509.NameConstraints).value
    except x509.ExtensionNotFound:
        return None


def _permitted(entry: x509.IPAddress | x509.DNSName, nc: x509.NameConstraints | None) -> bool:
    """Whether a CA with name constraints ``nc`` may sign for ``entry`` (RFC 5280, 4.2.1.10)."""
    if nc is None or nc.permitted_subtrees is None:
        return True
    if isinstance(entry, x509.IPAddress):
        nets = [g.value for g in nc.permitted_subtrees if isinstance(g, x509.IPAddress)]
        return any(entry.value in net for net in nets)  # type: ignore[operator]
    names = [str(g.value) for g in nc.permitted_subtrees if isinstance(g, x509.DNSName)]
    name = str(entry.value)
    return any(name == d or name.endswith("." + d) for d in names)


def _new_ca(
    hostname: str, now: dt.datetime, sans: Sequence[x509.IPAddress | x509.DNSName]
) -> tuple[x509.Certificate, ec.EllipticCurvePrivateKey]:
    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name(
        [
            x509.NameAttribute(NameOID.COMMON_NAME, f"studio local CA ({hostname})"[:64]),
            x509.NameAttribute(NameOID.ORGANIZATION_NAME, "studio"),
        ]
    )
    ski = x509.SubjectKeyIdentifier.from_public_key(key.public_key())
    cert = (
        x509.CertificateBuilder()
        .subject_name(name)
        .issuer_name(name)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - CLOCK_SKEW)
        .not_valid_after(now - CLOCK_SKEW + CA_VALIDITY)
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        # a stolen or misused CA key signs for this machine's names and private addresses only
        .add_extension(_name_constraints(sans), critical=True)
        .add_extension(
            x509.KeyUsage(
                digital_signature=False,
                content_commitment=False,
                key_encipherment=False,
                data_encipherment=False,
                key_agreement=False,
                key_cert_sign=True,
                crl_sign=True,
                encipher_only=False,
                decipher_only=False,
            ),
            critical=True,
        )
        .add_extension(ski, critical=False)
        .sign(key, hashes.SHA256())
    )
    return cert, key


def _new_server(
    sans: Sequence[x509.IPAddress | x509.DNSName],
    ca: x509.Certificate,
    ca_key: ec.EllipticCurvePrivateKey,
    hostname: str,
    now: dt.datetime,
) -> tuple[x509.Certificate, ec.EllipticCurvePrivateKey]:
    key = ec.generate_private_key(ec.SECP256R1())
    start = now - CLOCK_SKEW
    end = min(start + SERVER_VALIDITY, ca.not_valid_after_utc)
    ski = ca.extensions.get_extension_for_class(x509.SubjectKeyIdentifier).value
    cert = (
        x509.CertificateBuilder()
        .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, f"studio ({hostname})"[:64])]))
        .issuer_name(ca.subject)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(start)
        .not_valid_after(end)
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(
            x509.KeyUsage(
                digital_signature=True,
                content_commitment=False,
                key_encipherment=False,
                data_encipherment=False,
                key_agreement=False,
                key_cert_sign=False,
                crl_sign=False,
                encipher_only=False,
                decipher_only=False,
            ),
            critical=True,
        )
        .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH]), critical=False)
        .add_extension(x509.SubjectAlternativeName(list(sans)), critical=False)
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(key.public_key()), critical=False)
        .add_extension(x509.AuthorityKeyIdentifier.from_issuer_subject_key_identifier(ski), critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    return cert, key


def _server_reusable(
    cert_path: Path,
    key_path: Path,
    ca: x509.Certificate,
    sans: Sequence[x509.GeneralName],
    now: dt.datetime,
) -> bool:
    """True when the server certificate on disk is signed by ``ca``, matches its key, holds exactly
    ``sans`` and stays valid for more than `RENEW_BEFORE`."""
    if not (cert_path.is_file() and key_path.is_file()):
        return False
    try:
        cert = x509.load_pem_x509_certificate(cert_path.read_bytes())
        key = _load_key(key_path)
        cert.verify_directly_issued_by(ca)
        have = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    except (ValueError, TypeError, TLSError, InvalidSignature, x509.ExtensionNotFound, OSError):
        return False
    return (
        _same_public_key(cert, key)
        and set(have) == set(sans)
        and cert.not_valid_before_utc <= now
        and cert.not_valid_after_utc - now > RENEW_BEFORE
    )


def _load_or_create_ca(
    ca_cert: Path,
    ca_key: Path,
    hostname: str,
    now: dt.datetime,
    sans: Sequence[x509.IPAddress | x509.DNSName],
) -> tuple[x509.Certificate, ec.EllipticCurvePrivateKey]:
    have_cert, have_key = ca_cert.exists(), ca_key.exists()
    if not have_cert and not have_key:
        cert, key = _new_ca(hostname, now, sans)
        _write(ca_key, _key_pem(key), 0o600)
        _write(ca_cert, cert.public_bytes(serialization.Encoding.PEM), 0o644)
        return cert, key
    fix = (
        f"delete {ca_cert.parent} to create a new CA (it must then be installed and trusted on "
        "the headset again)"
    )
    if not (have_cert and have_key):
        missing = ca_key if have_cert else ca_cert
        raise TLSError(f"the local CA is incomplete: {missing} is missing; {fix}")
    try:
        cert = x509.load_pem_x509_certificate(ca_cert.read_bytes())
        key = _load_key(ca_key)
    except (ValueError, TypeError, OSError) as exc:
        raise TLSError(f"cannot read the local CA in {ca_cert.parent}: {exc}; {fix}") from exc
    if not _same_public_key(cert, key):
        raise TLSError(f"{ca_key} is not the key of {ca_cert}; {fix}")
    if cert.not_valid_after_utc <= now + RENEW_BEFORE:
        raise TLSError(f"the local CA {ca_cert} expires on {cert.not_valid_after_utc:%Y-%m-%d}; {fix}")
    return cert, key


def ensure_certificates(names: Sequence[str], directory: Path | None = None) -> TLSFiles:
    """Create the local CA if missing, and (re)issue the server certificate when needed.

    The CA (ECDSA P-256, 10-year validity) is created only when neither ``ca.crt`` nor ``ca.key``
    exists, and is never replaced afterwards; it is name-constrained to `CA_NETWORKS` and to the
    addresses and DNS names of ``names`` at that time. The server certificate (ECDSA P-256, serverAuth,
    at most 397 days) is reissued when it is missing or unreadable, not signed by the CA, does not
    match its key, its subject alternative names differ from ``names`` + ``localhost`` +
    ``127.0.0.1``, or it expires within 30 days. Otherwise the files are left untouched. Private keys
    are written with mode 0600, the folder with 0700.

    Args:
        names: IP addresses (become IPAddress SANs) and DNS names (become DNSName SANs), e.g.
            `default_names()`. Order and duplicates do not matter.
        directory: the configuration folder; files go to ``directory/tls``. Default `config_dir()`.

    Returns:
        The paths, the SANs of the server certificate, and the names the CA does not cover (left
        out of the certificate).

    Raises:
        TLSError: a name is neither an IP address nor a valid DNS name, or the existing CA is
            half-missing, unreadable or expiring (the message says how to start over).
    """
    wanted = _wanted_sans(names)
    folder = (config_dir() if directory is None else Path(directory)) / "tls"
    folder.mkdir(parents=True, exist_ok=True, mode=0o700)
    hostname = _hostname()
    with _locked(folder):
        now = _now()
        ca, ca_key = _load_or_create_ca(folder / "ca.crt", folder / "ca.key", hostname, now, wanted)
        nc = _constraints(ca)
        sans = [s for s in wanted if _permitted(s, nc)]
        files = TLSFiles(
            ca_cert=folder / "ca.crt",
            ca_key=folder / "ca.key",
            cert=folder / "server.crt",
            key=folder / "server.key",
            names=tuple(_san_text(s) for s in sans),
            uncovered=tuple(_san_text(s) for s in wanted if s not in sans),
            constrained=nc is not None,
        )
        if not _server_reusable(files.cert, files.key, ca, sans, now):
            cert, key = _new_server(sans, ca, ca_key, hostname, now)
            _write(files.key, _key_pem(key), 0o600)
            _write(files.cert, cert.public_bytes(serialization.Encoding.PEM), 0o644)
    return files


def certificate_fingerprint(path: Path) -> str:
    """SHA-256 fingerprint of a PEM certificate, as visionOS/iOS show it in the profile details.

    Args:
        path: a PEM certificate, e.g. ``TLSFiles.ca_cert``.

    Returns:
        Colon-separated uppercase hex, 32 bytes (``"AB:CD:..."``).
    """
    try:
        cert = x509.load_pem_x509_certificate(Path(path).read_bytes())
    except (ValueError, OSError) as exc:
        raise TLSError(f"cannot read certificate {path}: {exc}") from exc
    return cert.fingerprint(hashes.SHA256()).hex(":").upper()


def ssl_context(files: TLSFiles) -> ssl.SSLContext:
    """A server-side TLS context (TLS 1.2 or newer) presenting the server certificate.

    Args:
        files: from `ensure_certificates`.

    Returns:
        An `ssl.SSLContext` for ``asyncio``/``aiohttp`` servers or ``SSLContext.wrap_socket``.

    Raises:
        TLSError: the certificate or key cannot be loaded.
    """
    context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
    context.minimum_version = ssl.TLSVersion.TLSv1_2
    try:
        context.load_cert_chain(certfile=files.cert, keyfile=files.key)
    except (OSError, ssl.SSLError) as exc:
        raise TLSError(f"cannot load {files.cert} / {files.key}: {exc}") from exc
    return context


# --------------------------------------------------------------------------------------------------
# Pairing token and QR codes


def new_token() -> str:
    """A fresh random token (a pairing code, a session secret).

    Returns:
        URL-safe base64 text (43 characters) of 256 random bits.
    """
    return secrets.token_urlsafe(TOKEN_BYTES)


def token_matches(given: str | None, expected: str) -> bool:
    """Compare a token from a request with the expected one in constant time.

    Args:
        given: the token the client sent (``None`` when it sent none).
        expected: the server's token.

    Returns:
        True only for an exact match.
    """
    if given is None or not expected:
        return False
    # as bytes: compare_digest refuses non-ASCII str, and a lone surrogate (from a URL's
    # percent-escapes) cannot even be encoded strictly
    return hmac.compare_digest(given.encode("utf-8", "surrogatepass"), expected.encode())


__all__ = [
    "ALWAYS_NAMES",
    "CA_MIME",
    "SERVER_VALIDITY",
    "TLSError",
    "TLSFiles",
    "certificate_fingerprint",
    "config_dir",
    "ensure_certificates",
    "new_token",
    "ssl_context",
    "token_matches",
]
