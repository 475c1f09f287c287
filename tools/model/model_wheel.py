"""The single torus wheel of paper section 2 (docs/design.md §3), written along Appendix A.

q = (u_w, v_w, u_g, v_g, psi)            paper eq. (10)
p = (g, m_w, r1 = tube radius, r2 = rim radius)
The paper calls the tube radius r1 and the rim (major) radius r2; the inertia matrix below (paper,
after eq. 16) and the Appendix A chain use them that way.
"""

import sympy as sp

from codegen import Coord, Inputs, Kernel, Model, Param
from symbolic import Coordinates, Jet, RigidBody, body_dynamics, ground_frame, skew, vee

COORDS = (Coord("u_w", "rad"), Coord("v_w", "rad"), Coord("u_g", "m"), Coord("v_g", "m"), Coord("psi", "rad"))
NAMES = tuple(c.name for c in COORDS)
# The wheel's run-time parameters, in the order of p[]: the declaration of each (docs/design.md
# §3.1 defaults). Bounds: a body needs mass and a torus both radii for M to be definite; g may be 0.
PARAM_DECL = (
    Param("g", 9.81, "m/s^2", "gravity, along -z", lower=0),
    Param("mass", 1.0, "kg", "wheel mass", lower=0, strict=True),
    Param("tube_radius", 0.05, "m", "tube radius r1 (paper), < rim_radius", lower=0, strict=True),
    Param("rim_radius", 0.25, "m", "rim (major) radius r2 (paper)", lower=0, strict=True),
)
PARAMS = tuple(p.name for p in PARAM_DECL)
NJET = 10  # one terrain jet: f and its partials up to the third order


def model():
    """The wheel's metadata (generated/wmr_wheel_meta.{h,c}): 5 coordinates, 2 no-slip rows."""
    return Model("wheel", "Single torus wheel (paper section 2)", COORDS, PARAM_DECL, (), nh=0, nc=2, ncontact=1,
                 extra_defines=[("NJET", NJET, "one terrain jet, at (u_g, v_g) = (q[2], q[3])")])


def transform_12(psi):
    """{1} -> {2}: Appendix A, rotation by psi composed with a flip of the normal (no translation)."""
    c, s = sp.cos(psi), sp.sin(psi)
    return sp.Matrix([[c, -s, 0], [-s, -c, 0], [0, 0, -1]])


def transform_23(u, r1):
    """{2} -> {3}: across the tube by u_w; translation (0, 0, -r1) (Appendix A)."""
    c, s = sp.cos(u), sp.sin(u)
    return sp.Matrix([[s, 0, c], [0, 1, 0], [-c, 0, s]]), sp.Matrix([0, 0, -r1])


def transform_34(v, r2):
    """{3} -> {4}: around the axle by v_w; translation (0, 0, -r2) (Appendix A)."""
    c, s = sp.cos(v), sp.sin(v)
    return sp.Matrix([[1, 0, 0], [0, -s, c], [0, -c, -s]]), sp.Matrix([0, 0, -r2])


ROT_4W = sp.diag(-1, 1, -1)  # {4} -> {w}: x_w along the axle


def torus_inertia(m, r1, r2):
    """Paper, after eq. (16): I_w in {w}, x_w the axle."""
    a = m * (3 * r1**2 + 4 * r2**2) / 4
    b = m * (5 * r1**2 + 4 * r2**2) / 8
    return sp.diag(a, b, b)


def wheel_pose(jet, u, v, psi, r1, r2):
    """T_0w = T_01(u_g, v_g) T_12(psi) T_23(u_w) T_34(v_w) T_4w (Appendix A, orthonormal {1})."""
    R01 = ground_frame(jet)
    pc = sp.Matrix([0, 0, 0])  # filled by the caller with (u_g, v_g, f)
    R12 = transform_12(psi)
    R23, t23 = transform_23(u, r1)
    R34, t34 = transform_34(v, r2)
    R = R01 * R12 * R23 * R34 * ROT_4W
    offset = R01 * R12 * (t23 + R23 * t34)  # wheel centre minus contact point, in {0}
    return R, offset, R01, pc


