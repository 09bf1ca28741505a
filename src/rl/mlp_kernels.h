// Forward and backward passes of the paper's two network shapes on raw float arrays, with no
// autograd: the PPO update runs ~1,300 minibatches of 16 samples per iteration, and at that
// size the cost of an autograd graph (a few microseconds per op, dozens of ops) is far larger
// than the arithmetic. The autograd versions (networks.cc) are the tests' reference.
//
// Layouts (row-major, as torch stores the ParameterBlock views):
//   decentralized  w1 [n,4,2] b1 [n,4]  w2 [n,4,4] b2 [n,4]  w3 [n,2,4] b3 [n,2]
//                  x [batch, 2n] with row stride x_stride; out [batch, 2n]
//   dense          w1 [h,in] b1 [h]  w2 [h,h] b2 [h]  w3 [out,h] b3 [out]
//                  x [batch, in] with row stride x_stride; y [batch, out]
#pragma once

#include <cstdint>

namespace gridrl::rl {

// Pointers to one network's parameters, or to their gradients (same layout).
struct MlpParams {
  const float *w1, *b1, *w2, *b2, *w3, *b3;
};
struct MlpGrads {
  float *w1, *b1, *w2, *b2, *w3, *b3;
};

// tanh of n floats in place (vectorized).
void tanh_in_place(float* values, int64_t n);

namespace decentralized {
constexpr int kHidden = 4;
// h1, h2: [batch, n, 4] activations kept for the backward pass.
void forward(const float* x, int64_t x_stride, int64_t batch, int64_t n, const MlpParams& p,
             float* h1, float* h2, float* out);
// Accumulates the parameter gradients of sum(out * g) into d (and into dx [batch, 2n] unless
// it is null). g: [batch, 2n].
void backward(const float* x, int64_t x_stride, int64_t batch, int64_t n, const MlpParams& p,
              const float* h1, const float* h2, const float* g, const MlpGrads& d, float* dx);
}  // namespace decentralized

namespace dense {
struct Shape {
  int64_t in, hidden, out;
};
// h1, h2: [batch, hidden] activations kept for the backward pass.
void forward(const float* x, int64_t x_stride, int64_t batch, const Shape& s, const MlpParams& p,
             float* h1, float* h2, float* y);
// Accumulates the parameter gradients of sum(y * g) into d. g: [batch, out]; scratch: at
// least 2 x batch x hidden floats. No input gradient (the inputs are observations).
void backward(const float* x, int64_t x_stride, int64_t batch, const Shape& s, const MlpParams& p,
              const float* h1, const float* h2, const float* g, const MlpGrads& d, float* scratch);
}  // namespace dense

}  // namespace gridrl::rl
