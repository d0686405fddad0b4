// ExactSum (kernels/core/exact_sum.h), the exact accumulator of Kulisch's long accumulator in the
// form of Neal's small superaccumulator (R. M. Neal, "Fast exact summation using small and large
// superaccumulators", arXiv:1505.05571, 2015): exact where naive summation is not, correctly
// rounded, independent of the order of the terms and of their split into partial accumulators
// (added as objects or word by word, as an MPI_Allreduce with MPI_SUM will), NaN after a
// non-finite term.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "kernels/core/exact_sum.h"

namespace odem {
namespace {

uint64_t bits_of(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

double exact_sum(const std::vector<double>& terms) {
  ExactSum s;
  for (double x : terms) s.add(x);
  return s.to_double();
}

#if defined(__SIZEOF_FLOAT128__)
using Wide = __float128;  // 113-bit significand: the reference of the random sums
#else
using Wide = long double;
#endif

// |a - b| in units in the last place of b.
double ulps(double a, double b) {
  return std::fabs(a - b) / (std::nextafter(std::fabs(b), INFINITY) - std::fabs(b));
}

// Reference: the exact sum is 1 (naive: 0).
TEST(ExactSum, CancellationOfLargeTermsKeepsTheSmallOne) {
  EXPECT_EQ(exact_sum({1e16, 1.0, -1e16}), 1.0);
  EXPECT_EQ((1e16 + 1.0) - 1e16, 0.0);  // what naive summation gives
  EXPECT_EQ(exact_sum({1.0, 1e100, 1.0, -1e100}), 2.0);
  EXPECT_EQ(exact_sum({DBL_MAX, DBL_MAX, -DBL_MAX}), DBL_MAX);  // naive: inf
  EXPECT_EQ(exact_sum({1e300, -1e300, 1e-300, 1e-300}), 2e-300);
}

// Reference: 2^60 + 1000 * 2^-20 - 2^60 = 1000 * 2^-20 exactly; 1e300 + 1024 * 1e-300 - 1e300 =
// 1024 * 1e-300 (a power of two times a double: exact).
TEST(ExactSum, ManyTinyTermsBetweenHugeOnesSumExactly) {
  std::vector<double> t = {std::ldexp(1.0, 60)};
  for (int k = 0; k < 1000; ++k) t.push_back(std::ldexp(1.0, -20));
  t.push_back(-std::ldexp(1.0, 60));
  EXPECT_EQ(exact_sum(t), 1000 * std::ldexp(1.0, -20));
  std::vector<double> u = {1e300};
  for (int k = 0; k < 1024; ++k) u.push_back(1e-300);
  u.push_back(-1e300);
  EXPECT_EQ(exact_sum(u), 1024 * 1e-300);
}

// Reference: integer terms m 2^e (|m| < 2^53, -30 <= e <= 30) summed exactly in a 128-bit
// integer scaled by 2^30, converted with one correct rounding (the conversion of __int128 to
// double rounds to nearest, ties to even).
TEST(ExactSum, RandomIntegerTermsGiveTheCorrectlyRoundedIntegerSum) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int64_t> mantissa(-(int64_t(1) << 53) + 1, (int64_t(1) << 53) - 1);
  std::uniform_int_distribution<int> exponent(-30, 30);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> t;
    __int128 exact = 0;
    for (int k = 0; k < 2000; ++k) {
      const int64_t m = mantissa(rng);
      const int e = exponent(rng);
      t.push_back(std::ldexp(static_cast<double>(m), e));
      exact += static_cast<__int128>(m) * (static_cast<__int128>(1) << (e + 30));
    }
    const double expected = std::ldexp(static_cast<double>(exact), -30);
    EXPECT_EQ(bits_of(exact_sum(t)), bits_of(expected)) << "trial " << trial;
  }
}

// Reference: IEEE 754 round to nearest, ties to even, of exact values built from the terms.
TEST(ExactSum, RoundsToNearestWithTiesToEvenAndFarStickyBits) {
  const double u = std::ldexp(1.0, -53);  // half an ulp of 1
  EXPECT_EQ(exact_sum({1.0, u}), 1.0);                             // tie: to even
  EXPECT_EQ(exact_sum({1.0 + 2 * u, u}), 1.0 + 4 * u);             // tie: odd rounds up
  EXPECT_EQ(exact_sum({1.0, u, std::ldexp(1.0, -1074)}), 1.0 + 2 * u);  // just above the tie
  EXPECT_EQ(exact_sum({1.0, u, -std::ldexp(1.0, -1074)}), 1.0);         // just below
  EXPECT_EQ(exact_sum({-1.0, -u, -std::ldexp(1.0, -1074)}), -1.0 - 2 * u);
  EXPECT_EQ(exact_sum({DBL_MAX, DBL_MAX}), INFINITY);
  EXPECT_EQ(exact_sum({-DBL_MAX, -DBL_MAX}), -INFINITY);
  EXPECT_EQ(exact_sum({DBL_MAX, std::ldexp(1.0, 970)}), INFINITY);  // tie at DBL_MAX: up
  EXPECT_EQ(exact_sum({DBL_MAX, std::ldexp(1.0, 969)}), DBL_MAX);
}

// Reference: subnormal arithmetic is exact (multiples of 2^-1074).
TEST(ExactSum, SubnormalsSumExactly) {
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(exact_sum({tiny, tiny, tiny}), 3 * tiny);
  EXPECT_EQ(exact_sum({tiny, -tiny}), 0.0);
  EXPECT_EQ(exact_sum({DBL_MIN, -tiny}), std::nextafter(DBL_MIN, 0.0));
  EXPECT_EQ(exact_sum({1.0, tiny, -1.0}), tiny);  // naive: 0
  std::vector<double> t(4096, std::nextafter(DBL_MIN, 0.0));  // into the normal range
  EXPECT_EQ(exact_sum(t), 4096 * std::nextafter(DBL_MIN, 0.0));
  EXPECT_EQ(exact_sum({-tiny, -tiny}), -2 * tiny);
}

// Reference: the negated terms sum to the negated sum; an exact zero is +0.
TEST(ExactSum, NegativeTermsSubtract) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> t, minus;
  for (int k = 0; k < 10000; ++k) {
    t.push_back(std::ldexp(u(rng), static_cast<int>(rng() % 200) - 100));
    minus.push_back(-t.back());
  }
  EXPECT_EQ(bits_of(exact_sum(minus)), bits_of(-exact_sum(t)));
  std::vector<double> both = t;
  both.insert(both.end(), minus.begin(), minus.end());
  EXPECT_EQ(bits_of(exact_sum(both)), bits_of(0.0));
  EXPECT_EQ(exact_sum({-3.5, -0.25, 1.0}), -2.75);
  EXPECT_EQ(bits_of(exact_sum({-0.0, -0.0})), bits_of(0.0));
}

