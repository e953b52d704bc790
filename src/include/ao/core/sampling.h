// Counter-based randomness: integer hashes and hash-based Owen-scrambled Sobol points (Burley
// 2020, "Practical Hash-based Owen Scrambling", JCGT 9(4)). Every value is a pure function of its
// arguments, so any pixel, sample or dimension can be recomputed alone, on any thread.
#pragma once

#include <cstdint>

namespace ao {

// --- Counter hashes ---------------------------------------------------------------------------
// 32-bit integer mixer (the "lowbias32" finaliser: xor-shift / multiply rounds). Bijective on
// uint32; avalanche bias ~0.17% (Wellons, "Hash Prospector", 2018). Thread-safe, constexpr-cheap.
std::uint32_t Hash32(std::uint32_t x);
// 64-bit mixer (SplitMix64's finaliser, Steele et al. 2014). Bijective on uint64.
std::uint64_t Hash64(std::uint64_t x);
// Order-dependent combination of a running hash with one more value (64-bit, then mixed).
std::uint64_t HashCombine(std::uint64_t seed, std::uint64_t value);
// Convenience: hash of (a, b, c, d) in that order; the counter hash for "seed, pixel, sample, dim".
std::uint64_t HashTuple(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0, std::uint64_t d = 0);
// Uniform float in [0, 1) from the top 24 bits of a 32-bit value (exactly representable).
inline float ToUnitFloat(std::uint32_t x) { return float(x >> 8) * (1.0f / 16777216.0f); }
// Uniform double in [0, 1) from all 32 bits.
inline double ToUnitDouble(std::uint32_t x) { return double(x) * (1.0 / 4294967296.0); }

// --- Sobol points -----------------------------------------------------------------------------
// Dimensions available from SobolSample. Dimension 0 is the van der Corput sequence; dimensions
// 1.. use Joe & Kuo's primitive polynomials and initial direction numbers (new-joe-kuo-6.21201).
constexpr int kSobolDimensions = 6;

// The unscrambled 32-bit Sobol value of `index` in dimension `dim` in [0, kSobolDimensions).
// Table-driven (one lookup per index byte).
std::uint32_t SobolSample(std::uint32_t index, int dim);
// The same by the plain bit-by-bit matrix product (the twin the tests compare against).
std::uint32_t SobolSampleReference(std::uint32_t index, int dim);

// Reverses the bit order of a 32-bit value.
inline std::uint32_t ReverseBits32(std::uint32_t x) {
  x = __builtin_bswap32(x);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  return ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
}

// Laine-Karras-style permutation (Burley 2020, §3 and listing 3): bijective on uint32; each output
// bit depends only on the same and lower input bits, so applied to bit-reversed values it is a
// nested uniform (Owen) scramble. `seed` selects the permutation.
inline std::uint32_t LaineKarrasPermutation(std::uint32_t x, std::uint32_t seed) {
  // Burley 2020, listing 3 (the improved constants found by his hash search). Multiplying by an
  // even constant and xoring only carries information from lower to higher bits.
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

// Owen scramble of a 32-bit fixed-point value (Burley 2020, listing 4): reverse, permute, reverse.
inline std::uint32_t NestedUniformScramble(std::uint32_t x, std::uint32_t seed) {
  return ReverseBits32(LaineKarrasPermutation(ReverseBits32(x), seed));
}

// One point of an Owen-scrambled, index-shuffled Sobol sequence (Burley 2020, §4, listing 5):
// the index itself is Owen-scrambled with `seed` (shuffling the order while keeping every aligned
// power-of-two block a (0,m,2)-net in dims 0 and 1), then every dimension is scrambled with a seed
// derived from (seed, dim). The first 2^k points are a permutation of one aligned block of 2^k
// Sobol points, so any prefix of power-of-two length is stratified. Returns fixed point in 32 bits
// (value / 2^32 is in [0,1)). `dim` in [0, kSobolDimensions).
std::uint32_t OwenSobolSample(std::uint32_t index, int dim, std::uint32_t seed);
// The per-dimension scramble seed OwenSobolSample derives from `seed` (for callers that hoist it
// out of a sample loop): OwenSobolSample(i, d, s) ==
// NestedUniformScramble(SobolSample(NestedUniformScramble(i, s), d), DimensionSeed(s, d)).
std::uint32_t DimensionSeed(std::uint32_t seed, int dim);

// Dimension 0 of OwenSobolSample given the already shuffled index: Sobol dimension 0 is the bit
// reversal of the index, so its Owen scramble is ReverseBits32(LaineKarrasPermutation(idx, s)).
// Equals NestedUniformScramble(SobolSample(shuffledIndex, 0), dimSeed).
inline std::uint32_t OwenSobolDim0(std::uint32_t shuffledIndex, std::uint32_t dimSeed) {
  return ReverseBits32(LaineKarrasPermutation(shuffledIndex, dimSeed));
}

// Per-(pixel, replicate) scramble seed: independent replicates of the sequence come from
// independent seeds (Owen 1997: independent random scrambles give unbiased, independent means).
std::uint32_t SequenceSeed(std::uint64_t globalSeed, std::uint64_t pixelIndex, std::uint32_t replicate);

}  // namespace ao
