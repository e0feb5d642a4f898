# Learned generative planners (LibTorch): the VQ-VAE social-navigation planner
# and the CVAE perception planner, as JointSamplers of generative/.
hindsight_module(NAME genplan
  SOURCES register.cc
  DEPS hindsight::socialnav hindsight::generative hindsight::learned ${TORCH_LIBRARIES})
