"""The platform side of the three-wheeled robot (paper sections 3-4, docs/design.md §4).

The wheels' own energy and no-slip rows are the single-wheel kernels (model_wheel.py) applied to
each wheel's five contact coordinates: a wheel's kinetic energy is computed from its contact chain,
as in the paper. What this file adds depends only on the 12 platform-side coordinates
    theta_1, theta_2, theta_3, delta_1, delta_2, phi_3, alpha, beta, gamma, x_c, y_c, z_c
(q[15..26] of the robot's 27):
  - the platform, the passive links and the actuators (paper eqs. 27-28 and section 4.1);
  - each wheel's pose through the platform and its joints, with Jacobians, for the 18 closure
    equations (paper eq. 23, written as full pose equality per wheel, docs/design.md §4.4).
"""

from collections import namedtuple

import sympy as sp

import model_wheel
from codegen import Coord, Input, Inputs, Kernel, Model, Param
from symbolic import Coordinates, RigidBody, body_dynamics, rot_x, rot_y, rot_z, vee

NWHEEL = 3
# wheel i's five contact coordinates, q[5(i-1) .. 5(i-1)+4]: the wheel model's, named STEM_i
WHEEL_STEMS = ("u", "v", "ug", "vg", "psi")
PLATFORM = (Coord("theta_1", "rad"), Coord("theta_2", "rad"), Coord("theta_3", "rad"), Coord("delta_1", "rad"),
            Coord("delta_2", "rad"), Coord("phi_3", "rad"), Coord("alpha", "rad"), Coord("beta", "rad"),
            Coord("gamma", "rad"), Coord("x_c", "m"), Coord("y_c", "m"), Coord("z_c", "m"))
NAMES = tuple(c.name for c in PLATFORM)
OFFSET = NWHEEL * len(WHEEL_STEMS)  # index of theta_1 in the robot's q
COORDS = tuple(Coord("%s_%d" % (stem, i + 1), wc.unit) for i in range(NWHEEL)
               for stem, wc in zip(WHEEL_STEMS, model_wheel.COORDS)) + PLATFORM

