/* robot_tree_suite: the platform's frame tree as the generator emits it (generated/wmr_robot_tree.h,
 * from tools/model/model_robot.py FRAMES and WHEELS), which lib/platform_kin.hpp walks at run time.
 * The generator checks some of this as it writes the table; these tests hold the emitted header
 * itself, and the facts about this vehicle a reader can check against the paper by hand, so that
 * an edit of the model file that would make the run-time walk wrong (a child before its parent, a
 * coordinate twice, a chain column list that is not its path) fails here by name, not as a
 * numerical difference in robot_kernel_suite.
 */
#include <Eigen/Dense> /* platform_kin.hpp uses cross() and includes only Eigen/Core */
#include <cstring>

#include "platform_kin.hpp"
#include "wmr.h"

/* last: check.h defines a macro `fail` that breaks <iostream>-based headers such as Eigen's */
#include <check.h>

using PK = wmr::PlatformKin;

namespace {
constexpr int IPLAT = WMR_GEN_ROBOT_IPLAT;
const char *const kNames[PK::NFRAME] = WMR_GEN_ROBOT_TREE_NAMES;

int frame(const char *name) {
  for (int k = 0; k < PK::NFRAME; k++)
    if (std::strcmp(kNames[k], name) == 0) return k;
  return -1;
}
}  // namespace

/* parents first, so that one forward pass sees each parent computed; axes, coordinates and
 * inertias in range, no coordinate twice (each turns one frame). */
START_TEST(tree_well_formed) {
  bool used[PK::NPL] = {};
  int roots = 0;
  for (int k = 0; k < PK::NFRAME; k++) {
    ck_assert_msg(PK::kParent[k] >= -1 && PK::kParent[k] < k, "frame %s: parent %d does not precede it", kNames[k],
                  PK::kParent[k]);
    roots += PK::kParent[k] == -1;
    ck_assert_msg(PK::kAxis[k] >= 0 && PK::kAxis[k] <= 2, "frame %s: axis %d", kNames[k], PK::kAxis[k]);
    const int c = PK::kCoord[k];
    ck_assert_msg(c >= 0 && c < PK::NPL, "frame %s: coordinate %d out of range", kNames[k], c);
    ck_assert_msg(!used[c], "frame %s: coordinate %d turns another frame too", kNames[k], c);
    used[c] = true;
    const int i = PK::kInertia[k];
    ck_assert_msg(i == -1 || (i >= 0 && i + 2 < WMR_GEN_ROBOT_NP), "frame %s: inertia index %d", kNames[k], i);
  }
  ck_assert_int_eq(roots, 1);
  for (int a = 0; a < 3; a++) {
    ck_assert_msg(!used[PK::kTrans[a]], "translation column %d also turns a frame", PK::kTrans[a]);
    used[PK::kTrans[a]] = true;
  }
  for (int c = 0; c < PK::NPL; c++) ck_assert_msg(used[c], "platform-side coordinate %d is in no frame", c);
  // BODY: exactly the frames with an inertia, in table order (the order M and h are summed in)
  int nb = 0;
  for (int k = 0; k < PK::NFRAME; k++)
    if (PK::kInertia[k] >= 0) {
      ck_assert_int_lt(nb, PK::NBODY);
      ck_assert_int_eq(PK::kBody[nb], k);
      nb++;
    }
  ck_assert_int_eq(nb, PK::NBODY);
  ck_assert_int_eq(PK::kInertia[PK::PLATFORM], WMR_ROBOT_P_PLATFORM_IXX);
  ck_assert_int_eq(WMR_GEN_ROBOT_TREE_MASS, WMR_ROBOT_P_PLATFORM_MASS);
}
END_TEST

/* each wheel's chain columns: the coordinates on the path from its hanging frame up to the
 * world, in that order (the null-space solve's column order), then x_c, y_c, z_c; and the tree's
 * depth bounds a frame's Jacobian (PlatformKin::MAXC). */
START_TEST(tree_chain_columns) {
  int depth_max = 0;
  for (int k = 0; k < PK::NFRAME; k++) {
    int d = 0;
    for (int j = k; j >= 0; j = PK::kParent[j]) d++;
    if (d > depth_max) depth_max = d;
  }
  ck_assert_int_eq(depth_max, PK::MAXC);
  for (int w = 0; w < PK::NWHEEL; w++) {
    int n = 0;
    for (int j = PK::kHang[w]; j >= 0; j = PK::kParent[j], n++) {
      ck_assert_int_lt(n, PK::NCHAIN_COLS - 3);
      ck_assert_msg(PK::kChainCols[w][n] == PK::kCoord[j], "wheel %d, column %d: %d, the path has %s's %d", w + 1, n,
                    PK::kChainCols[w][n], kNames[j], PK::kCoord[j]);
    }
    ck_assert_int_eq(n + 3, PK::NCHAIN_COLS);
    for (int a = 0; a < 3; a++) ck_assert_int_eq(PK::kChainCols[w][n + a], PK::kTrans[a]);
  }
}
END_TEST

/* The vehicle as the paper draws it (sections 3-4, eq. 21), written out by hand: the things the
 * table must say for this robot. */
