// Counter hashes and hash-based Owen-scrambled Sobol points (Burley 2020, JCGT 9(4)).
// The Sobol generator matrices are derived here from Joe & Kuo's direction numbers.
#include "ao/core/sampling.h"

#include <array>

#include "ao/core/error.h"

namespace ao {

std::uint32_t Hash32(std::uint32_t x) {
  // "lowbias32" from Chris Wellons' Hash Prospector (2018), public-domain constants.
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

std::uint64_t Hash64(std::uint64_t x) {
  // SplitMix64 finaliser (Steele, Lea, Flood 2014; the constants of its published mix function).
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

std::uint64_t HashCombine(std::uint64_t seed, std::uint64_t value) {
  // 0x9e37... is 2^64 / golden ratio: keeps value 0 from being a fixed point of the combination.
  return Hash64(seed ^ (Hash64(value) + 0x9e3779b97f4a7c15ull + (seed << 6) + (seed >> 2)));
}

std::uint64_t HashTuple(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  return HashCombine(HashCombine(HashCombine(Hash64(a), b), c), d);
}

namespace {

// Joe & Kuo, "Constructing Sobol sequences with better two-dimensional projections", SIAM J.
// Sci. Comput. 30 (2008), direction-number file new-joe-kuo-6.21201: for their dimensions 2..6,
// the degree s of the primitive polynomial, its inner coefficients a (bits, highest first) and the
// initial odd direction integers m_1..m_s. Their dimension 1 (our 0) is van der Corput.
struct JoeKuoEntry {
  int s;
  std::uint32_t a;
  std::array<std::uint32_t, 4> m;
};
constexpr std::array<JoeKuoEntry, kSobolDimensions - 1> kJoeKuo = {{
    {1, 0, {1, 0, 0, 0}},
    {2, 1, {1, 3, 0, 0}},
    {3, 1, {1, 3, 1, 0}},
    {3, 2, {1, 1, 1, 0}},
    {4, 1, {1, 1, 3, 3}},
}};

using Matrix = std::array<std::uint32_t, 32>;  // column k: the direction number for index bit k

// Bratley & Fox 1988 recurrence (as in Joe & Kuo's notes): V_k = m_k 2^(32-k) for k <= s, then
// V_k = V_{k-s} ^ (V_{k-s} >> s) ^ sum_{i=1}^{s-1} a_i V_{k-i}.
std::array<Matrix, kSobolDimensions> BuildMatrices() {
  std::array<Matrix, kSobolDimensions> out{};
  for (int k = 0; k < 32; ++k) out[0][std::size_t(k)] = 1u << (31 - k);
  for (int d = 1; d < kSobolDimensions; ++d) {
    const JoeKuoEntry& e = kJoeKuo[std::size_t(d - 1)];
    std::array<std::uint32_t, 33> v{};  // 1-based
    for (int k = 1; k <= 32; ++k) {
      if (k <= e.s) {
        v[std::size_t(k)] = e.m[std::size_t(k - 1)] << (32 - k);
      } else {
        std::uint32_t x = v[std::size_t(k - e.s)] ^ (v[std::size_t(k - e.s)] >> e.s);
        for (int i = 1; i < e.s; ++i)
          if ((e.a >> (e.s - 1 - i)) & 1u) x ^= v[std::size_t(k - i)];
        v[std::size_t(k)] = x;
      }
    }
    for (int k = 0; k < 32; ++k) out[std::size_t(d)][std::size_t(k)] = v[std::size_t(k + 1)];
  }
  return out;
}

const std::array<Matrix, kSobolDimensions>& Matrices() {
  static const std::array<Matrix, kSobolDimensions> m = BuildMatrices();
  return m;
}

// The matrix-vector product over GF(2) one index byte at a time: table[d][b][v] is the XOR of the
// direction numbers of byte b's set bits (4 lookups per sample instead of up to 32 steps).
using ByteTables = std::array<std::array<std::array<std::uint32_t, 256>, 4>, kSobolDimensions>;
ByteTables BuildByteTables() {
  ByteTables t{};
  const auto& m = Matrices();
  for (std::size_t d = 0; d < std::size_t(kSobolDimensions); ++d)
    for (std::size_t b = 0; b < 4; ++b)
      for (unsigned v = 0; v < 256; ++v) {
        std::uint32_t x = 0;
        for (std::size_t k = 0; k < 8; ++k)
          if ((v >> k) & 1u) x ^= m[d][8 * b + k];
        t[d][b][v] = x;
      }
  return t;
}
const ByteTables& Tables() {
  static const ByteTables t = BuildByteTables();
  return t;
}

}  // namespace

std::uint32_t SobolSampleReference(std::uint32_t index, int dim) {
  AO_CHECK(dim >= 0 && dim < kSobolDimensions);
  const Matrix& m = Matrices()[std::size_t(dim)];
  std::uint32_t x = 0;
  for (int k = 0; index != 0; ++k, index >>= 1)
    if (index & 1u) x ^= m[std::size_t(k)];
  return x;
}

std::uint32_t SobolSample(std::uint32_t index, int dim) {
  AO_DCHECK(dim >= 0 && dim < kSobolDimensions);
  const auto& t = Tables()[std::size_t(dim)];
  return t[0][index & 0xffu] ^ t[1][(index >> 8) & 0xffu] ^ t[2][(index >> 16) & 0xffu] ^ t[3][index >> 24];
}

std::uint32_t OwenSobolSample(std::uint32_t index, int dim, std::uint32_t seed) {
  const std::uint32_t shuffled = NestedUniformScramble(index, seed);
  return NestedUniformScramble(SobolSample(shuffled, dim), DimensionSeed(seed, dim));
}

std::uint32_t DimensionSeed(std::uint32_t seed, int dim) {
  return std::uint32_t(HashCombine(seed, std::uint64_t(dim) + 1));
}

std::uint32_t SequenceSeed(std::uint64_t globalSeed, std::uint64_t pixelIndex, std::uint32_t replicate) {
  return std::uint32_t(HashTuple(globalSeed, pixelIndex, replicate, 0x5eed));
}

}  // namespace ao
