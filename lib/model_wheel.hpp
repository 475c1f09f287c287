// The single torus wheel (paper section 2) as a Model for wmr::Solver: 5 coordinates, 2 no-slip
// constraints, no holonomic ones (the contact parametrization keeps the surfaces touching).
#ifndef WMR_MODEL_WHEEL_HPP
#define WMR_MODEL_WHEEL_HPP

#include <Eigen/Core>
#include <cmath>

#include "llt.hpp"
#include "wheel_kin.hpp"
#include "wmr.h"
#include "wmr_wheel_kernels.h"

namespace wmr {

struct WheelModel {
  static constexpr int NQ = WMR_GEN_WHEEL_NQ;
  static constexpr int NC = WMR_GEN_WHEEL_NC;
  static constexpr int NH = WMR_GEN_WHEEL_NH;
  static constexpr int NU = WMR_GEN_WHEEL_NU;
  using MassLLT = DenseLLT<NQ>;
  using Constrained = DenseSchur<NQ, NC, MassLLT>;
  static constexpr int NCONTACT = WMR_GEN_WHEEL_NCONTACT;
  struct Kern {  // dense: at 5 x 5 and 2 x 5 there is nothing to leave out
    Eigen::Matrix<double, NQ, NQ, Eigen::RowMajor> M;   // (5 x 5) mass matrix
    Eigen::Matrix<double, NQ, 1> h;                     // (5 x 1) bias
    Eigen::Matrix<double, NC, NQ, Eigen::RowMajor> Psi; // (2 x 5) constraint matrix
    Eigen::Matrix<double, NC, 1> psidot_qd;             // (2 x 1) Psidot qd
  };

  static void ground(const double *q, int, double *x, double *y) {
    *x = q[WMR_GEN_WHEEL_Q_U_G];
    *y = q[WMR_GEN_WHEEL_Q_V_G];
  }
  template <class K>
  static void kernels(const double *q, const double *qd, const double *jet, const double *p, K &k) {
    double o[WMR_GEN_WHEEL_DYN_OUT_N];  // one pass along the chain (lib/wheel_kin.hpp; layout of wmr_gen_wheel_dyn)
    wheel::dyn(q, qd, jet, p, o);
    k.M = Eigen::Map<const decltype(k.M)>(o + WMR_GEN_WHEEL_DYN_OUT_M);
    k.h = Eigen::Map<const decltype(k.h)>(o + WMR_GEN_WHEEL_DYN_OUT_H);
    k.Psi = Eigen::Map<const decltype(k.Psi)>(o + WMR_GEN_WHEEL_DYN_OUT_PSI);
    k.psidot_qd = Eigen::Map<const decltype(k.psidot_qd)>(o + WMR_GEN_WHEEL_DYN_OUT_PSIDOT_QD);
  }
  static Eigen::Matrix<double, NC, 1> psi_times(const Kern &k, const Eigen::Matrix<double, NQ, 1> &v) {
    return k.Psi * v;
  }
  template <class MatQ>
  static void dense_mass(const Kern &k, MatQ &M) {
    M = k.M;
  }
  static void constraint(const double *q, const double *jet, const double *p, double *Psi) {
    wheel::cons(q, nullptr, jet, p, Psi);
  }
  static void constraint(const double *q, const double *jet, const double *p, Kern &k) {
    constraint(q, jet, p, k.Psi.data());
  }
  static bool upright(const wmr_model *m, const double *q) {
    return std::fabs(q[WMR_GEN_WHEEL_Q_U_W] - 1.5707963267948966) < m->max_tilt;
  }
  static void holonomic(const double *, const double *, const double *, double *, double *, Kern * = nullptr) {}
  static void applied(const wmr_model *, const double *, const double *, const double *, double *Q) {
    for (int i = 0; i < NQ; i++) Q[i] = 0.0;  // paper section 2.2: no applied forces
  }
  static double power(const wmr_model *, const double *, const double *, const double *) { return 0.0; }
  static void observe(const wmr_model *m, const double *q, const double *qd, const double *jet, wmr_data *d) {
    double o[WMR_GEN_WHEEL_OBS_OUT_N];
    wheel::obs(q, qd, jet, m->param, o);
    for (int i = 0; i < 3; i++) {
      d->center[0][i] = o[WMR_GEN_WHEEL_OBS_OUT_PW + i];
      d->contact[0][i] = o[WMR_GEN_WHEEL_OBS_OUT_PC + i];
      d->slip[0][i] = o[WMR_GEN_WHEEL_OBS_OUT_SLIP + i];
    }
    d->ke = o[WMR_GEN_WHEEL_OBS_OUT_KE];
    d->pe = o[WMR_GEN_WHEEL_OBS_OUT_PE];
    d->energy = d->ke + d->pe;
  }
};

}  // namespace wmr
#endif
