// The MLP's single-sample kernels (policy/network/mlp_kernels.hpp): every instruction-set variant
// this CPU runs gives the bits of the defined operation order, so a policy flies, trains and
// hashes the same on a machine with or without AVX2 or AVX-512F.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "policy/network/mlp_kernels.hpp"
#include "sim/random.hpp"

namespace {

using corvus::policy::mlp_kernels::KernelSet;
namespace kernels = corvus::policy::mlp_kernels;

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// The operation order every kernel promises: y_i = ((b_i + w_i0 x_0) + w_i1 x_1) + ..., one
// rounding per product and per sum (the build passes -ffp-contract=off).
std::vector<double> affine_in_order(const std::vector<double>& w, int n_out, int n_in,
                                    const std::vector<double>& x) {
  std::vector<double> y(static_cast<std::size_t>(n_out));
  const std::size_t bias = static_cast<std::size_t>(n_out) * static_cast<std::size_t>(n_in);
  for (int i = 0; i < n_out; ++i) {
    double acc = w[bias + static_cast<std::size_t>(i)];
    for (int k = 0; k < n_in; ++k) {
      acc += w[static_cast<std::size_t>(k) * static_cast<std::size_t>(n_out) +
               static_cast<std::size_t>(i)] *
             x[static_cast<std::size_t>(k)];
    }
    y[static_cast<std::size_t>(i)] = acc;
  }
  return y;
}

TEST(MlpKernels, TheBaselineComesFirstAndTheWidestSupportedIsChosen) {
  const auto sets = kernels::supported();
  ASSERT_FALSE(sets.empty());
  EXPECT_EQ(sets.front().name, "baseline");
  EXPECT_EQ(&kernels::chosen(), &sets.back());
  // x86-64 CPUs with AVX-512F all have AVX2, so the list is a prefix of baseline, avx2, avx512f.
  const char* order[] = {"baseline", "avx2", "avx512f"};
  ASSERT_LE(sets.size(), 3U);
  for (std::size_t i = 0; i < sets.size(); ++i) EXPECT_EQ(sets[i].name, order[i]);
}

// Affine layers of every row count around the block sizes (2, 4, 8 lanes; 6, 8, 12 vector blocks:
// 12, 32, 96 rows) and of the shipped policies' shapes, with weights spanning 2^-20 .. 2^20.
TEST(MlpKernels, EverySupportedAffineGivesTheBitsOfTheDefinedOrder) {
  corvus::sim::Random rng(41);
  const int row_counts[] = {1, 2, 3, 4, 5, 7, 8, 9, 12, 13, 31, 32, 33, 64, 95, 96, 97, 100, 193};
  const int input_counts[] = {1, 3, 12, 96};
  int compared = 0;
  for (const int n_out : row_counts) {
    for (const int n_in : input_counts) {
      std::vector<double> w(static_cast<std::size_t>(n_out) * static_cast<std::size_t>(n_in + 1));
      for (double& v : w) v = std::ldexp(rng.normal(), static_cast<int>(rng.uniform(-20.0, 20.0)));
      std::vector<double> x(static_cast<std::size_t>(n_in));
      for (double& v : x) v = rng.normal();
      const std::vector<double> expected = affine_in_order(w, n_out, n_in, x);
      for (const KernelSet& set : kernels::supported()) {
        SCOPED_TRACE(std::string(set.name) + " " + std::to_string(n_out) + "x" +
                     std::to_string(n_in));
        std::vector<double> y(static_cast<std::size_t>(n_out), std::nan(""));
        set.affine(w.data(), n_out, n_in, x.data(), y.data());
        for (int i = 0; i < n_out; ++i) {
          ASSERT_EQ(bits(y[static_cast<std::size_t>(i)]),
                    bits(expected[static_cast<std::size_t>(i)]))
              << "row " << i;
        }
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 19 * 4);
}

// tanh over random magnitudes 2^-40 .. 2^6, both signs, and the special values, in runs of every
// length 1 .. 17 (so each variant's zero-padded tail is used): the same bits as the baseline's.
TEST(MlpKernels, EverySupportedTanhGivesTheBaselineBits) {
  corvus::sim::Random rng(43);
  std::vector<double> values = {0.0,
                                -0.0,
                                20.0,
                                -20.0,
                                20.5,
                                1e300,
                                -1e300,
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::denorm_min(),
                                -std::numeric_limits<double>::min(),
                                0.34657359027997264,  // ln2 / 2, the reduction's edge
                                std::numeric_limits<double>::quiet_NaN()};
  for (int k = 0; k < 20000; ++k) {
    values.push_back(std::ldexp(rng.uniform(-1.0, 1.0), static_cast<int>(rng.uniform(-40.0, 7.0))));
  }
  const KernelSet& baseline = kernels::supported().front();
  for (const KernelSet& set : kernels::supported()) {
    SCOPED_TRACE(std::string(set.name));
    for (int length = 1; length <= 17; ++length) {
      for (std::size_t start = 0; start + static_cast<std::size_t>(length) <= values.size();
           start += static_cast<std::size_t>(length) * 37) {
        std::vector<double> expected(values.begin() + static_cast<std::ptrdiff_t>(start),
                                     values.begin() + static_cast<std::ptrdiff_t>(start) + length);
        std::vector<double> got = expected;
        baseline.tanh(expected.data(), length);
        set.tanh(got.data(), length);
        for (int i = 0; i < length; ++i) {
          ASSERT_EQ(bits(got[static_cast<std::size_t>(i)]),
                    bits(expected[static_cast<std::size_t>(i)]))
              << "tanh(" << values[start + static_cast<std::size_t>(i)] << ")";
        }
      }
    }
  }
  // The baseline itself: odd, saturating, NaN-propagating (accuracy: Mlp.TanhIsAccurateToAFewUlp).
  double special[] = {-0.0, 1e300, -std::numeric_limits<double>::infinity(),
                      std::numeric_limits<double>::quiet_NaN()};
  baseline.tanh(special, 4);
  EXPECT_EQ(bits(special[0]), bits(-0.0));
  EXPECT_EQ(special[1], 1.0);
  EXPECT_EQ(special[2], -1.0);
  EXPECT_TRUE(std::isnan(special[3]));
}

}  // namespace
