# @package _global_
# Regime map axis: the square area's side (m), area_y following area_x; the other parameters at the default's.
axis: env.area_x
env:
  area_y: ${env.area_x}
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.area_x: 500.0,1000.0,2000.0
