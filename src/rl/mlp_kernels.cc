#include "rl/mlp_kernels.h"

#include <Eigen/Core>

namespace gridrl::rl {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMatrixMap = Eigen::Map<const RowMatrix>;
using MatrixMap = Eigen::Map<RowMatrix>;
using StridedInput = Eigen::Map<const RowMatrix, 0, Eigen::OuterStride<>>;
using ConstRowVectorMap = Eigen::Map<const Eigen::RowVectorXf>;
using RowVectorMap = Eigen::Map<Eigen::RowVectorXf>;

}  // namespace

void tanh_in_place(float* values, int64_t n) {
  Eigen::Map<Eigen::ArrayXf> a(values, n);
  a = a.tanh();
}

namespace decentralized {

// Per (sample, agent) row r the three affine maps are 8, 16 and 8 multiply-adds: plain loops
// (the compiler unrolls the fixed-size inner ones), then one vectorized tanh per layer.
void forward(const float* x, int64_t x_stride, int64_t batch, int64_t n, const MlpParams& p,
             float* h1, float* h2, float* out) {
  constexpr int H = kHidden;
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t i = 0; i < n; ++i) {
      const float* xi = x + b * x_stride + 2 * i;
      float* a = h1 + (b * n + i) * H;
      for (int o = 0; o < H; ++o) {
        const float* w = p.w1 + (i * H + o) * 2;
        a[o] = p.b1[i * H + o] + w[0] * xi[0] + w[1] * xi[1];
      }
    }
  }
  tanh_in_place(h1, batch * n * H);
  for (int64_t r = 0; r < batch * n; ++r) {
    const int64_t i = r % n;
    for (int o = 0; o < H; ++o) {
      const float* w = p.w2 + (i * H + o) * H;
      float acc = p.b2[i * H + o];
      for (int k = 0; k < H; ++k) acc += w[k] * h1[r * H + k];
      h2[r * H + o] = acc;
    }
  }
  tanh_in_place(h2, batch * n * H);
  for (int64_t r = 0; r < batch * n; ++r) {
    const int64_t i = r % n;
    for (int o = 0; o < 2; ++o) {
      const float* w = p.w3 + (i * 2 + o) * H;
      float acc = p.b3[i * 2 + o];
      for (int k = 0; k < H; ++k) acc += w[k] * h2[r * H + k];
      out[2 * r + o] = acc;
    }
  }
}

void backward(const float* x, int64_t x_stride, int64_t batch, int64_t n, const MlpParams& p,
              const float* h1, const float* h2, const float* g, const MlpGrads& d, float* dx) {
  constexpr int H = kHidden;
  for (int64_t r = 0; r < batch * n; ++r) {
    const int64_t b = r / n, i = r % n;
    const float* go = g + 2 * r;
    const float* a2 = h2 + r * H;
    const float* a1 = h1 + r * H;
    float g2[H] = {}, g1[H] = {};
    for (int o = 0; o < 2; ++o) {
      d.b3[i * 2 + o] += go[o];
      for (int k = 0; k < H; ++k) {
        d.w3[(i * 2 + o) * H + k] += go[o] * a2[k];
        g2[k] += p.w3[(i * 2 + o) * H + k] * go[o];
      }
    }
    for (int k = 0; k < H; ++k) g2[k] *= 1 - a2[k] * a2[k];
    for (int o = 0; o < H; ++o) {
      d.b2[i * H + o] += g2[o];
      for (int k = 0; k < H; ++k) {
        d.w2[(i * H + o) * H + k] += g2[o] * a1[k];
        g1[k] += p.w2[(i * H + o) * H + k] * g2[o];
      }
    }
    for (int k = 0; k < H; ++k) g1[k] *= 1 - a1[k] * a1[k];
    const float* xi = x + b * x_stride + 2 * i;
    for (int o = 0; o < H; ++o) {
      d.b1[i * H + o] += g1[o];
      for (int k = 0; k < 2; ++k) {
        d.w1[(i * H + o) * 2 + k] += g1[o] * xi[k];
        if (dx) dx[2 * r + k] += p.w1[(i * H + o) * 2 + k] * g1[o];
      }
    }
  }
}

}  // namespace decentralized

namespace dense {

void forward(const float* x, int64_t x_stride, int64_t batch, const Shape& s, const MlpParams& p,
             float* h1, float* h2, float* y) {
  const StridedInput X(x, batch, s.in, Eigen::OuterStride<>(x_stride));
  MatrixMap A1(h1, batch, s.hidden), A2(h2, batch, s.hidden), Y(y, batch, s.out);
  A1.noalias() = X * ConstMatrixMap(p.w1, s.hidden, s.in).transpose();
  A1.rowwise() += ConstRowVectorMap(p.b1, s.hidden);
  tanh_in_place(h1, batch * s.hidden);
  A2.noalias() = A1 * ConstMatrixMap(p.w2, s.hidden, s.hidden).transpose();
  A2.rowwise() += ConstRowVectorMap(p.b2, s.hidden);
  tanh_in_place(h2, batch * s.hidden);
  Y.noalias() = A2 * ConstMatrixMap(p.w3, s.out, s.hidden).transpose();
  Y.rowwise() += ConstRowVectorMap(p.b3, s.out);
}

void backward(const float* x, int64_t x_stride, int64_t batch, const Shape& s, const MlpParams& p,
              const float* h1, const float* h2, const float* g, const MlpGrads& d, float* scratch) {
  const StridedInput X(x, batch, s.in, Eigen::OuterStride<>(x_stride));
  const ConstMatrixMap A1(h1, batch, s.hidden), A2(h2, batch, s.hidden), G(g, batch, s.out);
  MatrixMap Z2(scratch, batch, s.hidden), Z1(scratch + batch * s.hidden, batch, s.hidden);
  MatrixMap(d.w3, s.out, s.hidden).noalias() += G.transpose() * A2;
  RowVectorMap(d.b3, s.out) += G.colwise().sum();
  // dL/dz2 = (g W3) * tanh'(z2), tanh' = 1 - a^2.
  Z2.noalias() = G * ConstMatrixMap(p.w3, s.out, s.hidden);
  Z2.array() *= 1 - A2.array().square();
  MatrixMap(d.w2, s.hidden, s.hidden).noalias() += Z2.transpose() * A1;
  RowVectorMap(d.b2, s.hidden) += Z2.colwise().sum();
  Z1.noalias() = Z2 * ConstMatrixMap(p.w2, s.hidden, s.hidden);
  Z1.array() *= 1 - A1.array().square();
  MatrixMap(d.w1, s.hidden, s.in).noalias() += Z1.transpose() * X;
  RowVectorMap(d.b1, s.hidden) += Z1.colwise().sum();
}

}  // namespace dense
}  // namespace gridrl::rl
