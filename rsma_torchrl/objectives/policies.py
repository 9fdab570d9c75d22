"""Probabilistic policies over the factorised one-hot action: the diffusion actor, a plain MLP or the
permutation-equivariant set actor; the one place where an actor config becomes the network that writes logits."""

from __future__ import annotations

from collections.abc import Sequence

from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torch import nn
from torchrl.envs.utils import ExplorationType
from torchrl.modules import ProbabilisticActor

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.diffusion import ChainNoise, DiffusionActor, NoiseMarginalLogits, ReverseDiffusion
from rsma_torchrl.modules.distribution import FactorizedCategorical
from rsma_torchrl.modules.networks import SoftBound, mlp_logits
from rsma_torchrl.modules.set_actor import SetLogits
from rsma_torchrl.objectives.configs import ActorConfig, DiffusionActorConfig, MlpActorConfig, SetActorConfig

SATURATION_KEY = "saturation"  # where the loss's diffusion actor writes its chain's saturation term


def make_policy(env: RsmaMecEnv, actor: ActorConfig = DiffusionActorConfig(), return_log_prob: bool = False,
                mish: str = "torch", population: int = 1, chain: str = "autograd") -> ProbabilisticActor:
    """ProbabilisticActor: logits from the network ``actor`` names (``ACTOR_LOGITS``: the DiffusionActor of GDRS,
    fresh chain noise: collection's; an MLP; the set actor), then FactorizedCategorical; ``population``
    independent actors on member-major batches (``modules.population``); ``chain`` 'fused': the diffusion chain
    by ``modules.fused_chain`` (refused for the other actors, which have no chain)."""
    if chain == "fused":
        if not isinstance(actor, DiffusionActorConfig):
            raise ValueError(f"chain='fused' is invalid with actor={actor.name}: only the diffusion actor has a chain")
        logits = diffusion_logits(env, actor, mish, population, chain)
    else:
        logits = ACTOR_LOGITS[actor.name](env, actor, mish, population)
    return _categorical_actor(env, logits, return_log_prob)


def diffusion_logits(env: RsmaMecEnv, actor: DiffusionActorConfig, mish: str, population: int,
                     chain: str = "autograd") -> TensorDictModule:
    """observation -> logits by GDRS's reverse diffusion chain (``DiffusionActor``), fresh noise at every call."""
    network = ReverseDiffusion(env.observation_spec["observation"].shape[-1], sum(env.action_branches.nvec),
                               actor.denoising_steps, actor.beta_min, actor.beta_max,
                               mish=mish, population=population, x0_bound=actor.logit_bound,
                               logit_scale=actor.logit_scale, learn_logit_scale=actor.learn_logit_scale,
                               eps_tanh=actor.eps_tanh, saturation_penalty=actor.saturation_penalty,
                               hidden=actor.hidden_width, chain=chain)
    return DiffusionActor(network, ChainNoise())


def set_logits(env: RsmaMecEnv, actor: SetActorConfig, mish: str, population: int) -> TensorDictModule:
    """observation -> logits by ``SetLogits`` for the env's branches; one actor only (``population`` 1)."""
    if population != 1:
        raise ValueError(f"population={population} is invalid with actor=set: the set actor trains one member at a "
                         "time (population=1)")
    branches = env.action_branches
    k = env.config.num_gts
    net = SetLogits(env.config.observe_tasks, branches.nvec[:3], branches.nvec[3], branches.nvec[3 + k],
                    width=actor.width, mish=mish, observe_scenario=env.config.observe_scenario)
    if actor.logit_bound is not None:
        net = nn.Sequential(net, SoftBound(actor.logit_bound))
    return TensorDictModule(net, in_keys=["observation"], out_keys=["logits"])


def flat_mlp_logits(env: RsmaMecEnv, actor: MlpActorConfig, mish: str, population: int) -> TensorDictModule:
    """observation -> logits by an MLP over the flat observation (PPORS's policy, the SAC ablation's actor)."""
    return mlp_logits(env.observation_spec["observation"].shape[-1], env.action_branches.nvec, mish=mish,
                      population=population, logit_bound=actor.logit_bound)


