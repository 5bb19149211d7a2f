// Tests for core/learn/mlp_kernels*.cpp: every kernel set this CPU runs performs the arithmetic
// mlp_kernels.h defines, to the bit: each kernel against a scalar evaluation of that definition
// written here, on sizes that exercise every tile remainder, mask and padding sample.
#include <QtTest/QtTest>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "core/learn/mlp_kernels.h"

namespace {

using eq::mlp::Kernels;

std::vector<const Kernels*> kernelSets() {
  std::vector<const Kernels*> sets;
  for (const std::string& name : eq::mlp::availableKernels()) {
    if (name == "portable") sets.push_back(&eq::mlp::kPortableKernels);
#if EQ_MLP_X86
    if (name == "avx2") sets.push_back(&eq::mlp::kAvx2Kernels);
    if (name == "avx512") sets.push_back(&eq::mlp::kAvx512Kernels);
#endif
  }
  return sets;
}

/// a * b + c rounded once (the C library's correctly rounded fmaf, or the FMA instruction).
float fmaRef(float a, float b, float c) { return std::fma(a, b, c); }

std::vector<float> randomFloats(std::size_t n, std::uint64_t seed, float lo = -1, float hi = 1) {
  std::mt19937_64 g(seed);
  std::vector<float> v(n);
  for (float& x : v) x = lo + (hi - lo) * static_cast<float>((g() >> 40) * 0x1.0p-24);
  return v;
}

bool sameBits(const float* a, const float* b, std::size_t n, std::size_t* where = nullptr) {
  for (std::size_t i = 0; i < n; ++i)
    if (std::memcmp(a + i, b + i, sizeof(float)) != 0) {
      if (where) *where = i;
      return false;
    }
  return true;
}

QString mismatch(const char* set, const char* what, std::size_t at, float got, float want) {
  return QString("%1 %2: first difference at %3: %4 against %5")
      .arg(set)
      .arg(what)
      .arg(at)
      .arg(double(got), 0, 'g', 9)
      .arg(double(want), 0, 'g', 9);
}

}  // namespace

class TestMlpKernels : public QObject {
  Q_OBJECT

 private slots:
  void portableIsAlwaysAvailable() {
    const std::vector<std::string> names = eq::mlp::availableKernels();
    QVERIFY(!names.empty());
    QCOMPARE(names.back(), std::string("portable"));
    for (const std::string& n : names) qInfo("kernel set available: %s", n.c_str());
#if EQ_MLP_X86
    if (names.size() < 3) qInfo("this CPU lacks avx512 or avx2: those sets are not tested here");
#endif
  }

  void reduce16FollowsTheDocumentedTree() {
    // values whose float sum depends on the order: the tree gives a different result from a
    // left-to-right sum, and from a pairwise sum of neighbours
    float s[16];
    for (int l = 0; l < 16; ++l) s[l] = (l % 2 ? 1.0f : -1.0f) * std::ldexp(1.0f, l) + 0.1f * l;
    float t8[8], t4[4];
    for (int l = 0; l < 8; ++l) t8[l] = s[l] + s[l + 8];
    for (int l = 0; l < 4; ++l) t4[l] = t8[l] + t8[l + 4];
    const float tree = (t4[0] + t4[2]) + (t4[1] + t4[3]);
    QCOMPARE(eq::mlp::reduce16(s), tree);
  }