# The robot's run-time parameters, in the order of p[] (a fit changes them without regenerating).
# docs/design.md §4.8 defaults: the paper's masses, inertias, k and c; a 1 m x 1 m plate; rear track
# 1 m, wheelbase 1 m, the platform centre at the centroid of the wheel centres. Bounds: every body
# needs mass and inertia (M must be definite), a torus both radii; g, springs and dampers may be 0.
_POS = dict(lower=0, strict=True)
_NONNEG = dict(lower=0)
PARAM_DECL = (
    Param("g", 9.81, "m/s^2", "gravity, along -z", **_NONNEG),
    Param("platform_mass", 10.0, "kg", "platform mass m_p, with the tilt links (paper)", **_POS),
    Param("platform_ixx", "10.0 / 12", "kg m^2", "platform inertia about x_p (assumed: a uniform 1 m x 1 m plate)", **_POS),
    Param("platform_iyy", "10.0 / 12", "kg m^2", "platform inertia about y_p (the same plate)", **_POS),
    Param("platform_izz", "10.0 / 6", "kg m^2", "platform inertia about z_p (the same plate)", **_POS),
    Param("wheel_mass", 1.0, "kg", "wheel mass m_w, with its actuator (paper)", **_POS),
    Param("tube_radius", 0.05, "m", "tube radius r1, < rim_radius (r1 + r2 = 0.3 m from the paper's k; the split is assumed)", **_POS),
    Param("rim_radius", 0.25, "m", "rim radius r2", **_POS),
    Param("actuator_ixx", 0.1, "kg m^2", "actuator inertia (paper)", **_POS),
    Param("actuator_iyy", 0.1, "kg m^2", "actuator inertia (paper)", **_POS),
    Param("actuator_izz", 0.1, "kg m^2", "actuator inertia (paper)", **_POS),
    Param("link_ixx", 0.1, "kg m^2", "link inertia (paper)", **_POS),
    Param("link_iyy", 0.1, "kg m^2", "link inertia (paper)", **_POS),
    Param("link_izz", 0.1, "kg m^2", "link inertia (paper)", **_POS),
    Param("k_1", 16.2376, "N m/rad", "suspension stiffness on delta_1 (paper: delta_max = pi/4 under W/3)", **_NONNEG),
    Param("k_2", 16.2376, "N m/rad", "suspension stiffness on delta_2 (paper)", **_NONNEG),
    Param("c_1", 0.574, "N m s/rad", "suspension damping on delta_1 (paper)", **_NONNEG),
    Param("c_2", 0.574, "N m s/rad", "suspension damping on delta_2 (paper)", **_NONNEG),
    Param("p1_x", 0.5, "m", "P_1, wheel 1's attachment in the platform frame (assumed: rear track 1 m)"),
    Param("p1_y", "-1.0 / 3", "m", "P_1 (assumed: wheelbase 1 m, platform centre at the wheels' centroid)"),
    Param("p1_z", 0.0, "m", "P_1"),
    Param("p2_x", -0.5, "m", "P_2, wheel 2's attachment"),
    Param("p2_y", "-1.0 / 3", "m", "P_2"),
    Param("p2_z", 0.0, "m", "P_2"),
    Param("p3_x", 0.0, "m", "P_3, wheel 3's (the steered front wheel's) attachment"),
    Param("p3_y", "2.0 / 3", "m", "P_3"),
    Param("p3_z", 0.0, "m", "P_3"),
)
PARAMS = tuple(p.name for p in PARAM_DECL)
# u = (tau_1, tau_2, tau_3): the scenario's inputs.tau_k, the LCM command's tau[k]
INPUTS = (
    Input("tau_1", "theta_1", "N m", "drive torque of rear wheel 1 (+x_p side)"),
    Input("tau_2", "theta_2", "N m", "drive torque of rear wheel 2"),
    Input("tau_3", "phi_3", "N m", "steering torque of the front wheel"),
)


def model():
    """The robot's metadata (generated/wmr_robot_meta.{h,c}). Constraints: per wheel, 6 closure rows
    (full pose equality, docs/design.md §4.4), then per wheel its 2 no-slip rows."""
    nh = 6 * NWHEEL
    return Model("robot", "Three-wheeled robot (paper sections 3-5)", COORDS, PARAM_DECL, INPUTS,
                 nh=nh, nc=nh + 2 * NWHEEL, ncontact=NWHEEL,
                 extra_defines=[("NWHEEL", NWHEEL, "wheels, each with the wheel model's coordinates"),
                                ("IPLAT", OFFSET, "first platform-side coordinate (theta_1)"),
                                ("NPLAT", len(PLATFORM), "platform-side coordinates")])


