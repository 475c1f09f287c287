/* FMI 2.0 co-simulation front end of the plant (fmu_plant.h). Model exchange is not offered
 * (modelDescription.xml has only <CoSimulation>): its functions exist, as every FMI 2 binary must
 * export them, and return fmi2Error. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_plant.h"
#include "fmu_token.h" /* WMR_FMU_TOKEN, WMR_FMU_LOG_*: written with modelDescription.xml (fmu/gen_fmu.py) */

typedef struct {
  fmu_plant *p;
  fmi2CallbackFunctions cb;
  char name[256];
} inst2;

static fmi2Status error_cb(const fmi2CallbackFunctions *cb, const char *name, const char *fn, const char *msg) {
  if (cb && cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, WMR_FMU_LOG_ERROR, "%s: %s", fn, msg);
  return fmi2Error;
}
/* NULL-safe: the calls that refuse whatever their arguments pass their instance unchecked */
static fmi2Status error(inst2 *c, const char *fn, const char *msg) { return c ? error_cb(&c->cb, c->name, fn, msg) : fmi2Error; }
static fmi2Status perr(inst2 *c, const char *fn) { return error(c, fn, fmu_plant_error(c->p)); }

/* Every call that reads its instance starts with INSTANCE: a NULL one is refused silently (the
   callbacks are in the instance). */
#define INSTANCE(comp) \
  inst2 *c = (comp);   \
  if (!c) return fmi2Error
