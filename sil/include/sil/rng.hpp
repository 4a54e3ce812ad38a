// Seeded, platform-independent random numbers for the plant: SplitMix64 (Vigna's reference
// constants) as a stream generator, its finaliser as a hash of integer keys (the terrain's
// hashed grids draw each cell's features from hash(seed, class, cell x, cell y)), uniforms from
// the top 53 bits and Gaussians by Box-Muller. Integer arithmetic is bit-exact everywhere; the
// Gaussians depend only on the platform's log/cos/sin (last-ulp differences at most).
#pragma once

#include <cmath>
#include <cstdint>

namespace sil {

/// SplitMix64 finaliser: a bijective 64-bit mix (good avalanche), used as a hash.
inline uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// The first half of hash_keys(a, b, c, d): a state that depends on (a, b) only, so callers
/// that hash many (c, d) under the same (a, b) compute it once (hash_keys_rest finishes it).
inline uint64_t hash_keys_head(uint64_t a, uint64_t b) {
  return mix64(mix64(a + 0x9E3779B97F4A7C15ULL) ^ (b + 0x632BE59BD9B4E019ULL));
}
/// hash_keys(a, b, c, d) from head = hash_keys_head(a, b).
inline uint64_t hash_keys_rest(uint64_t head, uint64_t c, uint64_t d) {
  return mix64(mix64(head ^ (c + 0x8CB92BA72F3D8DD7ULL)) ^ (d + 0xD1B54A32D192ED03ULL));
}
/// Hash of up to four integer keys (order matters).
inline uint64_t hash_keys(uint64_t a, uint64_t b, uint64_t c = 0, uint64_t d = 0) {
  return hash_keys_rest(hash_keys_head(a, b), c, d);
}

/// SplitMix64 stream with uniform and Gaussian draws.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix64(state_);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in (0, 1] (its log is finite).
  double uniform_pos() { return static_cast<double>((next() >> 11) + 1) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller, the spare kept for the next call).
  double gauss() {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    const double u1 = uniform_pos();
    const double u2 = uniform();
    const double rad = std::sqrt(-2.0 * std::log(u1));
    constexpr double kTwoPi = 6.283185307179586476925;
    spare_ = rad * std::sin(kTwoPi * u2);
    have_spare_ = true;
    return rad * std::cos(kTwoPi * u2);
  }
  /// Poisson count of mean `lambda` (>= 0) by Knuth's product method, capped at `cap` (a fixed
  /// loop bound; callers keep lambda small, ~1, so the cap is never reached in practice).
  int poisson(double lambda, int cap) { return poisson_below(std::exp(-lambda), cap); }
  /// The same with exp(-lambda) precomputed by the caller.
  int poisson_below(double limit, int cap) {
    double p = uniform_pos();
    int k = 0;
    while (p > limit && k < cap) {
      p *= uniform_pos();
      ++k;
    }
    return k;
  }

 private:
  uint64_t state_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace sil
