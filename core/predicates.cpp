#include "core/predicates.h"

#include <gmp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

namespace sketchbone {

namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon() / 2;  // 2^-53
// Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
// Predicates" (1997): the first-stage error bounds of orient3d and orient2d. Where the
// filter cannot decide, the sign is computed exactly: as a sum of exact products of the
// coordinate differences (an expansion, below) where those differences are exact doubles,
// as for coplanar faces of a regular or subdivided mesh (a third of GMP's time), else in
// GMP's integers.
constexpr double kOrient3dBound = (7 + 56 * kEpsilon) * kEpsilon;
constexpr double kOrient2dBound = (3 + 16 * kEpsilon) * kEpsilon;

thread_local long fallbacks = 0;

int sign(double x) { return (x > 0) - (x < 0); }

// GMP's integers for the exact path, kept per thread and reused: once they have grown to
// the size the coordinates need, the exact path allocates nothing (with temporaries of
// mpz_class it spent most of its time in malloc, realloc and free).
class Scratch {
 public:
  static constexpr int kValues = 12, kTemporaries = 12;
  Scratch() {
    for (auto& x : values_) mpz_init2(x, 256);
    for (auto& x : temporaries_) mpz_init2(x, 512);
  }
  ~Scratch() {
    for (auto& x : values_) mpz_clear(x);
    for (auto& x : temporaries_) mpz_clear(x);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  mpz_ptr value(int i) { return values_[i]; }
  mpz_ptr temporary(int i) { return temporaries_[i]; }

 private:
  std::array<mpz_t, kValues> values_;
  std::array<mpz_t, kTemporaries> temporaries_;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// The doubles as integers over one common power of two (every double is an integer
// times a power of two), into the scratch's values: the determinants' signs in integer
// arithmetic, which needs no fractions (GMP's rationals normalise after every operation,
// several times slower).
template <std::size_t N>
void as_integers(const std::array<double, N>& x, Scratch& s) {
  static_assert(N <= Scratch::kValues);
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
  for (std::size_t i = 0; i < N; ++i) {
    mpz_ptr out = s.value(static_cast<int>(i));
    mpz_set_si(out, mantissa[i]);
    if (mantissa[i] != 0) mpz_mul_2exp(out, out, static_cast<mp_bitcnt_t>(exponent[i] - lowest));
  }
}

int exact_orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& d) {
  Scratch& s = scratch();
  as_integers<12>({a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z(), d.x(), d.y(),
                   d.z()},
                  s);
  // ad, bd, cd: the differences to d (x, y, z each)
  mpz_ptr ad[3] = {s.temporary(0), s.temporary(1), s.temporary(2)};
  mpz_ptr bd[3] = {s.temporary(3), s.temporary(4), s.temporary(5)};
  mpz_ptr cd[3] = {s.temporary(6), s.temporary(7), s.temporary(8)};
  for (int k = 0; k < 3; ++k) {
    mpz_sub(ad[k], s.value(k), s.value(9 + k));
    mpz_sub(bd[k], s.value(3 + k), s.value(9 + k));
    mpz_sub(cd[k], s.value(6 + k), s.value(9 + k));
  }
  mpz_ptr minor = s.temporary(9), term = s.temporary(10), det = s.temporary(11);
  // det = adx (bdy cdz - bdz cdy) + ady (bdz cdx - bdx cdz) + adz (bdx cdy - bdy cdx)
  mpz_set_ui(det, 0);
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    mpz_mul(minor, bd[i], cd[j]);
    mpz_mul(term, bd[j], cd[i]);
    mpz_sub(minor, minor, term);
    mpz_addmul(det, ad[k], minor);
  }
  return mpz_sgn(det);
}

int exact_orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  Scratch& s = scratch();
  as_integers<6>({a.x(), a.y(), b.x(), b.y(), c.x(), c.y()}, s);
  mpz_ptr left = s.temporary(0), right = s.temporary(1), t = s.temporary(2);
  // (ax - cx) (by - cy) - (ay - cy) (bx - cx)
  mpz_sub(left, s.value(0), s.value(4));
  mpz_sub(t, s.value(3), s.value(5));
  mpz_mul(left, left, t);
  mpz_sub(right, s.value(1), s.value(5));
  mpz_sub(t, s.value(2), s.value(4));
  mpz_mul(right, right, t);
  return mpz_cmp(left, right) > 0 ? 1 : mpz_cmp(left, right) < 0 ? -1 : 0;
}

