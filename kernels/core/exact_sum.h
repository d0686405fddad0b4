// ExactSum: the exact sum of any number of doubles, rounded once at the end (a
// "superaccumulator"). Host code: the engine sums the terms the kernels write (one per particle,
// contact, wall entry or bond: kernels/loops/reductions.h, host/engine/term_sums.h), so that
// energies do not depend on the thread count, the storage order, or how the particles are split
// into partial sums (ranks of a domain decomposition).
//
// Method: Kulisch's long accumulator (U. Kulisch, "Computer Arithmetic and Validity", 2nd ed.,
// de Gruyter 2013) in the deferred-carry form of Neal's small superaccumulator (R. M. Neal, "Fast
// exact summation using small and large superaccumulators", arXiv:1505.05571, 2015). Every finite
// double is m * 2^e with integer 0 <= m < 2^53 and -1074 <= e <= 971, so every sum of doubles is an
// integer multiple of 2^-1074: a fixed-point number with bits from 2^-1074 to 2^1024, and above
// for the carries of many terms. It is held in kLimbs int64 limbs, limb k worth 2^(32 k - 1074)
// (limbs 0..64 hold any double; 65 and 66, the top, take carries and the sign). A term's m, shifted
// by its exponent's place s within its limb k, is added (for a negative term, subtracted) in two
// parts, with no carry: its low 32 bits to limb k, the rest (below 2^52) to limb k + 1, as in
// Neal's 64-bit chunks 32 bits apart. Integer addition is exact and
// associative, so the sum depends on the multiset of terms only, never on their order or on how
// they were split into partial accumulators.
//
// Carry bounds. normalize() propagates the carries (limbs 0..kLimbs-2 into [0, 2^32), the sign in
// the top limb); the normalised form of a value is unique. An accumulator counts its "units": every
// limb's magnitude stays below units * 2^32. Normalised it has 1; a term adds kTermUnits = 2^20
// (its parts are below 2^52); add(ExactSum) adds the other's. |limb| < 2^63 needs units < 2^31:
// add() normalises first when the units would pass kMaxUnits = 2^30, i.e. after 1023 terms (a
// carry pass of 66 limbs per 1023 terms).
//
// Sums of accumulators word by word (MPI). words() is kWords int64: the limbs, then the count of
// non-finite terms. Adding the words of R normalised accumulators as integers (MPI_Allreduce with
// MPI_SUM over MPI_INT64_T) gives limbs 0..kLimbs-2 in [0, R 2^32), below 2^52 for R <= 2^20 (and
// still below 2^63 for R < 2^31), and a top limb that is the sum of the accumulators' top limbs,
// each floor(value / 2^1038): 0 or -1 unless its magnitude passed 2^1038 (2^14 terms near
// DBL_MAX), far from overflowing (a top limb beyond 2^32 means beyond 2^1070). from_words(w, R)
// makes that an accumulator of R units (R <= kMaxUnits), whose normalize() and to_double() are
// exact: the same bits as one accumulator of all the terms.
//
// to_double() rounds the exact value to nearest, ties to even (correctly rounded: within half an ulp
// of the exact sum, so within 1 ulp), to +-inf beyond DBL_MAX; the same exact value always gives the
// same double, and an exact zero gives +0. A non-finite term (NaN, +-inf) makes the result NaN,
// whatever else was added, so that a guard sees a non-finite sum.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace odem {

class ExactSum {
 public:
  static constexpr int kLimbBits = 32;
  static constexpr int kLimbs = 67;          // 2^-1074 .. 2^1070 and the top limb's carries
  static constexpr int kWords = kLimbs + 1;  // the limbs, then the count of non-finite terms
  static constexpr int64_t kMaxUnits = int64_t(1) << 30;
  static constexpr int64_t kTermUnits = int64_t(1) << 20;

  void add(double x) { add(&x, 1); }

  // Adds x[0] .. x[n-1]: the loop of a sum of many terms.
  void add(const double* x, std::size_t n) {
    while (n > 0) {
      if (units_ > kMaxUnits - kTermUnits) normalize();
      const std::size_t run =
          std::min<std::size_t>(n, static_cast<std::size_t>((kMaxUnits - units_) / kTermUnits));
      int64_t* const w = words_.data();
      int64_t non_finite = 0;
      for (std::size_t t = 0; t < run; ++t) non_finite += deposit(w, x[t]);
      words_[kLimbs] += non_finite;
      units_ += static_cast<int64_t>(run) * kTermUnits;
      x += run;
      n -= run;
    }
  }

  // Adds another accumulator limb by limb (normalised or not).
  void add(const ExactSum& o) {
    if (units_ + o.units_ > kMaxUnits) {
      normalize();
      if (o.units_ >= kMaxUnits) {
        ExactSum n = o;
        n.normalize();
        add(n);
        return;
      }
    }
    for (int k = 0; k < kWords; ++k) words_[k] += o.words_[k];
    units_ += o.units_;
  }

