# @package _global_
# Study row sac-mlp-exact-init-imitation500-prior0.1-nstep3: sac-mlp-exact-init-imitation500-prior0.1 with optim.n_steps=3 (three-step returns for the critics) (gdrs.py): the agent, warm-started
# from the 500-layout imitation policy, kept near it by 0.1 * KL(pi || pi_init) and learning the motion alone
# (allocation=exact).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp-500/seed_0/policy.pt
allocation: exact
loss:
  prior_weight: 0.1
optim:
  n_steps: 3
method:
  name: sac-mlp-exact-init-imitation500-prior0.1-nstep3
  kind: train
