// The single-sample vector kernels behind Mlp::forward (mlp.cpp), one set per instruction set:
// baseline x86-64 (SSE2), AVX2 and AVX-512F. Every set computes each output element by the same
// sequence of IEEE operations, so all give the same bits; forward() runs the widest this CPU has.
// Exposed so that a test can hold every supported set to that.
#pragma once

#include <span>
#include <string_view>

namespace corvus::policy::mlp_kernels {

struct KernelSet {
  std::string_view name;
  /// y = W x + b; W is n_out x n_in column-major at `w`, b (n_out) follows it.
  void (*affine)(const double* w, int n_out, int n_in, const double* x, double* y);
  /// tanh of y[0, n) in place.
  void (*tanh)(double* y, int n);
};

/// Every set this CPU can run, the baseline first.
std::span<const KernelSet> supported();
/// The set Mlp::forward and forward_batch use: the last of supported().
const KernelSet& chosen();

}  // namespace corvus::policy::mlp_kernels