static fmi2Status null_arg(inst2 *c, const char *fn, const char *arg, const char *count, size_t n) {
  char msg[160];
  if (count) snprintf(msg, sizeof msg, "%s is NULL with %s = %zu", arg, count, n);
  else snprintf(msg, sizeof msg, "%s is NULL", arg);
  return error(c, fn, msg);
}
/* A pointer the call reads or writes through; an array of n elements, which may be NULL when empty. */
#define NEED(ptr) \
  do { if (!(ptr)) return null_arg(c, __func__, #ptr, NULL, 0); } while (0)
#define NEED_N(ptr, n) \
  do { if ((n) > 0 && !(ptr)) return null_arg(c, __func__, #ptr, #n, (n)); } while (0)
/* The value references and the values of a getter or setter */
#define NEED_VALUES() \
  NEED_N(vr, nvr);    \
  NEED_N(value, nvr)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]) {
  INSTANCE(comp);
  NEED_N(categories, nCategories);
  (void)loggingOn;
  return fmi2OK; /* errors are always logged; there is nothing else to log */
}

/* fmuResourceLocation is a file URI (file:///dir, file:/dir, file://localhost/dir): the path,
   percent-decoded; -1 for any other kind of URI. */
static int uri_path(const char *uri, char *out, size_t outlen) {
  const char *s = NULL;
  if (strncmp(uri, "file://localhost/", 17) == 0) s = uri + 16;
  else if (strncmp(uri, "file:///", 8) == 0) s = uri + 7;
  else if (strncmp(uri, "file:/", 6) == 0) s = uri + 5;
  if (!s) return -1;
  size_t n = 0;
  for (; *s; s++) {
    int ch = (unsigned char)*s;
    if (ch == '%') {
      unsigned v;
      if (sscanf(s + 1, "%2x", &v) != 1 || !s[1] || !s[2]) return -1;
      ch = (int)v;
      s += 2;
    }
    if (n + 1 >= outlen || ch == 0) return -1;
    out[n++] = (char)ch;
  }
  out[n] = 0;
  return 0;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID, fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible, fmi2Boolean loggingOn) {
  (void)visible, (void)loggingOn;
  const char *name = instanceName ? instanceName : "";
  if (fmuType != fmi2CoSimulation) {
    error_cb(functions, name, "fmi2Instantiate", "wmr_robot is a co-simulation FMU only");
    return NULL;
  }
  if (!fmuGUID || strcmp(fmuGUID, WMR_FMU_TOKEN) != 0) {
    error_cb(functions, name, "fmi2Instantiate", "fmuGUID does not match this binary's (" WMR_FMU_TOKEN ")");
    return NULL;
  }
  char dir[4096];
  if (!fmuResourceLocation || uri_path(fmuResourceLocation, dir, sizeof dir) != 0) {
    error_cb(functions, name, "fmi2Instantiate", "fmuResourceLocation must be a file: URI of the FMU's resources/ folder");
    return NULL;
  }
  inst2 *c = calloc(1, sizeof *c);
  if (!c) {
    error_cb(functions, name, "fmi2Instantiate", "out of memory");
    return NULL;
  }
  if (functions) c->cb = *functions;
  snprintf(c->name, sizeof c->name, "%s", name);
  char err[1024];
  c->p = fmu_plant_new(dir, err, sizeof err);
  if (!c->p) {
    error(c, "fmi2Instantiate", err);
    free(c);
    return NULL;
  }
  return c;
}

void fmi2FreeInstance(fmi2Component comp) {
  inst2 *c = comp;
  if (!c) return;
  fmu_plant_free(c->p);
  free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  INSTANCE(comp);
  (void)toleranceDefined, (void)tolerance, (void)stopTimeDefined, (void)stopTime;
  if (startTime != 0.0) return error(c, "fmi2SetupExperiment", "startTime must be 0 (the scenario's initial state is at t = 0)");
  return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp) {
  INSTANCE(comp);
  return fmu_plant_enter_init(c->p) == 0 ? fmi2OK : perr(c, "fmi2EnterInitializationMode");
}
fmi2Status fmi2ExitInitializationMode(fmi2Component comp) {
  INSTANCE(comp);
  return fmu_plant_exit_init(c->p) == 0 ? fmi2OK : perr(c, "fmi2ExitInitializationMode");
}
fmi2Status fmi2Terminate(fmi2Component comp) {
  INSTANCE(comp);
  fmu_plant_set_mode(c->p, FMU_MODE_TERMINATED);
  return fmi2OK;
}
fmi2Status fmi2Reset(fmi2Component comp) {
  INSTANCE(comp);
  return fmu_plant_reset(c->p) == 0 ? fmi2OK : perr(c, "fmi2Reset");
}

/* The FMI 2 description leaves the independent variable out (fmu/gen_fmu.py, xml2): its value
   reference is not one of this FMU's, though the core (shared with FMI 3) has it. */
static fmi2Status no_time(inst2 *c, const char *fn) {
  return error(c, fn, "no Real variable with value reference 0: the FMI 2 description has no time variable "
                      "(fmi2GetRealStatus(fmi2LastSuccessfulTime) gives the plant's time)");
}

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  INSTANCE(comp);
  NEED_VALUES();
  for (size_t i = 0; i < nvr; i++) {
    if (vr[i] == FMU_VR_TIME) return no_time(c, "fmi2GetReal");
    if (fmu_plant_get_f64(c->p, vr[i], &value[i]) != 0) return perr(c, "fmi2GetReal");
  }
  return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
  INSTANCE(comp);
  NEED_VALUES();
  for (size_t i = 0; i < nvr; i++) {
    int v = 0;
    if (fmu_plant_get_i32(c->p, vr[i], &v) != 0) return perr(c, "fmi2GetInteger");
    value[i] = v;
  }
  return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
  INSTANCE(comp);
  NEED_VALUES();
  return nvr == 0 ? fmi2OK : error(c, "fmi2GetBoolean", "the model has no Boolean variables");
}
fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
  INSTANCE(comp);
  NEED_VALUES();
  for (size_t i = 0; i < nvr; i++)
    if (fmu_plant_get_str(c->p, vr[i], &value[i]) != 0) return perr(c, "fmi2GetString");
  return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
  INSTANCE(comp);
  NEED_VALUES();
  for (size_t i = 0; i < nvr; i++) {
    if (vr[i] == FMU_VR_TIME) return no_time(c, "fmi2SetReal");
    if (fmu_plant_set_f64(c->p, vr[i], value[i]) != 0) return perr(c, "fmi2SetReal");
  }
  return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
  INSTANCE(comp);
  NEED_VALUES();
  return nvr == 0 ? fmi2OK : error(c, "fmi2SetInteger", "the model has no settable Integer variables");
}
fmi2Status fmi2SetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
  INSTANCE(comp);
  NEED_VALUES();
  return nvr == 0 ? fmi2OK : error(c, "fmi2SetBoolean", "the model has no Boolean variables");
}
fmi2Status fmi2SetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
  INSTANCE(comp);
  NEED_VALUES();
  return nvr == 0 ? fmi2OK : error(c, "fmi2SetString", "the model has no settable String variables");
}

fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *state) {
  INSTANCE(comp);
  NEED(state);
  fmu_state *s = fmu_state_get(c->p, *state);
  if (!s) return error(c, "fmi2GetFMUstate", "out of memory");
  *state = s;
  return fmi2OK;
}
fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate state) {
  INSTANCE(comp);
  NEED(state);
  return fmu_state_set(c->p, state) == 0 ? fmi2OK : perr(c, "fmi2SetFMUstate");
}
fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *state) {
  INSTANCE(comp);
  if (state) {
    fmu_state_free(*state);
    *state = NULL;
  }
  return fmi2OK;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate state, size_t *size) {
  INSTANCE(comp);
  NEED(size);
  (void)state;
  *size = fmu_state_size();
  return fmi2OK;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
  INSTANCE(comp);
  NEED(state);
  if (size != fmu_state_size()) return error(c, "fmi2SerializeFMUstate", "buffer size is not fmi2SerializedFMUstateSize's");
  NEED_N(bytes, size);
  memcpy(bytes, state, size);
  return fmi2OK;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
  INSTANCE(comp);
  NEED_N(bytes, size);
  NEED(state);
  fmu_state *s = NULL;
  if (fmu_state_from_bytes(c->p, bytes, size, &s) != 0) return perr(c, "fmi2DeSerializeFMUstate");
  *state = s;
  return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component comp, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference k[],
                                        size_t nk, const fmi2Real dk[], fmi2Real du[]) {
  (void)u, (void)nu, (void)k, (void)nk, (void)dk, (void)du;
  return error(comp, "fmi2GetDirectionalDerivative", "not provided (providesDirectionalDerivative is false)");
}

#define NO_ME(CALL) return error(comp, CALL, "co-simulation only: no model exchange")
fmi2Status fmi2EnterEventMode(fmi2Component comp) { NO_ME("fmi2EnterEventMode"); }
fmi2Status fmi2NewDiscreteStates(fmi2Component comp, fmi2EventInfo *info) {
  (void)info;
  NO_ME("fmi2NewDiscreteStates");
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component comp) { NO_ME("fmi2EnterContinuousTimeMode"); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component comp, fmi2Boolean noSetFMUStatePriorToCurrentPoint, fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation) {
  (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
  NO_ME("fmi2CompletedIntegratorStep");
}
fmi2Status fmi2SetTime(fmi2Component comp, fmi2Real time) {
  (void)time;
  NO_ME("fmi2SetTime");
}
fmi2Status fmi2SetContinuousStates(fmi2Component comp, const fmi2Real x[], size_t nx) {
  (void)x, (void)nx;
  NO_ME("fmi2SetContinuousStates");
}
fmi2Status fmi2GetDerivatives(fmi2Component comp, fmi2Real dx[], size_t nx) {
  (void)dx, (void)nx;
  NO_ME("fmi2GetDerivatives");
}
fmi2Status fmi2GetEventIndicators(fmi2Component comp, fmi2Real z[], size_t nz) {
  (void)z, (void)nz;
  NO_ME("fmi2GetEventIndicators");
}
fmi2Status fmi2GetContinuousStates(fmi2Component comp, fmi2Real x[], size_t nx) {
  (void)x, (void)nx;
  NO_ME("fmi2GetContinuousStates");
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component comp, fmi2Real x[], size_t nx) {
  (void)x, (void)nx;
  NO_ME("fmi2GetNominalsOfContinuousStates");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
  (void)vr, (void)nvr, (void)order, (void)value;
  return error(comp, "fmi2SetRealInputDerivatives", "not provided (canInterpolateInputs is false: the inputs are held)");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
  (void)vr, (void)nvr, (void)order, (void)value;
  return error(comp, "fmi2GetRealOutputDerivatives", "not provided (maxOutputDerivativeOrder is 0)");
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
  INSTANCE(comp);
  (void)noSetFMUStatePriorToCurrentPoint;
  double last_ok; /* = the plant's time, which fmi2GetRealStatus(fmi2LastSuccessfulTime) reports */
  if (fmu_plant_do_step(c->p, currentCommunicationPoint, communicationStepSize, &last_ok) != 0) return perr(c, "fmi2DoStep");
  return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component comp) {
  return error(comp, "fmi2CancelStep", "fmi2DoStep never returns fmi2Pending: there is nothing to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Status *value) {
  (void)s, (void)value;
  return error(comp, "fmi2GetStatus", "no asynchronous steps");
}
fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *value) {
  INSTANCE(comp);
  if (s != fmi2LastSuccessfulTime) return error(c, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime");
  NEED(value);
  *value = fmu_plant_time(c->p);
  return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Integer *value) {
  (void)s, (void)value;
  return error(comp, "fmi2GetIntegerStatus", "no integer status");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Boolean *value) {
  INSTANCE(comp);
  if (s != fmi2Terminated) return error(c, "fmi2GetBooleanStatus", "only fmi2Terminated");
  NEED(value);
  *value = fmi2False;
  return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component comp, const fmi2StatusKind s, fmi2String *value) {
  (void)s, (void)value;
  return error(comp, "fmi2GetStringStatus", "no string status");
}
