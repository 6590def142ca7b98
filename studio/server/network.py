"""This machine's names: the addresses other devices on the LAN reach it at, and its hostname.

Nothing here sends network packets: addresses are read from the local interfaces (ifaddr, on Linux,
macOS and Windows alike).
"""

from __future__ import annotations

import ipaddress
import re
import socket
from collections.abc import Sequence

import ifaddr

_DNS_LABEL = re.compile(r"^(?!-)[a-z0-9-]{1,63}(?<!-)$")


def valid_dns(name: str) -> bool:
    """True for a DNS name a certificate may hold (lowercase labels of letters, digits, hyphens)."""
    return 0 < len(name) <= 253 and all(_DNS_LABEL.match(label) for label in name.split("."))


def _usable(ip: ipaddress.IPv4Address | ipaddress.IPv6Address) -> bool:
    """True for an address another device on the LAN could reach this machine at."""
    return not (ip.is_loopback or ip.is_link_local or ip.is_unspecified or ip.is_multicast)


def _from_interfaces(ipv6: bool) -> list[str]:
    """Each interface's addresses (ifaddr: getifaddrs on Linux and macOS, the adapters API on
    Windows); empty when the system will not say."""
    try:
        adapters = ifaddr.get_adapters()
    except OSError:
        return []
    found: list[str] = []
    for adapter in adapters:
        for ip in adapter.ips:
            if isinstance(ip.ip, str):
                found.append(ip.ip)
            elif ipv6:
                found.append(ip.ip[0])
    return found


def _from_hostname() -> list[str]:
    """Addresses the hostname resolves to (``/etc/hosts`` first; may consult the system resolver)."""
    try:
        infos = socket.getaddrinfo(socket.gethostname(), None, type=socket.SOCK_STREAM)
    except (OSError, UnicodeError):
        return []
    return [str(info[4][0]) for info in infos]


def _clean(candidates: Sequence[str], ipv6: bool) -> list[str]:
    """Usable, de-duplicated addresses, IPv4 first, then numerically sorted."""
    seen: set[ipaddress.IPv4Address | ipaddress.IPv6Address] = set()
    for text in candidates:
        try:
            ip = ipaddress.ip_address(text.split("%", 1)[0])
        except ValueError:
            continue
        if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
            ip = ip.ipv4_mapped
        if (ip.version == 6 and not ipv6) or not _usable(ip):
            continue
        seen.add(ip)
    return [str(ip) for ip in sorted(seen, key=lambda ip: (ip.version, int(ip)))]


def lan_addresses(ipv6: bool = False) -> list[str]:
    """This machine's addresses that other devices on the LAN can use, without sending any packets.

    The interfaces are enumerated (:func:`_from_interfaces`). Only when that finds nothing is the
    hostname resolved with ``getaddrinfo``, which reads ``/etc/hosts`` first. Failures give fewer addresses,
    never an exception. Loopback, link-local, unspecified and multicast addresses are left out;
    container bridges (e.g. ``docker0``) are not told apart and are included.

    Args:
        ipv6: also list IPv6 addresses (global and unique-local). Off by default: they change
            with the router's prefix (and privacy addresses rotate: they cannot be told apart
            portably), and every change reissues the server certificate.

    Returns:
        Address strings, IPv4 first, each family in numeric order, no duplicates.
    """
    candidates = _from_interfaces(ipv6)
    if not _clean(candidates, ipv6):
        candidates += _from_hostname()
    return _clean(candidates, ipv6)


def default_names(ipv6: bool = False) -> list[str]:
    """Names for the server certificate: the LAN addresses, the hostname and its ``.local`` name.

    Args:
        ipv6: include IPv6 addresses (see `lan_addresses`).

    Returns:
        ``lan_addresses()`` followed by the lowercase hostname and, for a single-label hostname, its
        mDNS name ``<hostname>.local``; hostnames that are not valid DNS names are left out.
    """
    names = lan_addresses(ipv6=ipv6)
    host = socket.gethostname().strip().rstrip(".").lower()
    hosts = [host] if "." in host else [host, f"{host}.local"]
    for name in hosts:
        if name and valid_dns(name) and name not in names:
            names.append(name)
    return names
