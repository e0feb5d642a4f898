# The learned predictor (issue 4): featurisation and training samples from any
# store, the options, and the learned and TorchScript predictor specs. All
# torch-free: the network, training, fine-tuning and the predictors
# themselves are in the LibTorch plugin (src/learned/torch/), which backend.cc
# loads when one of them is first called.
hindsight_module(NAME learned
  SOURCES features.cc dataset.cc model_config.cc evaluation.cc training_options.cc backend.cc
          learned_predictor.cc
  DEPS hindsight::prediction hindsight::traffic hindsight::metrics hindsight::log
       nlohmann_json::nlohmann_json
  TESTS test/features_test.cc test/dataset_test.cc
  TEST_DEPS hindsight::sim hindsight::scenarios)
