"""Probabilistic policies over the factorised one-hot action: the diffusion actor or a plain MLP."""

from __future__ import annotations

from tensordict.nn import TensorDictModule
from torchrl.envs.utils import ExplorationType
from torchrl.modules import ProbabilisticActor

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.diffusion import (
    BETA_MAX,
    BETA_MIN,
    DENOISING_STEPS,
    DiffusionActor,
    NoiseMarginalLogits,
    ReverseDiffusion,
)
from rsma_torchrl.modules.distribution import FactorizedCategorical
from rsma_torchrl.modules.networks import mlp_logits

ACTORS = ("diffusion", "mlp")


def make_policy(env: RsmaMecEnv, actor: str = "diffusion", denoising_steps: int = DENOISING_STEPS,
                beta_min: float = BETA_MIN, beta_max: float = BETA_MAX, eval_seed: int = 0,
                return_log_prob: bool = False, mish: str = "torch", population: int = 1,
                logit_bound: float | None = None, logit_scale: float | None = None,
                learn_logit_scale: bool = True, eps_tanh: bool = True, saturation_penalty: float = 0.0
                ) -> ProbabilisticActor:
    """ProbabilisticActor: logits from the DiffusionActor (GDRS) or an MLP, then FactorizedCategorical;
    ``population`` independent actors on member-major batches (``modules.population``). ``logit_bound`` = c
    keeps the logits in (-c, c): the diffusion chain bounds its x0 estimate, the MLP ends in c tanh(x / c).
    ``logit_scale`` = s0 gives the diffusion actor's logits a gain starting at s0, learned unless
    ``learn_logit_scale`` is False, and ``eps_tanh`` False drops the paper's tanh of the chain's noise
    estimate and ``saturation_penalty`` > 0 penalises its saturation (``ReverseDiffusion``)."""
    obs_dim = env.observation_spec["observation"].shape[-1]
    nvec = env.action_branches.nvec
    if actor == "diffusion":
        logits = DiffusionActor(obs_dim, nvec, denoising_steps, beta_min, beta_max, eval_seed, mish=mish,
                                population=population, x0_bound=logit_bound, logit_scale=logit_scale,
                                learn_logit_scale=learn_logit_scale, eps_tanh=eps_tanh,
                                saturation_penalty=saturation_penalty)
    elif actor == "mlp":
        if logit_scale is not None:
            raise ValueError(f"logit_scale={logit_scale} is invalid for actor='mlp': it is an option of the "
                             "diffusion actor, must be null")
        if saturation_penalty:
            raise ValueError(f"saturation_penalty={saturation_penalty} is invalid for actor='mlp': it is an option "
                             "of the diffusion actor, must be 0")
        logits = mlp_logits(obs_dim, nvec, mish=mish, population=population, logit_bound=logit_bound)
    else:
        raise ValueError(f"actor={actor!r} is invalid: must be one of {ACTORS}")
    return _categorical_actor(env, logits, return_log_prob)


def noise_marginal_policy(env: RsmaMecEnv, policy: ProbabilisticActor, draws: int) -> ProbabilisticActor:
    """The diffusion ``policy`` whose logits are its branch probabilities averaged over ``draws`` runs of its
    chain (``NoiseMarginalLogits``), so its deterministic action is the mode of the policy over the chain's
    noise; it shares ``policy``'s parameters."""
    chains = [m for m in policy.modules() if isinstance(m, ReverseDiffusion)]
    if not chains:
        raise ValueError(f"mode_draws={draws} is invalid for a policy without a diffusion chain: its mode is "
                         "exact, must be 1")
    logits = TensorDictModule(NoiseMarginalLogits(chains[0], env.action_branches.nvec, draws),
                              in_keys=["observation"], out_keys=["logits"])
    return _categorical_actor(env, logits, False)


def _categorical_actor(env: RsmaMecEnv, logits: TensorDictModule, return_log_prob: bool) -> ProbabilisticActor:
    """ProbabilisticActor of FactorizedCategorical over the ``logits`` the module writes."""
    return ProbabilisticActor(
        logits,
        in_keys=["logits"],
        out_keys=["action"],
        spec=env.action_spec_unbatched,
        distribution_class=FactorizedCategorical,
        distribution_kwargs={"nvec": env.action_branches.nvec},
        default_interaction_type=ExplorationType.RANDOM,
        return_log_prob=return_log_prob,
    ).to(env.device)
