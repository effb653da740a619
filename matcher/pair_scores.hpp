#pragma once
/// A matcher's scores of every ordered pair, held by column: a mine of N observations has N^2
/// pairs (14 million at 3,760), most of them stopped at a cheap stage with no transform, so a
/// pair costs its fixed fields, its features and, only when it has one other than the
/// identity, its transform. Reads give PairScore values; the same values as were put in.
#include <Eigen/Geometry>
#include <cstdint>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mineloop::matcher {

/// One ordered pair (source i, target j) as a matcher scored it.
struct PairScore {
  int i = 0, j = 0;       ///< observation ids (source, target)
  double score = 0.0;     ///< higher: more alike
  bool accepted = false;  ///< a match at the matcher's operating point
  /// Index into Matcher::stages() of the stage that stopped the pair; stages().size() when it
  /// passed every stage (for the built-in matchers: exactly the accepted pairs).
  int stage = 0;
  /// Estimated target node frame from source node frame (p_target = T * p_source), if any.
  std::optional<Eigen::Isometry3d> T_target_source;
  std::vector<double> features;  ///< Matcher::features()' order
};

class PairScores {
 public:
  PairScores() = default;
  PairScores(const std::vector<PairScore>& pairs);  // NOLINT: a list converts implicitly

  std::size_t size() const { return heads_.size(); }
  bool empty() const { return heads_.empty(); }
  /// Room for n pairs of `features` features each, so that filling it never reallocates.
  void reserve(std::size_t n, std::size_t features = 0) {
    heads_.reserve(n);
    features_.reserve(n * features);
  }
  void push_back(const PairScore& p);
  /// Pair k, whole.
  PairScore operator[](std::size_t k) const;
  PairScore at(std::size_t k) const { return (*this)[k]; }  ///< std::out_of_range past the end
  PairScore back() const { return (*this)[size() - 1]; }
  std::vector<PairScore> toVector() const;
  /// Every pair of `other` after this one's.
  void append(const PairScores& other);

  /// The pairs as bytes (a versioned little-endian dump of the columns) and back: how the
  /// parts of a split run travel. decode throws std::invalid_argument on bytes it did not write.
  std::string encode() const;
  static PairScores decode(std::string_view bytes);

  /// Fields of pair k without the rest.
  int i(std::size_t k) const { return heads_[k].i; }
  int j(std::size_t k) const { return heads_[k].j; }
  double score(std::size_t k) const { return heads_[k].score; }
  bool accepted(std::size_t k) const { return heads_[k].accepted != 0; }
  int stage(std::size_t k) const { return heads_[k].stage; }
  bool hasTransform(std::size_t k) const { return heads_[k].pose != kNoPose; }
  /// Pair k's acceptance and stage replaced (an operating point applied to scored pairs).
  void setDecision(std::size_t k, bool accepted, int stage);

  class const_iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = PairScore;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = PairScore;
    const_iterator(const PairScores* s, std::size_t k) : s_(s), k_(k) {}
    PairScore operator*() const { return (*s_)[k_]; }
    const_iterator& operator++() {
      ++k_;
      return *this;
    }
    bool operator==(const const_iterator& o) const { return k_ == o.k_; }
    bool operator!=(const const_iterator& o) const { return k_ != o.k_; }

   private:
    const PairScores* s_;
    std::size_t k_;
  };
  const_iterator begin() const { return {this, 0}; }
  const_iterator end() const { return {this, size()}; }

 private:
  static constexpr std::uint32_t kNoPose = 0, kIdentity = 1;  ///< else 2 + index in poses_
  struct Head {
    std::int32_t i = 0, j = 0;
    double score = 0.0;
    std::int32_t stage = 0;
    std::uint32_t pose = kNoPose;
    std::uint32_t features = 0;  ///< how many
    std::uint8_t accepted = 0;
    std::uint8_t unused[3] = {0, 0, 0};  ///< no padding of undefined value in encode()
  };
  static_assert(sizeof(Head) == 32, "PairScores::Head has padding");
  std::size_t featureOffset(std::size_t k) const;

  std::vector<Head> heads_;
  std::vector<double> features_;
  /// Offset of each pair's features in features_; empty while every pair has `stride_`.
  std::vector<std::uint64_t> offsets_;
  std::uint32_t stride_ = 0;
  std::vector<Eigen::Matrix4d> poses_;
};

}  // namespace mineloop::matcher
