# trainer/: everything that learns (paper Sec. 3.2, 4.1): demonstrations,
# state-estimator pretraining, SAC, the three-agent schedule, evaluation,
# checkpoints; writes the model bundle.
add_library(jezero_trainer
  agent_training.cpp
  dagger.cpp
  attack_flight.cpp
  navigation_filter.cpp
  attack_gradient.cpp
  attack_tamper.cpp
  bundle_scenario.cpp
  detector_training.cpp
  demonstrations.cpp
  estimator.cpp
  estimator_probe.cpp
  evaluate.cpp
  experiment_table5.cpp
  experiment_table6.cpp
  frame_set.cpp
  learning_curve.cpp
  own_flight_figures.cpp
  random_pairs.cpp
  replay.cpp
  sac.cpp
  shap_dataset.cpp
  shap_explainer.cpp
  state_encoding.cpp
  train_run.cpp
  vision_policy.cpp
  ensemble.cpp)
target_include_directories(jezero_trainer PUBLIC ${PROJECT_SOURCE_DIR})
# jezero_target: the executive's alarm rule (target/alarm_filter.hpp), flown in the loop as in flight.
target_link_libraries(jezero_trainer PUBLIC jezero_sim jezero_nn jezero_common jezero_target nlohmann_json::nlohmann_json)
jezero_warnings(jezero_trainer)
