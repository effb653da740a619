#include "matcher/node_source.hpp"

namespace mineloop::matcher {

const std::vector<NodeRecord>& allRecords(const NodeSource& source,
                                          std::vector<NodeRecord>& storage) {
  if (const std::vector<NodeRecord>* nodes = source.resident()) return *nodes;
  storage.clear();
  storage.reserve(source.size());
  for (std::size_t k = 0; k < source.size(); ++k) storage.push_back(source.load(k));
  return storage;
}

}  // namespace mineloop::matcher
