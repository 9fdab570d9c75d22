# GDRS's diffusion actor (docs/system_model.md section 6); used by loss=sac only.
name: diffusion
denoising_steps: 20
beta_min: 0.1
beta_max: 10.0
eval_seed: 0
logit_scale: null      # s0 > 0: logits = a learned per-logit gain (starting at s0) times z_0; null: the paper's
loss_noise: fresh      # fresh: new chain noise in every loss evaluation, as collection samples (the paper); fixed: the eval_seed draw in every update (the project's default before 2026-12-21)
eps_tanh: true         # false: the chain's noise estimate without the paper's tanh (DDPM's raw denoiser output)
saturation_penalty: 0.0  # lambda > 0: the actor loss adds lambda * mean relu(|x| - 2.65)^2 over the tanh's inputs x
learn_logit_scale: true  # false: the gain stays s0 (a fixed softmax temperature 1 / s0); only with logit_scale
logit_bound: null      # c > 0: logits kept in (-c, c) (diffusion: bounded x0 estimate at every step; mlp: c tanh(x / c)); null: the paper's
ema_decay: 0.0         # d in (0, 1): evaluate a moving average of the actor's weights (w_avg <- d w_avg + (1 - d) w per update); 0: the trained weights
