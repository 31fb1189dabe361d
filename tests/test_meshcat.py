"""Meshcat is never reachable from other machines."""

from pathlib import Path

from roledrake.output.visualization import start_meshcat

LISTEN = "0A"   # TCP state code in /proc/net/tcp*
LOOPBACK = {"0100007F",                               # 127.0.0.1
            "00000000000000000000000001000000"}       # ::1


def _listening_addresses(port):
    """Hex local addresses of the sockets listening on ``port``."""
    addresses = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        path = Path(table)
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            fields = line.split()
            address, port_hex = fields[1].split(":")
            if int(port_hex, 16) == port and fields[3] == LISTEN:
                addresses.append(address)
    return addresses


def test_meshcat_listens_on_localhost_only():
    meshcat = start_meshcat()
    addresses = _listening_addresses(meshcat.port())
    assert addresses, "meshcat is not listening"
    assert set(addresses) <= LOOPBACK, addresses
