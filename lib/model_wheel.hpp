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
  static constexpr int NQ = WMR_WHEEL_NQ;
  static constexpr int NC = WMR_WHEEL_NC;
  static constexpr int NH = 0;
  static constexpr int NU = 0;
  using MassLLT = DenseLLT<NQ>;
  using Constrained = DenseSchur<NQ, NC, MassLLT>;
  static constexpr int NCONTACT = 1;

  static void ground(const double *q, int, double *x, double *y) {
    *x = q[2];  // u_g
    *y = q[3];  // v_g
  }
  template <class Kern>
  static void kernels(const double *q, const double *qd, const double *jet, const double *p, Kern &k) {
    double o[25 + 5 + 10 + 2];  // one pass along the chain (lib/wheel_kin.hpp; layout of wmr_gen_wheel_dyn)
    wheel::dyn(q, qd, jet, p, o);
    k.M = Eigen::Map<const decltype(k.M)>(o);
    k.h = Eigen::Map<const decltype(k.h)>(o + 25);
    k.Psi = Eigen::Map<const decltype(k.Psi)>(o + 30);
    k.psidot_qd = Eigen::Map<const decltype(k.psidot_qd)>(o + 40);
  }
  static void mass(const double *q, const double *jet, const double *p, double *M) {
    wheel::mass(q, nullptr, jet, p, M);
  }
  static void constraint(const double *q, const double *jet, const double *p, double *Psi) {
    wheel::cons(q, nullptr, jet, p, Psi);
  }
  static bool upright(const wmr_model *m, const double *q) {
    return std::fabs(q[0] - 1.5707963267948966) < m->max_tilt;  // u_w
  }
  static void holonomic(const double *, const double *, const double *, double *, double *, double * = nullptr) {}
  static void applied(const wmr_model *, const double *, const double *, const double *, double *Q) {
    for (int i = 0; i < NQ; i++) Q[i] = 0.0;  // paper section 2.2: no applied forces
  }
  static double power(const wmr_model *, const double *, const double *, const double *) { return 0.0; }
  static void observe(const wmr_model *m, const double *q, const double *qd, const double *jet, wmr_data *d) {
    double o[WMR_WHEEL_NOBS];
    wheel::obs(q, qd, jet, m->param, o);
    for (int i = 0; i < 3; i++) {
      d->center[0][i] = o[i];
      d->contact[0][i] = o[3 + i];
      d->slip[0][i] = o[6 + i];
    }
    d->ke = o[9];
    d->pe = o[10];
    d->energy = d->ke + d->pe;
  }
};

}  // namespace wmr
#endif
