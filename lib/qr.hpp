// Householder QR of small tall fixed-size matrices, A = Q [T; 0], with a rank test. The robot's
// constrained solve uses it to split each wheel's constraint rows into the part that fixes the
// wheel's own rates and the part that constrains the platform (model_robot.hpp).
#ifndef WMR_QR_HPP
#define WMR_QR_HPP

#include <Eigen/Core>
#include <cmath>
#include <utility>

#include "wmr_status.h"

namespace wmr {

template <int R, int C>
struct HouseQR {
  static_assert(R >= C, "HouseQR: tall matrices only");
  Eigen::Matrix<double, R, C> V;  // (R x C) Householder vector k in rows k..R-1 of column k
  double beta[C];                 // H_k = I - beta_k v_k v_k^T
  Eigen::Matrix<double, C, C> T;  // (C x C) upper triangle of the factor
  // The factor's doubles one array at a time (for copying it without the struct's padding) and
  // their number; kDoubles follows from the members' own sizes.
  static constexpr int kDoubles = decltype(V)::SizeAtCompileTime + C + decltype(T)::SizeAtCompileTime;
  template <class Self, class F>
  static void fields(Self &x, F &&f) {
    f(x.V.data(), (int)x.V.size());
    f(x.beta, C);
    f(x.T.data(), (int)x.T.size());
  }

  // A pivot tiny relative to the largest means the columns are (numerically) dependent.
  template <class Mat>
  wmr_status factor(const Mat &A, double tol) {
    Eigen::Matrix<double, R, C> W = A;
    double lo = HUGE_VAL, hi = 0.0;
    if (!factor_(W, lo, hi, std::make_integer_sequence<int, C>())) return WMR_ERR_SINGULAR;
    T = W.template topRows<C>().template triangularView<Eigen::Upper>();
    if (!(lo > tol * hi)) return WMR_ERR_SINGULAR;
    return WMR_OK;
  }
  template <int... K>
  bool factor_(Eigen::Matrix<double, R, C> &W, double &lo, double &hi, std::integer_sequence<int, K...>) {
    return (column<K>(W, lo, hi) && ...);
  }
  // Householder step K (compile-time, like reflect below): v = x - alpha e_1 on rows K..R-1.
  template <int K>
  bool column(Eigen::Matrix<double, R, C> &W, double &lo, double &hi) {
    constexpr int N = R - K;
    const double norm = std::sqrt(W.col(K).template tail<N>().squaredNorm());
    if (!(norm > 0.0)) return false;  // also catches NaN
    const double x0 = W(K, K), alpha = x0 > 0.0 ? -norm : norm;
    V.col(K).template head<K>().setZero();
    V.col(K).template tail<N>() = W.col(K).template tail<N>();
    V(K, K) -= alpha;
    beta[K] = 1.0 / (norm * (norm + std::fabs(x0)));  // 2 / (v^T v)
    W(K, K) = alpha;
    if constexpr (K + 1 < C) {
      auto v = V.col(K).template tail<N>();
      auto Wr = W.template block<N, C - K - 1>(K, K + 1);
      const Eigen::Matrix<double, 1, C - K - 1> s = beta[K] * v.transpose().lazyProduct(Wr);
      Wr.noalias() -= v.lazyProduct(s);
    }
    lo = std::fmin(lo, norm);
    hi = std::fmax(hi, norm);
    return true;
  }
  // H_k touches rows k..R-1 only; k is a template parameter so that every reflection is a pair of
  // fixed-size products the compiler unrolls (the loops they replace were 3x the instructions).
  template <int K, class Mat>
  void reflect(Mat &Y) const {
    constexpr int N = R - K;
    auto v = V.col(K).template tail<N>();
    auto Yk = Y.template bottomRows<N>();
    const Eigen::Matrix<double, 1, Mat::ColsAtCompileTime> s = beta[K] * v.transpose().lazyProduct(Yk);
    Yk.noalias() -= v.lazyProduct(s);
  }
  template <class Mat, int... K>
  void apply_qt_(Mat &Y, std::integer_sequence<int, K...>) const {
    (reflect<K>(Y), ...);
  }
  template <class Mat, int... K>
  void apply_q_(Mat &Y, std::integer_sequence<int, K...>) const {
    (reflect<C - 1 - K>(Y), ...);
  }
  template <class Mat>
  void apply_qt(Mat &Y) const {  // Y <- Q^T Y = H_{C-1} ... H_0 Y
    apply_qt_(Y, std::make_integer_sequence<int, C>());
  }
  template <class Mat>
  void apply_q(Mat &Y) const {  // Y <- Q Y = H_0 ... H_{C-1} Y
    apply_q_(Y, std::make_integer_sequence<int, C>());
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
