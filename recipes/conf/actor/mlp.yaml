# A plain MLP actor: with loss=sac, the "discrete SAC without diffusion" ablation.
name: mlp
logit_bound: null      # c > 0: logits kept in (-c, c) (diffusion: bounded x0 estimate at every step; mlp: c tanh(x / c)); null: the paper's
ema_decay: 0.0         # d in (0, 1): evaluate a moving average of the actor's weights (w_avg <- d w_avg + (1 - d) w per update); 0: the trained weights
