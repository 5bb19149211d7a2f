// Deterministic random numbers for reproducible runs: one engine, our own distributions, named
// streams and a serialisable state. Below every other core library (plant, learn, eval use it).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace eq {

/// Every random consumer of a run draws from its own stream of the project seed:
/// Rng(Rng::deriveSeed(project_seed, RandomStream::X)). The numbers are part of the
/// reproducibility contract (same seed, same bits): never renumber, only add.
enum class RandomStream : std::uint64_t {
  kNetworkWeights = 1,    ///< initial forward-model weights
  kExplorationNoise = 2,  ///< babbling noise (eqs. 11-12)
  kTraining = 3,          ///< minibatch order of the forward model's training
  kGridEvaluation = 7,    ///< grid evaluation (plant reseeded from rest with it)
  kInverseModel = 11,     ///< inverse-network baselines (weights and minibatch order)
  kUniformBabbling = 12,  ///< the uniform-babbling baseline's stimulations
  kSettleBenchmark = 99,  ///< `equilibria bench` random stimulations
};

/// Which uniform mapping a Box-Muller pair draws from. Two exist so that seeds kept their bits
/// when the two former implementations were merged here; new code uses normal().
enum class BoxMullerUniform {
  kOpen01,        ///< (x + 0.5) 2^-53, in (0, 1): the forward model's weight initialisation
  kOpenClosed01,  ///< (x + 1) 2^-53, in (0, 1]: the plants' sensor noise and drift
};

/// A seeded random source with bit-reproducible output on every platform and standard library.
///
/// std::mt19937_64 is specified exactly by the C++ standard, but std::uniform_real_distribution,
/// std::normal_distribution and std::shuffle are not, so this class draws its own: uniform01()
/// uses the top 53 bits of one engine output, normal() is Marsaglia's polar method (uses only
/// std::log and std::sqrt; sqrt is exact in IEEE 754, log is the platform libm's, so runs repeat
/// bit for bit on one platform), uniformInt() rejects to avoid modulo bias, shuffle() is
/// Fisher-Yates on uniformInt(). Give every random consumer its own stream with deriveSeed().
/// Copying an Rng copies its full state (including a cached normal deviate); state() and
/// setState() carry the same full state through a string (for checkpoints).
class Rng {
 public:
  /// Seeds the engine with `seed` directly (no hashing; use deriveSeed for streams).
  explicit Rng(std::uint64_t seed = 1);

  /// Raw 64-bit engine output.
  std::uint64_t nextU64();
  /// Skips `count` engine outputs (as if nextU64() were called `count` times).
  void discard(std::uint64_t count);
  /// Uniform double in [0, 1) with 53 random bits: (x >> 11) * 2^-53.
  double uniform01();
  /// Standard normal deviate N(0, 1) by Marsaglia's polar method; deviates come in pairs, the
  /// second is cached for the next call.
  double normal();
  /// Two independent N(0, scale^2) deviates by Box-Muller from two uniforms of `kind`
  /// (scale * r * cos t, scale * r * sin t); two engine outputs, no cache.
  std::pair<double, double> boxMullerPair(double scale, BoxMullerUniform kind);
  /// Uniform integer in [0, n). Throws std::invalid_argument if n <= 0.
  int uniformInt(int n);
  /// In-place Fisher-Yates shuffle (from the back, j = uniformInt(i + 1)).
  void shuffle(std::vector<int>& values);

  /// The underlying engine, for APIs that take std::mt19937_64& (e.g. ForwardModel::train).
  /// Drawing from it directly advances this Rng's stream.
  std::mt19937_64& engine() { return engine_; }

  /// The full state as printable ASCII: the engine's standard text form ([rand.req.eng]: 312
  /// words), then the cached normal deviate's flag and bit pattern. Same state, same string.
  std::string state() const;
  /// Restores a state written by state(); the stream continues exactly where it was.
  /// Throws std::invalid_argument (naming what is wrong) on a malformed string.
  void setState(const std::string& state);

  /// Seed of stream `stream` derived from a project seed with splitmix64 (Steele, Lea & Flood,
  /// OOPSLA 2014, doi:10.1145/2660193.2660195): mix(mix(seed) + (stream + 1) * golden gamma).
  /// Different streams of one seed give unrelated seeds; same inputs, same output.
  static std::uint64_t deriveSeed(std::uint64_t seed, RandomStream stream);
  /// The same for an ad-hoc stream number (tests, benchmarks); runs use RandomStream.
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