// Error-free transformations (Shewchuk 1997; Ogita, Rump and Oishi 2005): a + b, a - b and
// a * b as the double nearest them plus the exact rest, in doubles (with no overflow and
// no underflow, which the callers rule out).
void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a, av = x - bv;
  y = (a - av) + (b - bv);
}
// Whether a - b is exactly x (the rest of the difference is zero).
bool exact_difference(double a, double b, double& x) {
  x = a - b;
  const double bv = a - x, av = x + bv;
  return (a - av) + (bv - b) == 0;
}
void two_product(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

// A sum of doubles held exactly: nonoverlapping components of increasing magnitude, none
// zero (Shewchuk's expansions), so its sign is its largest component's.
class Expansion {
 public:
  // Adds b (Shewchuk's Grow-Expansion, zeros dropped).
  void add(double b) {
    int m = 0;
    for (int i = 0; i < n_; ++i) {
      double x, y;
      two_sum(b, c_[i], x, y);
      b = x;
      if (y != 0) c_[m++] = y;
    }
    if (b != 0) c_[m++] = b;
    n_ = m;
  }
  // Adds a * b exactly.
  void add_product(double a, double b) {
    double x, y;
    two_product(a, b, x, y);
    add(y);
    add(x);
  }
  int sign() const { return n_ == 0 ? 0 : c_[n_ - 1] > 0 ? 1 : -1; }

 private:
  static constexpr int kMost = 64;  // (orient3d adds 24 components: 12 products, each two)
  std::array<double, kMost> c_{};
  int n_ = 0;
};

// Magnitudes within which products of up to three doubles and their rests neither
// overflow nor underflow: the expansion path below is exact there.
bool in_safe_range(double x) {
  const double m = std::abs(x);
  return m == 0 || (m > 0x1p-300 && m < 0x1p+300);
}

// The exact sign of orient3d where the differences to d are exact doubles: each term
// adx * (bdy cdz) split into exact products, summed as an expansion. False where a
// difference is not exact or out of range (then GMP decides).
bool expansion_orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, const Eigen::Vector3d& d, int& result) {
  std::array<double, 9> e{};
  for (int k = 0; k < 3; ++k)
    if (!exact_difference(a[k], d[k], e[k]) || !exact_difference(b[k], d[k], e[3 + k]) ||
        !exact_difference(c[k], d[k], e[6 + k]))
      return false;
  for (double x : e)
    if (!in_safe_range(x)) return false;
  const double *ad = &e[0], *bd = &e[3], *cd = &e[6];
  Expansion det;
  // det = sum over k of ad[k] (bd[i] cd[j] - bd[j] cd[i]), (i, j) = (k + 1, k + 2) mod 3
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    for (const auto& [u, v, s] : {std::tuple{bd[i], cd[j], 1.0}, std::tuple{bd[j], cd[i], -1.0}}) {
      double p, q;
      two_product(u, v, p, q);  // u v = p + q exactly
      if (!in_safe_range(p) || !in_safe_range(q)) return false;
      det.add_product(s * ad[k], p);
      det.add_product(s * ad[k], q);
    }
  }
  result = det.sign();
  return true;
}

// The same for orient2d: (a - c) x (b - c) as two exact products.
bool expansion_orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        const Eigen::Vector2d& c, int& result) {
  double acx, acy, bcx, bcy;
  if (!exact_difference(a.x(), c.x(), acx) || !exact_difference(a.y(), c.y(), acy) ||
      !exact_difference(b.x(), c.x(), bcx) || !exact_difference(b.y(), c.y(), bcy))
    return false;
  for (double x : {acx, acy, bcx, bcy})
    if (!in_safe_range(x)) return false;
  Expansion det;
  det.add_product(acx, bcy);
  det.add_product(-acy, bcx);
  result = det.sign();
  return true;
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
  int result = 0;
  if (expansion_orient3d(a, b, c, d, result)) return result;
  return exact_orient3d(a, b, c, d);
}

int orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double left = (a.x() - c.x()) * (b.y() - c.y());
  const double right = (a.y() - c.y()) * (b.x() - c.x());
  const double det = left - right;
  if (std::abs(det) > kOrient2dBound * (std::abs(left) + std::abs(right))) return sign(det);
  if (!(a.allFinite() && b.allFinite() && c.allFinite())) return 0;
  ++fallbacks;
  int result = 0;
  if (expansion_orient2d(a, b, c, result)) return result;
  return exact_orient2d(a, b, c);
}

long exact_fallbacks() { return fallbacks; }

}  // namespace sketchbone
