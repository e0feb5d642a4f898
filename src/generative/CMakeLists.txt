# Generative planners' likelihoods (docs/method.md §1, §3, §4): the joint-sampler
# contract, per-step product-kernel KDE with exact box probabilities and the
# Bayes conditional, generalized regret. Plain C++: learned samplers (VQ-VAE,
# CVAE, LibTorch) implement JointSampler in their own module.
hindsight_module(NAME generative
  SOURCES sampler.cc kde.cc generalized_regret.cc sampler_registry.cc
  DEPS hindsight::core hindsight::metrics
  TESTS test/sampler_test.cc test/kde_test.cc test/generalized_regret_test.cc
        test/sampler_registry_test.cc)
