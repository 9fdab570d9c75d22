"""rsma-torchrl: learning-based control of RSMA UAV edge-computing networks on TorchRL."""

from rsma_torchrl.envs import RsmaMecEnv, ScenarioConfig

__all__ = ["RsmaMecEnv", "ScenarioConfig"]
__version__ = "0.1.0"
