"""Write the lock file: the exact version of every distribution in this environment.

``nox -s lock`` runs it in a fresh environment where the packages were just installed at the
newest versions their ranges allow (torch held at the CPU build); ``nox -s tests`` (CI) installs
from the result, so a green run means the same on every machine. The packages themselves
(editable installs, or stale metadata of them) are left out.
"""

from __future__ import annotations

import platform
import subprocess
import sys
import time
from pathlib import Path


def main(out: str) -> None:
    frozen = subprocess.run(
        [sys.executable, "-m", "pip", "freeze", "--exclude-editable"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.splitlines()
    ours = ("aria2mano==", "aria2mesh==", "hug-grasp==", "hug_grasp==", "hug==")  # stale metadata, if any
    pins = sorted(
        (line for line in frozen if "==" in line and not line.startswith(("-e", *ours))), key=str.lower
    )
    header = [
        "# The test environment's exact versions, written by `nox -s lock` (constraints/write_lock.py).",
        f"# Resolved {time.strftime('%Y-%m-%d', time.gmtime())} on Python {platform.python_version()}, "
        f"{platform.system()} {platform.machine()}, from the newest versions the packages' ranges allow",
        "# with torch held at the CPU build (constraints/cpu.txt). Regenerate with `nox -s lock`.",
    ]
    Path(out).write_text("\n".join(header + pins) + "\n")
    print(f"{out}: {len(pins)} pins")


if __name__ == "__main__":
    main(sys.argv[1])
