#include "matcher/pair_scores.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace mineloop::matcher {

PairScores::PairScores(const std::vector<PairScore>& pairs) {
  reserve(pairs.size());
  for (const PairScore& p : pairs) push_back(p);
}

void PairScores::push_back(const PairScore& p) {
  Head h;
  h.i = p.i;
  h.j = p.j;
  h.score = p.score;
  h.stage = p.stage;
  h.accepted = p.accepted ? 1 : 0;
  h.features = static_cast<std::uint32_t>(p.features.size());
  if (p.T_target_source) {
    // Exactly the identity (every bit): a flag; any other transform: stored whole.
    if (p.T_target_source->matrix() == Eigen::Matrix4d::Identity()) {
      h.pose = kIdentity;
    } else {
      if (poses_.size() + 2 > UINT32_MAX) throw std::length_error("PairScores: too many poses");
      h.pose = static_cast<std::uint32_t>(2 + poses_.size());
      poses_.push_back(p.T_target_source->matrix());
    }
  }
  if (heads_.empty()) stride_ = h.features;
  if (offsets_.empty() && h.features != stride_) {
    // The first pair with another count: every pair's offset from now on.
    offsets_.reserve(heads_.capacity());
    for (std::size_t k = 0; k < heads_.size(); ++k) offsets_.push_back(k * stride_);
  }
  if (!offsets_.empty()) offsets_.push_back(features_.size());
  features_.insert(features_.end(), p.features.begin(), p.features.end());
  heads_.push_back(h);
}

std::size_t PairScores::featureOffset(std::size_t k) const {
  return offsets_.empty() ? k * stride_ : offsets_[k];
}

PairScore PairScores::operator[](std::size_t k) const {
  const Head& h = heads_.at(k);
  PairScore p;
  p.i = h.i;
  p.j = h.j;
  p.score = h.score;
  p.stage = h.stage;
  p.accepted = h.accepted != 0;
  if (h.pose == kIdentity) p.T_target_source = Eigen::Isometry3d::Identity();
  if (h.pose >= 2) p.T_target_source = Eigen::Isometry3d(poses_[h.pose - 2]);
  const auto first = features_.begin() + static_cast<std::ptrdiff_t>(featureOffset(k));
  p.features.assign(first, first + h.features);
  return p;
}

std::vector<PairScore> PairScores::toVector() const {
  std::vector<PairScore> out;
  out.reserve(size());
  for (std::size_t k = 0; k < size(); ++k) out.push_back((*this)[k]);
  return out;
}

void PairScores::append(const PairScores& other) {
  heads_.reserve(heads_.size() + other.size());
  for (std::size_t k = 0; k < other.size(); ++k) push_back(other[k]);
}

namespace {

constexpr char kMagic[8] = {'M', 'L', 'P', 'A', 'I', 'R', 'S', '1'};

template <typename T>
void put(std::string& out, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out.append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
}

template <typename T>
std::vector<T> take(std::string_view& in) {
  std::uint64_t n = 0;
  if (in.size() < sizeof n) throw std::invalid_argument("PairScores: truncated");
  std::memcpy(&n, in.data(), sizeof n);
  in.remove_prefix(sizeof n);
  if (n > in.size() / sizeof(T)) throw std::invalid_argument("PairScores: truncated");
  std::vector<T> v(n);
  std::memcpy(static_cast<void*>(v.data()), in.data(), n * sizeof(T));
  in.remove_prefix(n * sizeof(T));
  return v;
}

}  // namespace

std::string PairScores::encode() const {
  std::string out(kMagic, sizeof kMagic);
  out.append(reinterpret_cast<const char*>(&stride_), sizeof stride_);
  put(out, heads_);
  put(out, features_);
  put(out, offsets_);
  put(out, poses_);
  return out;
}

PairScores PairScores::decode(std::string_view in) {
  if (in.size() < sizeof kMagic + sizeof(std::uint32_t) ||
      std::memcmp(in.data(), kMagic, sizeof kMagic) != 0)
    throw std::invalid_argument("PairScores: not an encoded set of pair scores");
  in.remove_prefix(sizeof kMagic);
  PairScores s;
  std::memcpy(&s.stride_, in.data(), sizeof s.stride_);
  in.remove_prefix(sizeof s.stride_);
  s.heads_ = take<Head>(in);
  s.features_ = take<double>(in);
  s.offsets_ = take<std::uint64_t>(in);
  s.poses_ = take<Eigen::Matrix4d>(in);
  if (!in.empty()) throw std::invalid_argument("PairScores: trailing bytes");
  // Every reference inside the columns in range, so that no read can go past them.
  const bool offsets_ok = s.offsets_.empty() || s.offsets_.size() == s.heads_.size();
  std::uint64_t need = 0;
  for (std::size_t k = 0; offsets_ok && k < s.heads_.size(); ++k) {
    const Head& h = s.heads_[k];
    if (h.pose >= 2 && h.pose - 2 >= s.poses_.size())
      throw std::invalid_argument("PairScores: a pose out of range");
    if (s.offsets_.empty() && h.features != s.stride_)
      throw std::invalid_argument("PairScores: a feature count off the stride");
    need = std::max<std::uint64_t>(need, s.featureOffset(k) + h.features);
  }
  if (!offsets_ok || need > s.features_.size())
    throw std::invalid_argument("PairScores: features out of range");
  return s;
}

void PairScores::setDecision(std::size_t k, bool accepted, int stage) {
  heads_.at(k).accepted = accepted ? 1 : 0;
  heads_.at(k).stage = stage;
}

}  // namespace mineloop::matcher
