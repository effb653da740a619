# Grading and the data the report is drawn from (the figures are drawn by plot_report.py).
add_library(mineloop_results
  curves.cpp      # ROC and precision-recall curves
  grading.cpp     # any matcher's pairs against the truth
  grade_json.cpp  # a grade as summary.json holds it
  map_grading.cpp         # the mapper against the true map
  degree_confusion.cpp    # detected against true degree
  localization_files.cpp  # localization.csv and summary.json's "localization"
  pair_files.cpp  # scores.csv and pairs.csv, written and read
  pairs.cpp       # the pairs a report shows
  regression.cpp  # a run against its committed reference
)
target_include_directories(mineloop_results PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mineloop_results PUBLIC mineloop_matcher mineloop_mapper mineloop_common
                      PRIVATE mineloop_warnings)
