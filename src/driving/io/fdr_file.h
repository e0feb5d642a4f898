// The p-value file of `hindsight mine --reference --fdr --pvalues FILE.csv`
// (`hindsight.fdr/1`), which `hindsight report --fdr` reads: one row per
// test scene with its score, conformal p-value, BH line, whether BH flagged
// it and its BH-adjusted p-value (docs/fdr.md):
//   # hindsight.fdr/1 column=grm_avg q=0.1 m=96 n_ref=960 k=12 p_cutoff=0.0052 score_cutoff=0.0123
//   # scores: out/scores.csv
//   # reference: source-scores.csv
//   scene,score,p,bh_threshold,flagged,q_value
//   merge-0004,0.0734,0.00104,0.00104,1,0.05
// A scene without a score has empty score, p, bh_threshold and q_value and
// flagged 0; score_cutoff is empty when nothing is flagged and -inf when
// every scored scene is. pandas: `pd.read_csv(path, comment='#')`.
#pragma once

#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/conformal.h"
#include "metrics/score_table.h"

namespace hindsight {

inline constexpr const char* kFdrFormat = "hindsight.fdr/1";

/// One row of the file.
struct FdrFileRow {
  std::string scene;
  double score = std::numeric_limits<double>::quiet_NaN();
  double p = std::numeric_limits<double>::quiet_NaN();
  double bh_threshold = std::numeric_limits<double>::quiet_NaN();
  bool flagged = false;
  double q_value = std::numeric_limits<double>::quiet_NaN();
};

/// The whole file.
struct FdrFile {
  std::string column;  ///< the ranking column, e.g. grm_avg
  double q = 0.0;
  std::size_t m = 0, n_ref = 0, k = 0;
  double p_cutoff = std::numeric_limits<double>::quiet_NaN();
  double score_cutoff = std::numeric_limits<double>::quiet_NaN();
  std::string scores;            ///< the test score table's file (provenance)
  std::string reference;         ///< the reference score table's file
  std::vector<FdrFileRow> rows;  ///< in the test table's order
};

/// The file's content for MineFdr's result over `test`.
FdrFile MakeFdrFile(const ScoreTable& test, const FdrResult& result, std::string scores,
                    std::string reference);

/// CSV text and back; `source` names the text in errors
/// ("p.csv:5: column p = \"x\": must be a number in [0, 1] or empty").
/// Throws InvalidInput for a malformed line, header or value.
std::string FdrFileToCsv(const FdrFile& file);
FdrFile ParseFdrFileCsv(std::string_view text, const std::string& source);

/// Writes (atomically) / reads a .csv file. Throws InvalidInput for another
/// extension or malformed content, IoError when it cannot be read or written.
void WriteFdrFile(const FdrFile& file, const std::filesystem::path& path);
FdrFile ReadFdrFile(const std::filesystem::path& path);

}  // namespace hindsight
