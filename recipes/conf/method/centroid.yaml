# @package _global_
# Reference policy: fly to the GT centroid at the speed limit and circle it, full power (no training).
method:
  name: centroid
  kind: heuristic
