/* FMI 3.0 co-simulation front end of the plant (fmu_plant.h). Model exchange and scheduled
 * execution are not offered (modelDescription.xml has only <CoSimulation>): their functions
 * exist, as the standard requires of every binary, and return fmi3Error. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_plant.h"
#include "fmu_token.h" /* WMR_FMU_TOKEN, WMR_FMU_LOG_*: written with modelDescription.xml (fmu/gen_fmu.py) */

typedef struct {
  fmu_plant *p;
  fmi3LogMessageCallback log;
  fmi3InstanceEnvironment env;
  char name[256];
} inst3;

static fmi3Status error(inst3 *c, const char *fn, const char *msg) {
  if (c && c->log) {
    char line[1400];
    snprintf(line, sizeof line, "%s: %s", fn, msg);
    c->log(c->env, fmi3Error, WMR_FMU_LOG_ERROR, line);
  }
  return fmi3Error;
}
static fmi3Status perr(inst3 *c, const char *fn) { return error(c, fn, fmu_plant_error(c->p)); }

/* Every call that reads its instance starts with INSTANCE: a NULL one is refused silently (the
   logger is in the instance); the calls that refuse whatever their arguments pass it to error(),
   which takes NULL. */
#define INSTANCE(instance) \
  inst3 *c = (instance);   \
  if (!c) return fmi3Error