  void forwardIsOneFmaChainFromTheBias_data() {
    QTest::addColumn<int>("M");
    QTest::addColumn<int>("K");
    QTest::addColumn<int>("B");
    QTest::newRow("300x300, batch 32") << 300 << 300 << 32;
    QTest::newRow("37x6, batch 17") << 37 << 6 << 17;
    QTest::newRow("2x45, batch 50") << 2 << 45 << 50;
    QTest::newRow("13x9, batch 1") << 13 << 9 << 1;
  }
  void forwardIsOneFmaChainFromTheBias() {
    QFETCH(int, M);
    QFETCH(int, K);
    QFETCH(int, B);
    const int P = (B + 31) / 32 * 32;
    const std::vector<float> W = randomFloats(std::size_t(M) * K, 1), b = randomFloats(M, 2);
    const std::vector<float> X = randomFloats(std::size_t(K) * P, 3);
    for (bool relu : {false, true}) {
      std::vector<float> want(std::size_t(M) * P);
      for (int i = 0; i < M; ++i)
        for (int j = 0; j < P; ++j) {
          float acc = b[i];
          for (int k = 0; k < K; ++k) acc = fmaRef(W[std::size_t(k) * M + i], X[k * P + j], acc);
          want[std::size_t(i) * P + j] = relu ? (acc > 0.0f ? acc : 0.0f) : acc;
        }
      for (const Kernels* ks : kernelSets()) {
        std::vector<float> got(want.size(), NAN);
        const int cut = M / 2;  // two calls: any split of the rows gives the same values
        ks->forward(W.data(), b.data(), M, K, X.data(), P, B, got.data(), relu, 0, cut);
        ks->forward(W.data(), b.data(), M, K, X.data(), P, B, got.data(), relu, cut, M);
        std::size_t at = 0;
        QVERIFY2(sameBits(got.data(), want.data(), want.size(), &at),
                 qPrintable(mismatch(ks->name, "forward", at, got[at], want[at])));
      }
    }
  }

  void backwardPartialIsOneFmaChainPerBlock() {
    const int M = 70, K = 40, B = 50, P = 64, i0 = 16, i1 = 57;
    const std::vector<float> W = randomFloats(std::size_t(M) * K, 4), D = randomFloats(M * P, 5);
    std::vector<float> want(std::size_t(K) * P);
    for (int k = 0; k < K; ++k)
      for (int j = 0; j < P; ++j) {
        float acc = 0.0f;
        for (int i = i0; i < i1; ++i) acc = fmaRef(W[std::size_t(k) * M + i], D[i * P + j], acc);
        want[std::size_t(k) * P + j] = acc;
      }
    for (const Kernels* ks : kernelSets()) {
      std::vector<float> got(want.size(), NAN);
      ks->backwardPartial(W.data(), M, K, D.data(), P, B, got.data(), i0, i1);
      std::size_t at = 0;
      QVERIFY2(sameBits(got.data(), want.data(), want.size(), &at),
               qPrintable(mismatch(ks->name, "backwardPartial", at, got[at], want[at])));
    }
  }

  void transposeAndGradientFollowTheDefinition_data() {
    QTest::addColumn<int>("kind");
    QTest::newRow("sgd") << int(eq::OptimizerKind::Sgd);
    QTest::newRow("momentum") << int(eq::OptimizerKind::Momentum);
    QTest::newRow("adam") << int(eq::OptimizerKind::Adam);
  }
  void transposeAndGradientFollowTheDefinition() {
    QFETCH(int, kind);
    const int M = 45, K = 23, B = 19, P = 32;
    eq::mlp::OptStep o;
    o.kind = static_cast<eq::OptimizerKind>(kind);
    o.lr = 0.01f, o.decay = 0.999f, o.mu = 0.9f, o.wd = 1e-3f, o.b1 = 0.9f, o.b2 = 0.999f;
    o.step_size = 0.0123f, o.inv_sqrt_bc2 = 3.7f, o.eps = 1e-8f;
    const std::vector<float> D = randomFloats(std::size_t(M) * P, 6), X = randomFloats(K * P, 7);
    const std::vector<float> W0 = randomFloats(std::size_t(M) * K, 8);
    const std::vector<float> m0 = randomFloats(W0.size(), 9),
                             v0 = randomFloats(W0.size(), 10, 0, 1);
    // the definition, scalar: DT, db by sequential sums, g by fma chains, update by updateOne
    std::vector<float> DTw(std::size_t(B) * M), dbw(M), Ww = W0, mw = m0, vw = v0;
    for (int i = 0; i < M; ++i) {
      float s = 0.0f;
      for (int j = 0; j < B; ++j) DTw[std::size_t(j) * M + i] = D[i * P + j], s += D[i * P + j];
      dbw[i] = s;
    }
    for (int k = 0; k < K; ++k)
      for (int i = 0; i < M; ++i) {
        float g = 0.0f;
        for (int j = 0; j < B; ++j) g = fmaRef(X[k * P + j], D[i * P + j], g);
        const std::size_t at = std::size_t(k) * M + i;
        eq::mlp::updateOne(Ww[at], &mw[at], &vw[at], g, o);
      }
    for (const Kernels* ks : kernelSets()) {
      std::vector<float> DT(DTw.size(), NAN), db(M, NAN), Wg = W0, mg = m0, vg = v0;
      ks->transpose(D.data(), M, P, B, DT.data(), db.data(), 0, 16);
      ks->transpose(D.data(), M, P, B, DT.data(), db.data(), 16, M);
      std::size_t at = 0;
      QVERIFY2(sameBits(DT.data(), DTw.data(), DT.size(), &at),
               qPrintable(mismatch(ks->name, "transpose", at, DT[at], DTw[at])));
      QVERIFY2(sameBits(db.data(), dbw.data(), db.size(), &at),
               qPrintable(mismatch(ks->name, "bias gradient", at, db[at], dbw[at])));
      const bool sgd = o.kind == eq::OptimizerKind::Sgd;
      const bool adam = o.kind == eq::OptimizerKind::Adam;
      ks->gradient(Wg.data(), sgd ? nullptr : mg.data(), adam ? vg.data() : nullptr, M, K,
                   DT.data(), B, X.data(), P, o, 0, 32);
      ks->gradient(Wg.data(), sgd ? nullptr : mg.data(), adam ? vg.data() : nullptr, M, K,
                   DT.data(), B, X.data(), P, o, 32, M);
      QVERIFY2(sameBits(Wg.data(), Ww.data(), Wg.size(), &at),
               qPrintable(mismatch(ks->name, "updated weights", at, Wg[at], Ww[at])));
      if (!sgd) QVERIFY(sameBits(mg.data(), mw.data(), mg.size()));
      if (adam) QVERIFY(sameBits(vg.data(), vw.data(), vg.size()));
    }
  }

