// make bench: per-step and per-kernel cost of the wheel and robot plants, and the real-time
// factors; the SymPy kernels (the references) next to the run-time functions the plant uses.
// Figures, not pass/fail. Each figure is the median of several repetitions; compare ratios
// measured in the same run (the machines are shared and noisy).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <unistd.h>

#include "platform_kin.hpp"
#include "wheel_kin.hpp"
#include "wmr.h"
#include "wmr_robot_kernels.h"
#include "wmr_wheel_kernels.h"

#ifndef WMR_BUILD_FLAGS
#define WMR_BUILD_FLAGS "unknown"
#endif

static double now() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void machine(char *buf, size_t n) {
  std::snprintf(buf, n, "unknown CPU");
  FILE *f = std::fopen("/proc/cpuinfo", "r");
  if (!f) return;
  char line[512];
  while (std::fgets(line, sizeof line, f)) {
    if (std::strncmp(line, "model name", 10) == 0) {
      const char *c = std::strchr(line, ':');
      if (c) std::snprintf(buf, n, "%s", c + 2);
      buf[std::strcspn(buf, "\n")] = 0;
      break;
    }
  }
  std::fclose(f);
}

template <class F>
static double median_ns(F &&f, long iters, int reps = 7) {
  double t[16];
  for (int r = 0; r < reps; r++) {
    double t0 = now();
    f(iters);
    t[r] = (now() - t0) / iters * 1e9;
  }
  std::sort(t, t + reps);
  return t[reps / 2];
}

static volatile double sink;

// The wheel on t: its kernels (the SymPy ones and the run-time ones the plant uses), the terrain
// jet, the step. m: the wheel model (its parameters serve the robot's per-wheel kernel too).
static void bench_wheel(wmr_terrain &t, wmr_model &m) {
  wmr_model_wheel(&m, &t, nullptr);
  const double q0[5] = {1.5698, 1.5 * M_PI, 4.00103, 0.49346, -3.141545}, qd0[5] = {0, 2, 0, 0, 0};
  wmr_data d;
  wmr_data_reset(&m, &d, q0, qd0);
  const int given[WMR_GEN_WHEEL_NQ - WMR_GEN_WHEEL_NC] = {WMR_GEN_WHEEL_Q_U_W, WMR_GEN_WHEEL_Q_V_W, WMR_GEN_WHEEL_Q_PSI};
  wmr_consistent_rates(&m, &d, given, WMR_GEN_WHEEL_NQ - WMR_GEN_WHEEL_NC);
  const wmr_data start = d;

  double jet[10], out[128];  // >= the largest kernel output (dynjac: 78)
  wmr_terrain_jet(&t, d.q[WMR_GEN_WHEEL_Q_U_G], d.q[WMR_GEN_WHEEL_Q_V_G], jet);
  struct K {
    const char *name;
    void (*f)(const double *, const double *, const double *, const double *, double *);
  } ks[] = {{"sympy mass", wmr_gen_wheel_mass}, {"sympy bias", wmr_gen_wheel_bias}, {"sympy cons", wmr_gen_wheel_cons},
            {"sympy cons_dot", wmr_gen_wheel_cons_dot}, {"sympy dyn", wmr_gen_wheel_dyn}, {"sympy dynjac", wmr_gen_wheel_dynjac},
            {"sympy obs", wmr_gen_wheel_obs}, {"sympy pose", wmr_gen_wheel_pose},
            {"run-time dyn", wmr::wheel::dyn}, {"run-time dynjac", wmr::wheel::dynjac}, {"run-time obs", wmr::wheel::obs}};
  // the plant uses the run-time ones (lib/wheel_kin.hpp); the SymPy kernels are their reference
  std::printf("bench: wheel kernels (ns per call)\n");
  for (auto &k : ks) {
    double ns = median_ns([&](long n) {
      for (long i = 0; i < n; i++) {
        k.f(d.q, d.qd, jet, m.param, out);
        sink = out[0];
      }
    }, 200000);
    std::printf("  %-16s %8.1f ns\n", k.name, ns);
  }
  {
    double ns = median_ns([&](long n) {
      for (long i = 0; i < n; i++) {
        wmr_terrain_jet(&t, d.q[WMR_GEN_WHEEL_Q_U_G] + 1e-9 * (double)(i & 7), d.q[WMR_GEN_WHEEL_Q_V_G], jet);
        sink = jet[0];
      }
    }, 200000);
    std::printf("  %-10s %8.1f ns (sum-of-sines terrain)\n", "jet", ns);
  }
  const long nsteps = 20000;
  double step_ns = median_ns([&](long n) {
    d = start;
    for (long i = 0; i < n; i++)
      if (wmr_step(&m, &d) != WMR_OK) break;
    sink = d.q[0];
  }, nsteps, 5);
  std::printf("bench: wheel RK4 step (4 dynamics evaluations + projection + observables): %.0f ns\n", step_ns);
  std::printf("bench: wheel realtime factor at dt = %g s: %.0fx\n", m.dt, m.dt / (step_ns * 1e-9));

}

