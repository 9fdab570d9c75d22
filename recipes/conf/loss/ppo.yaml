# TorchRL ClipPPOLoss + GAE with an MLP policy (PPORS); on-policy, so the replay and
# updates_per_transition fields do not apply.
name: ppo
steps_per_batch: 1000
epochs: 10
minibatch_size: 64
clip_epsilon: 0.2
entropy_coeff: 0.01
critic_coeff: 0.5
gae_lambda: 0.95
max_grad_norm: 0.5
