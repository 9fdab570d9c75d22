# A plain MLP actor: with loss=sac, the "discrete SAC without diffusion" ablation.
name: mlp
logit_bound: null      # c > 0: logits kept in (-c, c) (diffusion: bounded x0 estimate at every step; mlp: c tanh(x / c)); null: the paper's
