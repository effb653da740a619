#pragma once
/// A funnel: the pairs remaining after each stage of a matcher's cascade (Table 1's rows).
#include <string>
#include <vector>

namespace mineloop::results {

struct FunnelRow {
  std::string stage;
  int incorrect = 0, correct = 0;  ///< pairs remaining after the stage
};
using Funnel = std::vector<FunnelRow>;

}  // namespace mineloop::results