def ground_rates(co, jet):
    """Angular velocity of the ground frame {1} (Appendix A, orthonormal {1}) as omega_1 = G (u_g-dot, v_g-dot)
    in {0}, and 'Gdot qd' = d/dt (G (u_g-dot, v_g-dot)) along the motion with qdd = 0.

    vee(R_01-dot R_01^T) expands badly in SymPy; written in {1} it is short. With a = |(1, 0, fx)|,
    b = |(-fx, -fy, 1)|, x1 = (1, 0, fx)/a, z1 = n and y1 = (-fx fy, a^2, fy)/(a b), and fx', fy' the
    rates of fx, fy along the motion, the components (omega.x1, omega.y1, omega.z1) =
    (-z1'.y1, z1'.x1, x1'.y1) are
        ((a^2 fy' - fx fy fx') / (a b^2),  -fx' / (a b),  fy fx' / (a^2 b)).
    Since sum_i c_i e_i' = omega x omega = 0 for omega = sum_i c_i e_i, 'Gdot qd' is R_01 times the
    rates of those components: the only place the third terrain partials enter the wheel.
    """
    fx, fy = jet["fx"], jet["fy"]
    ugd, vgd = co.qd[2], co.qd[3]
    fxd = jet["fxx"] * ugd + jet["fxy"] * vgd
    fyd = jet["fxy"] * ugd + jet["fyy"] * vgd
    a2, b2 = 1 + fx**2, 1 + fx**2 + fy**2
    c = [(a2 * fyd - fx * fy * fxd) / (sp.sqrt(a2) * b2), -fxd / sp.sqrt(a2 * b2), fy * fxd / (a2 * sp.sqrt(b2))]
    R01 = ground_frame(jet)
    G = (R01 * sp.Matrix(c)).jacobian([ugd, vgd])
    gdot = R01 * sp.Matrix([co.time_derivative(ck) for ck in c])
    return G, gdot


def _check_ground_rates(co, jet, R01, G, gdot):
    """ground_rates against the definition omega_1^ = R_01-dot R_01^T at two fixed rational points, to 40 digits
    (a cheap guard: comparing the expressions symbolically takes minutes)."""
    Gdef = sp.Matrix.hstack(*[vee(R01.applyfunc(lambda e, k=k: co.partial(e, k)) * R01.T) for k in (2, 3)])
    gdef = (Gdef * sp.Matrix(co.qd[2:4])).applyfunc(co.time_derivative)
    syms = [jet[n] for n in ("fx", "fy", "fxx", "fxy", "fyy", "fxxx", "fxxy", "fxyy", "fyyy")] + co.qd[2:4]
    for k0 in (1, 4):
        at = {s: sp.Rational(((k0 + 3 * i) % 11) - 5, 7) for i, s in enumerate(syms)}
        for mine, ref in ((G, Gdef), (gdot, gdef)):
            if any(abs(e.subs(at).evalf(40)) > 1e-30 for e in (mine - ref)):
                raise AssertionError("ground_rates disagrees with vee(R_01-dot R_01^T)")


def _inputs(co, jet, params):
    """The kernels' arguments, in the order of their C signature: q, qd, the terrain jet, p."""
    inputs = Inputs()
    inputs.add("q", co.q)
    inputs.add("qd", co.qd)
    inputs.add_at("jet", 0, [jet[n] for n in ("f", "fx", "fy", "fxx", "fxy", "fyy", "fxxx", "fxxy", "fxyy", "fyyy")])
    inputs.add("p", params)
    return inputs


def _doc():
    """The kernels' inputs as wmr_wheel_kernels.txt lists them; the header gets no defines."""
    return {
        "defines": [],
        "inputs": [
            "q[5]   = (u_w, v_w, u_g, v_g, psi)  [rad, rad, m, m, rad]",
            "qd[5]  = their rates",
            "jet[10] = terrain jet at (u_g, v_g): f, fx, fy, fxx, fxy, fyy, fxxx, fxxy, fxyy, fyyy",
            "p[%d]   = %s" % (len(PARAM_DECL), ", ".join("%s [%s]" % (q.name, q.unit) for q in PARAM_DECL)),
        ],
    }


