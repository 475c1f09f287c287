// Cholesky factorizations with a rank test, used by wmr::Solver for M and the Schur complement.
#ifndef WMR_LLT_HPP
#define WMR_LLT_HPP

#include <Eigen/Dense>
#include <cmath>
#include <cstddef>
#include <tuple>
#include <type_traits>

#include "wmr_status.h"

namespace wmr {

// Dense Cholesky with the rank test: a pivot tiny relative to the largest means (numerically)
// singular, which a plain Cholesky would not report. Unblocked, fixed size: for the orders here
// (2 .. 27) this beats Eigen's blocked LLT, whose panel updates go through its general GEMM and
// triangular-solve kernels (profiled on the robot: 24 x 24 Schur complements, four per step).
template <int N>
struct DenseLLT {
  Eigen::Matrix<double, N, N, Eigen::RowMajor> L;  // lower triangle used
  Eigen::Matrix<double, N, 1> dinv;                // 1 / diag(L)

  template <class Mat>
  wmr_status factor(const Mat &A, double tol) {
    double lo = HUGE_VAL, hi = 0.0;
    for (int j = 0; j < N; j++) {
      double d = A(j, j);
      for (int k = 0; k < j; k++) d -= L(j, k) * L(j, k);
      if (!(d > 0.0)) return WMR_ERR_SINGULAR;  // also catches NaN
      const double ljj = std::sqrt(d), inv = 1.0 / ljj;
      L(j, j) = ljj;
      dinv[j] = inv;
      lo = std::fmin(lo, ljj);
      hi = std::fmax(hi, ljj);
      for (int i = j + 1; i < N; i++) {
        double v = A(i, j);
        for (int k = 0; k < j; k++) v -= L(i, k) * L(j, k);
        L(i, j) = v * inv;
      }
    }
    if (!(lo > tol * hi)) return WMR_ERR_SINGULAR;
    return WMR_OK;
  }
  template <class Rhs>
  typename Rhs::PlainObject solve(const Rhs &b) const {
    typename Rhs::PlainObject x = b;
    for (int c = 0; c < x.cols(); c++) {
      for (int i = 0; i < N; i++) {  // L y = b
        double v = x(i, c);
        for (int k = 0; k < i; k++) v -= L(i, k) * x(k, c);
        x(i, c) = v * dinv[i];
      }
      for (int i = N - 1; i >= 0; i--) {  // L^T x = y
        double v = x(i, c);
        for (int k = i + 1; k < N; k++) v -= L(k, i) * x(k, c);
        x(i, c) = v * dinv[i];
      }
    }
    return x;
  }
};

// Cholesky of a block-diagonal mass matrix, block by block (sizes S..., summing to the order).
// The models build M with structurally zero off-diagonal blocks; only the diagonal blocks are read.
template <int... S>
struct BlockLLT {
  static constexpr int N = (S + ...);
  // Per block: its inverse, formed once per factorization from the Cholesky factor. The blocks
  // are small (5 and 12) and well conditioned, and products with a fixed-size inverse beat
  // Eigen's generic triangular solves on many right-hand sides by a wide margin (profiled).
  template <int B>
  using Inv = Eigen::Matrix<double, B, B>;
  std::tuple<Inv<S>...> inv;

