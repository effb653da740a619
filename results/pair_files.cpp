#include "results/pair_files.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "common/error.hpp"
#include "common/fixed.hpp"
#include "common/geometry.hpp"

namespace mineloop::results {
namespace {

/// The shortest text that reads back as the same double.
std::string exact(double v) {
  if (v == -INFINITY) return "-inf";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}


int idField(const std::string& s, const std::string& where) {
  int v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw InputError(where + ": \"" + s + "\" is not an observation id");
  return v;
}

}  // namespace

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> f;
  std::string field;
  std::istringstream ls(line);
  while (std::getline(ls, field, ',')) f.push_back(field);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

double numberField(const std::string& s, const std::string& where, bool allow_minus_inf) {
  if (allow_minus_inf && s == "-inf") return -INFINITY;
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
    throw InputError(where + ": \"" + s + "\" is not a number");
  return v;
}

const std::vector<std::string>& transformColumns() {
  static const std::vector<std::string> c = {"x", "y", "z", "roll", "pitch", "yaw"};
  return c;
}

void writeScoresCsv(std::ostream& csv, const matcher::PairScores& pairs, bool with_transform) {
  csv << "i,j,score,accepted";
  if (with_transform)
    for (const std::string& c : transformColumns()) csv << ',' << c;
  csv << '\n';
  for (const matcher::PairScore& p : pairs) {
    csv << p.i << ',' << p.j << ',' << exact(p.score) << ',' << (p.accepted ? 1 : 0);
    if (with_transform) {
      if (p.T_target_source) {
        const Eigen::Vector3d t = p.T_target_source->translation();
        const Eigen::Vector3d a = rpy(p.T_target_source->linear());
        for (const double v : {t.x(), t.y(), t.z(), a.x(), a.y(), a.z()}) csv << ',' << exact(v);
      } else {
        csv << ",,,,,,";
      }
    }
    csv << '\n';
  }
}

std::string scoresCsv(const matcher::PairScores& pairs, bool with_transform) {
  std::ostringstream csv;
  writeScoresCsv(csv, pairs, with_transform);
  return csv.str();
}

Eigen::Isometry3d asWrittenInScores(const Eigen::Isometry3d& T) {
  // exact() writes the shortest text that reads back as the same double.
  const Eigen::Vector3d t = T.translation();
  const Eigen::Vector3d a = rpy(T.linear());
  return poseFromXyzRpy(t.x(), t.y(), t.z(), a.x(), a.y(), a.z());
}

std::string pairsCsvHeader(const std::vector<matcher::FeatureDecl>& features) {
  std::string h = "i,j,truth,stage";
  for (const matcher::FeatureDecl& f : features) h += "," + f.name;
  for (const std::string& c : transformColumns()) h += "," + c;
  return h;
}

void writePairsCsv(std::ostream& csv, const matcher::PairScores& pairs,
                   const std::vector<std::string>& stages,
                   const std::vector<matcher::FeatureDecl>& features,
                   const std::vector<std::vector<char>>* correct) {
  csv << pairsCsvHeader(features) << '\n';
  const std::size_t n = correct ? correct->size() : 0;
  std::size_t k = 0;
  for (const matcher::PairScore& p : pairs) {
    std::string truth;
    if (correct) {
      const std::size_t i = k / (n - 1), j0 = k % (n - 1), j = j0 >= i ? j0 + 1 : j0;
      truth = (*correct)[i][j] ? "1" : "0";
    }
    ++k;
    csv << p.i << ',' << p.j << ',' << truth << ',' << matcher::stageName(stages, p.stage);
    for (std::size_t f = 0; f < features.size(); ++f) {
      const double v = p.features.at(f);
      csv << ',';
      if (std::isnan(v)) continue;
      csv << (features[f].labels.empty() ? fixed(v, features[f].digits)
                                         : features[f].labels.at(static_cast<std::size_t>(v)));
    }
    if (p.T_target_source) {
      const Eigen::Vector3d t = p.T_target_source->translation();
      const Eigen::Vector3d a = rpy(p.T_target_source->linear());
      csv << ',' << fixed(t.x()) << ',' << fixed(t.y()) << ',' << fixed(t.z()) << ','
          << fixed(a.x(), 5) << ',' << fixed(a.y(), 5) << ',' << fixed(a.z(), 5);
    } else {
      csv << ",,,,,,";
    }
    csv << '\n';
  }
}

std::string pairsCsv(const matcher::PairScores& pairs, const std::vector<std::string>& stages,
                     const std::vector<matcher::FeatureDecl>& features,
                     const std::vector<std::vector<char>>* correct) {
  std::ostringstream csv;
  writePairsCsv(csv, pairs, stages, features, correct);
  return csv.str();
}

}  // namespace mineloop::results

