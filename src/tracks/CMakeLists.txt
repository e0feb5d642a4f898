# Real recorded tracks (docs/method.md §3, issue 5 "real pedestrians"): loaders for
# CITR and ETH/UCY, resampling, the hardware log path (12 Hz -> SMA -> 2 Hz
# headings), episodes placed into the social-navigation scene, and a per-source
# summary of a data folder. No LibTorch.
hindsight_module(NAME tracks
  SOURCES track.cc resample.cc hardware_path.cc episode.cc summary.cc
  DEPS hindsight::core
  TESTS test/track_test.cc test/resample_test.cc test/hardware_path_test.cc
        test/episode_test.cc test/summary_test.cc test/real_data_test.cc)
