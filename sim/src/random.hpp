// Private: a small, portable, seeded PRNG (SplitMix64), so that results do not depend on the
// standard library's distribution implementations.
#pragma once

#include <cmath>
#include <cstdint>

namespace reasonnavi::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // [0, n), n > 0.
  int Below(int n) { return static_cast<int>(Uniform() * n) % n; }
  int Poisson(double mean) {  // Knuth; fine for small means.
    const double l = std::exp(-mean);
    int k = 0;
    double p = 1.0;
    do {
      ++k;
      p *= Uniform();
    } while (p > l && k < 1000);
    return k - 1;
  }

 private:
  std::uint64_t state_;
};

}  // namespace reasonnavi::sim
