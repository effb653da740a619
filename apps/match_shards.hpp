#pragma once
/// `mineloop match` split across processes (--shard i/N, or the ranks of mpirun): part i
/// scores the pairs whose source is among observations [i n / N, (i + 1) n / N) and stages
/// them under DIR/shards/; once every part is there, they merge into the files one unsplit
/// `match` writes, byte for byte (the rows are in source order, so the parts follow on).
#include <filesystem>
#include <optional>
#include <string>

#include "apps/output.hpp"
#include "matcher/matcher.hpp"

namespace mineloop::app {

struct MatchShard {
  int part = 0, parts = 1;
};
/// "i/N" with 0 <= i < N; InputError otherwise.
MatchShard parseMatchShard(const std::string& text);

/// The sources part `shard` of a data set of n observations scores.
matcher::SourceRange shardSources(std::size_t n, MatchShard shard);

/// Part `shard` of `match DATASET --model FILE`: shards/part_I_of_N.bin (its pairs) and
/// shards/part_I_of_N.json (what it was made from, for the merge to check).
OutputSet runMatchShard(const std::string& dataset, const std::string& model_file,
                        const std::string& kind, MatchShard shard, std::string* report);

/// When every part of `parts` is under DIR/shards/, each made from this data set and this
/// model: the merged files of `match` (matchFiles). No value while parts are missing;
/// InputError for a part made from something else or a corrupt one.
std::optional<OutputSet> mergeMatchShards(const std::filesystem::path& dir,
                                          const std::string& dataset,
                                          const std::string& model_file, int parts,
                                          std::string* report,
                                          const std::filesystem::path& spool = {});

}  // namespace mineloop::app
