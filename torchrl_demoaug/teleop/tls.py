"""HTTPS for the teleop page on a LAN address: a self-signed certificate, generated once per host name.

WebXR only runs in a secure context: ``http://127.0.0.1`` (and localhost) is
one, a LAN address is one only over HTTPS. The certificate and its key live
in the user's cache (``$XDG_CACHE_HOME/torchrl_demoaug/teleop``, else
``~/.cache/...``), the key readable by the user alone; the headset's browser
warns once about the unknown issuer, and the fingerprint printed at start-up
lets the user check that it is this one.
"""

from __future__ import annotations

import datetime
import hashlib
import ipaddress
import os
import ssl
from pathlib import Path

from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import NameOID

LOOPBACK_HOSTS = ("127.0.0.1", "::1", "localhost")
VALID_DAYS = 365


def needs_tls(host: str) -> bool:
    """Every address but the loopback one is reachable by others, and WebXR needs HTTPS there."""
    return host not in LOOPBACK_HOSTS


def cache_dir() -> Path:
    root = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(root) / "torchrl_demoaug" / "teleop"


def _subject_names(host: str) -> list[x509.GeneralName]:
    names: list[x509.GeneralName] = [x509.DNSName("localhost"), x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]
    try:
        names.append(x509.IPAddress(ipaddress.ip_address(host)))
    except ValueError:  # a host name, not an address
        names.append(x509.DNSName(host))
    return names


def _write_certificate(host: str, cert_path: Path, key_path: Path) -> None:
    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, f"torchrl-demoaug teleop ({host})")])
    now = datetime.datetime.now(datetime.timezone.utc)
    certificate = (
        x509.CertificateBuilder()
        .subject_name(name)
        .issuer_name(name)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))
        .not_valid_after(now + datetime.timedelta(days=VALID_DAYS))
        .add_extension(x509.SubjectAlternativeName(_subject_names(host)), critical=False)
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .sign(key, hashes.SHA256())
    )
    cert_path.parent.mkdir(parents=True, exist_ok=True)
    # The key file is created owner-only before anything is written into it.
    fd = os.open(key_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(
            key.private_bytes(
                serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()
            )
        )
    cert_path.write_bytes(certificate.public_bytes(serialization.Encoding.PEM))


def _still_valid(cert_path: Path, host: str) -> bool:
    certificate = x509.load_pem_x509_certificate(cert_path.read_bytes())
    if certificate.not_valid_after_utc < datetime.datetime.now(datetime.timezone.utc) + datetime.timedelta(days=1):
        return False
    names = certificate.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    return all(n in names for n in _subject_names(host))


def ensure_certificate(host: str, directory: Path | None = None) -> tuple[Path, Path]:
    """``(certificate, key)`` for ``host``: the cached pair, or a new one when missing, expiring or for another host."""
    directory = directory or cache_dir()
    safe = host.replace(":", "_").replace("/", "_")
    cert_path, key_path = directory / f"{safe}.cert.pem", directory / f"{safe}.key.pem"
    if not (cert_path.is_file() and key_path.is_file() and _still_valid(cert_path, host)):
        _write_certificate(host, cert_path, key_path)
    return cert_path, key_path


def fingerprint(cert_path: Path) -> str:
    """SHA-256 of the DER certificate, as browsers show it (AA:BB:...)."""
    der = ssl.PEM_cert_to_DER_cert(cert_path.read_text())
    return ":".join(f"{b:02X}" for b in hashlib.sha256(der).digest())


def server_context(host: str, directory: Path | None = None) -> tuple[ssl.SSLContext, Path]:
    cert_path, key_path = ensure_certificate(host, directory)
    context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
    context.minimum_version = ssl.TLSVersion.TLSv1_2
    context.load_cert_chain(cert_path, key_path)
    return context, cert_path
