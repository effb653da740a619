#pragma once
/// The observations a matcher scores, read one at a time, so that a mine's thousands of scans
/// need not all be resident at once: a count and each record on demand.
#include <cstddef>
#include <vector>

#include "matcher/node.hpp"

namespace mineloop::matcher {

class NodeSource {
 public:
  virtual ~NodeSource() = default;
  virtual std::size_t size() const = 0;
  /// The k-th observation with its clouds; safe to call from several threads at once.
  virtual NodeRecord load(std::size_t k) const = 0;
  /// Every record, when the source holds them in memory; nullptr otherwise.
  virtual const std::vector<NodeRecord>* resident() const { return nullptr; }
};

/// The records of a vector (not owned: it must outlive the source).
class NodeVector final : public NodeSource {
 public:
  explicit NodeVector(const std::vector<NodeRecord>& nodes) : nodes_(&nodes) {}
  std::size_t size() const override { return nodes_->size(); }
  NodeRecord load(std::size_t k) const override { return nodes_->at(k); }
  const std::vector<NodeRecord>* resident() const override { return nodes_; }

 private:
  const std::vector<NodeRecord>* nodes_;
};

/// Every record of `source` at once: its own vector when it has one, else each record loaded
/// into `storage` (for the matchers that need them all).
const std::vector<NodeRecord>& allRecords(const NodeSource& source,
                                          std::vector<NodeRecord>& storage);

}  // namespace mineloop::matcher
