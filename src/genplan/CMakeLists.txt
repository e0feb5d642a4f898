# Learned generative planners (LibTorch): the VQ-VAE social-navigation planner
# and the CVAE perception planner, as JointSamplers of generative/. Only
# nets.cc, vqvae.cc and cvae.cc include torch; the public headers are
# torch-free.
hindsight_module(NAME genplan
  SOURCES common.cc kmeans.cc evaluation.cc nets.cc vqvae.cc cvae.cc register.cc
  DEPS hindsight::socialnav hindsight::generative hindsight::learned
       nlohmann_json::nlohmann_json ${TORCH_LIBRARIES}
  TESTS test/kmeans_test.cc test/evaluation_test.cc test/vqvae_test.cc test/cvae_test.cc
        test/register_test.cc)
