# Learned generative planners: the VQ-VAE social-navigation planner and the
# CVAE perception planner, as JointSamplers of generative/. Torch-free: the
# networks, their training and the samplers are in the LibTorch plugin
# (src/learned/torch/), which backend.cc loads when one is first needed.
hindsight_module(NAME learned_planners
  SOURCES common.cc kmeans.cc evaluation.cc vqvae.cc cvae.cc backend.cc register.cc
  DEPS hindsight::socialnav hindsight::perception hindsight::generative nlohmann_json::nlohmann_json
  TESTS test/kmeans_test.cc test/evaluation_test.cc
  TORCH_TESTS test/register_test.cc)
