/* wmr-fmu-describe RESOURCES_DIR: the FMU's variables as the plant core enumerates them
 * (fmu_var_at), with the start values of an instance built from RESOURCES_DIR (the scenario's
 * parameters, its dt), one tab-separated line each:
 *     vr type causality variability name unit start min min_strict description
 * fmu/gen_fmu.py writes both modelDescription.xml files and the docs table from this. Exit 2 with
 * a one-line message when the scenario cannot be built. */
#include <stdio.h>

#include "fmu_plant.h"

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: wmr-fmu-describe RESOURCES_DIR\n");
    return 2;
  }
  char err[1024];
  fmu_plant *p = fmu_plant_new(argv[1], err, sizeof err);
  if (!p) {
    fprintf(stderr, "wmr-fmu-describe: %s\n", err);
    return 2;
  }
  static const char *const types[] = {"Float64", "Int32", "String"};
  static const char *const caus[] = {"independent", "input", "parameter", "output", "local"};
  static const char *const vars[] = {"constant", "fixed", "tunable", "discrete", "continuous"};
  fmu_var v;
  for (int k = 0; fmu_var_at(k, &v); k++) {
    char start[300] = "";
    if (v.causality == FMU_C_INPUT || v.causality == FMU_C_PARAMETER || v.variability == FMU_V_CONSTANT) {
      if (v.type == FMU_T_FLOAT64) {
        double x = 0;
        fmu_plant_get_f64(p, v.vr, &x);
        snprintf(start, sizeof start, "%.17g", x);
      } else if (v.type == FMU_T_STRING) {
        const char *s = "";
        fmu_plant_get_str(p, v.vr, &s);
        snprintf(start, sizeof start, "%s", s);
      }
    }
    char min[40] = "";
    if (v.has_min) snprintf(min, sizeof min, "%.17g", v.min);
    printf("%u\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%d\t%s\n", v.vr, types[v.type], caus[v.causality], vars[v.variability], v.name, v.unit,
           start, min, v.min_strict, v.desc);
  }
  fmu_plant_free(p);
  return 0;
}
