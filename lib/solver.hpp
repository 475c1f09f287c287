// The fixed-step constrained solver, generic over the model's sizes.
//
// A Model supplies, as static members:
//   NQ, NC, NH, NU, NCONTACT           sizes (NH of the NC constraints are holonomic)
//   MassLLT                            factorization of M (DenseLLT<NQ> or BlockLLT<...>)
//   Constrained                        factor(Kern), accel(Kern, ...), project(Kern, qd): the constrained solve;
//                                      factor = factor_psi (Psi alone) + factor_mass; kCachesPsi: the
//                                      first part goes into wmr_data.cache (save_psi / load_psi)
//                                      (DenseSchur, or one that knows Psi's structure)
//   ground(q, k, &x, &y)               where contact k touches the ground
//   Kern, kernels(q, qd, jet, p, Kern&)  mass matrix, bias, Psi, Psidot qd (generated code), in the
//                                      form the model's Constrained solve takes
//   psi_times(Kern, v)                 Psi v from a Kern's Psi (in whatever form it keeps it)
//   dense_mass(Kern, M)                a Kern's M, dense (the position projection's metric)
//   constraint(q, jet, p, Psi)         Psi alone, dense (consistent rates), or into a Kern's Psi
//   holonomic(q, jet, p, res, J, Kern*)  holonomic residuals and their Jacobian (NH > 0 only);
//                                      Psi at q into the Kern as well when one is given
//   upright(model, q)                  false once a wheel has tilted past model->max_tilt
//   applied(model, q, qd, u, Q)        generalized applied forces
//   power(model, q, qd, u)             power of the non-conservative ones (work -> energy balance)
//   observe(model, q, qd, jet, data)   observables into wmr_data
//
// One step is an ordered list of stages (MuJoCo's engine_forward in spirit):
//   stage_jets -> stage_dynamics    (x4, the RK4 stages)
//   stage_project_position -> stage_jets -> stage_project_velocity -> stage_observe
// Everything is Eigen fixed-size: nothing is allocated, ever.
#ifndef WMR_SOLVER_HPP
#define WMR_SOLVER_HPP

#include <Eigen/Dense>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <tuple>
#include <type_traits>

#include "llt.hpp"
#include "wmr.h"

namespace wmr {

template <class Model>
struct Solver {
  static constexpr int NQ = Model::NQ;
  static constexpr int NC = Model::NC;
  static constexpr int NH = Model::NH;
  static constexpr int NK = Model::NCONTACT;
  static constexpr int NJ = NK * WMR_JET_N;

  using VecQ = Eigen::Matrix<double, NQ, 1>;
  using VecC = Eigen::Matrix<double, NC, 1>;
  using MatQ = Eigen::Matrix<double, NQ, NQ, Eigen::RowMajor>;
  using MatCQ = Eigen::Matrix<double, NC, NQ, Eigen::RowMajor>;
  using MatQC = Eigen::Matrix<double, NQ, NC>;
  using MatC = Eigen::Matrix<double, NC, NC>;

  struct DenseKern {  // the kernels at one state, dense (the tests' form)
    MatQ M;           // (NQ x NQ) mass matrix
    VecQ h;           // (NQ x 1) bias: Coriolis/centrifugal + gravity
    MatCQ Psi;        // (NC x NQ) constraint matrix
    VecC psidot_qd;   // (NC x 1) Psidot qd
  };
  using Kern = typename Model::Kern;  // what the step's solve takes: the model's form

  // ---- stage: terrain jets at the ground contacts -------------------------------------------
  static wmr_status stage_jets(const wmr_model *m, const double *q, double *jet) {
    for (int k = 0; k < NK; k++) {
      double x, y;
      Model::ground(q, k, &x, &y);
      wmr_status s = wmr_terrain_jet(m->terrain, x, y, jet + k * WMR_JET_N);
      if (s != WMR_OK) return s;
    }
    return WMR_OK;
  }

  using MassLLT = typename Model::MassLLT;
  using Constrained = typename Model::Constrained;  // the constrained solve and the velocity projection
  static constexpr double kClosureTol = 1e-14;   // [m] / [rad]: holonomic residual treated as met
  static constexpr double kClosureFail = 1e-10;  // left after the last sweep: projection failed

  template <class Mat, class LLT>
  static wmr_status factor(const Mat &A, LLT &llt, double tol) {
    return llt.factor(A, tol);
  }

