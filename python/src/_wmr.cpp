// wmr._wmr: the C library and the plant runner (rig/runtime/plant.h) under Python. Low level on purpose:
// the names, the argument checks that give one-line ValueErrors and PlantError live in
// wmr/__init__.py; this file owns the memory, the loops and the threads (never lib/).
//
// Linked against build/pic/libwmr.a and build/pic/librig.a, compiled with the release build's
// flags (make pic-libs), so that a rollout gives wmr-sim's bits.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "plant.h"  // C headers with their own extern "C"
#include "wmr.h"

namespace py = pybind11;
using arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace {

// What a model's terrain pointer points into: a plane made here, or a scenario's setup (whose
// spline block and inputs live as long as any model or scenario object refers to them).
struct Terrain {
  std::shared_ptr<const wmr_terrain> t;
};

struct Model {
  wmr_model m;
  std::shared_ptr<const wmr_terrain> terrain;
};

struct Data {
  wmr_data d;
  int nq = 0, nc = 0, nu = 0, ncontact = 0, kind = 0;
};

struct ScenarioHolder {
  wmr_scn scn;
  wmr_setup su;
  long every = 1;
  bool open = false;
  ~ScenarioHolder() {
    if (open) wmr_plant_close(&scn, &su);
  }
};

struct Scenario {
  std::shared_ptr<ScenarioHolder> h;
};

// Zero-copy views on the structs' arrays; the owner handle keeps the struct alive.
py::array view(double *p, std::vector<py::ssize_t> shape, py::handle owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t s = sizeof(double);
  for (size_t i = shape.size(); i-- > 0;) {
    strides[i] = s;
    s *= shape[i];
  }
  return py::array_t<double>(shape, strides, p, owner);
}

Data make_data(const wmr_model &m, const wmr_data &d) {
  Data r;
  r.d = d;
  r.nq = m.nq;
  r.nc = m.nc;
  r.nu = m.nu;
  r.ncontact = m.ncontact;
  r.kind = m.kind;
  return r;
}

void need_same(const Model &M, const Data &D) {
  if (D.kind != M.m.kind || D.nq != M.m.nq)
    throw py::value_error("the data was made for another model kind (nq " + std::to_string(D.nq) + ", the model has " +
                          std::to_string(M.m.nq) + ")");
}

const double *vec_ptr(const arr &a, py::ssize_t n, const char *what) {
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(std::string(what) + ": expected shape (" + std::to_string(n) + ",)");
  return a.data();
}

// ---- rollouts -------------------------------------------------------------------------------

enum { HOLD_ZERO = WMR_HOLD_ZERO, HOLD_LINEAR = WMR_HOLD_LINEAR, NMETRICS = 6 };

// Where one run writes its rows: raw pointers into arrays allocated (with the GIL) before the run.
// The scalar observables (lib/wmr.h's WMR_OBSERVABLES): names, units, meanings, wmr_data offsets.
#define OBS_NAME_(field, unit, in_csv, meaning) #field,
#define OBS_UNIT_(field, unit, in_csv, meaning) unit,
#define OBS_DOC_(field, unit, in_csv, meaning) meaning,
#define OBS_OFF_(field, unit, in_csv, meaning) offsetof(wmr_data, field),
constexpr const char *kObsName[] = {WMR_OBSERVABLES(OBS_NAME_)};
constexpr const char *kObsUnit[] = {WMR_OBSERVABLES(OBS_UNIT_)};
constexpr const char *kObsDoc[] = {WMR_OBSERVABLES(OBS_DOC_)};
constexpr size_t kObsOff[] = {WMR_OBSERVABLES(OBS_OFF_)};
#undef OBS_NAME_
#undef OBS_UNIT_
#undef OBS_DOC_
#undef OBS_OFF_
double obs_value(const wmr_data &d, int k) {
  double v;
  std::memcpy(&v, reinterpret_cast<const char *>(&d) + kObsOff[k], sizeof v);
  return v;
}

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

// the terrains
void bind_terrain(py::module_ &mod) {
  py::class_<Terrain>(mod, "Terrain");
  mod.def("plane", [](double z0, double sx, double sy) {
    auto t = std::make_shared<wmr_terrain>();
    if (wmr_terrain_plane(t.get(), z0, sx, sy) != WMR_OK) throw py::value_error("plane: non-finite height or slope");
    return Terrain{t};
  });

}

// Model and its constructors
void bind_model(py::module_ &mod) {
  py::class_<Model>(mod, "Model", py::dynamic_attr())
      .def_property_readonly("kind", [](const Model &M) { return M.m.kind; })
      .def_property_readonly("nq", [](const Model &M) { return M.m.nq; })
      .def_property_readonly("nh", [](const Model &M) { return M.m.nh; })
      .def_property_readonly("nc", [](const Model &M) { return M.m.nc; })
      .def_property_readonly("nu", [](const Model &M) { return M.m.nu; })
      .def_property_readonly("ncontact", [](const Model &M) { return M.m.ncontact; })
      .def_property_readonly("np", [](const Model &M) { return M.m.np; })
      .def_property("dt", [](const Model &M) { return M.m.dt; }, [](Model &M, double v) { M.m.dt = v; })
      .def_property("position_iterations", [](const Model &M) { return M.m.position_iterations; },
                    [](Model &M, int v) { M.m.position_iterations = v; })
      .def_property("velocity_projection", [](const Model &M) { return M.m.velocity_projection; },
                    [](Model &M, int v) { M.m.velocity_projection = v; })
      .def_property("singular_tol", [](const Model &M) { return M.m.singular_tol; },
                    [](Model &M, double v) { M.m.singular_tol = v; })
      .def_property("max_tilt", [](const Model &M) { return M.m.max_tilt; }, [](Model &M, double v) { M.m.max_tilt = v; })
      .def_property("input_hold", [](const Model &M) { return M.m.input_hold; }, [](Model &M, int v) { M.m.input_hold = v; })
      .def_property_readonly("param_array", [](py::object self) {
        Model &M = self.cast<Model &>();
        return view(M.m.param, {M.m.np}, self);
      })
      .def_property_readonly("param_names", [](const Model &M) {
        std::vector<std::string> v;
        for (int i = 0; i < M.m.np; i++) v.emplace_back(wmr_param_name(&M.m, i));
        return v;
      })
      .def_property_readonly("coord_names", [](const Model &M) {
        std::vector<std::string> v;
        for (int i = 0; i < M.m.nq; i++) v.emplace_back(wmr_coord_name(&M.m, i));
        return v;
      })
      .def_property_readonly("input_names", [](const Model &M) {
        std::vector<std::string> v;
        for (int i = 0; i < M.m.nu; i++) v.emplace_back(wmr_input_name(&M.m, i));
        return v;
      })
      .def_property_readonly("input_coords", [](const Model &M) {
        std::vector<int> v;
        for (int i = 0; i < M.m.nu; i++) v.push_back(wmr_input_coord(&M.m, i));
        return v;
      })
      .def("check", [](const Model &M) { return (int)wmr_model_check(&M.m); })
      .def("copy", [](const Model &M) { return M; });

  auto make_model = [](bool robot, const Terrain &T, py::object param) {
    Model M;
    M.terrain = T.t;
    const double *p = nullptr;
    arr a;
    if (!param.is_none()) {
      a = arr(param);
      p = a.data();
    }
    std::memset(&M.m, 0, sizeof M.m);
    wmr_status s = robot ? wmr_model_robot(&M.m, T.t.get(), nullptr) : wmr_model_wheel(&M.m, T.t.get(), nullptr);
    if (s == WMR_OK && p) {
      vec_ptr(a, M.m.np, "param");
      s = robot ? wmr_model_robot(&M.m, T.t.get(), p) : wmr_model_wheel(&M.m, T.t.get(), p);
    }
    if (s != WMR_OK) throw py::value_error(std::string("model: ") + wmr_status_name(s) + " (a parameter out of its range?)");
    return M;
  };
  mod.def("model_robot", [make_model](const Terrain &T, py::object p) { return make_model(true, T, p); });
  mod.def("model_wheel", [make_model](const Terrain &T, py::object p) { return make_model(false, T, p); });

}

// Data, and the scalar observables (wmr.OBSERVABLES)
void bind_data(py::module_ &mod) {
  py::class_<Data> data_cls(mod, "Data", py::dynamic_attr());
  data_cls
      .def(py::init([](const Model &M, const arr &q, const arr &qd) {
        Data D = make_data(M.m, wmr_data{});
        wmr_status s = wmr_data_reset(&M.m, &D.d, vec_ptr(q, M.m.nq, "q"), vec_ptr(qd, M.m.nq, "qd"));
        if (s != WMR_OK) throw py::value_error(std::string("data: ") + wmr_status_name(s));
        return D;
      }))
      .def_property("t", [](const Data &D) { return D.d.t; }, [](Data &D, double v) { D.d.t = v; })
      .def_property("step", [](const Data &D) { return D.d.step; }, [](Data &D, long long v) { D.d.step = v; })
      .def_property_readonly("q_array", [](py::object self) { Data &D = self.cast<Data &>(); return view(D.d.q, {D.nq}, self); })
      .def_property_readonly("qd_array", [](py::object self) { Data &D = self.cast<Data &>(); return view(D.d.qd, {D.nq}, self); })
      .def_property_readonly("qdd_array", [](py::object self) { Data &D = self.cast<Data &>(); return view(D.d.qdd, {D.nq}, self); })
      .def_property_readonly("lambda_", [](py::object self) { Data &D = self.cast<Data &>(); return view(D.d.lambda, {D.nc}, self); })
      .def_property_readonly("u_array", [](py::object self) { Data &D = self.cast<Data &>(); return view(D.d.u, {D.nu}, self); })
      .def_property_readonly("u_end_array", [](py::object self) { Data &D = self.cast<Data &>(); return view(D.d.u_end, {D.nu}, self); })
      .def_property_readonly("contact", [](py::object self) { Data &D = self.cast<Data &>(); return view(&D.d.contact[0][0], {D.ncontact, 3}, self); })
      .def_property_readonly("center", [](py::object self) { Data &D = self.cast<Data &>(); return view(&D.d.center[0][0], {D.ncontact, 3}, self); })
      .def_property_readonly("slip", [](py::object self) { Data &D = self.cast<Data &>(); return view(&D.d.slip[0][0], {D.ncontact, 3}, self); })
      .def_property_readonly("jet", [](py::object self) { Data &D = self.cast<Data &>(); return view(&D.d.jet[0][0], {D.ncontact, WMR_JET_N}, self); })
      .def_property("status", [](const Data &D) { return D.d.status; }, [](Data &D, int v) { D.d.status = v; })
      .def_property_readonly("nfault", [](const Data &D) { return D.d.nfault; })
      .def_property_readonly("nq", [](const Data &D) { return D.nq; })
      .def_property_readonly("kind", [](const Data &D) { return D.kind; })
      .def("copy", [](const Data &D) { return D; });
  py::tuple obs((size_t)WMR_NOBS);
  for (int k = 0; k < WMR_NOBS; k++) {
    data_cls.def_property_readonly(kObsName[k], [k](const Data &D) { return obs_value(D.d, k); }, kObsDoc[k]);
    obs[k] = py::make_tuple(kObsName[k], kObsUnit[k], kObsDoc[k]);
  }
  mod.attr("OBSERVABLES") = obs;  // (name, unit, meaning) of each scalar observable

}

// the C calls
void bind_calls(py::module_ &mod) {
  // The C calls, each returning the wmr_status as an int (wmr/__init__.py raises).
  mod.def("step", [](const Model &M, Data &D) { need_same(M, D); return (int)wmr_step(&M.m, &D.d); });
  mod.def("forward", [](const Model &M, Data &D) { need_same(M, D); return (int)wmr_forward(&M.m, &D.d); });
  mod.def("observe", [](const Model &M, Data &D) { need_same(M, D); return (int)wmr_observe(&M.m, &D.d); });
  mod.def("consistent_rates", [](const Model &M, Data &D, std::vector<int> given) {
    need_same(M, D);
    return (int)wmr_consistent_rates(&M.m, &D.d, given.data(), (int)given.size());
  });
  mod.def("applied_force", [](const Model &M, const Data &D) {
    need_same(M, D);
    py::array_t<double> Q(M.m.nq);
    int s = (int)wmr_applied_force(&M.m, &D.d, Q.mutable_data());
    return py::make_tuple(s, Q);
  });
  mod.def("robot_place", [](const Model &M, double xc, double yc, double gamma, py::object joints) {
    py::array_t<double> q(M.m.nq);
    arr j;
    const double *jp = nullptr;
    if (!joints.is_none()) {
      j = arr(joints);
      jp = vec_ptr(j, 6, "joints");
    }
    int s = (int)wmr_robot_place(&M.m, xc, yc, gamma, jp, q.mutable_data());
    return py::make_tuple(s, q);
  });
  mod.def("solve_closure", [](const Model &M, const arr &q0, std::vector<int> unknown) {
    py::array_t<double> q(M.m.nq);
    std::memcpy(q.mutable_data(), vec_ptr(q0, M.m.nq, "q"), sizeof(double) * (size_t)M.m.nq);
    int s = (int)wmr_solve_closure(&M.m, q.mutable_data(), unknown.data(), (int)unknown.size());
    return py::make_tuple(s, q);
  });

}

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

// scenarios
void bind_scenarios(py::module_ &mod) {
  // Scenarios: the plant runner's open (wmr-sim's), with "KEY=VALUE" overrides.
  py::class_<Scenario>(mod, "Scenario")
      .def_property_readonly("model", [](const Scenario &S) {
        Model M;
        M.m = S.h->su.model;
        M.terrain = std::shared_ptr<const wmr_terrain>(S.h, &S.h->su.terrain);
        return M;
      })
      .def_property_readonly("data0", [](const Scenario &S) { return make_data(S.h->su.model, S.h->su.data0); })
      .def_property_readonly("terrain", [](const Scenario &S) {
        return Terrain{std::shared_ptr<const wmr_terrain>(S.h, &S.h->su.terrain)};
      })
      .def_property_readonly("steps", [](const Scenario &S) { return S.h->su.steps; })
      .def_property_readonly("duration", [](const Scenario &S) { return S.h->su.duration; })
      .def_property_readonly("every", [](const Scenario &S) { return S.h->every; })
      .def_property_readonly("model_name", [](const Scenario &S) { return std::string(S.h->su.model_name); })
      // the hold the scenario asks for its own inputs (inputs.hold), which wmr-sim applies; the
      // model keeps the zero hold, as the setup leaves it to the runner
      .def_property_readonly("input_hold", [](const Scenario &S) { return S.h->su.input_hold; })
      // the scenario's inputs at the times t (rig/runtime/inputs.c): (len(t) x nu)
      .def("inputs", [](const Scenario &S, const arr &t) {
        if (t.ndim() != 1) throw py::value_error("t: expected a 1-D array of times");
        const int nu = S.h->su.ninputs;
        py::array_t<double> u({t.shape(0), (py::ssize_t)nu});
        double *up = u.mutable_data();
        for (py::ssize_t i = 0; i < t.shape(0); i++) wmr_inputs_eval(S.h->su.inputs, nu, t.data()[i], up + i * nu);
        return u;
      });
  mod.def("load", [](const std::string &path, std::vector<std::string> sets) {
    auto h = std::make_shared<ScenarioHolder>();
    std::vector<const char *> sp;
    for (auto &s : sets) sp.push_back(s.c_str());
    wmr_plant_opts o{};
    o.scenario = path.c_str();
    o.sets = sp.data();
    o.nsets = (int)sp.size();
    o.check_every = 1;
    char err[1024] = "";
    if (wmr_plant_open(&h->scn, &h->su, &o, &h->every, err, sizeof err) != 0) throw py::value_error(err);
    h->open = true;
    return Scenario{h};
  });
}

}  // namespace

PYBIND11_MODULE(_wmr, mod) {
  mod.doc() = "wmr's C library (low level; use the wmr package)";
  mod.attr("MAX_NU") = WMR_MAX_NU;

  mod.def("status_name", [](int s) { return std::string(wmr_status_name((wmr_status)s)); });

  bind_terrain(mod);
  bind_model(mod);
  bind_data(mod);
  bind_calls(mod);
  bind_rollouts(mod);
  bind_scenarios(mod);
}
