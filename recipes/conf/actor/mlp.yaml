# A plain MLP actor: with loss=sac, the "discrete SAC without diffusion" ablation.
name: mlp