// Terms spread over the exponents of `lo` .. `hi`, random signs and significands.
std::vector<double> spread_terms(std::mt19937_64& rng, int n, int lo, int hi) {
  std::uniform_real_distribution<double> significand(0.5, 1.0);
  std::uniform_int_distribution<int> exponent(lo, hi);
  std::vector<double> t(n);
  for (double& x : t) x = std::ldexp(rng() & 1 ? significand(rng) : -significand(rng), exponent(rng));
  return t;
}

// A split of `terms` into 1..64 partial accumulators at random cuts, added together in random
// order, and the word-by-word integer sum of the same partials once normalised (MPI_SUM).
struct SplitSums {
  double objects, words;
};
SplitSums split_sum(const std::vector<double>& terms, std::mt19937_64& rng) {
  std::vector<std::size_t> cuts = {0, terms.size()};
  for (std::size_t k = rng() % 64; k > 0; --k) cuts.push_back(rng() % terms.size());
  std::sort(cuts.begin(), cuts.end());
  std::vector<ExactSum> parts(cuts.size() - 1);
  for (std::size_t p = 0; p + 1 < cuts.size(); ++p)
    for (std::size_t k = cuts[p]; k < cuts[p + 1]; ++k) parts[p].add(terms[k]);
  std::shuffle(parts.begin(), parts.end(), rng);
  ExactSum all;
  std::array<int64_t, ExactSum::kWords> words{};
  for (ExactSum& p : parts) {
    all.add(p);
    p.normalize();
    for (int w = 0; w < ExactSum::kWords; ++w) words[w] += p.words()[w];
  }
  return {all.to_double(),
          ExactSum::from_words(words, static_cast<int64_t>(parts.size())).to_double()};
}

