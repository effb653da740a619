#pragma once
/// The matcher's one way of running independent work items in parallel (TBB): each call of
/// `f` writes only its own slot, so results do not depend on the number of threads.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>

namespace mineloop::matcher {

/// f(k) for every k in [0, n), one index per task (items are whole alignments).
template <typename F>
void parallelFor(std::size_t n, F&& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const auto& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) f(k);
  });
}

}  // namespace mineloop::matcher