  // ---- stage: constrained dynamics (paper eqs. 5-9) ------------------------------------------
  // M qdd + h = Q + Psi^T lambda,  Psi qdd + Psidot qd = 0 (the model's Constrained solve).
  // keep: if not null, the kernels are left there (the first stage's M is the projections' metric).
  // psi_factor: if not null, the step cache's factorization of Psi at q, in place of factor_psi.
  static wmr_status stage_dynamics(const wmr_model *m, const double *q, const double *qd, const double *u,
                                   const double *jet, double *qdd, double *lambda, double *Qout,
                                   Kern *keep = nullptr, const double *psi_factor = nullptr) {
    Kern here;
    Kern &k = keep ? *keep : here;
    Model::kernels(q, qd, jet, m->param, k);
    VecQ Q;
    Model::applied(m, q, qd, u, Q.data());
    Constrained sc;
    wmr_status s = WMR_OK;
    if (psi_factor)
      sc.load_psi(psi_factor);
    else
      s = sc.factor_psi(k, m->singular_tol);
    if (s == WMR_OK) s = sc.factor_mass(k, m->singular_tol);
    if (s != WMR_OK) return s;
    sc.accel(k, VecQ(Q - k.h), qdd, lambda);
    if (Qout) VecQ::Map(Qout) = Q;
    return WMR_OK;
  }

  // ---- the step cache (lib/wmr.h, wmr_data.cache) -----------------------------------------
  // cache.factor: the Psi factorization (Constrained::save_psi), then the jets at the key's q
  static constexpr size_t kCacheJets = Constrained::kPsiDoubles;
  static_assert(!Constrained::kCachesPsi || kCacheJets + NJ <= WMR_CACHE_N,
                "WMR_CACHE_N too small for the model's Psi factorization and jets");
  static bool cache_hit(const wmr_model *m, const wmr_data *d, const double *q) {
    if constexpr (Constrained::kCachesPsi) {
      const auto &c = d->cache;
      return c.valid == 1 && c.terrain == m->terrain &&
             std::memcmp(&c.singular_tol, &m->singular_tol, sizeof(double)) == 0 &&
             std::memcmp(c.param, m->param, sizeof(double) * (size_t)m->np) == 0 &&
             std::memcmp(c.q, q, sizeof(double) * NQ) == 0;
    }
    (void)m;
    (void)d;
    (void)q;
    return false;
  }
  static void cache_put(const wmr_model *m, wmr_data *d, const double *q, const double *jet, const Constrained &sc) {
    if constexpr (Constrained::kCachesPsi) {
      auto &c = d->cache;
      c.terrain = m->terrain;
      c.singular_tol = m->singular_tol;
      std::memcpy(c.param, m->param, sizeof(double) * (size_t)m->np);
      std::memcpy(c.q, q, sizeof(double) * NQ);
      sc.save_psi(c.factor);
      std::memcpy(c.factor + kCacheJets, jet, sizeof(double) * NJ);
      c.valid = 1;
    } else {
      d->cache.valid = 0;
    }
    (void)m;
    (void)d;
    (void)q;
    (void)jet;
    (void)sc;
  }

  // Right-hand side of the first-order system x = (q, qd, work). cached: a wmr_data whose step
  // cache, if made at q, gives the jets and the Psi factorization.
  static wmr_status rhs(const wmr_model *m, const double *q, const double *qd, const double *u, double *qdd,
                        double *power, double *lambda, Kern *keep = nullptr, const wmr_data *cached = nullptr) {
    double jet[NJ];
    const double *psi_factor = nullptr;
    wmr_status s = WMR_OK;
    if (cached && cache_hit(m, cached, q)) {
      psi_factor = cached->cache.factor;
      std::memcpy(jet, psi_factor + kCacheJets, sizeof jet);
    } else if ((s = stage_jets(m, q, jet)) != WMR_OK) {
      return s;
    }
    VecQ Q;
    s = stage_dynamics(m, q, qd, u, jet, qdd, lambda, Q.data(), keep, psi_factor);
    if (s != WMR_OK) return s;
    *power = Model::power(m, q, qd, u);  // non-conservative forces only; stored energy is in d->energy
    return WMR_OK;
  }

