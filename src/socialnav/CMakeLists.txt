# Social navigation (docs/method.md §3): the social-navigation world (Dubins robot,
# single-integrator pedestrian, two robot goals, three human goals, the
# behaviour cue), its rule-based generator, the perception-failure world and
# its demonstrator; both generators are JointSamplers of generative/; real
# tracks (tracks/) placed into the scene.
hindsight_module(NAME socialnav
  SOURCES kinematics.cc world.cc rule_based.cc perception.cc real_tracks.cc register.cc
  DEPS hindsight::generative hindsight::tracks hindsight::dynamics hindsight::core
  TESTS test/kinematics_test.cc test/world_test.cc test/rule_based_test.cc
        test/perception_test.cc test/regret_on_generators_test.cc
        test/real_tracks_test.cc test/conformance_test.cc)