static fmi3Status null_arg(inst3 *c, const char *fn, const char *arg, const char *count, size_t n) {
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
  NEED_N(values, nValues)

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories, const fmi3String categories[]) {
  INSTANCE(instance);
  NEED_N(categories, nCategories);
  (void)loggingOn;
  return fmi3OK; /* errors are always logged; there is nothing else to log */
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
                                          fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
  (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
  if (logMessage) logMessage(instanceEnvironment, fmi3Error, WMR_FMU_LOG_ERROR, "wmr_robot is a co-simulation FMU only");
  return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
                                               fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
  (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn, (void)clockUpdate,
      (void)lockPreemption, (void)unlockPreemption;
  if (logMessage) logMessage(instanceEnvironment, fmi3Error, WMR_FMU_LOG_ERROR, "wmr_robot is a co-simulation FMU only");
  return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
                                         fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
  (void)visible, (void)loggingOn, (void)earlyReturnAllowed, (void)requiredIntermediateVariables, (void)intermediateUpdate;
  inst3 tmp = {.log = logMessage, .env = instanceEnvironment};
  if (eventModeUsed || nRequiredIntermediateVariables) {
    error(&tmp, "fmi3InstantiateCoSimulation", "event mode and intermediate variables are not supported");
    return NULL;
  }
  if (!instantiationToken || strcmp(instantiationToken, WMR_FMU_TOKEN) != 0) {
    error(&tmp, "fmi3InstantiateCoSimulation", "instantiationToken does not match this binary's (" WMR_FMU_TOKEN ")");
    return NULL;
  }
  if (!resourcePath) {
    error(&tmp, "fmi3InstantiateCoSimulation", "no resourcePath: the scenario and the DEM are in the FMU's resources/");
    return NULL;
  }
  inst3 *c = calloc(1, sizeof *c);
  if (!c) {
    error(&tmp, "fmi3InstantiateCoSimulation", "out of memory");
    return NULL;
  }
  *c = tmp;
  snprintf(c->name, sizeof c->name, "%s", instanceName ? instanceName : "");
  char err[1024];
  c->p = fmu_plant_new(resourcePath, err, sizeof err);
  if (!c->p) {
    error(c, "fmi3InstantiateCoSimulation", err);
    free(c);
    return NULL;
  }
  return c;
}

void fmi3FreeInstance(fmi3Instance instance) {
  inst3 *c = instance;
  if (!c) return;
  fmu_plant_free(c->p);
  free(c);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
  INSTANCE(instance);
  (void)toleranceDefined, (void)tolerance, (void)stopTimeDefined, (void)stopTime;
  if (startTime != 0.0) return error(c, "fmi3EnterInitializationMode", "startTime must be 0 (the scenario's initial state is at t = 0)");
  return fmu_plant_enter_init(c->p) == 0 ? fmi3OK : perr(c, "fmi3EnterInitializationMode");
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
  INSTANCE(instance);
  return fmu_plant_exit_init(c->p) == 0 ? fmi3OK : perr(c, "fmi3ExitInitializationMode");
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { return error(instance, "fmi3EnterEventMode", "no event mode"); }

fmi3Status fmi3Terminate(fmi3Instance instance) {
  INSTANCE(instance);
  fmu_plant_set_mode(c->p, FMU_MODE_TERMINATED);
  return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
  INSTANCE(instance);
  return fmu_plant_reset(c->p) == 0 ? fmi3OK : perr(c, "fmi3Reset");
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[], size_t nValues) {
  INSTANCE(instance);
  if (nValues != nvr) return error(c, "fmi3GetFloat64", "nValues != nValueReferences (no array variables)");
  NEED_VALUES();
  for (size_t i = 0; i < nvr; i++)
    if (fmu_plant_get_f64(c->p, vr[i], &values[i]) != 0) return perr(c, "fmi3GetFloat64");
  return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 values[], size_t nValues) {
  INSTANCE(instance);
  if (nValues != nvr) return error(c, "fmi3SetFloat64", "nValues != nValueReferences (no array variables)");
  NEED_VALUES();
  for (size_t i = 0; i < nvr; i++)
    if (fmu_plant_set_f64(c->p, vr[i], values[i]) != 0) return perr(c, "fmi3SetFloat64");
  return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[], size_t nValues) {
  INSTANCE(instance);
  if (nValues != nvr) return error(c, "fmi3GetInt32", "nValues != nValueReferences (no array variables)");
  NEED_VALUES();
  for (size_t i = 0; i < nvr; i++) {
    int v = 0;
    if (fmu_plant_get_i32(c->p, vr[i], &v) != 0) return perr(c, "fmi3GetInt32");
    values[i] = v;
  }
  return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3String values[], size_t nValues) {
  INSTANCE(instance);
  if (nValues != nvr) return error(c, "fmi3GetString", "nValues != nValueReferences (no array variables)");
  NEED_VALUES();
  for (size_t i = 0; i < nvr; i++)
    if (fmu_plant_get_str(c->p, vr[i], &values[i]) != 0) return perr(c, "fmi3GetString");
  return fmi3OK;
}

/* The types the model has no variables of: any value reference is unknown (nvr == 0 is a no-op). */
#define NO_GET(NAME, T)                                                                                              \
  fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, T values[], size_t nValues) {   \
    INSTANCE(instance);                                                                                              \
    NEED_VALUES();                                                                                                   \
    return nvr == 0 ? fmi3OK : error(c, #NAME, "the model has no variables of this type");                          \
  }
#define NO_SET(NAME, T)                                                                                                \
  fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const T values[], size_t nValues) { \
    INSTANCE(instance);                                                                                                \
    NEED_VALUES();                                                                                                     \
    return nvr == 0 ? fmi3OK : error(c, #NAME, "the model has no settable variables of this type");                   \
  }
NO_GET(fmi3GetFloat32, fmi3Float32)
NO_GET(fmi3GetInt8, fmi3Int8)
NO_GET(fmi3GetUInt8, fmi3UInt8)
NO_GET(fmi3GetInt16, fmi3Int16)
NO_GET(fmi3GetUInt16, fmi3UInt16)
NO_GET(fmi3GetUInt32, fmi3UInt32)
NO_GET(fmi3GetInt64, fmi3Int64)
NO_GET(fmi3GetUInt64, fmi3UInt64)
NO_GET(fmi3GetBoolean, fmi3Boolean)
NO_SET(fmi3SetFloat32, fmi3Float32)
NO_SET(fmi3SetInt8, fmi3Int8)
NO_SET(fmi3SetUInt8, fmi3UInt8)
NO_SET(fmi3SetInt16, fmi3Int16)
NO_SET(fmi3SetUInt16, fmi3UInt16)
NO_SET(fmi3SetInt32, fmi3Int32)
NO_SET(fmi3SetUInt32, fmi3UInt32)
NO_SET(fmi3SetInt64, fmi3Int64)
NO_SET(fmi3SetUInt64, fmi3UInt64)
NO_SET(fmi3SetBoolean, fmi3Boolean)
NO_SET(fmi3SetString, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues) {
  INSTANCE(instance);
  NEED_VALUES();
  NEED_N(valueSizes, nValues);
  return nvr == 0 ? fmi3OK : error(c, "fmi3GetBinary", "the model has no Binary variables");
}
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
  INSTANCE(instance);
  NEED_VALUES();
  NEED_N(valueSizes, nValues);
  return nvr == 0 ? fmi3OK : error(c, "fmi3SetBinary", "the model has no Binary variables");
}
fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
  INSTANCE(instance);
  NEED_N(vr, nvr);
  NEED_N(values, nvr);
  return nvr == 0 ? fmi3OK : error(c, "fmi3GetClock", "the model has no clocks");
}
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
  INSTANCE(instance);
  NEED_N(vr, nvr);
  NEED_N(values, nvr);
  return nvr == 0 ? fmi3OK : error(c, "fmi3SetClock", "the model has no clocks");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr, size_t *n) {
  (void)vr, (void)n;
  return error(instance, "fmi3GetNumberOfVariableDependencies", "not provided (providesPerElementDependencies is false)");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
  (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents, (void)dependencyKinds,
      (void)nDependencies;
  return error(instance, "fmi3GetVariableDependencies", "not provided (providesPerElementDependencies is false)");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *state) {
  INSTANCE(instance);
  NEED(state);
  fmu_state *s = fmu_state_get(c->p, *state);
  if (!s) return error(c, "fmi3GetFMUState", "out of memory");
  *state = s;
  return fmi3OK;
}
fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state) {
  INSTANCE(instance);
  NEED(state);
  return fmu_state_set(c->p, state) == 0 ? fmi3OK : perr(c, "fmi3SetFMUState");
}
fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *state) {
  INSTANCE(instance);
  if (state) {
    fmu_state_free(*state);
    *state = NULL;
  }
  return fmi3OK;
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState state, size_t *size) {
  INSTANCE(instance);
  NEED(size);
  (void)state;
  *size = fmu_state_size();
  return fmi3OK;
}
fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState state, fmi3Byte serializedState[], size_t size) {
  INSTANCE(instance);
  NEED(state);
  if (size != fmu_state_size()) return error(c, "fmi3SerializeFMUState", "buffer size is not fmi3SerializedFMUStateSize's");
  NEED_N(serializedState, size);
  memcpy(serializedState, state, size);
  return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size, fmi3FMUState *state) {
  INSTANCE(instance);
  NEED_N(serializedState, size);
  NEED(state);
  fmu_state *s = NULL;
  if (fmu_state_from_bytes(c->p, serializedState, size, &s) != 0) return perr(c, "fmi3DeserializeFMUState");
  *state = s;
  return fmi3OK;
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
  (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity, (void)nSensitivity;
  return error(instance, "fmi3GetDirectionalDerivative", "not provided (providesDirectionalDerivatives is false)");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
  (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity, (void)nSensitivity;
  return error(instance, "fmi3GetAdjointDerivative", "not provided (providesAdjointDerivatives is false)");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
  return error(instance, "fmi3EnterConfigurationMode", "no structural parameters (dt and the terrain are fixed at export)");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
  return error(instance, "fmi3ExitConfigurationMode", "no structural parameters");
}

#define NO_CLOCK(CALL) return error(instance, CALL, "the model has no clocks")
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
  (void)vr, (void)nvr, (void)intervals, (void)qualifiers;
  NO_CLOCK("fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
  (void)vr, (void)nvr, (void)counters, (void)resolutions, (void)qualifiers;
  NO_CLOCK("fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[]) {
  (void)vr, (void)nvr, (void)shifts;
  NO_CLOCK("fmi3GetShiftDecimal");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[]) {
  (void)vr, (void)nvr, (void)counters, (void)resolutions;
  NO_CLOCK("fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 intervals[]) {
  (void)vr, (void)nvr, (void)intervals;
  NO_CLOCK("fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
  (void)vr, (void)nvr, (void)counters, (void)resolutions;
  NO_CLOCK("fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[]) {
  (void)vr, (void)nvr, (void)shifts;
  NO_CLOCK("fmi3SetShiftDecimal");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
  (void)vr, (void)nvr, (void)counters, (void)resolutions;
  NO_CLOCK("fmi3SetShiftFraction");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) { return error(instance, "fmi3EvaluateDiscreteStates", "no event mode"); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate, fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged, fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime) {
  (void)discreteStatesNeedUpdate, (void)terminateSimulation, (void)nominalsOfContinuousStatesChanged,
      (void)valuesOfContinuousStatesChanged, (void)nextEventTimeDefined, (void)nextEventTime;
  return error(instance, "fmi3UpdateDiscreteStates", "no event mode");
}

#define NO_ME(CALL) return error(instance, CALL, "co-simulation only: no model exchange")
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { NO_ME("fmi3EnterContinuousTimeMode"); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
  (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
  NO_ME("fmi3CompletedIntegratorStep");
}
fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
  (void)time;
  NO_ME("fmi3SetTime");
}
fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t nx) {
  (void)x, (void)nx;
  NO_ME("fmi3SetContinuousStates");
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 dx[], size_t nx) {
  (void)dx, (void)nx;
  NO_ME("fmi3GetContinuousStateDerivatives");
}
fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 z[], size_t nz) {
  (void)z, (void)nz;
  NO_ME("fmi3GetEventIndicators");
}
fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx) {
  (void)x, (void)nx;
  NO_ME("fmi3GetContinuousStates");
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nx) {
  (void)nominals, (void)nx;
  NO_ME("fmi3GetNominalsOfContinuousStates");
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nz) {
  (void)nz;
  NO_ME("fmi3GetNumberOfEventIndicators");
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nx) {
  (void)nx;
  NO_ME("fmi3GetNumberOfContinuousStates");
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) { return error(instance, "fmi3EnterStepMode", "no event mode"); }

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues) {
  (void)vr, (void)nvr, (void)orders, (void)values, (void)nValues;
  return error(instance, "fmi3GetOutputDerivatives", "not provided (maxOutputDerivativeOrder is 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
  INSTANCE(instance);
  (void)noSetFMUStatePriorToCurrentPoint;
  double last = 0.0;
  const int rc = fmu_plant_do_step(c->p, currentCommunicationPoint, communicationStepSize, &last);
  if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
  if (terminateSimulation) *terminateSimulation = fmi3False;
  if (earlyReturn) *earlyReturn = fmi3False;
  if (lastSuccessfulTime) *lastSuccessfulTime = last;
  return rc == 0 ? fmi3OK : perr(c, "fmi3DoStep");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference, fmi3Float64 activationTime) {
  (void)clockReference, (void)activationTime;
  return error(instance, "fmi3ActivateModelPartition", "co-simulation only: no scheduled execution");
}
