// The circle fitted to the rim crest points (crater analysis, host/analysis/crater_rim.cpp):
// the algebraic Kasa fit (x^2 + y^2 + D x + E y + F = 0 in the least-squares sense; I. Kasa,
// IEEE Trans. Instrum. Meas. 25, 8 (1976)), optionally refined by Gauss-Newton on the geometric
// distances sum (|p_i - c| - R)^2.
#pragma once
#include <vector>

#include "host/analysis/crater_steps.h"

namespace odem::crater {

struct CircleFit {
  double a = kNaN, b = kNaN, R = kNaN;  // centre (a, b), radius R
  bool ok = false;
};

// Algebraic (Kasa) fit; not ok for fewer than 3 points or a degenerate system.
CircleFit kasa_fit(const std::vector<double>& x, const std::vector<double>& y);

// Geometric refinement of c (returns c unchanged where it does not converge to a circle).
CircleFit geometric_fit(const std::vector<double>& x, const std::vector<double>& y, CircleFit c);

// RMS distance of the points from the circle (NaN without points).
double fit_rms(const std::vector<double>& x, const std::vector<double>& y, const CircleFit& c);

}  // namespace odem::crater
