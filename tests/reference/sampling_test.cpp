// Sampling primitives (src/sampling.cpp): Sobol matrices from Joe & Kuo, the table-driven product
// against its bit-by-bit twin, (0,m,2)-net stratification before and after Owen scrambling and
// shuffling, the nested property of the scramble, and uniformity over seeds.
#include "ao/core/sampling.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

namespace ao {
namespace {

double U(std::uint32_t x) { return ToUnitDouble(x); }

TEST(Sampling, SobolDimension1MatchesJoeKuoDirectionNumbers) {
  // s = 1, a = 0, m1 = 1: v1 = 1/2, v2 = 3/4, v3 = 5/8; points in natural (not Gray-code) order.
  const double expected[8] = {0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875};
  for (std::uint32_t i = 0; i < 8; ++i) EXPECT_EQ(U(SobolSample(i, 1)), expected[i]) << i;
  for (std::uint32_t i = 0; i < 8; ++i) EXPECT_EQ(SobolSample(i, 0), ReverseBits32(i));  // van der Corput
}

TEST(Sampling, TableProductEqualsBitByBitTwin) {
  std::uint32_t x = 12345;
  for (int n = 0; n < 20000; ++n) {
    x = Hash32(x + std::uint32_t(n));
    for (int d = 0; d < kSobolDimensions; ++d)
      ASSERT_EQ(SobolSample(x, d), SobolSampleReference(x, d)) << x << " " << d;
  }
}

// Every elementary interval [a/2^i, (a+1)/2^i) x [b/2^j, (b+1)/2^j) with i + j = m holds exactly one
// of the 2^m points: the (0,m,2)-net property of Sobol dims 0 and 1.
bool IsNet(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pts, int m) {
  for (int i = 0; i <= m; ++i) {
    const int j = m - i;
    std::set<std::uint64_t> cells;
    for (const auto& [x, y] : pts) {
      const std::uint64_t cx = i == 0 ? 0 : x >> (32 - i), cy = j == 0 ? 0 : y >> (32 - j);
      if (!cells.insert((cx << 32) | cy).second) return false;
    }
  }
  return true;
}

TEST(Sampling, ScrambledShuffledPrefixesAreNets) {
  for (int m : {4, 7, 10}) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> plain, owen;
    for (std::uint32_t i = 0; i < (1u << m); ++i) {
      plain.emplace_back(SobolSample(i, 0), SobolSample(i, 1));
      owen.emplace_back(OwenSobolSample(i, 0, 0xabcdef12u), OwenSobolSample(i, 1, 0xabcdef12u));
    }
    EXPECT_TRUE(IsNet(plain, m)) << m;
    EXPECT_TRUE(IsNet(owen, m)) << m;
  }
  // Independent hash points are not a net (sanity check of the checker).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> rnd;
  for (std::uint32_t i = 0; i < 1024; ++i) rnd.emplace_back(Hash32(i), Hash32(i + 77777));
  EXPECT_FALSE(IsNet(rnd, 10));
}

TEST(Sampling, ScrambleIsNestedAndBijective) {
  // Values sharing their top k bits keep sharing them after the scramble (nested uniform scramble).
  for (std::uint32_t n = 0; n < 2000; ++n) {
    const std::uint32_t a = Hash32(n), seed = Hash32(n + 9);
    const int k = int(n % 31) + 1;
    const std::uint32_t b = (a & ~(0xffffffffu >> k)) | (Hash32(n + 3) & (0xffffffffu >> k));
    const std::uint32_t mask = ~(0xffffffffu >> k);
    EXPECT_EQ(NestedUniformScramble(a, seed) & mask, NestedUniformScramble(b, seed) & mask);
  }
  // A permutation of the 16-bit prefixes (top 16 bits determine the top 16 output bits).
  std::set<std::uint32_t> seen;
  for (std::uint32_t i = 0; i < 65536; ++i) seen.insert(NestedUniformScramble(i << 16, 0x1234567u) >> 16);
  EXPECT_EQ(seen.size(), 65536u);
  for (std::uint32_t i = 0; i < 1000; ++i)
    EXPECT_EQ(OwenSobolDim0(i * 7919u, 42u), NestedUniformScramble(SobolSample(i * 7919u, 0), 42u));
}

TEST(Sampling, ScrambledPointIsUniformOverSeeds) {
  // Mean and second moment of the first point over 40000 seeds: E = 1/2, E[u^2] = 1/3; the standard
  // errors are 0.289/200 and 0.298/200, so 5-sigma bounds are 7.2e-3 and 7.5e-3.
  double m = 0, m2 = 0;
  constexpr int kSeeds = 40000;
  for (int s = 0; s < kSeeds; ++s) {
    const double u = U(OwenSobolSample(0, 1, SequenceSeed(7, std::uint64_t(s), 0)));
    m += u;
    m2 += u * u;
  }
  EXPECT_NEAR(m / kSeeds, 0.5, 7.2e-3);
  EXPECT_NEAR(m2 / kSeeds, 1.0 / 3.0, 7.5e-3);
  EXPECT_NE(SequenceSeed(1, 2, 3), SequenceSeed(1, 2, 4));
  EXPECT_NE(SequenceSeed(1, 2, 3), SequenceSeed(1, 3, 3));
}

}  // namespace
}  // namespace ao
