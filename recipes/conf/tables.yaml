# The committed tables' members that are not study rows (a row says its own tables: method.tables of conf/row/,
# rsma_torchrl/analysis/row_tables.py). Read by recipes/aggregate.py; not a Hydra config of any recipe.
headline:      # RESULTS.md's first table, beside its rows (order: the position among them; the centroid is last)
  cloned:      # the one policy for every layout, read from its imitation run (under results/)
    name: imitation-mlp-500
    run: demonstrations/imitation-mlp-500/seed_0
    order: 9
    what: "one MLP policy for every layout, cloned from the DP on 500 other layouts, then DAgger (`python recipes/imitate.py imitation.layouts=500`; no training on these layouts)"
  centroid: "centroid heuristic (no training)"
demonstrations:  # results/demonstrations/: the generalisation part's methods beside the imitation runs
  generalisation: generalise
  methods: [centroid, sac_mlp_envs8, sac_mlp, gdrs_tuned]
