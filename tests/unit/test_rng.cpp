#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/rng.hpp"

namespace mineloop {
namespace {

TEST(Rng, SameSeedAndStreamGiveTheSameNumbers) {
  Rng a(7, "worldgen.pillars"), b(7, "worldgen.pillars");
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
}

TEST(Rng, StreamsAndSeedsAreIndependent) {
  Rng a(7, "worldgen.pillars"), b(7, "worldgen.ribs"), c(8, "worldgen.pillars");
  int same_ab = 0, same_ac = 0;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next();
    same_ab += x == b.next();
    same_ac += x == c.next();
  }
  EXPECT_EQ(same_ab, 0);
  EXPECT_EQ(same_ac, 0);
}

TEST(Rng, ForkDoesNotDependOnOrderOfUse) {
  const Rng base(3, "s");
  Rng f1 = base.fork(5);
  Rng consumed = base;
  consumed.next();
  // fork() of the same base state gives the same sub-stream; a consumed copy differs.
  EXPECT_EQ(f1.next(), Rng(base).fork(5).next());
  EXPECT_NE(base.fork(5).next(), base.fork(6).next());
}

TEST(Rng, DistributionMomentsMatchWithinSamplingError) {
  Rng r(1, "test.moments");
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    su += r.uniform();
    const double z = r.normal(2.0, 0.5);
    sn += z;
    sn2 += z * z;
    hits += r.bernoulli(0.3);
  }
  const double mean_u = su / n, mean_n = sn / n, var_n = sn2 / n - mean_n * mean_n;
  // 5 standard errors.
  EXPECT_NEAR(mean_u, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(mean_n, 2.0, 5 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var_n), 0.5, 5 * 0.5 / std::sqrt(2.0 * n));
  EXPECT_NEAR(hits / double(n), 0.3, 5 * std::sqrt(0.3 * 0.7 / n));
  for (int i = 0; i < 1000; ++i) EXPECT_LT(r.below(7), 7u);
}

TEST(Rng, BulkNormalsAreStandardAndUncorrelated) {
  Rng r(2, "test.pairs");
  const int n = 200000;
  std::vector<float> z(2 * n + 1);  // odd: the last pair is cut in half
  r.normals(z.data(), z.size());
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  int beyond2 = 0;
  for (int i = 0; i < n; ++i) {
    const double a = z[2 * i], b = z[2 * i + 1];
    sa += a;
    sb += b;
    saa += a * a;
    sbb += b * b;
    sab += a * b;
    beyond2 += std::abs(a) > 2.0;
  }
  const double se = 5.0 / std::sqrt(n);  // 5 standard errors of a unit-variance mean
  EXPECT_NEAR(sa / n, 0.0, se);
  EXPECT_NEAR(sb / n, 0.0, se);
  EXPECT_NEAR(saa / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sbb / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sab / n, 0.0, se);
  // The tails of a normal, not just its moments: P(|z| > 2) = 0.0455.
  EXPECT_NEAR(beyond2 / double(n), 0.0455, 5.0 * std::sqrt(0.0455 * 0.9545 / n));
}

}  // namespace
}  // namespace mineloop