# The platform side's frame tree: the one description of it. lib/platform_kin.hpp walks the same
# table at run time (emitted as generated/wmr_robot_tree.h), and build() below walks it for the
# symbolic kernels that check it, so the two cannot describe different vehicles. Each frame is its
# parent (None: the world) turned about one of its own axes by one platform-side coordinate, so a
# frame's rotation is the product of the rotations on its path from the world. The order is
# parents first, and also the order the bodies' contributions are summed in (at run time too:
# reordering it changes the last bits of M and h).
#   inertia: the principal inertias (Ixx, Iyy, Izz) the frame's body carries, as the prefix of its
#   parameters, or None for the intermediate Euler frames. Links are lumped with the platform and
#   actuators with the wheels for mass (paper section 4.1): only the platform has mass, below.
TreeFrame = namedtuple("TreeFrame", "name parent axis coord inertia")
FRAMES = (
    # R_p = Rz(gamma) Ry(beta) Rx(alpha), paper eq. (21), a 3-2-1 Euler parametrization
    TreeFrame("gamma", None, "z", "gamma", None),
    TreeFrame("beta", "gamma", "y", "beta", None),
    TreeFrame("platform", "beta", "x", "alpha", "platform"),      # eqs. (27)-(28)
    TreeFrame("link_1", "platform", "y", "delta_1", "link"),      # Omega_links_1
    TreeFrame("link_2", "platform", "y", "delta_2", "link"),      # Omega_links_2
    TreeFrame("actuator_1", "link_1", "x", "theta_1", "actuator"),  # Omega_actuators_1
    TreeFrame("actuator_2", "link_2", "x", "theta_2", "actuator"),  # Omega_actuators_2
    TreeFrame("actuator_3", "platform", "z", "phi_3", "actuator"),  # Omega_actuators_3
    TreeFrame("link_3", "actuator_3", "x", "theta_3", "link"),    # Omega_links_3
)
AXES = ("x", "y", "z")
# the frame that translates by (x_c, y_c, z_c), carries the mass, and holds the wheels' attachments
PLATFORM_FRAME = "platform"
TRANSLATION = ("x_c", "y_c", "z_c")
PLATFORM_MASS = "platform_mass"
# wheel i: the frame whose rotation is the wheel's (its hub), and its attachment point P_i in the
# platform frame (the wheel centre is p_c + R_p P_i)
TreeWheel = namedtuple("TreeWheel", "hang attach")
WHEELS = (
    TreeWheel("actuator_1", ("p1_x", "p1_y", "p1_z")),
    TreeWheel("actuator_2", ("p2_x", "p2_y", "p2_z")),
    TreeWheel("link_3", ("p3_x", "p3_y", "p3_z")),  # the steered front wheel
)


def tree():
    """FRAMES and WHEELS as indices (checked): what generated/wmr_robot_tree.h holds. Coordinates
    are platform-side (q[IPLAT + k]), parameters p[] indices."""
    names = [f.name for f in FRAMES]
    parent, axis, coord, inertia = [], [], [], []
    for k, f in enumerate(FRAMES):
        pk = -1 if f.parent is None else names.index(f.parent)
        if pk >= k:
            raise ValueError("frame %s: its parent %s must come first" % (f.name, f.parent))
        parent.append(pk)
        axis.append(AXES.index(f.axis))
        coord.append(NAMES.index(f.coord))
        if f.inertia is None:
            inertia.append(-1)
        else:
            i0 = PARAMS.index(f.inertia + "_ixx")
            if PARAMS[i0:i0 + 3] != tuple(f.inertia + s for s in ("_ixx", "_iyy", "_izz")):
                raise ValueError("frame %s: %s_ixx, _iyy, _izz must be consecutive in p[]" % (f.name, f.inertia))
            inertia.append(i0)
    if len(set(coord)) != len(coord) or len(set(names)) != len(names):
        raise ValueError("a coordinate or a frame name appears twice in FRAMES")
    trans = [NAMES.index(c) for c in TRANSLATION]

    def path(k):  # the frame's coordinates from itself up to the world
        out = []
        while k >= 0:
            out.append(coord[k])
            k = parent[k]
        return out
    hang, attach, chain_cols = [], [], []
    for w in WHEELS:
        hang.append(names.index(w.hang))
        a0 = PARAMS.index(w.attach[0])
        if PARAMS[a0:a0 + 3] != tuple(w.attach):
            raise ValueError("wheel at %s: %s must be consecutive in p[]" % (w.hang, w.attach))
        attach.append(a0)
        # the columns its chain depends on: the rotations above its hub, and the translation
        chain_cols.append(path(hang[-1]) + trans)
    if len(set(map(len, chain_cols))) != 1:
        raise ValueError("every wheel's chain must depend on as many columns (one block size)")
    return dict(names=names, parent=parent, axis=axis, coord=coord, inertia=inertia,
                body=[k for k in range(len(FRAMES)) if inertia[k] >= 0], platform=names.index(PLATFORM_FRAME),
                mass=PARAMS.index(PLATFORM_MASS), translation=trans, hang=hang, attach=attach,
                chain_cols=chain_cols, maxdepth=max(len(path(k)) for k in range(len(FRAMES))))


