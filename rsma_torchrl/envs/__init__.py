"""The RSMA UAV-MEC environment: config, physics, the batched TorchRL env and gymnasium fronts (single, vector)."""

import gymnasium

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv

GYM_ID = "RsmaMec-v0"

if GYM_ID not in gymnasium.registry:
    gymnasium.register(id=GYM_ID, entry_point="rsma_torchrl.envs.gym_env:RsmaMecGymEnv",
                       vector_entry_point="rsma_torchrl.envs.gym_vector_env:RsmaMecVectorEnv")

__all__ = ["GYM_ID", "ActionBranches", "RsmaMecEnv", "ScenarioConfig"]