namespace mineloop::results {
namespace {

/// Column positions of a scores.csv header; InputError for an unknown or missing column.
struct ScoresColumns {
  int i = -1, j = -1, score = -1, accepted = -1;
  std::vector<int> transform;
};

ScoresColumns scoresColumns(const std::string& header, const std::string& source) {
  ScoresColumns c;
  std::map<std::string, int> at;
  const std::vector<std::string> names = splitCsv(header);
  for (std::size_t k = 0; k < names.size(); ++k)
    if (!at.emplace(names[k], static_cast<int>(k)).second)
      throw InputError(source + ": line 1: column \"" + names[k] + "\" given twice");
  const std::set<std::string> known = {"i", "j", "score", "accepted", "x", "y", "z", "roll",
                                       "pitch", "yaw"};
  for (const std::string& n : names)
    if (!known.count(n))
      throw InputError(source + ": line 1: unknown column \"" + n +
                       "\" (expected i,j,score[,accepted][,x,y,z,roll,pitch,yaw])");
  for (const char* required : {"i", "j", "score"})
    if (!at.count(required))
      throw InputError(source + ": line 1: no column \"" + required + "\"");
  c.i = at["i"], c.j = at["j"], c.score = at["score"];
  if (at.count("accepted")) c.accepted = at["accepted"];
  int given = 0;
  for (const std::string& t : transformColumns()) given += at.count(t) ? 1 : 0;
  if (given != 0 && given != 6)
    throw InputError(source + ": line 1: give all six transform columns or none");
  if (given == 6)
    for (const std::string& t : transformColumns()) c.transform.push_back(at[t]);
  return c;
}

}  // namespace

ScoresFile parseScoresCsv(const std::string& text, const std::string& source,
                          const std::vector<int>& ids) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(source + ": empty (no header line)");
  const ScoresColumns c = scoresColumns(line, source);
  const std::size_t width = splitCsv(line).size();
  const std::set<int> known(ids.begin(), ids.end());
  ScoresFile out;
  out.has_accepted = c.accepted >= 0;
  out.has_transform = !c.transform.empty();
  std::map<std::pair<int, int>, int> seen;  // pair -> line
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::string where = source + ": line " + std::to_string(row);
    const std::vector<std::string> f = splitCsv(line);
    if (f.size() != width)
      throw InputError(where + ": " + std::to_string(f.size()) + " fields, not " +
                       std::to_string(width));
    matcher::PairScore p;
    p.i = idField(f[c.i], where);
    p.j = idField(f[c.j], where);
    for (const int id : {p.i, p.j})
      if (!known.count(id)) throw InputError(where + ": unknown observation id " + std::to_string(id));
    if (p.i == p.j) throw InputError(where + ": a pair of one observation with itself");
    const auto dup = seen.emplace(std::make_pair(p.i, p.j), row);
    if (!dup.second)
      throw InputError(where + ": pair " + std::to_string(p.i) + "," + std::to_string(p.j) +
                       " given again (first on line " + std::to_string(dup.first->second) + ")");
    p.score = numberField(f[c.score], where, true);
    if (c.accepted >= 0) {
      const std::string& a = f[c.accepted];
      if (a != "0" && a != "1" && a != "true" && a != "false")
        throw InputError(where + ": accepted is \"" + a + "\", not 0 or 1");
      p.accepted = a == "1" || a == "true";
    }
    p.stage = p.accepted ? 1 : 0;
    if (out.has_transform) {
      bool empty = true;
      for (const int k : c.transform) empty = empty && f[k].empty();
      if (!empty) {
        double v[6];
        for (int k = 0; k < 6; ++k) v[k] = numberField(f[c.transform[k]], where, false);
        p.T_target_source = poseFromXyzRpy(v[0], v[1], v[2], v[3], v[4], v[5]);
      }
    }
    out.pairs.push_back(std::move(p));
  }
  for (const int i : ids)
    for (const int j : ids)
      if (i != j && !seen.count({i, j}))
        throw InputError(source + ": no score for the pair " + std::to_string(i) + "," +
                         std::to_string(j) + " (every ordered pair of observations is needed)");
  return out;
}

}  // namespace mineloop::results
