// The seeded stream: the same numbers on every platform, for every seed.

#include "roadschool/core/rng.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace roadschool {
namespace {

// std::mt19937_64 is specified exactly: the C++ standard gives its 10000th number from the
// default seed 5489 ([rand.predef]); our stream is that engine's
TEST(Rng, IsTheStandardsMersenneTwister) {
  Rng rng(5489);
  uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = rng.Next();
  EXPECT_EQ(x, 9981545732273789042ULL);
}

// the first numbers of seed 1, pinned: a change of engine or seeding changes every suite's traffic
TEST(Rng, TheFirstNumbersOfASeedArePinned) {
  Rng rng(1);
  EXPECT_EQ(rng.Next(), 2469588189546311528ULL);
  EXPECT_EQ(rng.Next(), 2516265689700432462ULL);
  EXPECT_EQ(rng.Next(), 8323445853463659930ULL);
}

// Uniform takes the top 53 bits of one number (no std distribution, whose output is not
// specified); Index is one number modulo n
TEST(Rng, UniformAndIndexAreMadeFromOneNumberEach) {
  Rng raw(7), uniform(7), index(7);
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = raw.Next();
    const double u = uniform.Uniform();
    EXPECT_EQ(u, static_cast<double>(x >> 11) * 0x1.0p-53);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    EXPECT_EQ(index.Index(10), x % 10);
  }
  Rng a(1);
  EXPECT_DOUBLE_EQ(a.Uniform(), 0.13387664401253263);  // 2469588189546311528 >> 11, over 2^53
  Rng b(1);
  EXPECT_DOUBLE_EQ(b.Uniform(10.0, 20.0), 10.0 + 10.0 * 0.13387664401253263);
}

TEST(Rng, DifferentSeedsGiveDifferentStreams) {
  Rng a(1), b(2);
  EXPECT_NE(a.Next(), b.Next());
}

}  // namespace
}  // namespace roadschool
