#pragma once
// Seeded random draws shared by the randomised tests (time laws, double-S).

#include <cmath>
#include <cstdint>
#include <random>

namespace coplan::test {

struct Fuzz {
  std::mt19937_64 rng;
  explicit Fuzz(std::uint64_t seed) : rng(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  double logUniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
};

}  // namespace coplan::test