  void narrowGradientSumsSixteenLanesThenTheTree() {
    const int M = 3, K = 11, B = 37, P = 64, n = 48;  // lanes over B rounded up to 16
    std::vector<float> D = randomFloats(std::size_t(M) * P, 11), X = randomFloats(K * P, 12);
    for (int i = 0; i < M; ++i)
      for (int j = B; j < P; ++j) D[i * P + j] = 0.0f;  // padding samples: no delta
    std::vector<float> Gw(std::size_t(M) * K), dbw(M);
    for (int i = 0; i < M; ++i) {
      float s[16] = {}, g[16];
      for (int j = 0; j < n; ++j) s[j % 16] += D[i * P + j];
      dbw[i] = eq::mlp::reduce16(s);
      for (int k = 0; k < K; ++k) {
        for (float& x : g) x = 0.0f;
        for (int j = 0; j < n; ++j) g[j % 16] = fmaRef(D[i * P + j], X[k * P + j], g[j % 16]);
        Gw[std::size_t(k) * M + i] = eq::mlp::reduce16(g);
      }
    }
    for (const Kernels* ks : kernelSets()) {
      std::vector<float> G(Gw.size(), NAN), db(M, NAN);
      ks->narrowGradient(D.data(), M, X.data(), P, B, G.data(), db.data(), 0, K);
      std::size_t at = 0;
      QVERIFY2(sameBits(G.data(), Gw.data(), G.size(), &at),
               qPrintable(mismatch(ks->name, "narrow gradient", at, G[at], Gw[at])));
      QVERIFY2(sameBits(db.data(), dbw.data(), db.size(), &at),
               qPrintable(mismatch(ks->name, "narrow bias gradient", at, db[at], dbw[at])));
    }
  }

  void unknownOrMissingKernelSetIsAClearError() {
    qputenv("EQ_LEARN_KERNELS", "sse9");
    try {
      eq::mlp::selectedKernels();
      QFAIL("EQ_LEARN_KERNELS=sse9 was accepted");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(QString(e.what()).contains("EQ_LEARN_KERNELS=sse9") &&
                   QString(e.what()).contains("avx512, avx2, portable"),
               e.what());
    }
    qputenv("EQ_LEARN_KERNELS", "portable");
    QCOMPARE(std::string(eq::mlp::selectedKernels().name), std::string("portable"));
    qunsetenv("EQ_LEARN_KERNELS");
    QCOMPARE(std::string(eq::mlp::selectedKernels().name), eq::mlp::availableKernels().front());
  }
};

QTEST_GUILESS_MAIN(TestMlpKernels)
#include "test_mlp_kernels.moc"