def check_shared(envs: Sequence[RsmaMecEnv], actor: ActorConfig) -> None:
    """Refuse, before any work, a mix of envs that one actor cannot act on: only the set actor's weights fit every
    K, and the envs must agree on everything but K that its shapes depend on (the motion's branches, each GT's
    options, what it observes)."""
    if len(envs) > 1 and not isinstance(actor, SetActorConfig):
        raise ValueError(f"actor={actor.name} is invalid for a mix of {len(envs)} scenarios: only actor=set acts at "
                         "any number of GTs")

    def shapes(env: RsmaMecEnv) -> tuple:
        k, nvec = env.config.num_gts, env.action_branches.nvec
        return tuple(nvec[:3]), nvec[3], nvec[3 + k], env.config.observe_tasks, env.config.observe_scenario

    differ = [env.config.num_gts for env in envs[1:] if shapes(env) != shapes(envs[0])]
    if differ:
        raise ValueError(f"num_gts={differ} is invalid beside num_gts={envs[0].config.num_gts} for one set actor: "
                         "their motion branches, GT options or observation fields (observe_tasks, observe_scenario) "
                         "differ")


def shared_policies(envs: Sequence[RsmaMecEnv], actor: ActorConfig, mish: str = "torch") -> list[ProbabilisticActor]:
    """One actor's policy on each of ``envs`` (a mix of K, ``check_shared``), all sharing its weights."""
    check_shared(envs, actor)
    first = make_policy(envs[0], actor, mish=mish)
    logits = first.module[0]
    return [first, *(_categorical_actor(env, logits, False) for env in envs[1:])]


# an actor kind: its config in objectives.configs.ACTOR_CONFIGS, its network here, the losses it fits in LOSS_ACTORS
ACTOR_LOGITS = {"diffusion": diffusion_logits, "mlp": flat_mlp_logits, "set": set_logits}


def diffusion_chain(policy: TensorDictModuleBase) -> ReverseDiffusion | None:
    """The reverse chain a policy runs, or None for a policy without one."""
    return next((m for m in policy.modules() if isinstance(m, ReverseDiffusion)), None)


def with_chain_noise(env: RsmaMecEnv, policy: ProbabilisticActor, noise: ChainNoise,
                     saturation: bool = False) -> ProbabilisticActor:
    """``policy`` with its chain run on ``noise``'s draws (and, with ``saturation``, writing the chain's
    saturation term to SATURATION_KEY); it shares ``policy``'s parameters. A policy without a chain is
    returned as it is."""
    chain = diffusion_chain(policy)
    if chain is None:
        return policy
    return _categorical_actor(env, DiffusionActor(chain, noise, saturation_key=SATURATION_KEY if saturation else None),
                              False)


def noise_marginal_policy(env: RsmaMecEnv, policy: ProbabilisticActor, draws: int,
                          noise: ChainNoise) -> ProbabilisticActor:
    """The diffusion ``policy`` whose logits are its branch probabilities averaged over ``draws`` runs of its
    chain on ``noise``'s draws (``NoiseMarginalLogits``), so its deterministic action is the mode of the policy
    over the chain's noise; it shares ``policy``'s parameters."""
    chain = diffusion_chain(policy)
    if chain is None:
        raise ValueError(f"mode_draws={draws} is invalid for a policy without a diffusion chain: its mode is "
                         "exact, must be 1")
    logits = TensorDictModule(NoiseMarginalLogits(chain, env.action_branches.nvec, draws, noise),
                              in_keys=["observation"], out_keys=["logits"])
    return _categorical_actor(env, logits, False)


def _categorical_actor(env: RsmaMecEnv, logits: TensorDictModuleBase, return_log_prob: bool) -> ProbabilisticActor:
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