  // Propagates the carries: limbs 0..kLimbs-2 in [0, 2^32), the sign and the rest in the top one.
  void normalize() {
    for (int k = 0; k + 1 < kLimbs; ++k) {
      const int64_t low = words_[k] & static_cast<int64_t>(kLow);
      words_[k + 1] += (words_[k] - low) / (int64_t(1) << kLimbBits);  // exact: a multiple of 2^32
      words_[k] = low;
    }
    units_ = 1;
  }

  // The exact sum, correctly rounded (header comment); NaN after a non-finite term.
  double to_double() const {
    if (words_[kLimbs] != 0) return std::numeric_limits<double>::quiet_NaN();
    ExactSum a = *this;
    a.normalize();
    const bool negative = a.words_[kLimbs - 1] < 0;
    if (negative) {
      for (int k = 0; k < kLimbs; ++k) a.words_[k] = -a.words_[k];
      a.normalize();
    }
    const double magnitude = a.round_positive();
    return negative ? -magnitude : magnitude;
  }

  bool non_finite() const { return words_[kLimbs] != 0; }

  // The words for a limb-wise sum of accumulators (header comment); normalize() first.
  const std::array<int64_t, kWords>& words() const { return words_; }
  // The word-wise sum of `accumulators` normalised accumulators' words, as an accumulator.
  static ExactSum from_words(const std::array<int64_t, kWords>& w, int64_t accumulators) {
    ExactSum s;
    s.words_ = w;
    s.units_ = accumulators;
    return s;
  }

 private:
  static constexpr uint64_t kLow = (uint64_t(1) << kLimbBits) - 1;

  // Adds x's chunks to the limbs w (without a branch on its sign or class: the signs of a sum's
  // terms are not predictable); returns 1 for a NaN or an infinity, which adds nothing.
  static int64_t deposit(int64_t* w, double x) {
    uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    const unsigned biased = static_cast<unsigned>(bits >> 52) & 0x7ffu;
    const uint64_t finite = biased != 0x7ffu;
    // |x| = m 2^(q - 1074): a subnormal (or zero, which adds nothing) has q = 0, a normal number
    // its hidden bit and q = biased - 1.
    const unsigned normal = biased != 0;
    const uint64_t m =
        ((bits & ((uint64_t(1) << 52) - 1)) | (uint64_t(normal) << 52)) & (0 - finite);
    const unsigned q = biased - normal, k = q / kLimbBits, s = q % kLimbBits;
    // m 2^s in two parts, bits 0..31 and 32..84 (m >> (32 - s), written so for s = 0), negated
    // for a negative x.
    const int64_t negative = -static_cast<int64_t>(bits >> 63);  // 0 or -1
    const int64_t low = static_cast<int64_t>((m << s) & kLow);
    const int64_t high = static_cast<int64_t>((m >> 1) >> (31 - s));
    w[k] += (low ^ negative) - negative;
    w[k + 1] += (high ^ negative) - negative;
    return static_cast<int64_t>(1 - finite);
  }

  // A normalised, non-negative value rounded to nearest, ties to even.
  double round_positive() const {
    int h = kLimbs - 1;
    while (h >= 0 && words_[h] == 0) --h;
    if (h < 0) return 0.0;
    const uint64_t hi = static_cast<uint64_t>(words_[h]);
    if (hi > kLow) return std::numeric_limits<double>::infinity();  // above 2^(32 kLimbs - 1074)
    // The top three limbs as X = hi 2^64 + mid 2^32 + lo (limbs below 0 count as zero), worth
    // X * 2^base; `sticky`: some limb below them is not zero.
    const uint64_t mid = h >= 1 ? static_cast<uint64_t>(words_[h - 1]) : 0;
    const uint64_t lo = h >= 2 ? static_cast<uint64_t>(words_[h - 2]) : 0;
    bool sticky = false;
    for (int k = 0; k < h - 2; ++k) sticky = sticky || words_[k] != 0;
    const unsigned __int128 one = 1;
    const unsigned __int128 x = (one * hi << 64) | (one * mid << 32) | lo;
    const int hi_bits = 64 - __builtin_clzll(hi);
    const int shift = 64 + hi_bits - 53;  // X has 64 + hi_bits bits: keep 53
    uint64_t mantissa = static_cast<uint64_t>(x >> shift);
    const unsigned __int128 rest = x & ((one << shift) - 1), half = one << (shift - 1);
    if (rest > half || (rest == half && (sticky || (mantissa & 1)))) ++mantissa;
    // mantissa <= 2^53 is exact as a double; ldexp is exact unless it overflows (then +inf, the
    // rounded value being >= 2^1024). A result below 2^-1021 has at most 53 bits from 2^-1074 up,
    // so nothing was rounded and the subnormal ldexp gives is exact.
    return std::ldexp(static_cast<double>(mantissa), kLimbBits * (h - 2) - 1074 + shift);
  }

  std::array<int64_t, kWords> words_{};
  int64_t units_ = 1;
};

}  // namespace odem