def build():
    co = Coordinates(NAMES)
    jet = Jet("g", 0)
    co.add_ground(jet, 2, 3)
    u, v, ug, vg, psi = co.q
    g, m, r1, r2 = (sp.Symbol(n, positive=True) for n in PARAMS)

    R, offset, R01, _ = wheel_pose(jet, u, v, psi, r1, r2)
    pc = sp.Matrix([ug, vg, jet["f"]])
    pw = pc + offset
    body = RigidBody("wheel", R, pw, m, torus_inertia(m, r1, r2))
    M, h, ke, pe, Jv, Jw = body_dynamics(co, body, g)

    # No slip (paper eq. 18): the wheel's material point at the contact has zero velocity,
    # v_c = V_w + omega x (p_c - p_w), omega = R Omega in {0}. Linear in qd: v_c = A qd.
    A = Jv - skew(pc - pw) * R * Jw
    qd = sp.Matrix(co.qd)
    vc = A * qd
    x1, y1, z1 = R01[:, 0], R01[:, 1], R01[:, 2]
    Psi = sp.Matrix.vstack(x1.T * A, y1.T * A)   # 2 x 5
    psi_qd = Psi * qd
    psidot_qd = psi_qd.applyfunc(co.time_derivative)
    slip = [x1.dot(vc), y1.dot(vc), z1.dot(vc)]

    # Contact-chain Jacobians in {0} for the robot's closure constraints: V_w = Jv qd,
    # omega = R Omega = (R Jw) qd, and their 'Jdot qd' terms.
    Jw0 = R * Jw
    jdv = (Jv * qd).applyfunc(co.time_derivative)
    jdw0 = (Jw0 * qd).applyfunc(co.time_derivative)

    # The terrain chain alone, for lib/wheel_kin.hpp (which does the joint chain {1}->{w} numerically).
    G, gdot = ground_rates(co, jet)
    _check_ground_rates(co, jet, R01, G, gdot)

    inputs = _inputs(co, jet, [g, m, r1, r2])

    P = "wmr_gen_wheel_"
    DYN = [("M", 25), ("H", 5), ("PSI", 10), ("PSIDOT_QD", 2)]
    JAC = [("JV", 15), ("JW", 15), ("JDV", 3), ("JDW", 3)]
    kernels = [
        Kernel(P + "pose", list(R) + list(pw), "pose of the wheel: R_0w and its centre p_w in {0}",
               "R_0w (3x3 row-major), p_w (3)", [("R", 9), ("PW", 3)]),
        Kernel(P + "mass", list(M), "mass matrix M(q), KE = 1/2 qd^T M qd (paper eq. 16)", "M (5x5 row-major)", [("M", 25)]),
        Kernel(P + "bias", list(h), "bias h(q, qd) = C(q, qd) qd + dPE/dq: M qdd + h = Q + Psi^T lambda (paper eq. 5)",
               "h (5)", [("H", 5)]),
        Kernel(P + "cons", list(Psi), "no-slip constraint matrix Psi (paper eq. 18): (x1, y1) . v_c = Psi qd",
               "Psi (2x5 row-major)", [("PSI", 10)]),
        Kernel(P + "cons_dot", list(psidot_qd), "Psidot qd, the time derivative of Psi along the motion",
               "Psidot qd (2)", [("PSIDOT_QD", 2)]),
        Kernel(P + "dyn", list(M) + list(h) + list(Psi) + list(psidot_qd),
               "everything one dynamics evaluation needs, sharing subexpressions: M, h, Psi, Psidot qd",
               "M (25), h (5), Psi (10), Psidot qd (2)", DYN),
        Kernel(P + "dynjac", list(M) + list(h) + list(Psi) + list(psidot_qd) + list(Jv) + list(Jw0) + list(jdv) + list(jdw0),
               "dyn and jac in one pass (the robot needs both per wheel; they share most subexpressions)",
               "M (25), h (5), Psi (10), Psidot qd (2), J_v (15), J_w (15), Jdot_v qd (3), Jdot_w qd (3)", DYN + JAC),
        Kernel(P + "jac", list(Jv) + list(Jw0) + list(jdv) + list(jdw0),
               "contact-chain Jacobians in {0}: V_w = J_v qd, omega = J_w qd, and Jdot qd (robot closure rows)",
               "J_v (3x5 row-major), J_w (3x5 row-major), Jdot_v qd (3), Jdot_w qd (3)", JAC),
        Kernel(P + "obs", list(pw) + list(pc) + slip + [ke, pe],
               "observables: wheel centre, contact point, slip velocity in {1}, energies",
               "p_w (3), p_c (3), slip (x1, y1, z1 components of v_c) (3), KE, PE",
               [("PW", 3), ("PC", 3), ("SLIP", 3), ("KE", 1), ("PE", 1)]),
        Kernel(P + "ground", list(R01) + list(G),
               "ground frame {1} and the Jacobian of its angular velocity: omega_1 = G (u_g-dot, v_g-dot) in {0}",
               "R_01 = [x1 y1 z1] (3x3 row-major), G (3x2 row-major)", [("R01", 9), ("G", 6)], sqrt_powers=True),
        Kernel(P + "ground_dot", list(gdot),
               "Gdot qd: the rate of omega_1 along the motion with qdd = 0 (third terrain partials); apart from "
               "ground so that every user of R_01 and G sees the same bits",
               "Gdot qd (3)", [("GDOT_QD", 3)], sqrt_powers=True),
    ]
    return kernels, inputs, _doc()
