"""Meshcat is never reachable from other machines."""

import subprocess

from roledrake.visualization import start_meshcat


def test_meshcat_listens_on_localhost_only():
    meshcat = start_meshcat()
    listening = subprocess.run(["ss", "-ltnH", f"sport = :{meshcat.port()}"],
                               capture_output=True, text=True).stdout
    addresses = [line.split()[3] for line in listening.splitlines()]
    assert addresses, "meshcat is not listening"
    assert all(address.startswith(("127.0.0.1:", "[::1]:"))
               for address in addresses), addresses
