eogs_add_module(NAME train
  SRCS
    adam.cc
    appearance.cc
    checkpoint.cc
    densification.cc
    early_stopping.cc
    initialization.cc
    losses.cc
    rng.cc
    train_options.cc
    trained_run.cc
    trainer.cc
    training_scene.cc
    training_targets.cc
    view_consistency.cc
  PUBLIC eogs_flow eogs_splat eogs_camera eogs_io eogs_util
  PRIVATE nlohmann_json::nlohmann_json)
