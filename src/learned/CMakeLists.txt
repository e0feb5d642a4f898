# The learned predictor (issue 4): featurisation and training samples from any
# store (torch-free), the LibTorch network, training / fine-tuning, and the
# learned and TorchScript predictors behind the Predictor interface. Only
# net.cc, training.cc and learned_predictor.cc include torch.
hindsight_module(NAME learned
  SOURCES features.cc dataset.cc model_config.cc evaluation.cc net.cc training.cc
          learned_predictor.cc
  DEPS hindsight::prediction hindsight::traffic hindsight::metrics hindsight::log
       nlohmann_json::nlohmann_json ${TORCH_LIBRARIES}
  TESTS test/features_test.cc test/dataset_test.cc test/net_test.cc test/training_test.cc
        test/learned_predictor_test.cc
  TEST_DEPS hindsight::sim hindsight::scenarios)
