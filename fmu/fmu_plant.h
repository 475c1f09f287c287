/* The plant behind both FMI front ends (fmu/fmi3.c, fmu/fmi2.c): one instance = the scenario packed
 * in the FMU's resources/, its setup (terrain, model, the consistent initial state; rig/runtime/plant.h,
 * the same runner as wmr-sim), the parameters a tool has set, the inputs and the state. Nothing
 * here is global: instances are independent. Every function that can fail writes a one-line
 * message into the instance (fmu_plant_error) for the front end to pass to the tool's logger.
 *
 * The variables (value references, names, units, causality) are enumerated by fmu_var_at from the
 * model's metadata (generated/wmr_robot_meta.c); modelDescription.xml is written from that
 * enumeration (fmu/describe.c, fmu/gen_fmu.py), so the XML and the getters cannot disagree. */
#ifndef WMR_FMU_PLANT_H
#define WMR_FMU_PLANT_H

#include <stddef.h>

#include "wmr.h"

/* Value references. Each group is a base plus an index (the metadata's order). */
enum {
  FMU_VR_TIME = 0,
  FMU_VR_U = 1,          /* + input index: tau_1 .. tau_3 */
  FMU_VR_P = 100,        /* + parameter index (wmr_param_name) */
  FMU_VR_DT = 200,       /* the plant step, fixed at export */
  FMU_VR_TERRAIN = 201,  /* the terrain packed in resources/ (string) */
  FMU_VR_SCENARIO = 202, /* the scenario the FMU was exported from: its file name (string) */
  FMU_VR_Q = 1000,       /* + coordinate index */
  FMU_VR_QD = 2000,      /* + coordinate index */
  FMU_VR_CONTACT = 3000, /* + 9 contact + (xw, yw, zw, xc, yc, zc, slip_x, slip_y, slip_z) */
  FMU_VR_OBS = 4000,     /* + index in WMR_OBSERVABLES (lib/wmr.h): ke, pe, energy, ... */
  FMU_VR_STATUS = 4100   /* Int32: wmr_status of the last plant step */
};

enum { FMU_T_FLOAT64, FMU_T_INT32, FMU_T_STRING };
enum { FMU_C_INDEPENDENT, FMU_C_INPUT, FMU_C_PARAMETER, FMU_C_OUTPUT, FMU_C_LOCAL };
enum { FMU_V_CONSTANT, FMU_V_FIXED, FMU_V_TUNABLE, FMU_V_DISCRETE, FMU_V_CONTINUOUS };

typedef struct {
  unsigned vr;
  int type, causality, variability;
  char name[48];
  char unit[24];        /* the metadata's spelling ("N m", "kg m^2"); "" for none */
  char desc[200];
  int has_min;          /* a lower bound: the parameter must be >= min (GE) or > min (GT) */
  int min_strict;
  double min;
} fmu_var;

/* The k-th variable in the model description's order into *v: 1, or 0 past the last. */
int fmu_var_at(int k, fmu_var *v);
/* The variable with value reference vr into *v: 1, or 0 if there is none. */
int fmu_var_find(unsigned vr, fmu_var *v);

typedef struct fmu_plant fmu_plant;

/* Modes, as the front ends see them (the FMI state machine, co-simulation only). */
enum { FMU_MODE_INSTANTIATED, FMU_MODE_INIT, FMU_MODE_STEP, FMU_MODE_TERMINATED, FMU_MODE_ERROR };

/* A new instance from the scenario in resdir (the one *.toml there and its DEM, as fmu/gen_fmu.py
   packs them): NULL on failure with the message in err. */
fmu_plant *fmu_plant_new(const char *resdir, char *err, size_t errlen);
void fmu_plant_free(fmu_plant *p);
const char *fmu_plant_error(const fmu_plant *p);
int fmu_plant_mode(const fmu_plant *p);
void fmu_plant_set_mode(fmu_plant *p, int mode);

/* The FMI calls; 0 ok, -1 error (message in fmu_plant_error). */
int fmu_plant_enter_init(fmu_plant *p);
int fmu_plant_exit_init(fmu_plant *p);
/* Back to the state after fmu_plant_new: the scenario's parameters, its initial state. */
int fmu_plant_reset(fmu_plant *p);
int fmu_plant_get_f64(fmu_plant *p, unsigned vr, double *v);
int fmu_plant_set_f64(fmu_plant *p, unsigned vr, double v);
int fmu_plant_get_i32(fmu_plant *p, unsigned vr, int *v);
int fmu_plant_get_str(fmu_plant *p, unsigned vr, const char **v);
/* Advance from t to t + h: h must be a whole multiple n >= 1 of dt (|h / dt - n| <= FMU_STEP_TOL);
   n plant steps with the inputs held. On a plant error the state is the last valid one (after the
   last successful plant step); *last_ok its time. */
#define FMU_STEP_TOL 1e-6
int fmu_plant_do_step(fmu_plant *p, double t, double h, double *last_ok);
double fmu_plant_time(const fmu_plant *p);

/* FMU states: a copy of the plant's data, parameters and inputs (no pointers: serializable as
   bytes). */
typedef struct fmu_state fmu_state;
fmu_state *fmu_state_get(fmu_plant *p, fmu_state *reuse);
int fmu_state_set(fmu_plant *p, const fmu_state *s);
void fmu_state_free(fmu_state *s);
size_t fmu_state_size(void);
int fmu_state_from_bytes(fmu_plant *p, const void *bytes, size_t n, fmu_state **out);

#endif
