"""Certificates for a fleet's mutual TLS (``profeta router --certs DIR fleet.toml``), so nobody needs openssl.

:func:`make_certificates` writes a certificate authority (``ca.pem``, its key
``ca.key``), the router's certificate (``router.pem``/``router.key``, valid
for the host names and addresses given, and ``localhost``/``127.0.0.1``) and one
per agent login (``NAME.pem``/``NAME.key``) whose common name is the login, as
the router's access control matches it. Keys are written with mode 0600. It
needs the ``cryptography`` package (the ``zenoh`` extra).
"""

from __future__ import annotations

import datetime
import ipaddress
import os
from pathlib import Path
from typing import Iterable

__all__ = ["make_certificates"]

#: How long the certificates made are valid.
VALID_DAYS = 825


def _write(path: Path, data: bytes, private: bool) -> None:
    if path.exists():
        path.unlink()  # a fresh file, so a key is never left readable by others
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600 if private else 0o644)
    with os.fdopen(fd, "wb") as out:
        out.write(data)


def _alt_names(hosts: Iterable[str]) -> list:
    from cryptography import x509

    names: list = []
    for host in dict.fromkeys(["localhost", "127.0.0.1", *hosts]):
        try:
            names.append(x509.IPAddress(ipaddress.ip_address(host)))
        except ValueError:
            names.append(x509.DNSName(host))
    return names


def make_certificates(directory: str | os.PathLike, logins: Iterable[str], hosts: Iterable[str] = (),
                      fleet: str = "profeta") -> list[Path]:
    """Write a CA, the router's certificate and one per login in ``directory``; the files written.

    An existing ``ca.pem``/``ca.key`` there is reused, so certificates for agents
    added later are signed by the same authority.
    """
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    now = datetime.datetime.now(datetime.timezone.utc) - datetime.timedelta(minutes=5)
    written: list[Path] = []

    def pem_key(key: ec.EllipticCurvePrivateKey) -> bytes:
        return key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                 serialization.NoEncryption())

    ca_pem, ca_key_file = out / "ca.pem", out / "ca.key"
    if ca_pem.is_file() and ca_key_file.is_file():
        ca_cert = x509.load_pem_x509_certificate(ca_pem.read_bytes())
        ca_key = serialization.load_pem_private_key(ca_key_file.read_bytes(), None)
    else:
        ca_key = ec.generate_private_key(ec.SECP256R1())
        ca_name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, f"{fleet} fleet CA")])
        ca_cert = (x509.CertificateBuilder().subject_name(ca_name).issuer_name(ca_name)
                   .public_key(ca_key.public_key()).serial_number(x509.random_serial_number())
                   .not_valid_before(now).not_valid_after(now + datetime.timedelta(days=VALID_DAYS))
                   .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
                   .add_extension(x509.KeyUsage(False, False, False, False, False, True, True, False, False),
                                  critical=True)
                   .sign(ca_key, hashes.SHA256()))
        _write(ca_key_file, pem_key(ca_key), True)
        _write(ca_pem, ca_cert.public_bytes(serialization.Encoding.PEM), False)
        written += [ca_pem, ca_key_file]

    def issue(stem: str, common_name: str, server: bool) -> None:
        key = ec.generate_private_key(ec.SECP256R1())
        builder = (x509.CertificateBuilder()
                   .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, common_name)]))
                   .issuer_name(ca_cert.subject).public_key(key.public_key())
                   .serial_number(x509.random_serial_number())
                   .not_valid_before(now).not_valid_after(now + datetime.timedelta(days=VALID_DAYS))
                   .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
                   .add_extension(x509.ExtendedKeyUsage(
                       [ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH] if server
                       else [ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False))
        if server:
            builder = builder.add_extension(x509.SubjectAlternativeName(_alt_names(hosts)), critical=False)
        cert = builder.sign(ca_key, hashes.SHA256())
        _write(out / f"{stem}.key", pem_key(key), True)
        _write(out / f"{stem}.pem", cert.public_bytes(serialization.Encoding.PEM), False)
        written.extend([out / f"{stem}.pem", out / f"{stem}.key"])

    issue("router", "router", True)
    for login in logins:
        issue(login, login, False)
    return written
