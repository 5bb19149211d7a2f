// Deterministic random numbers for reproducible runs: one engine, our own distributions.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace eq {

/// A seeded random source with bit-reproducible output on every platform and standard library.
///
/// std::mt19937_64 is specified exactly by the C++ standard, but std::uniform_real_distribution,
/// std::normal_distribution and std::shuffle are not, so this class draws its own: uniform01()
/// uses the top 53 bits of one engine output, normal() is Marsaglia's polar method (uses only
/// std::log and std::sqrt; sqrt is exact in IEEE 754, log is the platform libm's, so runs repeat
/// bit for bit on one platform), uniformInt() rejects to avoid modulo bias, shuffle() is
/// Fisher-Yates on uniformInt(). Give every random consumer its own stream with deriveSeed().
/// Copying an Rng copies its full state (including a cached normal deviate).
class Rng {
 public:
  /// Seeds the engine with `seed` directly (no hashing; use deriveSeed for streams).
  explicit Rng(std::uint64_t seed = 1);

  /// Raw 64-bit engine output.
  std::uint64_t nextU64();
  /// Uniform double in [0, 1) with 53 random bits: (x >> 11) * 2^-53.
  double uniform01();
  /// Standard normal deviate N(0, 1) by Marsaglia's polar method; deviates come in pairs, the
  /// second is cached for the next call.
  double normal();
  /// Uniform integer in [0, n). Throws std::invalid_argument if n <= 0.
  int uniformInt(int n);
  /// In-place Fisher-Yates shuffle (from the back, j = uniformInt(i + 1)).
  void shuffle(std::vector<int>& values);

  /// The underlying engine, for APIs that take std::mt19937_64& (e.g. ForwardModel::train).
  /// Drawing from it directly advances this Rng's stream.
  std::mt19937_64& engine() { return engine_; }

  /// Seed of stream `stream` derived from a project seed with splitmix64 (Steele, Lea & Flood,
  /// OOPSLA 2014, doi:10.1145/2660193.2660195): mix(mix(seed) + (stream + 1) * golden gamma).
  /// Different streams of one seed give unrelated seeds; same inputs, same output.
  static std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream);

 private:
  std::mt19937_64 engine_;
  double cached_normal_{0.0};
  bool has_cached_normal_{false};
};

/// Fisher-Yates shuffle drawing straight from `engine` (rejection of the lowest 2^64 mod k values,
/// no modulo bias): the minibatch order of ForwardModel::train and InverseModel::trainDistal.
void shuffleWithEngine(std::vector<int>& values, std::mt19937_64& engine);

}  // namespace eq
