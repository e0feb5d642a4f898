# The fine-tuning case study (the paper's §6; docs/casestudy.md): torch-free
# statistics over scenes, the held-out split and the fine-tuning sets
# (stats, splits, protocol), the tables from per-scene rows (summary), and
# the resumable pipeline that deploys, fine-tunes, re-deploys and writes the
# tables and the report page (case_study; it reaches LibTorch only through
# src/learned, which loads the plugin).
hindsight_module(NAME casestudy
  SOURCES stats.cc splits.cc protocol.cc summary.cc case_study.cc
  DEPS hindsight::core hindsight::storage hindsight::learned hindsight::sim hindsight::scenarios hindsight::scoring
       hindsight::io hindsight::metrics hindsight::driving_report nlohmann_json::nlohmann_json fmt::fmt
  TESTS test/stats_test.cc test/splits_test.cc test/protocol_test.cc test/summary_test.cc
  TORCH_TESTS test/case_study_test.cc)
