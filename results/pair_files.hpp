#pragma once
/// The two per-pair files, defined once here for every writer and reader:
/// - scores.csv, the exchange format of any matcher (built-in or an outside program):
///   i,j,score[,accepted][,x,y,z,roll,pitch,yaw]; `mineloop grade` reads it.
/// - pairs.csv, a matcher's own table: i,j,truth,stage, its named features, then the
///   transform (target node frame from source node frame: x, y, z [m], roll, pitch, yaw [rad]).
#include <ostream>
#include <string>
#include <vector>

#include "matcher/matcher.hpp"

namespace mineloop::results {

/// The fields of one CSV line (no quoting; a trailing comma gives a last empty field).
std::vector<std::string> splitCsv(const std::string& line);

/// A finite number (or -inf when `allow_minus_inf`); InputError "`where`: "s" is not a number".
double numberField(const std::string& s, const std::string& where, bool allow_minus_inf = false);

/// The transform's columns, after a file's other columns.
const std::vector<std::string>& transformColumns();

/// scores.csv of `pairs` (full precision: reading it back gives the same doubles), with the
/// accepted column, and the transform columns when `with_transform`.
void writeScoresCsv(std::ostream& out, const matcher::PairScores& pairs, bool with_transform);
std::string scoresCsv(const matcher::PairScores& pairs, bool with_transform);

/// A transform as parseScoresCsv reads it back from scoresCsv: the same bits, without the file.
Eigen::Isometry3d asWrittenInScores(const Eigen::Isometry3d& T_target_source);

struct ScoresFile {
  std::vector<matcher::PairScore> pairs;  ///< stage 1 when accepted, 0 when not
  bool has_accepted = false;              ///< the file gave an operating point
  bool has_transform = false;
};

/// Reads a scores.csv for the observations `ids`: every ordered pair of distinct ids exactly
/// once, in any order. InputError naming `source` and the line: a missing, unknown or
/// duplicate column, a non-number, an unknown id, a duplicate pair, a missing pair (named).
/// Scores are finite numbers or -inf ("not compared").
ScoresFile parseScoresCsv(const std::string& text, const std::string& source,
                          const std::vector<int>& ids);

/// pairs.csv's header for a matcher's features.
std::string pairsCsvHeader(const std::vector<matcher::FeatureDecl>& features);

/// pairs.csv: truth from `correct` ([i][j] by position, in the order of `pairs`: i major, j
/// minor), empty when it is null (an unlabelled data set).
void writePairsCsv(std::ostream& out, const matcher::PairScores& pairs,
                   const std::vector<std::string>& stages,
                   const std::vector<matcher::FeatureDecl>& features,
                   const std::vector<std::vector<char>>* correct);
std::string pairsCsv(const matcher::PairScores& pairs, const std::vector<std::string>& stages,
                     const std::vector<matcher::FeatureDecl>& features,
                     const std::vector<std::vector<char>>* correct);

}  // namespace mineloop::results
