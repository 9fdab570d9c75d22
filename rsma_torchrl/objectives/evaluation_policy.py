"""What an evaluation acts with, decided here and not in the loss: the trained weights or their moving average,
the diffusion chain's evaluation noise, and the mode over several chain runs."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from tensordict.nn import TensorDictModuleBase
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.diffusion import ChainNoise
from rsma_torchrl.objectives.policies import noise_marginal_policy, with_chain_noise


@dataclass
class EvaluationPolicy:
    """The deterministic policies an evaluation runs, built over ``trained`` (the module training updates).

    ``policy`` acts with ``trained``'s weights, or with ``ema_decay`` > 0 with their exponential moving average
    (updated by ``update`` after every optimiser step), and then ``online`` acts with the trained weights so an
    evaluation can report both. A diffusion chain runs on the noise seeded ``noise_seed`` (``with_noise_seed``
    gives another seed's policy), and with ``mode_draws`` N > 1 the action is the policy's per-branch mode over
    N chain runs (``policies.noise_marginal_policy``). Policies without a chain act as they are.
    """

    env: RsmaMecEnv
    trained: TensorDictModuleBase
    noise_seed: int = 0
    mode_draws: int = 1
    ema_decay: float = 0.0
    average: AveragedModel | None = field(init=False)
    policy: TensorDictModuleBase = field(init=False)
    online: TensorDictModuleBase | None = field(init=False)

    def __post_init__(self) -> None:
        self.average = None
        if self.ema_decay:
            self.average = AveragedModel(self.trained, multi_avg_fn=get_ema_multi_avg_fn(self.ema_decay),
                                         use_buffers=False)
            self.average.requires_grad_(False)
        self.policy = self.with_noise_seed(self.noise_seed)
        self.online = None if self.average is None else self._acting(self.trained, self.noise_seed)

    def configured(self, mode_draws: int, ema_decay: float) -> EvaluationPolicy:
        """The same over the same trained module, with these evaluation settings (a fresh average)."""
        return replace(self, mode_draws=mode_draws, ema_decay=ema_decay)

    def with_noise_seed(self, seed: int) -> TensorDictModuleBase:
        """``policy`` with the chain's noise seeded ``seed``."""
        return self._acting(self.trained if self.average is None else self.average.module, seed)

    def _acting(self, weights: TensorDictModuleBase, seed: int) -> TensorDictModuleBase:
        noise = ChainNoise(seed)
        if self.mode_draws > 1:
            return noise_marginal_policy(self.env, weights, self.mode_draws, noise)
        return with_chain_noise(self.env, weights, noise)

    def update(self) -> None:
        """Move the average towards the trained weights (after an optimiser step); nothing without one."""
        if self.average is not None:
            self.average.update_parameters(self.trained)

    def state_dict(self) -> dict | None:
        return None if self.average is None else self.average.state_dict()

    def load_state_dict(self, state: dict | None) -> None:
        if (state is None) != (self.average is None):
            raise ValueError(f"the weight average's state is {'absent' if state is None else 'present'} but this "
                             f"evaluation {'has' if self.average is not None else 'has no'} average "
                             f"(eval.ema_decay={self.ema_decay})")
        if self.average is not None:
            self.average.load_state_dict(state)
