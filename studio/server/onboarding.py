"""How a headset gets to the studio: the pairing URL as a QR code (terminal and panel), and the
steps to trust the local CA on each kind of device.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit, urlunsplit

import numpy as np

from studio.server.tls import TLSError, certificate_fingerprint


def _qr(text: str, border: int) -> Any:  # qrcode ships no type hints
    import qrcode
    from qrcode.constants import ERROR_CORRECT_M

    if not text:
        raise TLSError("cannot make a QR code of empty text")
    qr = qrcode.QRCode(error_correction=ERROR_CORRECT_M, border=border)
    qr.add_data(text)
    qr.make(fit=True)
    return qr


def qr_ascii(text: str) -> str:
    """A QR code of ``text`` drawn with half-block characters, for a terminal.

    Two modules per character row; colours are inverted for the usual light-on-dark terminal. The
    quiet zone is 2 modules, which phones and headsets scan fine against a dark background.

    Args:
        text: what to encode, e.g. the pairing URL.

    Returns:
        Lines joined by newlines, ending with a newline.
    """
    qr = _qr(text, border=2)
    out = io.StringIO()
    qr.print_ascii(out=out, invert=True)
    return out.getvalue()


def qr_image(text: str, scale: int = 6) -> np.ndarray:
    """A QR code of ``text`` as an RGB image, black modules on white, 4-module quiet zone.

    Args:
        text: what to encode, e.g. the pairing URL.
        scale: pixels per module side (>= 1).

    Returns:
        ``(H, W, 3)`` uint8 array with ``H == W == (modules + 8) * scale`` pixels.

    Raises:
        TLSError: ``scale`` < 1 or ``text`` is empty.
    """
    if int(scale) != scale or scale < 1:
        raise TLSError(f"qr_image scale must be an integer >= 1 (pixels per module), got {scale!r}")
    qr = _qr(text, border=4)
    dark = np.asarray(qr.get_matrix(), dtype=bool)
    gray = np.where(dark, 0, 255).astype(np.uint8)
    gray = np.repeat(np.repeat(gray, int(scale), axis=0), int(scale), axis=1)
    return np.ascontiguousarray(np.broadcast_to(gray[:, :, None], (*gray.shape, 3)))


# --------------------------------------------------------------------------------------------------
# Instructions


def trust_instructions(url: str, ca_path: Path, port: int, http_port: int | None = None) -> str:
    """Step-by-step text for trusting the local CA on Apple Vision Pro and opening the studio on
    Meta Quest.

    Args:
        url: the studio URL the headset should open, e.g. ``https://192.168.1.20:8443/xr/?token=...``.
        ca_path: the CA certificate on this machine (``TLSFiles.ca_cert``).
        port: the HTTPS port of the studio server (it also serves the CA at ``/ca.crt``).
        http_port: port of a plain-HTTP studio listener on this machine for the Quest's USB route
            (``adb reverse`` + ``http://localhost``); default ``port``. Whatever listens there must
            speak plain HTTP: the headset opens ``http://localhost:<http_port>``.

    Returns:
        Plain text, numbered steps per headset.
    """
    parts = urlsplit(url)
    host = parts.hostname or "<this-computer's-IP>"
    if ":" in host:
        host = f"[{host}]"
    local = http_port if http_port is not None else port
    path = parts.path if parts.path not in ("", "/") else "/xr/"
    local_url = urlunsplit(("http", f"localhost:{local}", path, parts.query, ""))
    ca_url = f"https://{host}:{port}/ca.crt"
    try:
        fingerprint = certificate_fingerprint(ca_path)
    except TLSError:
        fingerprint = "(unreadable)"
    return "\n".join(
        [
            "Apple Vision Pro (visionOS 2 or newer), once per CA:",
            "  1. Get the CA certificate onto the headset. Either open in Safari",
            f"       {ca_url}",
            "     (Safari warns that the connection is not private, since the CA is not trusted",
            '     yet: choose "Show Details", then "visit this website") and allow the download,',
            "     or AirDrop this file from a Mac or iPhone:",
            f"       {ca_path}",
            '     The headset then says "Profile Downloaded".',
            "  2. Settings > General > VPN & Device Management: tap the studio local CA profile,",
            "     then Install (enter the passcode) and Install again.",
            "  3. Settings > General > About > Certificate Trust Settings: turn on full trust for",
            '     "studio local CA" and confirm.',
            "  4. Open in Safari",
            f"       {url}",
            "     WebXR is on by default since visionOS 2 (on visionOS 1: Settings > Apps > Safari >",
            "     Advanced > Feature Flags > WebXR Device API).",
            "  The CA's SHA-256 fingerprint, to compare with the profile's details:",
            f"       {fingerprint}",
            "",
            "Meta Quest (Quest browser):",
            "  Not every Horizon OS version lets the Quest browser (and its WebSockets) trust a",
            "  private CA, so use a USB cable instead: http://localhost is a secure context, and",
            "  WebXR works there without any certificate.",
            "  1. Turn on developer mode (Meta Horizon phone app > Devices > Headset settings >",
            "     Developer mode), connect the headset by USB and accept",
            '     "Allow USB debugging" inside the headset.',
            "  2. On this computer run the studio over plain HTTP (no --lan) and forward its port:",
            f"       studio serve --port {local}",
            f"       adb reverse tcp:{local} tcp:{local}",
            "  3. Open in the Quest browser",
            f"       {local_url}",
            "  If the headset shows Android's certificate settings (Security > Encryption &",
            "  credentials > Install a certificate > CA certificate), you may install the CA file",
            "  there instead and open the HTTPS address.",
        ]
    )