  template <class Mat>
  wmr_status factor(const Mat &M, double tol) {
    wmr_status s = WMR_OK;
    int off = 0;
    double lo = HUGE_VAL, hi = 0.0;
    auto one = [&](auto &mi) {
      constexpr int B = std::decay_t<decltype(mi)>::RowsAtCompileTime;
      DenseLLT<B> llt;
      if (llt.factor(M.template block<B, B>(off, off), 0.0) != WMR_OK) s = WMR_ERR_SINGULAR;
      auto d = llt.L.diagonal();
      lo = std::fmin(lo, d.minCoeff());
      hi = std::fmax(hi, d.maxCoeff());
      mi = llt.solve(Eigen::Matrix<double, B, B>::Identity());
      off += B;
    };
    std::apply([&](auto &...m) { (one(m), ...); }, inv);
    if (s == WMR_OK && !(lo > tol * hi)) s = WMR_ERR_SINGULAR;
    return s;
  }
  template <class Rhs>
  typename Rhs::PlainObject solve(const Rhs &b) const {
    typename Rhs::PlainObject x;
    int off = 0;
    auto one = [&](const auto &mi) {
      constexpr int B = std::decay_t<decltype(mi)>::RowsAtCompileTime;
      x.template middleRows<B>(off).noalias() = mi.lazyProduct(b.template middleRows<B>(off));
      off += B;
    };
    std::apply([&](const auto &...m) { (one(m), ...); }, inv);
    return x;
  }
};

// The constrained solve by the Schur complement S = Psi M^-1 Psi^T: accelerations (and lambda)
// and the velocity projection. Dense version for any model; a model whose Psi has structure
// supplies its own with the same members (the robot's is in null-space form).
template <int NQ, int NC, class MassLLT>
struct DenseSchur {
  using MatQ = Eigen::Matrix<double, NQ, NQ, Eigen::RowMajor>;
  using MatCQ = Eigen::Matrix<double, NC, NQ, Eigen::RowMajor>;
  MassLLT lm;
  Eigen::Matrix<double, NQ, NC> MiPt;  // (NQ x NC) M^-1 Psi^T
  DenseLLT<NC> ls;
  static constexpr bool kCachesPsi = false;  // M^-1 Psi^T: nothing here depends on Psi alone
  static constexpr size_t kPsiDoubles = 0;
  template <class Kern>
  wmr_status factor_psi(const Kern &, double) {
    return WMR_OK;
  }
  template <class Kern>
  wmr_status factor_mass(const Kern &k, double tol) {
    return factor(k.M, k.Psi, tol);
  }
  void save_psi(double *) const {}
  void load_psi(const double *) {}

  wmr_status factor(const MatQ &M, const MatCQ &Psi, double tol) {
    wmr_status s = lm.factor(M, tol);
    if (s != WMR_OK) return s;
    MiPt = lm.solve(Psi.transpose());
    return ls.factor(Eigen::Matrix<double, NC, NC>(Psi.lazyProduct(MiPt)), tol);
  }
  // qdd from M qdd = F + Psi^T lambda (F = Q - h), Psi qdd = -Psidot qd.
  void accel(const MatCQ &Psi, const Eigen::Matrix<double, NQ, 1> &F, const Eigen::Matrix<double, NC, 1> &psidot_qd,
             double *qdd, double *lambda) const {
    const Eigen::Matrix<double, NQ, 1> a0 = lm.solve(F);
    const Eigen::Matrix<double, NC, 1> lam = ls.solve(Eigen::Matrix<double, NC, 1>(-psidot_qd - Psi * a0));
    Eigen::Matrix<double, NQ, 1>::Map(qdd) = a0 + MiPt * lam;
    if (lambda) Eigen::Matrix<double, NC, 1>::Map(lambda) = lam;
  }
  // qd <- its projection onto ker Psi in the kinetic-energy metric; the second sweep removes
  // what rounding left of the first (residuals ~1e-16).
  // The same from a model's Kern (M, Psi, psidot_qd dense)
  template <class Kern>
  wmr_status factor(const Kern &k, double tol) {
    return factor(k.M, k.Psi, tol);
  }
  template <class Kern>
  void accel(const Kern &k, const Eigen::Matrix<double, NQ, 1> &F, double *qdd, double *lambda) const {
    accel(k.Psi, F, k.psidot_qd, qdd, lambda);
  }
  template <class Kern>
  void project(const Kern &k, double *qd) const {
    const MatCQ &Psi = k.Psi;
    Eigen::Map<Eigen::Matrix<double, NQ, 1>> v(qd);
    for (int i = 0; i < 2; i++) v -= MiPt * ls.solve(Eigen::Matrix<double, NC, 1>(Psi * v));
  }
};

}  // namespace wmr
#endif
