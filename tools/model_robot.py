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

import sympy as sp

from codegen import Inputs, Kernel
from symbolic import Coordinates, RigidBody, body_dynamics, rot_x, rot_y, rot_z, vee

NAMES = ("theta_1", "theta_2", "theta_3", "delta_1", "delta_2", "phi_3",
         "alpha", "beta", "gamma", "x_c", "y_c", "z_c")
OFFSET = 15  # index of theta_1 in the robot's q
PARAMS = ("g", "platform_mass", "platform_ixx", "platform_iyy", "platform_izz",
          "wheel_mass", "tube_radius", "rim_radius",
          "actuator_ixx", "actuator_iyy", "actuator_izz", "link_ixx", "link_iyy", "link_izz",
          "k_1", "k_2", "c_1", "c_2",
          "p1_x", "p1_y", "p1_z", "p2_x", "p2_y", "p2_z", "p3_x", "p3_y", "p3_z")


def platform_rotation(alpha, beta, gamma):
    """Paper eq. (21): R_p = Rz(gamma) Ry(beta) Rx(alpha), a 3-2-1 Euler parametrization."""
    return rot_z(gamma) * rot_y(beta) * rot_x(alpha)


def build():
    co = Coordinates(NAMES)
    th1, th2, th3, de1, de2, ph3, al, be, ga, xc, yc, zc = co.q
    P = {n: sp.Symbol(n, real=True) for n in PARAMS}
    g = P["g"]
    Rp = platform_rotation(al, be, ga)
    pc = sp.Matrix([xc, yc, zc])
    Ip = sp.diag(P["platform_ixx"], P["platform_iyy"], P["platform_izz"])
    Iact = sp.diag(P["actuator_ixx"], P["actuator_iyy"], P["actuator_izz"])
    Ilink = sp.diag(P["link_ixx"], P["link_iyy"], P["link_izz"])
    zero = sp.Integer(0)
    origin = sp.Matrix([0, 0, 0])

    # Bodies with the mass they carry (links lumped with the platform, actuators with the wheels:
    # paper section 4.1), so only the platform has translational energy here.
    bodies = [
        RigidBody("platform", Rp, pc, P["platform_mass"], Ip),                      # eq. (27)-(28)
        RigidBody("link_1", Rp * rot_y(de1), origin, zero, Ilink),                  # Omega_links_1
        RigidBody("link_2", Rp * rot_y(de2), origin, zero, Ilink),                  # Omega_links_2
        RigidBody("actuator_1", Rp * rot_y(de1) * rot_x(th1), origin, zero, Iact),  # Omega_actuators_1
        RigidBody("actuator_2", Rp * rot_y(de2) * rot_x(th2), origin, zero, Iact),  # Omega_actuators_2
        RigidBody("actuator_3", Rp * rot_z(ph3), origin, zero, Iact),               # Omega_actuators_3
        RigidBody("link_3", Rp * rot_z(ph3) * rot_x(th3), origin, zero, Ilink),     # Omega_links_3
    ]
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
    for i, (R, tag) in enumerate(((Rp * rot_y(de1) * rot_x(th1), 1), (Rp * rot_y(de2) * rot_x(th2), 2),
                                  (Rp * rot_z(ph3) * rot_x(th3), 3))):
        Pi = sp.Matrix([P["p%d_x" % tag], P["p%d_y" % tag], P["p%d_z" % tag]])
        pw = pc + Rp * Pi                                 # wheel centre through the platform
        Jv = co.jacobian(pw)
        # world angular velocity: omega^ = Rdot R^T
        Jw = sp.Matrix.hstack(*[vee(R.applyfunc(lambda e, k=k: co.partial(e, k)) * R.T) for k in range(n)])
        jdv = (Jv * qd).applyfunc(co.time_derivative)
        jdw = (Jw * qd).applyfunc(co.time_derivative)
        chains.append(Kernel("wmr_gen_robot_chain%d" % tag, list(pw) + list(R) + list(Jv) + list(Jw) + list(jdv) + list(jdw),
                             "wheel %d through the platform and its joints: centre, rotation, Jacobians on q[15..26]" % tag,
                             "p_w (3), R (3x3 row-major), J_v (3x12 row-major), J_w (3x12 row-major), Jdot_v qd (3), Jdot_w qd (3)"))

    inputs = Inputs()
    inputs.add_at("q", OFFSET, co.q)
    inputs.add_at("qd", OFFSET, co.qd)
    inputs.add("p", [P[k] for k in PARAMS])
    kernels = [
        Kernel("wmr_gen_robot_body", list(M) + list(h) + [ke, pe],
               "platform, links and actuators: mass matrix and bias on q[15..26], energies",
               "M_p (12x12 row-major), h_p (12), KE, PE"),
    ] + chains
    doc = {
        "defines": [
            "#define WMR_ROBOT_NQ 27   /* 3 x (u, v, u_g, v_g, psi), theta_1..3, delta_1..2, phi_3, alpha, beta, gamma, x_c, y_c, z_c */",
            "#define WMR_ROBOT_NPLAT 12 /* platform-side coordinates q[15..26] */",
            "#define WMR_ROBOT_NP %d" % len(PARAMS),
        ],
        "inputs": [
            "q[27], qd[27] = the robot's coordinates and rates (these kernels read q[15..26] only)",
            "jet: unused (the platform side does not touch the terrain)",
            "p[%d] = %s" % (len(PARAMS), ", ".join(PARAMS)),
        ],
    }
    return kernels, inputs, doc
