# GDRS's diffusion actor (docs/system_model.md section 6); used by loss=sac only.
name: diffusion
denoising_steps: 20
beta_min: 0.1
beta_max: 10.0
eval_seed: 0