  // ---- stage: projection onto the holonomic manifold (Gauss-Newton, mass-weighted) -----------
  // metric: the step's first-stage kernels, whose M (at the step's start) weighs the projection.
  // The metric only decides where along the manifold the projection lands, to first order in the
  // residual (~1e-12 after a step): M a step away moves the landing point by O(h) of that, ~1e-15,
  // and saves evaluating M again. rmax: the residual at the returned q.
  // jet, Psi (into kpsi): at the returned q, from the last residual check (NH > 0 only: *at_q
  // says so). kpsi may be metric itself: only its M is read here, and before its Psi is written.
  static wmr_status stage_project_position(const wmr_model *m, double *q, const Kern &metric, double *rmax_out,
                                           double *jet_out, Kern &kpsi, bool *at_q) {
    *rmax_out = 0.0;
    *at_q = false;
    if constexpr (NH > 0) {
      using MatHQ = Eigen::Matrix<double, NH, NQ, Eigen::RowMajor>;
      using VecH = Eigen::Matrix<double, NH, 1>;
      using MatH = Eigen::Matrix<double, NH, NH>;
      MassLLT lm;
      bool have_lm = false;
      // Residual checked before each sweep and once after the last: met -> done; still above
      // kClosureFail after the last sweep -> the projection failed (a named status, not a drift).
      for (int it = 0; it <= m->position_iterations; it++) {
        double *jet = jet_out;
        wmr_status s = stage_jets(m, q, jet);
        if (s != WMR_OK) return s;
        VecH r;
        MatHQ J;
        Model::holonomic(q, jet, m->param, r.data(), J.data(), &kpsi);
        *at_q = true;
        if (!r.allFinite()) return WMR_ERR_NONFINITE;
        const double rmax = r.cwiseAbs().maxCoeff();
        *rmax_out = rmax;
        if (rmax <= kClosureTol) break;  // converged: later sweeps would only add rounding
        if (it == m->position_iterations) {
          if (rmax > kClosureFail) return WMR_ERR_NO_CONVERGENCE;
          break;
        }
        if (!have_lm) {
          MatQ M;
          Model::dense_mass(metric, M);
          if ((s = factor(M, lm, m->singular_tol)) != WMR_OK) return s;
          have_lm = true;
        }
        Eigen::Matrix<double, NQ, NH> MiJt = lm.solve(J.transpose());
        DenseLLT<NH> ls;
        s = factor(MatH(J * MiJt), ls, m->singular_tol);
        if (s != WMR_OK) return s;
        VecQ::Map(q) -= MiJt * ls.solve(r);
        *at_q = false;
      }
    }
    (void)m;
    (void)q;
    (void)metric;
    (void)jet_out;
    (void)kpsi;
    return WMR_OK;
  }

  // ---- stage: projection of qd onto ker Psi, minimal in the kinetic-energy metric ------------
  // k: the step's first-stage kernels, whose M is the metric (see stage_project_position: any
  // metric gives a qd in ker Psi; this one, a step old, changes which by O(h) of the residual),
  // with Psi at q if have_Psi (the position projection's), else evaluated into it here. sc: the
  // factorization made, for the step cache (the next step's first stage, at this q, would compute
  // the same bits: its kernels give Psi from the same wheel and platform Jacobians as
  // constraint() and holonomic()).
  static wmr_status stage_project_velocity(const wmr_model *m, const double *q, const double *jet, double *qd,
                                           bool have_Psi, Kern &k, Constrained &sc) {
    if (!have_Psi) Model::constraint(q, jet, m->param, k);
    wmr_status s = sc.factor(k, m->singular_tol);
    if (s != WMR_OK) return s;
    sc.project(k, qd);
    return WMR_OK;
  }

  static bool finite(const double *x, int n) {
    for (int i = 0; i < n; i++)
      if (!std::isfinite(x[i])) return false;
    return true;
  }

