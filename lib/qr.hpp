// Householder QR of small tall fixed-size matrices, A = Q [T; 0], with a rank test. The robot's
// constrained solve uses it to split each wheel's constraint rows into the part that fixes the
// wheel's own rates and the part that constrains the platform (model_robot.hpp).
#ifndef WMR_QR_HPP
#define WMR_QR_HPP

#include <Eigen/Core>
#include <cmath>

#include "wmr_status.h"

namespace wmr {

template <int R, int C>
struct HouseQR {
  static_assert(R >= C, "HouseQR: tall matrices only");
  Eigen::Matrix<double, R, C> V;  // (R x C) Householder vector k in rows k..R-1 of column k
  double beta[C];                 // H_k = I - beta_k v_k v_k^T
  Eigen::Matrix<double, C, C> T;  // (C x C) upper triangle of the factor

  // A pivot tiny relative to the largest means the columns are (numerically) dependent.
  template <class Mat>
  wmr_status factor(const Mat &A, double tol) {
    Eigen::Matrix<double, R, C> W = A;
    double lo = HUGE_VAL, hi = 0.0;
    for (int k = 0; k < C; k++) {
      double nn = 0.0;
      for (int r = k; r < R; r++) nn += W(r, k) * W(r, k);
      const double norm = std::sqrt(nn);
      if (!(norm > 0.0)) return WMR_ERR_SINGULAR;  // also catches NaN
      const double alpha = W(k, k) > 0.0 ? -norm : norm;
      for (int r = 0; r < k; r++) V(r, k) = 0.0;
      for (int r = k; r < R; r++) V(r, k) = W(r, k);
      V(k, k) -= alpha;
      beta[k] = 1.0 / (norm * (norm + std::fabs(W(k, k))));  // 2 / (v^T v)
      W(k, k) = alpha;
      for (int j = k + 1; j < C; j++) {
        const double s = beta[k] * V.col(k).dot(W.col(j));  // V(0..k-1, k) = 0
        W.col(j) -= s * V.col(k);
      }
      lo = std::fmin(lo, norm);
      hi = std::fmax(hi, norm);
    }
    T = W.template topRows<C>().template triangularView<Eigen::Upper>();
    if (!(lo > tol * hi)) return WMR_ERR_SINGULAR;
    return WMR_OK;
  }
  // v_k is stored with zeros above row k, so a reflection is two fixed-size products over all R
  // rows, which the compiler unrolls and vectorizes (cheaper than the shorter loops it replaces).
  template <class Mat>
  void reflect(int k, Mat &Y) const {
    const Eigen::Matrix<double, 1, Mat::ColsAtCompileTime> s = beta[k] * V.col(k).transpose().lazyProduct(Y);
    Y.noalias() -= V.col(k).lazyProduct(s);
  }
  template <class Mat>
  void apply_qt(Mat &Y) const {  // Y <- Q^T Y = H_{C-1} ... H_0 Y
    for (int k = 0; k < C; k++) reflect(k, Y);
  }
  template <class Mat>
  void apply_q(Mat &Y) const {  // Y <- Q Y = H_0 ... H_{C-1} Y
    for (int k = C - 1; k >= 0; k--) reflect(k, Y);
  }
  template <class Mat>
  void solve_t(Mat &y) const {  // y <- T^-1 y
    for (int j = 0; j < y.cols(); j++)
      for (int i = C - 1; i >= 0; i--) {
        double v = y(i, j);
        for (int k = i + 1; k < C; k++) v -= T(i, k) * y(k, j);
        y(i, j) = v / T(i, i);
      }
  }
  template <class Mat>
  void solve_tt(Mat &y) const {  // y <- T^-T y
    for (int j = 0; j < y.cols(); j++)
      for (int i = 0; i < C; i++) {
        double v = y(i, j);
        for (int k = 0; k < i; k++) v -= T(k, i) * y(k, j);
        y(i, j) = v / T(i, i);
      }
  }
};

}  // namespace wmr
#endif
