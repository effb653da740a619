#include "results/degree_confusion.hpp"

#include <map>

namespace mineloop::results {

nlohmann::json degreeConfusionJson(const mapper::DegreePairs& pairs) {
  std::map<std::pair<int, int>, int> count;
  for (const auto& p : pairs) ++count[p];
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [p, n] : count)
    rows.push_back({{"true_degree", p.first}, {"detected_degree", p.second}, {"observations", n}});
  return rows;
}

}  // namespace mineloop::results