  // ---- one RK4 step on (q, qd, work), then the projections; commit only if all is well -------
  static wmr_status step(const wmr_model *m, wmr_data *d) {
    const double h = m->dt;
    // The inputs at the stage times t, t + h/2, t + h/2, t + h. Under the zero-order hold all are
    // d->u; under the first-order hold the midpoint is the mean, exact for a linear u (and equal
    // to d->u bit for bit when u_end == u, so constant inputs give the same step under both).
    const bool ramp = m->input_hold == WMR_HOLD_LINEAR;
    double umid[WMR_MAX_NU];
    if (ramp)
      for (int i = 0; i < m->nu; i++) umid[i] = 0.5 * (d->u[i] + d->u_end[i]);
    const double *u = d->u, *u_mid = ramp ? umid : d->u, *u_end = ramp ? d->u_end : d->u;
    VecQ q0 = Eigen::Map<const VecQ>(d->q), v0 = Eigen::Map<const VecQ>(d->qd);
    VecQ k1q, k2q, k3q, k4q, k1v, k2v, k3v, k4v, qs, vs;
    double p1, p2, p3, p4;
    VecC lam;
    wmr_status s;

    k1q = v0;
    Kern kern0;  // the first stage's kernels: their M (at q0) is the projections' metric
    if ((s = rhs(m, q0.data(), v0.data(), u, k1v.data(), &p1, lam.data(), &kern0, d)) != WMR_OK) return s;
    VecQ qdd0 = k1v;
    qs = q0 + 0.5 * h * k1q;
    vs = v0 + 0.5 * h * k1v;
    k2q = vs;
    if ((s = rhs(m, qs.data(), vs.data(), u_mid, k2v.data(), &p2, nullptr)) != WMR_OK) return s;
    qs = q0 + 0.5 * h * k2q;
    vs = v0 + 0.5 * h * k2v;
    k3q = vs;
    if ((s = rhs(m, qs.data(), vs.data(), u_mid, k3v.data(), &p3, nullptr)) != WMR_OK) return s;
    qs = q0 + h * k3q;
    vs = v0 + h * k3v;
    k4q = vs;
    if ((s = rhs(m, qs.data(), vs.data(), u_end, k4v.data(), &p4, nullptr)) != WMR_OK) return s;

    VecQ q1 = q0 + (h / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    VecQ v1 = v0 + (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    double w1 = d->work + (h / 6.0) * (p1 + 2.0 * p2 + 2.0 * p3 + p4);

    // The new state is assembled in `next` and committed only if every stage succeeds; the step
    // cache (the struct's last member, most of its bytes) is not copied, only replaced at the end.
    static_assert(offsetof(wmr_data, cache) + sizeof(d->cache) == sizeof(wmr_data), "the cache is last");
    constexpr size_t kState = offsetof(wmr_data, cache);
    wmr_data next;
    std::memcpy(static_cast<void *>(&next), d, kState);
    Constrained vsc;  // the velocity projection's factorization, at q1
    bool at_q1 = false;
    double rhol;
    // The projection's last residual check leaves the jets and Psi (in kern0, whose M stays the
    // metric) at the final q: they serve the velocity projection and the observables.
    if ((s = stage_project_position(m, q1.data(), kern0, &rhol, &next.jet[0][0], kern0, &at_q1)) != WMR_OK)
      return s;
    if (!at_q1 && (s = stage_jets(m, q1.data(), &next.jet[0][0])) != WMR_OK) return s;
    const bool project = m->velocity_projection != 0;
    if (project &&
        (s = stage_project_velocity(m, q1.data(), &next.jet[0][0], v1.data(), at_q1, kern0, vsc)) != WMR_OK)
      return s;
    const bool have_psi = project || at_q1;
    if (!finite(q1.data(), NQ) || !finite(v1.data(), NQ) || !std::isfinite(w1)) return WMR_ERR_NONFINITE;
    if (!Model::upright(m, q1.data())) return WMR_ERR_FALLEN;

    VecQ::Map(next.q) = q1;
    VecQ::Map(next.qd) = v1;
    VecQ::Map(next.qdd) = qdd0;
    VecC::Map(next.lambda) = lam;
    next.work = w1;
    next.step = d->step + 1;
    next.t = (double)next.step * h;  // no accumulated rounding in t
    if ((s = stage_observe(m, &next, have_psi ? &kern0 : nullptr, &rhol)) != WMR_OK) return s;
    std::memcpy(static_cast<void *>(d), &next, kState);
    if (project)
      cache_put(m, d, q1.data(), &next.jet[0][0], vsc);
    else
      d->cache.valid = 0;
    return WMR_OK;
  }

  // ---- stage: observables from (q, qd) and the jets already in d->jet ----------------------------
  // kpsi, rhol: a Kern with the constraint matrix at d->q and the holonomic residual there if the
  // caller has them (the projections do), else they are evaluated here.
  static wmr_status stage_observe(const wmr_model *m, wmr_data *d, const Kern *kpsi, const double *rhol) {
    const double *jet = &d->jet[0][0];
    Kern here;
    if (!kpsi) Model::constraint(d->q, jet, m->param, here);
    d->residual_velocity = Model::psi_times(kpsi ? *kpsi : here, Eigen::Map<const VecQ>(d->qd)).cwiseAbs().maxCoeff();
    d->residual_holonomic = rhol ? *rhol : 0.0;
    if constexpr (NH > 0) {
      if (!rhol) {
        Eigen::Matrix<double, NH, 1> r;
        Eigen::Matrix<double, NH, NQ, Eigen::RowMajor> J;
        Model::holonomic(d->q, jet, m->param, r.data(), J.data());
        d->residual_holonomic = r.cwiseAbs().maxCoeff();
      }
    }
    Model::observe(m, d->q, d->qd, jet, d);
    double sl = 0.0;
    for (int k = 0; k < NK; k++) {
      double n = std::sqrt(d->slip[k][0] * d->slip[k][0] + d->slip[k][1] * d->slip[k][1] + d->slip[k][2] * d->slip[k][2]);
      if (n > sl) sl = n;
    }
    d->slip_speed = sl;
    if (!std::isfinite(d->energy) || !std::isfinite(sl)) return WMR_ERR_NONFINITE;
    return WMR_OK;
  }

  static wmr_status observe(const wmr_model *m, wmr_data *d) {
    d->cache.valid = 0;  // lib/wmr.h: wmr_observe clears the step cache
    wmr_status s = stage_jets(m, d->q, &d->jet[0][0]);
    if (s != WMR_OK) return s;
    return stage_observe(m, d, nullptr, nullptr);
  }

  // Newton on the holonomic residuals for the coordinates unknown[0..NH-1]; the others are held.
  static wmr_status solve_closure(const wmr_model *m, double *q, const int *unknown, int n) {
    if constexpr (NH > 0) {
      if (n != NH || !unknown) return WMR_ERR_ARG;
      bool seen[NQ] = {};
      for (int i = 0; i < n; i++) {
        if (unknown[i] < 0 || unknown[i] >= NQ || seen[unknown[i]]) return WMR_ERR_ARG;
        seen[unknown[i]] = true;
      }
      using VecH = Eigen::Matrix<double, NH, 1>;
      using MatH = Eigen::Matrix<double, NH, NH>;
      for (int it = 0; it < 50; it++) {
        double jet[NJ];
        wmr_status s = stage_jets(m, q, jet);
        if (s != WMR_OK) return s;
        VecH r;
        Eigen::Matrix<double, NH, NQ, Eigen::RowMajor> J;
        Model::holonomic(q, jet, m->param, r.data(), J.data());
        if (!r.allFinite()) return WMR_ERR_NONFINITE;
        if (r.cwiseAbs().maxCoeff() <= 1e-12) return WMR_OK;
        MatH A;
        for (int c = 0; c < NH; c++) A.col(c) = J.col(unknown[c]);
        Eigen::FullPivLU<MatH> lu(A);
        lu.setThreshold(m->singular_tol);
        if (!lu.isInvertible()) return WMR_ERR_SINGULAR;
        VecH dx = lu.solve(r);
        for (int c = 0; c < NH; c++) q[unknown[c]] -= dx[c];
      }
      return WMR_ERR_NO_CONVERGENCE;
    }
    (void)m;
    (void)q;
    (void)unknown;
    (void)n;
    return WMR_ERR_ARG;
  }

  static wmr_status forward(const wmr_model *m, wmr_data *d) {
    double p;
    return rhs(m, d->q, d->qd, d->u, d->qdd, &p, d->lambda);
  }

  // The caller fixed the rates at given[]; solve Psi qd = 0 for the other NC.
  static wmr_status consistent_rates(const wmr_model *m, wmr_data *d, const int *given, int ngiven) {
    if (ngiven != NQ - NC || !given) return WMR_ERR_ARG;
    bool is_given[NQ] = {};
    for (int i = 0; i < ngiven; i++) {
      if (given[i] < 0 || given[i] >= NQ || is_given[given[i]]) return WMR_ERR_ARG;
      is_given[given[i]] = true;
    }
    double jet[NJ];
    wmr_status s = stage_jets(m, d->q, jet);
    if (s != WMR_OK) return s;
    MatCQ Psi;
    Model::constraint(d->q, jet, m->param, Psi.data());
    MatC A;
    VecC b = VecC::Zero();
    int free_idx[NC];
    for (int i = 0, c = 0; i < NQ; i++) {
      if (is_given[i])
        b -= Psi.col(i) * d->qd[i];
      else
        free_idx[c++] = i;
    }
    for (int c = 0; c < NC; c++) A.col(c) = Psi.col(free_idx[c]);
    Eigen::FullPivLU<MatC> lu(A);
    lu.setThreshold(m->singular_tol);
    if (!lu.isInvertible()) return WMR_ERR_SINGULAR;  // these rates do not determine the others
    VecC x = lu.solve(b);
    for (int c = 0; c < NC; c++) d->qd[free_idx[c]] = x[c];
    return observe(m, d);
  }
};

}  // namespace wmr

#endif
