// wmr._wmr's shared part (python/src/): the Python-side objects over the C structs, their
// helpers, the scalar observables; _wmr.cpp binds them, rollout.cpp runs rollouts on them.
#ifndef WMR_PYTHON_WMR_PY_HPP
#define WMR_PYTHON_WMR_PY_HPP

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>  // in every file of the module: its vector arguments convert alike

#include <cstddef>
#include <cstring>
#include <memory>
#include <string>

#include "plant.h"  // C headers with their own extern "C"
#include "wmr.h"

namespace py = pybind11;
using arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace wmr_py {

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

inline Data make_data(const wmr_model &m, const wmr_data &d) {
  Data r;
  r.d = d;
  r.nq = m.nq;
  r.nc = m.nc;
  r.nu = m.nu;
  r.ncontact = m.ncontact;
  r.kind = m.kind;
  return r;
}

inline void need_same(const Model &M, const Data &D) {
  if (D.kind != M.m.kind || D.nq != M.m.nq)
    throw py::value_error("the data was made for another model kind (nq " + std::to_string(D.nq) + ", the model has " +
                          std::to_string(M.m.nq) + ")");
}

enum { HOLD_ZERO = WMR_HOLD_ZERO, HOLD_LINEAR = WMR_HOLD_LINEAR, NMETRICS = 6 };

// The scalar observables (lib/wmr.h's WMR_OBSERVABLES): names, units, meanings, wmr_data offsets.
#define OBS_NAME_(field, unit, in_csv, meaning) #field,
#define OBS_UNIT_(field, unit, in_csv, meaning) unit,
#define OBS_DOC_(field, unit, in_csv, meaning) meaning,
#define OBS_OFF_(field, unit, in_csv, meaning) offsetof(wmr_data, field),
inline constexpr const char *kObsName[] = {WMR_OBSERVABLES(OBS_NAME_)};
inline constexpr const char *kObsUnit[] = {WMR_OBSERVABLES(OBS_UNIT_)};
inline constexpr const char *kObsDoc[] = {WMR_OBSERVABLES(OBS_DOC_)};
inline constexpr size_t kObsOff[] = {WMR_OBSERVABLES(OBS_OFF_)};
#undef OBS_NAME_
#undef OBS_UNIT_
#undef OBS_DOC_
#undef OBS_OFF_
inline double obs_value(const wmr_data &d, int k) {
  double v;
  std::memcpy(&v, reinterpret_cast<const char *>(&d) + kObsOff[k], sizeof v);
  return v;
}

// the rollouts' functions (rollout.cpp): rollout, rollout_batch, c_loop
void bind_rollouts(py::module_ &mod);

}  // namespace wmr_py

#endif
