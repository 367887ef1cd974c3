#include "core/predicates.h"

#include <gmpxx.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace sketchbone {

namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon() / 2;  // 2^-53
// Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
// Predicates" (1997): the first-stage error bounds of orient3d and orient2d.
constexpr double kOrient3dBound = (7 + 56 * kEpsilon) * kEpsilon;
constexpr double kOrient2dBound = (3 + 16 * kEpsilon) * kEpsilon;

thread_local long fallbacks = 0;

int sign(double x) { return (x > 0) - (x < 0); }

// The doubles as integers over one common power of two (every double is an integer
// times a power of two): the determinants' signs in integer arithmetic, which needs no
// fractions (GMP's rationals normalise after every operation, several times slower).
template <std::size_t N>
std::array<mpz_class, N> as_integers(const std::array<double, N>& x) {
  std::array<long, N> mantissa{};
  std::array<int, N> exponent{};
  int lowest = std::numeric_limits<int>::max();
  for (std::size_t i = 0; i < N; ++i) {
    int e = 0;
    const double f = std::frexp(x[i], &e);  // x = f 2^e, |f| in [0.5, 1)
    mantissa[i] = static_cast<long>(std::ldexp(f, 53));
    exponent[i] = e - 53;
    if (mantissa[i] != 0) lowest = std::min(lowest, exponent[i]);
  }
  std::array<mpz_class, N> out;
  for (std::size_t i = 0; i < N; ++i) {
    out[i] = mantissa[i];
    if (mantissa[i] != 0) mpz_mul_2exp(out[i].get_mpz_t(), out[i].get_mpz_t(), exponent[i] - lowest);
  }
  return out;
}

int exact_orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& d) {
  const auto v = as_integers<12>({a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(),
                                  c.z(), d.x(), d.y(), d.z()});
  const mpz_class adx = v[0] - v[9], ady = v[1] - v[10], adz = v[2] - v[11];
  const mpz_class bdx = v[3] - v[9], bdy = v[4] - v[10], bdz = v[5] - v[11];
  const mpz_class cdx = v[6] - v[9], cdy = v[7] - v[10], cdz = v[8] - v[11];
  const mpz_class det = adx * (bdy * cdz - bdz * cdy) + ady * (bdz * cdx - bdx * cdz) +
                        adz * (bdx * cdy - bdy * cdx);
  return sgn(det);
}

int exact_orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const auto v = as_integers<6>({a.x(), a.y(), b.x(), b.y(), c.x(), c.y()});
  const mpz_class det = (v[0] - v[4]) * (v[3] - v[5]) - (v[1] - v[5]) * (v[2] - v[4]);
  return sgn(det);
}

}  // namespace

int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y(), adz = a.z() - d.z();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y(), bdz = b.z() - d.z();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y(), cdz = c.z() - d.z();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det =
      adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * std::abs(adz) +
                           (std::abs(cdxady) + std::abs(adxcdy)) * std::abs(bdz) +
                           (std::abs(adxbdy) + std::abs(bdxady)) * std::abs(cdz);
  if (std::abs(det) > kOrient3dBound * permanent) return sign(det);
  // NaN fails the comparison; a coordinate that is not finite has no exact value, so the
  // point is called "on the plane". Finite coordinates whose products overflow go on.
  if (!(a.allFinite() && b.allFinite() && c.allFinite() && d.allFinite())) return 0;
  ++fallbacks;
  return exact_orient3d(a, b, c, d);
}

int orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double left = (a.x() - c.x()) * (b.y() - c.y());
  const double right = (a.y() - c.y()) * (b.x() - c.x());
  const double det = left - right;
  if (std::abs(det) > kOrient2dBound * (std::abs(left) + std::abs(right))) return sign(det);
  if (!(a.allFinite() && b.allFinite() && c.allFinite())) return 0;
  ++fallbacks;
  return exact_orient2d(a, b, c);
}

long exact_fallbacks() { return fallbacks; }

}  // namespace sketchbone