START_TEST(tree_paper_facts) {
  const int ga = frame("gamma"), be = frame("beta"), pl = frame("platform");
  const int l1 = frame("link_1"), l2 = frame("link_2"), l3 = frame("link_3");
  const int a1 = frame("actuator_1"), a2 = frame("actuator_2"), a3 = frame("actuator_3");
  ck_assert(ga >= 0 && be >= 0 && pl >= 0 && l1 >= 0 && l2 >= 0 && l3 >= 0 && a1 >= 0 && a2 >= 0 && a3 >= 0);
  ck_assert_int_eq(PK::NFRAME, 9);
  ck_assert_int_eq(PK::NBODY, 7);
  ck_assert_int_eq(pl, PK::PLATFORM);
  // R_p = Rz(gamma) Ry(beta) Rx(alpha); the Euler frames carry no inertia
  ck_assert_int_eq(PK::kParent[ga], -1);
  ck_assert_int_eq(PK::kParent[be], ga);
  ck_assert_int_eq(PK::kParent[pl], be);
  ck_assert_int_eq(PK::kAxis[ga], 2);
  ck_assert_int_eq(PK::kAxis[be], 1);
  ck_assert_int_eq(PK::kAxis[pl], 0);
  ck_assert_int_eq(PK::kCoord[ga], WMR_ROBOT_GAMMA - IPLAT);
  ck_assert_int_eq(PK::kCoord[be], WMR_ROBOT_BETA - IPLAT);
  ck_assert_int_eq(PK::kCoord[pl], WMR_ROBOT_ALPHA - IPLAT);
  ck_assert_int_eq(PK::kInertia[ga], -1);
  ck_assert_int_eq(PK::kInertia[be], -1);
  // rear wheels: link_i = R_p Ry(delta_i), actuator_i = link_i Rx(theta_i), the wheel on actuator_i
  const int link[2] = {l1, l2}, act[2] = {a1, a2};
  const int de[2] = {WMR_ROBOT_DELTA1, WMR_ROBOT_DELTA2}, th[2] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2};
  for (int i = 0; i < 2; i++) {
    ck_assert_int_eq(PK::kParent[link[i]], pl);
    ck_assert_int_eq(PK::kAxis[link[i]], 1);
    ck_assert_int_eq(PK::kCoord[link[i]], de[i] - IPLAT);
    ck_assert_int_eq(PK::kInertia[link[i]], WMR_ROBOT_P_LINK_IXX);
    ck_assert_int_eq(PK::kParent[act[i]], link[i]);
    ck_assert_int_eq(PK::kAxis[act[i]], 0);
    ck_assert_int_eq(PK::kCoord[act[i]], th[i] - IPLAT);
    ck_assert_int_eq(PK::kInertia[act[i]], WMR_ROBOT_P_ACTUATOR_IXX);
    ck_assert_int_eq(PK::kHang[i], act[i]);
  }
  // the steered wheel: actuator_3 = R_p Rz(phi_3), link_3 = actuator_3 Rx(theta_3), the wheel on link_3
  ck_assert_int_eq(PK::kParent[a3], pl);
  ck_assert_int_eq(PK::kAxis[a3], 2);
  ck_assert_int_eq(PK::kCoord[a3], WMR_ROBOT_PHI3 - IPLAT);
  ck_assert_int_eq(PK::kInertia[a3], WMR_ROBOT_P_ACTUATOR_IXX);
  ck_assert_int_eq(PK::kParent[l3], a3);
  ck_assert_int_eq(PK::kAxis[l3], 0);
  ck_assert_int_eq(PK::kCoord[l3], WMR_ROBOT_THETA3 - IPLAT);
  ck_assert_int_eq(PK::kInertia[l3], WMR_ROBOT_P_LINK_IXX);
  ck_assert_int_eq(PK::kHang[2], l3);
  // attachments P_1, P_2, P_3 in the parameters; the platform translates by x_c, y_c, z_c
  ck_assert_int_eq(PK::kAttach[0], WMR_ROBOT_P_P1);
  ck_assert_int_eq(PK::kAttach[1], WMR_ROBOT_P_P2);
  ck_assert_int_eq(PK::kAttach[2], WMR_ROBOT_P_P3);
  ck_assert_int_eq(PK::kTrans[0], WMR_ROBOT_XC - IPLAT);
  ck_assert_int_eq(PK::kTrans[1], WMR_ROBOT_YC - IPLAT);
  ck_assert_int_eq(PK::kTrans[2], WMR_ROBOT_ZC - IPLAT);
  // the chain columns this project had by hand before the table (lib/platform_kin.hpp's kChainCols)
  const int al = WMR_ROBOT_ALPHA - IPLAT, bt = WMR_ROBOT_BETA - IPLAT, gm = WMR_ROBOT_GAMMA - IPLAT;
  const int x = WMR_ROBOT_XC - IPLAT, y = WMR_ROBOT_YC - IPLAT, z = WMR_ROBOT_ZC - IPLAT;
  const int want[3][8] = {{WMR_ROBOT_THETA1 - IPLAT, WMR_ROBOT_DELTA1 - IPLAT, al, bt, gm, x, y, z},
                          {WMR_ROBOT_THETA2 - IPLAT, WMR_ROBOT_DELTA2 - IPLAT, al, bt, gm, x, y, z},
                          {WMR_ROBOT_THETA3 - IPLAT, WMR_ROBOT_PHI3 - IPLAT, al, bt, gm, x, y, z}};
  ck_assert_int_eq(PK::NCHAIN_COLS, 8);
  for (int w = 0; w < 3; w++)
    for (int j = 0; j < 8; j++) ck_assert_int_eq(PK::kChainCols[w][j], want[w][j]);
}
END_TEST

extern "C" Suite *robot_tree_suite(void) {
  Suite *s = suite_create("robot_tree");
  TCase *tc = tcase_create("emitted");
  tcase_add_test(tc, tree_well_formed);
  tcase_add_test(tc, tree_chain_columns);
  tcase_add_test(tc, tree_paper_facts);
  suite_add_tcase(s, tc);
  return s;
}
