"""How many CPUs this process may use: the affinity mask, capped by the cgroup's CPU quota.

``os.sched_getaffinity`` (what pytest-xdist's ``-n auto`` and ``os.process_cpu_count`` count) sees every
core a container may be scheduled on, not the quota it is held to: a pod limited to 2 CPUs on a 64-core host
reports 64. The test suite sizes its workers with ``available_cpus`` and the throughput benchmark its
concurrent processes.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

CGROUP_ROOT = Path("/sys/fs/cgroup")


def cgroup_cpu_quota(root: Path = CGROUP_ROOT) -> float | None:
    """The CPUs this process's cgroup may use per period (cgroup v2 ``cpu.max`` or v1 ``cpu.cfs_quota_us`` /
    ``cpu.cfs_period_us``), or None where no quota is set or the files are not there."""
    try:
        if (root / "cpu.max").is_file():
            quota, period = (root / "cpu.max").read_text().split()[:2]
        else:
            quota = (root / "cpu" / "cpu.cfs_quota_us").read_text().strip()
            period = (root / "cpu" / "cpu.cfs_period_us").read_text().strip()
    except (OSError, ValueError):
        return None
    if quota in ("max", "-1") or float(period) <= 0:
        return None
    return float(quota) / float(period)


def available_cpus(root: Path = CGROUP_ROOT) -> int:
    """The process's affinity mask, capped by its cgroup's CPU quota (rounded up), at least 1."""
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    quota = cgroup_cpu_quota(root)
    return max(1, min(cpus, math.ceil(quota))) if quota else cpus
