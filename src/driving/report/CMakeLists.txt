# The driving pages: replan pages and scene renders (render.h: replan_view,
# frame_writer, scene_page; render_internal.h between them), the dataset
# report (dataset_report) and the case-study page (casestudy_report), drawn
# with the domain-free canvas of report/.
hindsight_module(NAME driving_report
  SOURCES replan_view.cc frame_writer.cc scene_page.cc casestudy_report.cc dataset_report.cc explain_section.cc
          monitor_section.cc
          fdr_section.cc
  DEPS hindsight::report hindsight::storage hindsight::scoring hindsight::log hindsight::geometry hindsight::metrics
       hindsight::io hindsight::monitor nlohmann_json::nlohmann_json
  TESTS test/render_test.cc test/casestudy_report_test.cc test/dataset_report_test.cc
  TEST_DEPS hindsight::example)

# The browser check (label "browser"): headless Chromium opens a generated
# report and one of its scene pages (DOM, screenshot, console). Skipped, with
# one line, when `chromium` is not on PATH.
if(HINDSIGHT_BUILD_TESTS)
  add_executable(hindsight_report_browser_test test/browser_test.cc)
  target_link_libraries(hindsight_report_browser_test PRIVATE hindsight_driving_report
                        hindsight::example GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(hindsight_report_browser_test
                             PRIVATE HINDSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(hindsight_report_browser_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 300
                       PROPERTIES LABELS "browser")
endif()
