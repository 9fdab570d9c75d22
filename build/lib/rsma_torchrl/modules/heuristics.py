"""Fixed reference policies over the env's one-hot action (no learning)."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv


class HoverFullPowerPolicy(TensorDictModuleBase):
    """Hover at the start (move I, altitude I, shortest slot) and offload every GT at full power.

    'Full power' is the first power tuple whose fractions sum to 1 (e.g. (1/4, 3/4)); with the
    default equal split every such tuple gives the same NOMA-equivalent rate.
    """

    in_keys = []
    out_keys = ["action"]

    def __init__(self, env: RsmaMecEnv) -> None:
        super().__init__()
        layout, k = env.action_layout, env.config.num_gts
        full = next(i for i, p in enumerate(layout.power_fractions) if abs(sum(p) - 1) < 1e-9)
        index = torch.tensor([4, 2, 0] + [1] * k + [full] * k, device=env.device)
        self.register_buffer("action", layout.encode(index))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return tensordict.set("action", self.action.expand(*tensordict.batch_size, -1).clone())
