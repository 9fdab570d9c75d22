"""Builders wiring each agent to TorchRL's stock losses: GDRS (DiscreteSAC), PPORS (ClipPPO), DQNRS (DQN)."""

from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.dqn import make_dqn
from rsma_torchrl.objectives.gdrs import make_gdrs
from rsma_torchrl.objectives.policies import make_policy
from rsma_torchrl.objectives.ppo import make_ppo

__all__ = ["Agent", "make_dqn", "make_gdrs", "make_policy", "make_ppo"]
