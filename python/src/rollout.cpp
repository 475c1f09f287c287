// wmr._wmr's rollouts (see wmr_py.hpp): wmr-sim's loop into numpy arrays, one run or N on
// threads with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "wmr_py.hpp"

namespace wmr_py {
namespace {

// Where one run writes its rows: raw pointers into arrays allocated (with the GIL) before the run.
struct Out {
  double *t, *q, *qd, *contact, *center, *slip;
  double *obs[WMR_NOBS];  // (R x 1) each, in WMR_OBSERVABLES' order
  double *metrics;  // e0, max_slip, max_hres, max_vres, max_bal, max_ke
  int *status;
  long long *steps_done;
  wmr_data *final_d;
};

struct Job {
  wmr_model m;
  wmr_data d;
  const double *u;  // (steps x nu) or (steps+1 x nu) under the linear hold
};

struct Plan {
  long long steps, every, rows;
  int hold;
  int nq, nu, nc3;  // nc3: ncontact * 3
};

void record(const Plan &p, const Out &o, long long r, const wmr_data &d) {
  o.t[r] = d.t;
  std::memcpy(o.q + r * p.nq, d.q, sizeof(double) * (size_t)p.nq);
  std::memcpy(o.qd + r * p.nq, d.qd, sizeof(double) * (size_t)p.nq);
  for (int k = 0; k < WMR_NOBS; k++) o.obs[k][r] = obs_value(d, k);
  std::memcpy(o.contact + r * p.nc3, d.contact, sizeof(double) * (size_t)p.nc3);
  std::memcpy(o.center + r * p.nc3, d.center, sizeof(double) * (size_t)p.nc3);
  std::memcpy(o.slip + r * p.nc3, d.slip, sizeof(double) * (size_t)p.nc3);
}

// The loop of wmr-sim (rig/main_sim.c) without the files: the inputs of step k set before it,
// wmr_plant_step, the metrics; a row every `every` steps and at the last step.
void run_one(const Plan &p, Job &j, const Out &o) {
  wmr_data &d = j.d;
  wmr_metrics mt;
  wmr_metrics_init(&mt, &d);
  wmr_status st = WMR_OK;
  long long r = 0, k = 0;
  record(p, o, r++, d);
  for (; k < p.steps; k++) {
    std::memcpy(d.u, j.u + k * p.nu, sizeof(double) * (size_t)p.nu);
    if (p.hold == HOLD_LINEAR) std::memcpy(d.u_end, j.u + (k + 1) * p.nu, sizeof(double) * (size_t)p.nu);
    st = wmr_plant_step(&j.m, &d, &mt);
    if (st != WMR_OK) break;
    if (d.step % p.every == 0 || k + 1 == p.steps) record(p, o, r++, d);
  }
  // rows the run did not reach: NaN, so that no one mistakes them for states
  const double nan = std::nan("");
  for (long long i = r; i < p.rows; i++) {
    o.t[i] = nan;
    for (int k = 0; k < WMR_NOBS; k++) o.obs[k][i] = nan;
    std::fill(o.q + i * p.nq, o.q + (i + 1) * p.nq, nan);
    std::fill(o.qd + i * p.nq, o.qd + (i + 1) * p.nq, nan);
    std::fill(o.contact + i * p.nc3, o.contact + (i + 1) * p.nc3, nan);
    std::fill(o.center + i * p.nc3, o.center + (i + 1) * p.nc3, nan);
    std::fill(o.slip + i * p.nc3, o.slip + (i + 1) * p.nc3, nan);
  }
  o.metrics[0] = mt.e0;
  o.metrics[1] = mt.max_slip;
  o.metrics[2] = mt.max_hres;
  o.metrics[3] = mt.max_vres;
  o.metrics[4] = mt.max_bal;
  o.metrics[5] = mt.max_ke;
  *o.status = (int)st;
  *o.steps_done = k;
  *o.final_d = d;
}

// N runs on `threads` threads (GIL released); each run is independent and writes its own rows,
// so the results do not depend on the thread count or on which thread ran which case.
__attribute__((noinline)) py::dict run_batch(std::vector<Job> &jobs, long long steps, long long every, int hold, const wmr_model &m0,
                   int threads, bool batched) {
  const py::ssize_t N = (py::ssize_t)jobs.size();
  Plan p;
  p.steps = steps;
  p.every = every;
  p.rows = (steps + every - 1) / every + 1;
  p.hold = hold;
  p.nq = m0.nq;
  p.nu = m0.nu;
  p.nc3 = m0.ncontact * 3;
  auto shape = [&](std::vector<py::ssize_t> s) {
    if (batched) s.insert(s.begin(), N);
    return s;
  };
  std::vector<py::array_t<double>> obs;
  for (int k = 0; k < WMR_NOBS; k++) obs.emplace_back(shape({p.rows}));
  py::array_t<double> t(shape({p.rows})), q(shape({p.rows, p.nq})), qd(shape({p.rows, p.nq})), contact(shape({p.rows, m0.ncontact, 3})),
      center(shape({p.rows, m0.ncontact, 3})), slip(shape({p.rows, m0.ncontact, 3})), metrics(shape({NMETRICS}));
  py::array_t<int> status(shape({}));
  py::array_t<long long> steps_done(shape({}));
  std::vector<wmr_data> finals((size_t)N);
  std::vector<Out> outs((size_t)N);
  const py::ssize_t R = p.rows, Q = p.rows * p.nq, C = p.rows * p.nc3;
  for (py::ssize_t i = 0; i < N; i++) {
    Out &o = outs[(size_t)i];
    o.t = t.mutable_data() + i * R;
    o.q = q.mutable_data() + i * Q;
    o.qd = qd.mutable_data() + i * Q;
    for (int k = 0; k < WMR_NOBS; k++) o.obs[k] = obs[(size_t)k].mutable_data() + i * R;
    o.contact = contact.mutable_data() + i * C;
    o.center = center.mutable_data() + i * C;
    o.slip = slip.mutable_data() + i * C;
    o.metrics = metrics.mutable_data() + i * NMETRICS;
    o.status = status.mutable_data() + i;
    o.steps_done = steps_done.mutable_data() + i;
    o.final_d = &finals[(size_t)i];
  }
  {
    py::gil_scoped_release nogil;
    const int nt = (int)std::max<py::ssize_t>(1, std::min<py::ssize_t>(threads, N));
    if (nt == 1) {
      for (py::ssize_t i = 0; i < N; i++) run_one(p, jobs[(size_t)i], outs[(size_t)i]);
    } else {
      std::atomic<py::ssize_t> next{0};
      auto worker = [&]() {
        for (py::ssize_t i; (i = next.fetch_add(1)) < N;) run_one(p, jobs[(size_t)i], outs[(size_t)i]);
      };
      std::vector<std::thread> pool;
      for (int k = 0; k < nt; k++) pool.emplace_back(worker);
      for (auto &th : pool) th.join();
    }
  }
  py::dict r;
  r["t"] = t;
  r["q"] = q;
  r["qd"] = qd;
  for (int k = 0; k < WMR_NOBS; k++) r[kObsName[k]] = obs[(size_t)k];
  r["contact"] = contact;
  r["center"] = center;
  r["slip"] = slip;
  r["metrics"] = metrics;
  r["status"] = status;
  r["steps_done"] = steps_done;
  py::list fl;
  for (auto &fd : finals) fl.append(make_data(m0, fd));
  r["final"] = fl;
  return r;
}

// wmr-sim's loop with nothing recorded (the baseline of docs/python.md's overhead figure; not
// inlined, so that callgrind can count it alone).
__attribute__((noinline)) wmr_status bare_loop(const wmr_model &m, wmr_data &d, const double *u, long long steps) {
  wmr_metrics mt;
  wmr_metrics_init(&mt, &d);
  wmr_status st = WMR_OK;
  for (long long k = 0; k < steps; k++) {
    std::memcpy(d.u, u + k * m.nu, sizeof(double) * (size_t)m.nu);
    st = wmr_plant_step(&m, &d, &mt);
    if (st != WMR_OK) break;
  }
  return st;
}

// u: (steps x nu) for the zero hold, (steps+1 x nu) for the linear one; returns steps.
long long check_u(const arr &u, int nu, int hold) {
  if (u.ndim() != 2 || u.shape(1) != nu) throw py::value_error("u: expected shape (steps, " + std::to_string(nu) + ")");
  long long n = (long long)u.shape(0) - (hold == HOLD_LINEAR ? 1 : 0);
  if (n < 0) throw py::value_error("u: the linear hold needs steps + 1 >= 1 rows");
  return n;
}

}  // namespace

// rollouts
void bind_rollouts(py::module_ &mod) {
  // One run: u copied into the job, the data copied (the caller's stays as it was).
  mod.def("rollout", [](const Model &M, const Data &D, const arr &u, int hold, long long every) {
    need_same(M, D);
    long long steps = check_u(u, M.m.nu, hold);
    std::vector<Job> jobs(1);
    jobs[0].m = M.m;
    jobs[0].d = D.d;
    jobs[0].u = u.data();
    return run_batch(jobs, steps, every, hold, M.m, 1, false);
  });

  // N runs: models (one or N), datas (one or N), u (steps x nu) shared or (N x steps x nu).
  mod.def("rollout_batch", [](std::vector<Model *> models, std::vector<Data *> datas, const arr &u, int hold,
                              long long every, int threads) {
    const size_t N = std::max({models.size(), datas.size(), u.ndim() == 3 ? (size_t)u.shape(0) : (size_t)1});
    if (models.empty() || datas.empty()) throw py::value_error("rollout_batch: no models or no data");
    if ((models.size() != 1 && models.size() != N) || (datas.size() != 1 && datas.size() != N))
      throw py::value_error("rollout_batch: one or N models and data, N = " + std::to_string(N));
    const wmr_model &m0 = models[0]->m;
    long long steps;
    py::ssize_t ustride = 0;
    if (u.ndim() == 3) {
      if ((size_t)u.shape(0) != N) throw py::value_error("u: expected " + std::to_string(N) + " sequences, got " + std::to_string(u.shape(0)));
      if (u.shape(2) != m0.nu) throw py::value_error("u: expected shape (N, steps, " + std::to_string(m0.nu) + ")");
      steps = (long long)u.shape(1) - (hold == HOLD_LINEAR ? 1 : 0);
      if (steps < 0) throw py::value_error("u: the linear hold needs steps + 1 >= 1 rows");
      ustride = u.shape(1) * u.shape(2);
    } else {
      steps = check_u(u, m0.nu, hold);
    }
    std::vector<Job> jobs(N);
    for (size_t i = 0; i < N; i++) {
      const Model &M = *models[models.size() == 1 ? 0 : i];
      const Data &D = *datas[datas.size() == 1 ? 0 : i];
      if (M.m.kind != m0.kind) throw py::value_error("rollout_batch: models of different kinds");
      need_same(M, D);
      jobs[i].m = M.m;
      jobs[i].d = D.d;
      jobs[i].u = u.data() + (py::ssize_t)i * ustride;
    }
    return run_batch(jobs, steps, every, hold, m0, threads, true);
  });

  // The bare C loop (the inputs set, wmr_plant_step, nothing recorded): the baseline of the
  // per-step overhead figure in docs/python.md.
  mod.def("c_loop", [](const Model &M, const Data &D, const arr &u) {
    long long steps = check_u(u, M.m.nu, HOLD_ZERO);
    wmr_data d = D.d;
    wmr_status st;
    {
      py::gil_scoped_release nogil;
      st = bare_loop(M.m, d, u.data(), steps);
    }
    return py::make_tuple((int)st, d.energy);
  });

}

}  // namespace wmr_py
