"""Policies, the diffusion actor, critics and the factorised action distribution."""

from rsma_torchrl.modules.heuristics import HoverFullPowerPolicy

__all__ = ["HoverFullPowerPolicy"]
