// Mlp: a fully connected network with tanh or ReLU hidden layers and a linear output layer, over
// a flat parameter vector laid out layer by layer as W (n_out x n_in, column-major) then b
// (network_spec.hpp). forward() serves single-observation inference without allocating;
// forward_batch()/backward_batch() serve the PPO update (reverse-mode differentiation, Rumelhart,
// Hinton & Williams 1986); orthogonal_init() follows Saxe, McClelland & Ganguli 2014 with the
// gains CleanRL's ppo.py uses.
//
// forward() runs on the vector kernels below (affine layer and tanh, dispatched to AVX-512F or
// AVX2 when the CPU has it, bit-identical whichever runs: mlp_kernels.hpp). forward_batch() runs
// every sample through the same kernels, so a value or log-probability recorded during a rollout is
// reproduced bit for bit by the update's batch pass (the PPO ratio is exactly 1 before the first
// gradient step); backward_batch() uses Eigen's matrix products.
#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "policy/network/actor_critic.hpp"
#include "policy/network/mlp_kernels.hpp"

namespace corvus::policy {

namespace {

using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXd>;
using VectorMap = Eigen::Map<Eigen::VectorXd>;
using MatrixMap = Eigen::Map<Eigen::MatrixXd>;

// ---- Single-sample kernels ----------------------------------------------------------------------
//
// The project builds for baseline x86-64 (SSE2), where glibc's scalar tanh (~9 ns) would dominate
// inference. These kernels are written once over GCC/Clang vector types and instantiated for the
// baseline (2 lanes), AVX2 (4 lanes) and AVX-512F (8 lanes), the widest the CPU has chosen at run
// time. None may use FMA (the build passes -ffp-contract=off: AVX-512F has fused multiply-add,
// and GCC would otherwise contract a * b + c into it), and every output element goes through the
// same sequence of IEEE operations in all (the blocking only groups independent rows or lanes), so
// results are bit-identical whichever variant runs (mlp_kernels_test.cpp).
// Vector values never cross a function boundary by value (a 32- or 64-byte vector argument has
// a different ABI with and without AVX): the helpers work through pointers and are inlined.

using Vec2 = double __attribute__((vector_size(16)));
using Int2 = std::int64_t __attribute__((vector_size(16)));
using Vec4 = double __attribute__((vector_size(32)));
using Int4 = std::int64_t __attribute__((vector_size(32)));
using Vec8 = double __attribute__((vector_size(64)));
using Int8 = std::int64_t __attribute__((vector_size(64)));

/// y = b + W x for rows [0, lanes * Blocks) of a column-major n_out x n_in W: Blocks vector
/// accumulators, updated column by column (y_i = ((b_i + w_i0 x_0) + w_i1 x_1) + ...).
template <typename V, int Blocks>
[[gnu::always_inline]] inline void affine_rows(const double* w, const double* b, const double* x,
                                               double* y, int n_out, int n_in) {
  constexpr int lanes = sizeof(V) / sizeof(double);
  V acc[Blocks];
  for (int q = 0; q < Blocks; ++q) std::memcpy(&acc[q], b + lanes * q, sizeof(V));
  const double* column = w;
  for (int k = 0; k < n_in; ++k, column += n_out) {
    const V xk = V{} + x[k];
    for (int q = 0; q < Blocks; ++q) {
      V wq;
      std::memcpy(&wq, column + lanes * q, sizeof(V));
      acc[q] += wq * xk;
    }
  }
  for (int q = 0; q < Blocks; ++q) std::memcpy(y + lanes * q, &acc[q], sizeof(V));
}

/// y = W x + b; W is n_out x n_in column-major at `w`, b (n_out) follows it. Rows go in groups
/// of Blocks vectors V, then single vectors V, then single vectors Narrow (narrower than V, or V
/// itself), then one by one.
template <typename V, int Blocks, typename Narrow = V>
[[gnu::always_inline]] inline void affine_impl(const double* w, int n_out, int n_in,
                                               const double* x, double* y) {
  constexpr int lanes = sizeof(V) / sizeof(double);
  constexpr int narrow_lanes = sizeof(Narrow) / sizeof(double);
  const double* b = w + static_cast<std::ptrdiff_t>(n_out) * n_in;
  int i = 0;
  for (; i + lanes * Blocks <= n_out; i += lanes * Blocks) {
    affine_rows<V, Blocks>(w + i, b + i, x, y + i, n_out, n_in);
  }
  for (; i + lanes <= n_out; i += lanes) affine_rows<V, 1>(w + i, b + i, x, y + i, n_out, n_in);
  if constexpr (narrow_lanes < lanes) {
    for (; i + narrow_lanes <= n_out; i += narrow_lanes) {
      affine_rows<Narrow, 1>(w + i, b + i, x, y + i, n_out, n_in);
    }
  }
  for (; i < n_out; ++i) {  // the same operation order as a vector lane
    double acc = b[i];
    for (int k = 0; k < n_in; ++k) acc += w[static_cast<std::ptrdiff_t>(k) * n_out + i] * x[k];
    y[i] = acc;
  }
}

/// tanh of one vector of lanes in place, within 5 ulp, NaN-propagating. With a = min(|x|, 20)
/// (tanh(20) rounds to 1) and the Cody-Waite reduction -2a = k ln2 + r, |r| <= ln2/2 (ln2 split
/// in two as in fdlibm, k in [-58, 0]), e^r = (Q + rP) / (Q - rP) by the [6/6] Pade approximant
/// (Q, P even polynomials in r; relative error < 2e-19 for |r| <= ln2/2). Then
///   tanh a = (1 - 2^k e^r) / (1 + 2^k e^r)
///          = (Q (1 - 2^k) - rP (1 + 2^k)) / (Q (1 + 2^k) - rP (1 - 2^k)),
/// which for k = 0 is -rP / Q, free of cancellation. 2^k is assembled in the exponent bits.
template <typename V, typename I>
[[gnu::always_inline]] inline void tanh_lanes(double* lanes) {
  constexpr double shift = 0x1.8p52;  // adding it rounds |v| < 2^51 to an integer
  constexpr double inv_ln2 = 1.4426950408889634;
  constexpr double ln2_hi = 6.93147180369123816490e-01;  // 0x3fe62e42fee00000
  constexpr double ln2_lo = 1.90821492927058770002e-10;
  // Pade [6/6] of exp: numerator coefficients (12 - j)! 6! / (12! j! (6 - j)!).
  constexpr double c2 = 5.0 / 44.0, c3 = 1.0 / 66.0, c4 = 1.0 / 792.0, c5 = 1.0 / 15840.0,
                   c6 = 1.0 / 665280.0;
  const V one = V{} + 1.0;
  const V twenty = V{} + 20.0;
  const V shifter = V{} + shift;
  const I sign_bit = I{} + std::numeric_limits<std::int64_t>::min();

  V x;
  std::memcpy(&x, lanes, sizeof x);
  const I x_bits = __builtin_bit_cast(I, x);
  V a = __builtin_bit_cast(V, x_bits & ~sign_bit);
  const I large = a > twenty;  // false for NaN, which therefore propagates
  a = __builtin_bit_cast(
      V, (__builtin_bit_cast(I, a) & ~large) | (__builtin_bit_cast(I, twenty) & large));
  const V z = -2.0 * a;
  const V kd = z * inv_ln2 + shifter;
  const V k = kd - shifter;
  const V r = (z - k * ln2_hi) - k * ln2_lo;
  const V s = r * r;
  const V q = ((c6 * s + c4) * s + c2) * s + one;
  const V rp = r * ((c5 * s + c3) * s + 0.5);
  const I k_int = __builtin_bit_cast(I, kd) - __builtin_bit_cast(I, shifter);
  const V two_k = __builtin_bit_cast(V, (k_int + 1023) << 52);
  const V minus = one - two_k;  // exact
  const V plus = one + two_k;   // exact
  const V t = (q * minus - rp * plus) / (q * plus - rp * minus);
  const V result =
      __builtin_bit_cast(V, (__builtin_bit_cast(I, t) & ~sign_bit) | (x_bits & sign_bit));
  std::memcpy(lanes, &result, sizeof result);
}

template <typename V, typename I>
[[gnu::always_inline]] inline void tanh_impl(double* y, int n) {
  constexpr int width = sizeof(V) / sizeof(double);
  int i = 0;
  for (; i + width <= n; i += width) tanh_lanes<V, I>(y + i);
  if (i < n) {  // the tail through a zero-padded lane group
    double lanes[width] = {};
    for (int j = i; j < n; ++j) lanes[j - i] = y[j];
    tanh_lanes<V, I>(lanes);
    for (int j = i; j < n; ++j) y[j] = lanes[j - i];
  }
}

void affine_baseline(const double* w, int n_out, int n_in, const double* x, double* y) {
  affine_impl<Vec2, 6>(w, n_out, n_in, x, y);  // 12 of the 16 SSE registers accumulate
}
void tanh_baseline(double* y, int n) {
  tanh_impl<Vec2, Int2>(y, n);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CORVUS_MLP_AVX2 1
[[gnu::target("avx2")]] void affine_avx2(const double* w, int n_out, int n_in, const double* x,
                                         double* y) {
  affine_impl<Vec4, 8>(w, n_out, n_in, x, y);  // 8 of the 16 AVX registers accumulate
}
[[gnu::target("avx2")]] void tanh_avx2(double* y, int n) {
  tanh_impl<Vec4, Int4>(y, n);
}
// AVX-512F: 32 registers, so a 96-wide layer accumulates in one pass of 12 vectors.
[[gnu::target("avx512f")]] void affine_avx512(const double* w, int n_out, int n_in, const double* x,
                                              double* y) {
  affine_impl<Vec8, 12, Vec4>(w, n_out, n_in, x, y);
}
[[gnu::target("avx512f")]] void tanh_avx512(double* y, int n) {
  tanh_impl<Vec8, Int8>(y, n);
}
#endif

}  // namespace

namespace mlp_kernels {

namespace {

struct SupportedSets {
  std::array<KernelSet, 3> sets{};
  std::size_t count = 0;
};

const SupportedSets& supported_sets() {
  static const SupportedSets found = [] {
    SupportedSets s;
    s.sets[s.count++] = KernelSet{"baseline", affine_baseline, tanh_baseline};
#ifdef CORVUS_MLP_AVX2
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2")) {
      s.sets[s.count++] = KernelSet{"avx2", affine_avx2, tanh_avx2};
    }
    if (__builtin_cpu_supports("avx512f")) {
      s.sets[s.count++] = KernelSet{"avx512f", affine_avx512, tanh_avx512};
    }
#endif
    return s;
  }();
  return found;
}

}  // namespace

std::span<const KernelSet> supported() {
  const SupportedSets& s = supported_sets();
  return std::span<const KernelSet>(s.sets).first(s.count);
}

const KernelSet& chosen() {
  const SupportedSets& s = supported_sets();
  return s.sets[s.count - 1];
}

}  // namespace mlp_kernels

namespace {

/// y = W x + b for one sample.
void affine(const double* w, int n_out, int n_in, const double* x, double* y) {
  mlp_kernels::chosen().affine(w, n_out, n_in, x, y);
}

/// The hidden activation applied in place.
void activate(Activation activation, double* y, int n) {
  if (activation == Activation::tanh) {
    mlp_kernels::chosen().tanh(y, n);
  } else {
    for (int i = 0; i < n; ++i) y[i] = y[i] < 0.0 ? 0.0 : y[i];  // NaN propagates
  }
}

/// dL/dz from dL/da and the post-activation output a: tanh' = 1 - a^2; ReLU' = [a > 0] (0 at the
/// kink, where a == 0).
void activation_backward(Activation activation, const Eigen::MatrixXd& a, MatrixMap& delta) {
  if (activation == Activation::tanh) {
    delta.array() *= 1.0 - a.array().square();
  } else {
    delta = (a.array() > 0.0).select(delta, 0.0);
  }
}

[[noreturn]] void size_error(const char* what, std::size_t got, int expected) {
  throw std::invalid_argument(std::string("Mlp: ") + what + " has size " + std::to_string(got) +
                              ", expected " + std::to_string(expected));
}

/// A random n_out x n_in matrix with orthonormal columns (n_out >= n_in) or rows (n_out < n_in):
/// the Q factor of the QR decomposition of a standard Gaussian matrix, with each column multiplied
/// by the sign of the matching diagonal entry of R so that Q is Haar-distributed (Mezzadri 2007,
/// "How to generate random matrices from the classical compact groups"). The Gaussian entries are
/// drawn in column-major order of the tall orientation.
Eigen::MatrixXd random_orthogonal(int n_out, int n_in, sim::Random& rng) {
  const bool wide = n_out < n_in;
  const int rows = wide ? n_in : n_out;
  const int cols = wide ? n_out : n_in;
  Eigen::MatrixXd a(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) a(i, j) = rng.normal();
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
  for (int j = 0; j < cols; ++j) {
    if (qr.matrixQR()(j, j) < 0.0) q.col(j) = -q.col(j);
  }
  if (wide) return q.transpose();
  return q;
}

}  // namespace

Mlp::Mlp(int inputs, std::vector<int> hidden, int outputs, Activation activation)
    : inputs_(inputs), outputs_(outputs), hidden_(std::move(hidden)), activation_(activation) {
  if (inputs_ <= 0 || outputs_ <= 0) {
    throw std::invalid_argument("Mlp: inputs and outputs must be positive");
  }
  if (activation_ != Activation::tanh && activation_ != Activation::relu) {
    throw std::invalid_argument("Mlp: unknown activation");
  }
  int widest = 0;
  for (const int h : hidden_) {
    if (h <= 0) throw std::invalid_argument("Mlp: hidden widths must be positive");
    widest = std::max(widest, h);
  }
  parameter_count_ = mlp_parameter_count(inputs_, hidden_, outputs_);
  // Two ping-pong buffers of the widest hidden layer (one suffices for a single hidden layer).
  scratch_size_ = hidden_.size() > 1 ? 2 * widest : widest;
}

void Mlp::forward(std::span<const double> params, std::span<const double> input,
                  std::span<double> output, std::span<double> scratch) const {
  if (params.size() != static_cast<std::size_t>(parameter_count_)) {
    size_error("params", params.size(), parameter_count_);
  }
  if (input.size() != static_cast<std::size_t>(inputs_)) size_error("input", input.size(), inputs_);
  if (output.size() != static_cast<std::size_t>(outputs_)) {
    size_error("output", output.size(), outputs_);
  }
  if (scratch.size() < static_cast<std::size_t>(scratch_size_)) {
    size_error("scratch", scratch.size(), scratch_size_);
  }
  const double* w = params.data();
  const double* x = input.data();
  int n_in = inputs_;
  const int half = scratch_size_ / 2;
  for (std::size_t l = 0; l < hidden_.size(); ++l) {
    const int n_out = hidden_[l];
    double* y = scratch.data() + (l % 2 == 0 ? 0 : half);
    affine(w, n_out, n_in, x, y);
    activate(activation_, y, n_out);
    w += static_cast<std::ptrdiff_t>(n_out) * n_in + n_out;
    x = y;
    n_in = n_out;
  }
  affine(w, outputs_, n_in, x, output.data());
}

void Mlp::forward_batch(std::span<const double> params, const Eigen::MatrixXd& x,
                        Eigen::MatrixXd& y, BatchCache& cache) const {
  if (params.size() != static_cast<std::size_t>(parameter_count_)) {
    size_error("params", params.size(), parameter_count_);
  }
  if (x.rows() != inputs_)
    size_error("batch input rows", static_cast<std::size_t>(x.rows()), inputs_);
  const Eigen::Index batch = x.cols();
  cache.input = x;
  cache.layer_outputs.resize(hidden_.size());
  const double* w = params.data();
  const Eigen::MatrixXd* in = &cache.input;
  int n_in = inputs_;
  // Layer by layer (W stays in cache), each column through the single-sample kernel.
  for (std::size_t l = 0; l < hidden_.size(); ++l) {
    const int n_out = hidden_[l];
    Eigen::MatrixXd& out = cache.layer_outputs[l];
    out.resize(n_out, batch);
    for (Eigen::Index j = 0; j < batch; ++j) {
      affine(w, n_out, n_in, in->col(j).data(), out.col(j).data());
      activate(activation_, out.col(j).data(), n_out);
    }
    w += static_cast<std::ptrdiff_t>(n_out) * n_in + n_out;
    in = &out;
    n_in = n_out;
  }
  y.resize(outputs_, batch);
  for (Eigen::Index j = 0; j < batch; ++j) {
    affine(w, outputs_, n_in, in->col(j).data(), y.col(j).data());
  }
}

void Mlp::backward_batch(std::span<const double> params, const BatchCache& cache,
                         const Eigen::MatrixXd& dy, std::span<double> grad) const {
  if (params.size() != static_cast<std::size_t>(parameter_count_)) {
    size_error("params", params.size(), parameter_count_);
  }
  if (grad.size() != static_cast<std::size_t>(parameter_count_)) {
    size_error("grad", grad.size(), parameter_count_);
  }
  const Eigen::Index batch = cache.input.cols();
  if (dy.rows() != outputs_ || dy.cols() != batch) {
    throw std::invalid_argument("Mlp: dy must be outputs x batch of the cached forward pass");
  }
  if (cache.input.rows() != inputs_ || cache.layer_outputs.size() != hidden_.size()) {
    throw std::invalid_argument("Mlp: the cache was not filled by this network's forward_batch");
  }
  // delta = dL/dz of the current layer (pre-activation), n_out x B, in two ping-pong buffers
  // kept per thread: the update calls this every minibatch, and fresh buffers would make the
  // allocator return and re-fault the same pages each time.
  int widest = outputs_;
  for (const int h : hidden_) widest = std::max(widest, h);
  const auto slot = static_cast<std::size_t>(widest) * static_cast<std::size_t>(batch);
  thread_local std::vector<double> workspace;
  if (workspace.size() < 2 * slot) workspace.resize(2 * slot);
  double* buffers[2] = {workspace.data(), workspace.data() + slot};
  int current = 0;
  MatrixMap(buffers[0], outputs_, batch) = dy;
  std::ptrdiff_t end = parameter_count_;  // one past the current layer's parameters
  for (std::size_t l = hidden_.size() + 1; l-- > 0;) {
    const int n_out = l < hidden_.size() ? hidden_[l] : outputs_;
    const int n_in = l == 0 ? inputs_ : hidden_[l - 1];
    const std::ptrdiff_t w_offset = end - static_cast<std::ptrdiff_t>(n_out) * n_in - n_out;
    const ConstMatrixMap delta(buffers[current], n_out, batch);
    const Eigen::MatrixXd& a_in = l == 0 ? cache.input : cache.layer_outputs[l - 1];
    MatrixMap grad_w(grad.data() + w_offset, n_out, n_in);
    VectorMap grad_b(grad.data() + w_offset + static_cast<std::ptrdiff_t>(n_out) * n_in, n_out);
    grad_w.noalias() += delta * a_in.transpose();
    grad_b += delta.rowwise().sum();
    if (l == 0) break;
    const ConstMatrixMap w(params.data() + w_offset, n_out, n_in);
    MatrixMap delta_in(buffers[1 - current], n_in, batch);
    delta_in.noalias() = w.transpose() * delta;
    activation_backward(activation_, a_in, delta_in);
    current = 1 - current;
    end = w_offset;
  }
}

void Mlp::orthogonal_init(std::span<double> params, sim::Random& rng, double hidden_gain,
                          double output_gain) const {
  if (params.size() != static_cast<std::size_t>(parameter_count_)) {
    size_error("params", params.size(), parameter_count_);
  }
  double* w = params.data();
  int n_in = inputs_;
  for (std::size_t l = 0; l <= hidden_.size(); ++l) {
    const bool output_layer = l == hidden_.size();
    const int n_out = output_layer ? outputs_ : hidden_[l];
    const double gain = output_layer ? output_gain : hidden_gain;
    MatrixMap(w, n_out, n_in) = gain * random_orthogonal(n_out, n_in, rng);
    VectorMap(w + static_cast<std::ptrdiff_t>(n_out) * n_in, n_out).setZero();
    w += static_cast<std::ptrdiff_t>(n_out) * n_in + n_out;
    n_in = n_out;
  }
}

}  // namespace corvus::policy
