# The Hydra Ray launcher pointed at a running Ray cluster: "auto" finds the cluster this machine belongs to
# (started with `ray start --head` / `ray start --address=HEAD:6379`), or the one in $RAY_ADDRESS.
# The plugin's default object-store size is dropped, since Ray refuses one when it joins a cluster.
defaults:
  - ray
  - _self_

ray:
  init:
    address: auto
    object_store_memory: null