def build():
    co = Coordinates(NAMES)
    q = dict(zip(NAMES, co.q))
    P = {n: sp.Symbol(n, real=True) for n in PARAMS}
    g = P["g"]
    rot = {"x": rot_x, "y": rot_y, "z": rot_z}
    R = {}
    for f in FRAMES:  # parents first: R[child] = R[parent] rot_axis(coord), left to right
        r = rot[f.axis](q[f.coord])
        R[f.name] = r if f.parent is None else R[f.parent] * r
    Rp = R[PLATFORM_FRAME]
    pc = sp.Matrix([q[c] for c in TRANSLATION])
    zero = sp.Integer(0)
    origin = sp.Matrix([0, 0, 0])

    def inertia(prefix):
        return sp.diag(P[prefix + "_ixx"], P[prefix + "_iyy"], P[prefix + "_izz"])
    # only the platform has mass and translation here (the links' and actuators' with it and the wheels)
    bodies = [RigidBody(f.name, R[f.name], pc, P[PLATFORM_MASS], inertia(f.inertia)) if f.name == PLATFORM_FRAME
              else RigidBody(f.name, R[f.name], origin, zero, inertia(f.inertia))
              for f in FRAMES if f.inertia is not None]
    n = co.n
    M = sp.zeros(n, n)
    h = sp.zeros(n, 1)
    ke = pe = zero
    for b in bodies:
        Mb, hb, keb, peb, _, _ = body_dynamics(co, b, g)
        M += Mb
        h += hb
        ke += keb
        pe += peb

    qd = sp.Matrix(co.qd)
    chains = []
    for i, w in enumerate(WHEELS):
        tag, Rw = i + 1, R[w.hang]
        Pi = sp.Matrix([P[a] for a in w.attach])
        pw = pc + Rp * Pi                                 # wheel centre through the platform
        Jv = co.jacobian(pw)
        # world angular velocity: omega^ = Rdot R^T
        Jw = sp.Matrix.hstack(*[vee(Rw.applyfunc(lambda e, k=k: co.partial(e, k)) * Rw.T) for k in range(n)])
        jdv = (Jv * qd).applyfunc(co.time_derivative)
        jdw = (Jw * qd).applyfunc(co.time_derivative)
        chains.append(Kernel("wmr_gen_robot_chain%d" % tag, list(pw) + list(Rw) + list(Jv) + list(Jw) + list(jdv) + list(jdw),
                             "wheel %d through the platform and its joints: centre, rotation, Jacobians on q[15..26]" % tag,
                             "p_w (3), R (3x3 row-major), J_v (3x12 row-major), J_w (3x12 row-major), Jdot_v qd (3), Jdot_w qd (3)",
                             [("PW", 3), ("R", 9), ("JV", 3 * n), ("JW", 3 * n), ("JDV", 3), ("JDW", 3)]))

    inputs = Inputs()
    inputs.add_at("q", OFFSET, co.q)
    inputs.add_at("qd", OFFSET, co.qd)
    inputs.add("p", [P[k] for k in PARAMS])
    kernels = [
        Kernel("wmr_gen_robot_body", list(M) + list(h) + [ke, pe],
               "platform, links and actuators: mass matrix and bias on q[15..26], energies",
               "M_p (12x12 row-major), h_p (12), KE, PE", [("M", n * n), ("H", n), ("KE", 1), ("PE", 1)]),
    ] + chains
    doc = {
        "defines": [],
        "inputs": [
            "q[%d], qd[%d] = the robot's coordinates and rates (these kernels read q[%d..%d] only)"
            % (len(COORDS), len(COORDS), OFFSET, len(COORDS) - 1),
            "jet: unused (the platform side does not touch the terrain)",
            "p[%d] = %s" % (len(PARAMS), ", ".join(PARAMS)),
        ],
    }
    return kernels, inputs, doc
