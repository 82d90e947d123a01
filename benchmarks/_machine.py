"""Describe the machine a benchmark ran on (imported by the benchmark scripts:
``sys.path.insert(0, "benchmarks"); from _machine import describe``)."""

from __future__ import annotations

import os
import platform
import sys


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def describe() -> dict:
    """Platform, CPU model, logical core count, Python, NumPy and SciPy versions, thread env."""
    import numpy
    import scipy

    return {
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "unset"),
        "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "unset"),
    }


def print_machine(file=None) -> dict:
    """Print :func:`describe` as ``key: value`` lines and return it."""
    d = describe()
    for k, v in d.items():
        print(f"{k}: {v}", file=file or sys.stdout)
    return d


if __name__ == "__main__":
    print_machine()
