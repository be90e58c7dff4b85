eogs_add_module(NAME train
  SRCS
    adam.cc
    appearance.cc
    losses.cc
    rng.cc
    view_consistency.cc
  PUBLIC eogs_util)
