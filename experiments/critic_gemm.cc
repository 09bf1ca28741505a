// The critic's matrix products of one PPO update on IEEE 8500-Node (a 2,354-64-64-1,177 tanh
// critic; forward, and backward without the input gradient) timed two ways: Eigen, as
// src/rl/mlp_kernels.cc computes them, and OpenBLAS's cblas_sgemm. docs/benchmarks.md gives
// the build commands (Eigen for the default x86-64 target, and with -march=native) and the
// results; an experiment, not part of gridrl's build.
//
//   critic_gemm [MINIBATCH]   (default 16; the update is 20,480 rows: 10 epochs of 2,048)
#include <cblas.h>

#include <Eigen/Core>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using In = Eigen::Map<const RowMatrix>;
using Out = Eigen::Map<RowMatrix>;

constexpr int kIn = 2354, kHidden = 64, kOut = 1177, kUpdateRows = 20480;

struct Buffers {
  std::vector<float> x, w1, w2, w3, g, a1, a2, y, z1, z2, d1, d2, d3;
};

std::vector<float> random_floats(size_t count, std::mt19937* rng) {
  std::normal_distribution<float> normal;
  std::vector<float> v(count);
  for (float& f : v) f = normal(*rng);
  return v;
}

// The forward pass's three products (tanh left out), then dW3, the hidden gradients, dW2, dW1.
void eigen_products(int b, Buffers& m) {
  Out(m.a1.data(), b, kHidden).noalias() =
      In(m.x.data(), b, kIn) * In(m.w1.data(), kHidden, kIn).transpose();
  Out(m.a2.data(), b, kHidden).noalias() =
      In(m.a1.data(), b, kHidden) * In(m.w2.data(), kHidden, kHidden).transpose();
  Out(m.y.data(), b, kOut).noalias() =
      In(m.a2.data(), b, kHidden) * In(m.w3.data(), kOut, kHidden).transpose();
  Out(m.d3.data(), kOut, kHidden).noalias() +=
      In(m.g.data(), b, kOut).transpose() * In(m.a2.data(), b, kHidden);
  Out(m.z2.data(), b, kHidden).noalias() = In(m.g.data(), b, kOut) * In(m.w3.data(), kOut, kHidden);
  Out(m.d2.data(), kHidden, kHidden).noalias() +=
      In(m.z2.data(), b, kHidden).transpose() * In(m.a1.data(), b, kHidden);
  Out(m.z1.data(), b, kHidden).noalias() =
      In(m.z2.data(), b, kHidden) * In(m.w2.data(), kHidden, kHidden);
  Out(m.d1.data(), kHidden, kIn).noalias() +=
      In(m.z1.data(), b, kHidden).transpose() * In(m.x.data(), b, kIn);
}

void sgemm(CBLAS_TRANSPOSE ta, CBLAS_TRANSPOSE tb, int m, int n, int k, const float* a, int lda,
           const float* b, int ldb, float beta, float* c, int ldc) {
  cblas_sgemm(CblasRowMajor, ta, tb, m, n, k, 1.0f, a, lda, b, ldb, beta, c, ldc);
}

void blas_products(int b, Buffers& m) {
  const auto N = CblasNoTrans, T = CblasTrans;
  sgemm(N, T, b, kHidden, kIn, m.x.data(), kIn, m.w1.data(), kIn, 0, m.a1.data(), kHidden);
  sgemm(N, T, b, kHidden, kHidden, m.a1.data(), kHidden, m.w2.data(), kHidden, 0, m.a2.data(),
        kHidden);
  sgemm(N, T, b, kOut, kHidden, m.a2.data(), kHidden, m.w3.data(), kHidden, 0, m.y.data(), kOut);
  sgemm(T, N, kOut, kHidden, b, m.g.data(), kOut, m.a2.data(), kHidden, 1, m.d3.data(), kHidden);
  sgemm(N, N, b, kHidden, kOut, m.g.data(), kOut, m.w3.data(), kHidden, 0, m.z2.data(), kHidden);
  sgemm(T, N, kHidden, kHidden, b, m.z2.data(), kHidden, m.a1.data(), kHidden, 1, m.d2.data(),
        kHidden);
  sgemm(N, N, b, kHidden, kHidden, m.z2.data(), kHidden, m.w2.data(), kHidden, 0, m.z1.data(),
        kHidden);
  sgemm(T, N, kHidden, kIn, b, m.z1.data(), kHidden, m.x.data(), kIn, 1, m.d1.data(), kIn);
}

template <class Products>
double seconds_for_update(int b, Buffers& m, Products products) {
  const auto start = std::chrono::steady_clock::now();
  for (int done = 0; done < kUpdateRows; done += b) products(b, m);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int b = argc > 1 ? std::atoi(argv[1]) : 16;
  if (b < 1 || b > kUpdateRows) {
    std::fprintf(stderr, "critic_gemm: MINIBATCH must be 1..%d\n", kUpdateRows);
    return 2;
  }
  std::mt19937 rng(1);
  Buffers m;
  m.x = random_floats(size_t{1} * b * kIn, &rng);
  m.w1 = random_floats(size_t{1} * kHidden * kIn, &rng);
  m.w2 = random_floats(size_t{1} * kHidden * kHidden, &rng);
  m.w3 = random_floats(size_t{1} * kOut * kHidden, &rng);
  m.g = random_floats(size_t{1} * b * kOut, &rng);
  m.a1 = m.a2 = m.z1 = m.z2 = std::vector<float>(size_t{1} * b * kHidden);
  m.y = std::vector<float>(size_t{1} * b * kOut);
  m.d1 = std::vector<float>(m.w1.size());
  m.d2 = std::vector<float>(m.w2.size());
  m.d3 = std::vector<float>(m.w3.size());
  std::printf("minibatch %d, %d minibatches: eigen %.3f s, openblas %.3f s\n", b, kUpdateRows / b,
              seconds_for_update(b, m, eigen_products), seconds_for_update(b, m, blas_products));
  return 0;
}
