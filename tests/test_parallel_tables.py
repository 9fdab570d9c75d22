"""Allocation tables solved side by side (solvers.parallel): worker processes write the one DP cache with the
tables the experts and the optima then read, solving nothing again, and each table is the in-process one."""

import dataclasses

import pytest
import torch

from rsma_torchrl.envs import ScenarioConfig
from rsma_torchrl.imitation.demonstrations import expert_placements, layout_policies, layouts_env, layouts_placements
from rsma_torchrl.solvers import optimum
from rsma_torchrl.solvers.allocation import allocation_table
from rsma_torchrl.solvers.parallel import solve_tables
from rsma_torchrl.trainers.evaluation import eval_optima


@pytest.mark.long(30)
def test_tables_solved_in_two_processes_are_what_the_experts_and_optima_read(tmp_path, monkeypatch):
    monkeypatch.setenv("RSMA_TORCHRL_CACHE", str(tmp_path))
    cfg = ScenarioConfig(num_gts=2, observe_tasks=True)
    jobs = expert_placements(cfg, [11, 12]) + layouts_placements(cfg, [13])
    assert solve_tables(jobs, processes=2) == 3
    assert len(list((tmp_path / "table").glob("*.pt"))) == 3
    assert solve_tables(jobs, processes=2) == 0  # all cached
    scenario, terminals = jobs[0]
    stored = optimum.cached_allocation_table(scenario, terminals)
    fresh = allocation_table(scenario, *terminals)
    assert all(torch.equal(a, b) if isinstance(a, torch.Tensor) else a == b
               for a, b in zip(dataclasses.astuple(stored), dataclasses.astuple(fresh)))
    monkeypatch.setattr(optimum, "allocation_table", lambda *args: pytest.fail("a table was solved again"))
    layout_policies("dp", cfg, [11, 12])
    assert eval_optima(layouts_env(cfg, [13])) is not None


def test_solve_tables_refuses_a_bad_process_count():
    with pytest.raises(ValueError, match="processes=0 is invalid: must be an integer >= 1"):
        solve_tables([], processes=0)
