"""The test suite's own setup: how many xdist workers ``-n auto`` starts (tests/conftest.py, rsma_torchrl/cpus.py)."""

import os

import pytest

from rsma_torchrl.cpus import available_cpus, cgroup_cpu_quota

AFFINITY = len(os.sched_getaffinity(0))


def write_v2(root, text):
    root.mkdir(exist_ok=True)
    (root / "cpu.max").write_text(text)
    return root


def write_v1(root, quota, period="100000"):
    (root / "cpu").mkdir(parents=True, exist_ok=True)
    (root / "cpu" / "cpu.cfs_quota_us").write_text(quota + "\n")
    (root / "cpu" / "cpu.cfs_period_us").write_text(period + "\n")
    return root


@pytest.mark.parametrize(("text", "quota"), [("150000 100000\n", 1.5), ("50000 100000", 0.5), ("max 100000\n", None)])
def test_cgroup_v2_quota_is_read_from_cpu_max(tmp_path, text, quota):
    assert cgroup_cpu_quota(write_v2(tmp_path / "cg", text)) == quota


@pytest.mark.parametrize(("quota", "expected"), [("200000", 2.0), ("-1", None)])
def test_cgroup_v1_quota_is_read_from_cfs_files(tmp_path, quota, expected):
    assert cgroup_cpu_quota(write_v1(tmp_path / "cg", quota)) == expected


def test_workers_follow_the_affinity_mask_without_a_quota(tmp_path):
    assert cgroup_cpu_quota(tmp_path) is None  # no cgroup files at all
    assert available_cpus(tmp_path) == AFFINITY
    assert available_cpus(write_v2(tmp_path / "cg", "max 100000")) == AFFINITY


def test_a_quota_below_the_affinity_mask_caps_the_workers(tmp_path):
    assert available_cpus(write_v2(tmp_path / "half", "50000 100000")) == 1  # never below one worker
    assert available_cpus(write_v1(tmp_path / "v1", "100000")) == 1
    assert available_cpus(write_v2(tmp_path / "many", f"{100000 * (AFFINITY + 8)} 100000")) == AFFINITY
