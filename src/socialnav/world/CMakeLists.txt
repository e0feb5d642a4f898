# The social-navigation world (docs/socialnav.md): Dubins robot, single-integrator
# pedestrian, two robot goals, three human goals and the behavior cue; its
# rule-based generator (a JointSampler of generative/); real pedestrian tracks
# (tracks/) placed into the scene.
hindsight_module(NAME socialnav
  SOURCES kinematics.cc world.cc rule_based.cc real_tracks.cc register.cc
  DEPS hindsight::generative hindsight::tracks hindsight::dynamics hindsight::core
  TESTS test/kinematics_test.cc test/world_test.cc test/rule_based_test.cc
        test/regret_on_generators_test.cc test/real_tracks_test.cc test/conformance_test.cc)
