// wmr._wmr: the C library and the plant runner (rig/runtime/plant.h) under Python. Low level on purpose:
// the names, the argument checks that give one-line ValueErrors and PlantError live in
// wmr/__init__.py; this file owns the memory, the loops and the threads (never lib/): the objects
// and the C calls here, the rollouts in rollout.cpp (wmr_py.hpp: what both share).
//
// Linked against build/pic/libwmr.a and build/pic/librig.a, compiled with the release build's
// flags (make pic-libs), so that a rollout gives wmr-sim's bits.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "wmr_py.hpp"

namespace wmr_py {
namespace {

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

const double *vec_ptr(const arr &a, py::ssize_t n, const char *what) {
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(std::string(what) + ": expected shape (" + std::to_string(n) + ",)");
  return a.data();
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
}  // namespace wmr_py

PYBIND11_MODULE(_wmr, mod) {
  mod.doc() = "wmr's C library (low level; use the wmr package)";
  mod.attr("MAX_NU") = WMR_MAX_NU;

  mod.def("status_name", [](int s) { return std::string(wmr_status_name((wmr_status)s)); });

  using namespace wmr_py;
  bind_terrain(mod);
  bind_model(mod);
  bind_data(mod);
  bind_calls(mod);
  bind_rollouts(mod);
  bind_scenarios(mod);
}
