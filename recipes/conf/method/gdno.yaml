# @package _global_
# GDNO: the GDRS agent under NOMA (one message per GT, SIC by descending gain).
method:
  name: gdno
  kind: train
env:
  access: noma
