#include "core/base/rng.h"

#include <cmath>
#include <cstring>
#include <locale>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace eq {

namespace {

constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;

// splitmix64 finaliser (Steele, Lea & Flood 2014; constants of Vigna's reference code)
std::uint64_t splitmix64Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

Rng::Rng(std::uint64_t seed) : engine_(seed) {}

std::uint64_t Rng::nextU64() { return engine_(); }

void Rng::discard(std::uint64_t count) { engine_.discard(count); }

double Rng::uniform01() {
  // top 53 bits -> [0, 1) on the double grid of spacing 2^-53
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Rng::normal() {
  if (has_cached_normal_) {
    has_cached_normal_ = false;
    return cached_normal_;
  }
  // Marsaglia polar method: a uniform point in the unit disc (origin excluded) gives two deviates
  double v1 = 0.0, v2 = 0.0, s = 0.0;
  do {
    v1 = 2.0 * uniform01() - 1.0;
    v2 = 2.0 * uniform01() - 1.0;
    s = v1 * v1 + v2 * v2;
  } while (s >= 1.0 || s == 0.0);
  const double factor = std::sqrt(-2.0 * std::log(s) / s);
  cached_normal_ = v2 * factor;
  has_cached_normal_ = true;
  return v1 * factor;
}

std::pair<double, double> Rng::boxMullerPair(double scale, BoxMullerUniform kind) {
  // the offset keeps u1 away from 0, so log(u1) is finite
  const double offset = kind == BoxMullerUniform::kOpen01 ? 0.5 : 1.0;
  const double u1 = (static_cast<double>(engine_() >> 11) + offset) * 0x1.0p-53;
  const double u2 = (static_cast<double>(engine_() >> 11) + offset) * 0x1.0p-53;
  const double two_pi = 6.283185307179586476925286766559;
  const double scaled_radius = scale * std::sqrt(-2.0 * std::log(u1));
  const double angle_rad = two_pi * u2;
  return {scaled_radius * std::cos(angle_rad), scaled_radius * std::sin(angle_rad)};
}

int Rng::uniformInt(int n) {
  if (n <= 0) throw std::invalid_argument("Rng::uniformInt: n must be positive");
  // reject the top partial block of 2^64 so every residue is equally likely
  const std::uint64_t range = static_cast<std::uint64_t>(n);
  const std::uint64_t limit = UINT64_MAX - (UINT64_MAX % range + 1) % range;
  std::uint64_t x = engine_();
  while (x > limit) x = engine_();
  return static_cast<int>(x % range);
}

void Rng::shuffle(std::vector<int>& values) {
  // Fisher-Yates from the back
  for (int i = static_cast<int>(values.size()) - 1; i > 0; --i) {
    const int j = uniformInt(i + 1);
    std::swap(values[static_cast<std::size_t>(i)], values[static_cast<std::size_t>(j)]);
  }
}

void shuffleWithEngine(std::vector<int>& p, std::mt19937_64& g) {
  for (std::size_t i = p.size(); i > 1; --i) {
    const std::uint64_t threshold = (0 - static_cast<std::uint64_t>(i)) % i;  // 2^64 mod i
    std::uint64_t x = g();
    while (x < threshold) x = g();
    std::swap(p[i - 1], p[static_cast<std::size_t>(x % i)]);
  }
}

std::string Rng::state() const {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << engine_;
  std::uint64_t cached_bits = 0;
  std::memcpy(&cached_bits, &cached_normal_, sizeof cached_bits);
  out << ' ' << (has_cached_normal_ ? 1 : 0) << ' ' << cached_bits;
  return out.str();
}

void Rng::setState(const std::string& state) {
  std::istringstream in(state);
  in.imbue(std::locale::classic());
  std::mt19937_64 engine;
  int has_cached = -1;
  std::uint64_t cached_bits = 0;
  in >> engine >> has_cached >> cached_bits;
  if (in.fail() || (has_cached != 0 && has_cached != 1)) {
    throw std::invalid_argument("Rng::setState: not a state written by Rng::state() (" +
                                std::to_string(state.size()) + " characters)");
  }
  in >> std::ws;
  if (!in.eof()) throw std::invalid_argument("Rng::setState: trailing characters after the state");
  engine_ = engine;
  has_cached_normal_ = has_cached == 1;
  std::memcpy(&cached_normal_, &cached_bits, sizeof cached_bits);
}

std::uint64_t Rng::deriveSeed(std::uint64_t seed, RandomStream stream) {
  return deriveSeed(seed, static_cast<std::uint64_t>(stream));
}

std::uint64_t Rng::deriveSeed(std::uint64_t seed, std::uint64_t stream) {
  // one splitmix64 step of a generator seeded with mix(seed), advanced stream + 1 times
  return splitmix64Mix(splitmix64Mix(seed) + (stream + 1) * kGoldenGamma);
}

}  // namespace eq
