"""DP solves side by side (solvers.parallel): DP experts solved in two worker processes are the ones solved here,
and tables solved there are what the optima then read from the one DP cache, solving nothing again."""

import pytest
import torch

from rsma_torchrl.envs import ScenarioConfig
from rsma_torchrl.imitation.demonstrations import layout_policies, layouts_env, layouts_placements
from rsma_torchrl.solvers import optimum
from rsma_torchrl.solvers.parallel import pool_map, solve_tables
from rsma_torchrl.trainers.evaluation import eval_optima


@pytest.mark.long(30)
def test_experts_and_tables_solved_in_two_processes_are_those_solved_here(tmp_path, monkeypatch):
    monkeypatch.setenv("RSMA_TORCHRL_CACHE", str(tmp_path / "pool"))
    cfg = ScenarioConfig(num_gts=2, observe_tasks=True)
    pooled = layout_policies("dp", cfg, [11, 12], processes=2).policies
    assert len(list((tmp_path / "pool" / "table").glob("*.pt"))) == 2  # the workers wrote the one cache
    jobs = layouts_placements(cfg, [13, 14])
    assert solve_tables(jobs, processes=2) == 2 and solve_tables(jobs, processes=2) == 0  # then all cached
    monkeypatch.setattr(optimum, "allocation_table", lambda *args: pytest.fail("a table was solved again"))
    assert eval_optima(layouts_env(cfg, [13, 14])) is not None
    monkeypatch.undo()
    monkeypatch.setenv("RSMA_TORCHRL_CACHE", str(tmp_path / "here"))
    here = layout_policies("dp", cfg, [11, 12]).policies
    assert all(torch.equal(a.motions, b.motions) and torch.equal(a.table.choice_ok, b.table.choice_ok)
               for a, b in zip(pooled, here))
    assert pooled[1].model.next_state is pooled[0].model.next_state  # the grid's next states held once


def test_pool_map_keeps_order_and_refuses_a_bad_process_count():
    assert pool_map(divmod, [(7, 2), (9, 4)]) == [(3, 1), (2, 1)]
    assert layouts_placements(ScenarioConfig(), range(0)) == []  # imitate's validation layouts, when there are none
    with pytest.raises(ValueError, match="processes=0 is invalid: must be an integer >= 1"):
        pool_map(divmod, [], processes=0)
    with pytest.raises(ValueError, match="processes=0 is invalid: must be an integer >= 1"):
        solve_tables([], processes=0)
