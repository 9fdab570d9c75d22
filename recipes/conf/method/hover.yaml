# @package _global_
# Reference policy: hover at the start, every GT offloads at full power every slot (no training).
method:
  name: hover
  kind: heuristic
