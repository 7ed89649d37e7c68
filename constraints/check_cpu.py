"""Fail when the running environment holds a CUDA build of torch or any nvidia/CUDA wheel.

Run by every nox session that installs the packages (``nox -s tests`` in CI), so a dependency that
drags in a CUDA torch turns CI red instead of silently growing the environment by gigabytes.
Also prints the environment's size, which docs/benchmarks.md reports.
"""

from __future__ import annotations

import importlib.metadata
import os
import sys


def environment_bytes(root: str) -> int:
    total = 0
    for folder, _, files in os.walk(root):
        for name in files:
            path = os.path.join(folder, name)
            if not os.path.islink(path):
                total += os.path.getsize(path)
    return total


def main() -> int:
    names = sorted({(d.metadata["Name"] or "").lower() for d in importlib.metadata.distributions()})
    gpu = [n for n in names if n.startswith("nvidia-") or "cuda" in n or n.startswith("triton")]
    import torch

    problems = [f"GPU wheel installed: {n}" for n in gpu]
    if torch.version.cuda is not None:
        problems.append(f"torch {torch.__version__} is a CUDA build (CUDA {torch.version.cuda})")
    size_mb = environment_bytes(sys.prefix) / 2**20
    print(
        f"environment {sys.prefix}: {len(names)} distributions, {size_mb:,.0f} MiB, torch {torch.__version__}"
    )
    for p in problems:
        print(f"error: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