// Reference: 10^5 random doubles, summed in 20 random orders and split into random partial
// accumulators, give one result, bit for bit, within 1 ulp of a 113-bit (__float128) sum in order
// of increasing magnitude; naive double summation gives several results.
TEST(ExactSum, OrderAndSplitDoNotChangeTheBits) {
  std::mt19937_64 rng(2024);
  const struct { int lo, hi; } ranges[] = {{-60, 60}, {-300, 300}, {-1074, 1000}};
  for (const auto& range : ranges) {
    std::vector<double> t = spread_terms(rng, 100000, range.lo, range.hi);
    const double first = exact_sum(t);
    std::set<uint64_t> naive;
    for (int order = 0; order < 20; ++order) {
      std::shuffle(t.begin(), t.end(), rng);
      double plain = 0.0;
      for (double x : t) plain += x;
      naive.insert(bits_of(plain));
      EXPECT_EQ(bits_of(exact_sum(t)), bits_of(first));
      const SplitSums s = split_sum(t, rng);
      EXPECT_EQ(bits_of(s.objects), bits_of(first));
      EXPECT_EQ(bits_of(s.words), bits_of(first));
    }
    std::sort(t.begin(), t.end(), [](double a, double b) { return std::fabs(a) < std::fabs(b); });
    Wide wide = 0;
    for (double x : t) wide += x;
    EXPECT_LE(ulps(first, static_cast<double>(wide)), 1.0) << "exponents " << range.lo;
    if (range.lo == -60) {
      EXPECT_GT(naive.size(), 1u);  // the test would see an order-dependent sum
    }
  }
}

// Reference: x 2^45 from doubling an accumulator 45 times (the units pass kMaxUnits = 2^30, so
// add() normalises on the way), for terms whose chunks fill their limbs, of both signs.
TEST(ExactSum, DeferredCarriesSurviveManyAdditions) {
  for (double x : {-(1.0 - std::ldexp(1.0, -53)) * std::ldexp(1.0, 900), std::ldexp(1.0, -1000) * 3,
                   -std::nextafter(1.0, 0.0)}) {
    ExactSum s;
    s.add(x);
    s.add(-std::ldexp(x, -1));
    for (int k = 0; k < 45; ++k) {
      const ExactSum copy = s;
      s.add(copy);
    }
    EXPECT_EQ(s.to_double(), std::ldexp(x, 44)) << x;
  }
  ExactSum big;  // 2^20 DBL_MAX: beyond the double range, into the top limb; then back
  big.add(DBL_MAX);
  for (int k = 0; k < 20; ++k) big.add(ExactSum(big));
  EXPECT_EQ(big.to_double(), INFINITY);
  ExactSum back = big;
  for (int k = 0; k < (1 << 20) - 1; ++k) back.add(-DBL_MAX);
  EXPECT_EQ(back.to_double(), DBL_MAX);
}

// Reference: a NaN or infinite term makes the sum NaN, through partial sums and words alike.
TEST(ExactSum, NonFiniteTermsMakeTheSumNaN) {
  EXPECT_TRUE(std::isnan(exact_sum({1.0, NAN, 2.0})));
  EXPECT_TRUE(std::isnan(exact_sum({INFINITY})));
  EXPECT_TRUE(std::isnan(exact_sum({INFINITY, -INFINITY})));
  ExactSum a, b;
  a.add(1.0);
  b.add(-INFINITY);
  EXPECT_TRUE(b.non_finite());
  a.add(b);
  EXPECT_TRUE(std::isnan(a.to_double()));
  b.normalize();
  std::array<int64_t, ExactSum::kWords> w = ExactSum().words();
  for (int k = 0; k < ExactSum::kWords; ++k) w[k] += b.words()[k];
  EXPECT_TRUE(std::isnan(ExactSum::from_words(w, 2).to_double()));
  EXPECT_EQ(ExactSum().to_double(), 0.0);
}

}  // namespace
}  // namespace odem