// The robot's kernels at its state rd: the platform recursion, the SymPy kernels, the per-wheel one.
static void bench_robot_kernels(const wmr_terrain &t, const wmr_model &m, const wmr_model &rm, const wmr_data &rd) {
  double rjet[WMR_GEN_ROBOT_NCONTACT * WMR_JET_N], big[256];
  static_assert(WMR_GEN_ROBOT_BODY_OUT_N + WMR_GEN_ROBOT_CHAIN1_OUT_N <= 256, "big");
  for (int k = 0; k < WMR_GEN_ROBOT_NCONTACT; k++)
    wmr_terrain_jet(&t, rd.q[WMR_GEN_WHEEL_NQ * k + WMR_GEN_WHEEL_Q_U_G], rd.q[WMR_GEN_WHEEL_NQ * k + WMR_GEN_WHEEL_Q_V_G],
                    rjet + WMR_JET_N * k);
  struct RK {
    const char *name;
    void (*f)(const double *, const double *, const double *, const double *, double *);
  } rks[] = {{"sympy body", wmr_gen_robot_body}, {"sympy chain1", wmr_gen_robot_chain1}};
  std::printf("bench: robot kernels (ns per call)\n");
  {
    // the plant's platform side: one recursion serves the body and the three chains
    double ns = median_ns([&](long n) {
      for (long i = 0; i < n; i++) {
        wmr::PlatformKin pk;
        pk.set(rd.q + WMR_GEN_ROBOT_IPLAT, rd.qd + WMR_GEN_ROBOT_IPLAT);
        pk.body(rd.qd + WMR_GEN_ROBOT_IPLAT, rm.param, big);
        for (int w = 0; w < WMR_GEN_ROBOT_NWHEEL; w++) pk.chain(w, rm.param, big + WMR_GEN_ROBOT_BODY_OUT_N);
        sink = big[0] + big[WMR_GEN_ROBOT_BODY_OUT_N];
      }
    }, 100000);
    std::printf("  %-16s %8.1f ns (body + 3 chains, run-time recursion)\n", "platform", ns);
  }
  for (auto &k : rks) {
    double ns = median_ns([&](long n) {
      for (long i = 0; i < n; i++) {
        k.f(rd.q, rd.qd, rjet, rm.param, big);
        sink = big[0];
      }
    }, 100000);
    std::printf("  %-16s %8.1f ns\n", k.name, ns);
  }
  {
    double ns = median_ns([&](long n) {
      for (long i = 0; i < n; i++) {
        wmr_gen_wheel_jac(rd.q, rd.qd, rjet, m.param, big);
        sink = big[0];
      }
    }, 100000);
    std::printf("  %-16s %8.1f ns (per wheel)\n", "sympy wheel_jac", ns);
    ns = median_ns([&](long n) {
      for (long i = 0; i < n; i++) {
        wmr::wheel::jac(rd.q, rd.qd, rjet, m.param, big);
        sink = big[0];
      }
    }, 100000);
    std::printf("  %-16s %8.1f ns (per wheel)\n", "run-time jac", ns);
  }
}

// The robot on t: its kernels, one dynamics evaluation, the step.
static void bench_robot(wmr_terrain &t, const wmr_model &m) {
  wmr_model rm;
  wmr_model_robot(&rm, &t, nullptr);
  double rq[WMR_GEN_ROBOT_NQ], rqd[WMR_GEN_ROBOT_NQ] = {};
  wmr_robot_place(&rm, 4.5, 1.8, 0.2, nullptr, rq);
  wmr_data rd;
  wmr_data_reset(&rm, &rd, rq, rqd);
  const int rgiven[WMR_GEN_ROBOT_NQ - WMR_GEN_ROBOT_NC] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2, WMR_ROBOT_PHI3};
  wmr_consistent_rates(&rm, &rd, rgiven, WMR_GEN_ROBOT_NQ - WMR_GEN_ROBOT_NC);
  rd.u[WMR_GEN_ROBOT_U_TAU_1] = -0.35;
  rd.u[WMR_GEN_ROBOT_U_TAU_2] = -0.5;
  const wmr_data rstart = rd;
  bench_robot_kernels(t, m, rm, rd);
  double rstep = median_ns([&](long n) {
    rd = rstart;
    for (long i = 0; i < n; i++)
      if (wmr_step(&rm, &rd) != WMR_OK) break;
    sink = rd.q[0];
  }, 2000, 5);
  double rforward = median_ns([&](long n) {
    for (long i = 0; i < n; i++) wmr_forward(&rm, &rd);
    sink = rd.qdd[0];
  }, 2000, 5);
  std::printf("bench: robot dynamics evaluation (kernels + constrained solve): %.0f ns\n", rforward);
  std::printf("bench: robot RK4 step: %.0f ns; realtime factor at dt = %g s: %.0fx (target >= 100x)\n", rstep, rm.dt,
              rm.dt / (rstep * 1e-9));
}

int main() {
  char cpu[256];
  machine(cpu, sizeof cpu);
  std::printf("bench: machine %s, %ld cores online\n", cpu, (long)sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("bench: flags %s\n", WMR_BUILD_FLAGS);
  wmr_terrain t;
  const wmr_sine_term s[3] = {{0.12, 0.9, 0.3, 0.2}, {0.08, -0.4, 1.1, 1.0}, {0.05, 1.7, 0.6, -0.5}};
  wmr_terrain_sines(&t, 2.0, 3, s, 0, nullptr);
  wmr_model m;
  bench_wheel(t, m);
  bench_robot(t, m);
  return 0;
}
