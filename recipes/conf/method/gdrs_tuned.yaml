# @package _global_
# The tuned GDRS (agent=gdrs_tuned, recipes/conf/agent/gdrs_tuned.yaml) as a method of a figure's grid.
defaults:
  - override /agent: gdrs_tuned
method:
  name: gdrs_tuned
  kind: train
