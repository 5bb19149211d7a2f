// Portable training kernels (see mlp_kernels.h): plain loops with std::fma over the samples or
// rows, written so that a compiler may vectorise them across independent outputs (it may not
// reorder a sum), and the kernel choice.
#include "core/learn/mlp_kernels.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace eq::mlp {
namespace {

using std::size_t;

int padded(int B) { return (B + kChunk - 1) / kChunk * kChunk; }

void forwardPortable(const float* W, const float* b, int M, int K, const float* X, int P, int B,
                     float* Y, bool relu, int i_begin, int i_end) {
  const int n = padded(B);
  for (int i = i_begin; i < i_end; ++i) {
    float* y = Y + static_cast<size_t>(i) * P;
    for (int j = 0; j < n; ++j) y[j] = b[i];
    for (int k = 0; k < K; ++k) {
      const float w = W[static_cast<size_t>(k) * M + i];
      const float* x = X + static_cast<size_t>(k) * P;
      for (int j = 0; j < n; ++j) y[j] = std::fma(w, x[j], y[j]);
    }
    if (relu)
      for (int j = 0; j < n; ++j) y[j] = y[j] > 0.0f ? y[j] : 0.0f;
  }
}

void backwardPartialPortable(const float* W, int M, int K, const float* D, int P, int B, float* out,
                             int i_begin, int i_end) {
  const int n = padded(B);
  for (int k = 0; k < K; ++k) {
    float* o = out + static_cast<size_t>(k) * P;
    for (int j = 0; j < n; ++j) o[j] = 0.0f;
    for (int i = i_begin; i < i_end; ++i) {
      const float w = W[static_cast<size_t>(k) * M + i];
      const float* d = D + static_cast<size_t>(i) * P;
      for (int j = 0; j < n; ++j) o[j] = std::fma(w, d[j], o[j]);
    }
  }
}

void gradientPortable(float* W, float* m, float* v, int M, int K, const float* DT, int B,
                      const float* X, int P, const OptStep& o, int i_begin, int i_end) {
  constexpr int kRows = 64;  // gradient values kept on the stack per pass
  float g[kRows];
  for (int k = 0; k < K; ++k) {
    const float* x = X + static_cast<size_t>(k) * P;
    for (int i0 = i_begin; i0 < i_end; i0 += kRows) {
      const int rows = std::min(kRows, i_end - i0);
      for (int r = 0; r < rows; ++r) g[r] = 0.0f;
      for (int j = 0; j < B; ++j) {
        const float* d = DT + static_cast<size_t>(j) * M + i0;
        for (int r = 0; r < rows; ++r) g[r] = std::fma(x[j], d[r], g[r]);
      }
      const size_t at = static_cast<size_t>(k) * M + i0;
      applyUpdate(W + at, m ? m + at : nullptr, v ? v + at : nullptr, g, rows, o);
    }
  }
}

void narrowGradientPortable(const float* D, int M, const float* X, int P, int B, float* G,
                            float* db, int k_begin, int k_end) {
  const int n = (B + 15) / 16 * 16;
  float s[16];
  for (int i = 0; db && i < M; ++i) {
    const float* d = D + static_cast<size_t>(i) * P;
    for (int l = 0; l < 16; ++l) s[l] = 0.0f;
    for (int j = 0; j < n; j += 16)
      for (int l = 0; l < 16; ++l) s[l] += d[j + l];
    db[i] = reduce16(s);
  }
  for (int k = k_begin; k < k_end; ++k)
    for (int i = 0; i < M; ++i) {
      const float* d = D + static_cast<size_t>(i) * P;
      const float* x = X + static_cast<size_t>(k) * P;
      for (int l = 0; l < 16; ++l) s[l] = 0.0f;
      for (int j = 0; j < n; j += 16)
        for (int l = 0; l < 16; ++l) s[l] = std::fma(d[j + l], x[j + l], s[l]);
      G[static_cast<size_t>(k) * M + i] = reduce16(s);
    }
}

bool cpuHas(const char* feature) {
#if EQ_MLP_X86
  if (std::strcmp(feature, "avx512") == 0) return __builtin_cpu_supports("avx512f");
  if (std::strcmp(feature, "avx2") == 0)
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#endif
  return std::strcmp(feature, "portable") == 0;
}

}  // namespace

void transposePortable(const float* D, int M, int P, int B, float* DT, float* db, int i_begin,
                       int i_end) {
  for (int i = i_begin; i < i_end; ++i) {
    const float* d = D + static_cast<size_t>(i) * P;
    float sum = 0.0f;
    for (int j = 0; j < B; ++j) {
      DT[static_cast<size_t>(j) * M + i] = d[j];
      sum += d[j];
    }
    db[i] = sum;
  }
}

void applyUpdate(float* w, float* m, float* v, const float* g, Eigen::Index n, const OptStep& o) {
  for (Eigen::Index i = 0; i < n; ++i)
    updateOne(w[i], m ? m + i : nullptr, v ? v + i : nullptr, g[i], o);
}

void combineDeltas(const float* p0, const float* p1, const float* X, float* dX, int P, int B,
                   int k_begin, int k_end) {
  const int n = padded(B);
  for (int k = k_begin; k < k_end; ++k) {
    const std::size_t at = static_cast<std::size_t>(k) * P;
    for (int j = 0; j < n; ++j) {
      const float s = p1 ? p0[at + j] + p1[at + j] : p0[at + j];
      dX[at + j] = X[at + j] > 0.0f ? s : 0.0f;
    }
  }
}

void sumPartials(const float* p0, const float* p1, float* dX, int P, int B, int k_begin,
                 int k_end) {
  const int n = padded(B);
  for (int k = k_begin; k < k_end; ++k) {
    const std::size_t at = static_cast<std::size_t>(k) * P;
    for (int j = 0; j < n; ++j) dX[at + j] = p1 ? p0[at + j] + p1[at + j] : p0[at + j];
  }
}

const Kernels kPortableKernels{"portable",        forwardPortable,  backwardPartialPortable,
                               transposePortable, gradientPortable, narrowGradientPortable};

std::vector<std::string> availableKernels() {
  std::vector<std::string> names;
  for (const char* name : {"avx512", "avx2", "portable"})
    if (cpuHas(name)) names.emplace_back(name);
  return names;
}

const Kernels& selectedKernels() {
  const char* env = std::getenv("EQ_LEARN_KERNELS");
  const std::vector<std::string> names = availableKernels();
  const std::string wanted = env && *env ? env : names.front();
  std::string runs;
  for (const std::string& n : names) runs += (runs.empty() ? "" : ", ") + n;
  if (wanted != "avx512" && wanted != "avx2" && wanted != "portable")
    throw std::invalid_argument("EQ_LEARN_KERNELS=" + wanted +
                                ": unknown kernel set (allowed: avx512, avx2, portable; this "
                                "CPU runs: " +
                                runs + ")");
  if (std::find(names.begin(), names.end(), wanted) == names.end())
    throw std::invalid_argument("EQ_LEARN_KERNELS=" + wanted + ": this CPU cannot run the " +
                                wanted + " kernels (this CPU runs: " + runs + ")");
#if EQ_MLP_X86
  if (wanted == "avx512") return kAvx512Kernels;
  if (wanted == "avx2") return kAvx2Kernels;
#endif
  return kPortableKernels;
}

}  // namespace eq::mlp
