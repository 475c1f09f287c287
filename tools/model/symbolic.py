"""Shared machinery for the symbolic models: terrain jets, total derivatives, frames, rigid bodies.

The terrain f(x, y) never appears as a SymPy function. Each ground contact point carries a "jet" of
ten symbols (f, fx, fy, fxx, fxy, fyy, fxxx, fxxy, fxyy, fyyy), evaluated at run time by the terrain
module (lib/terrain.cpp). Differentiating an expression with respect to the contact's ground
coordinates (u_g, v_g) therefore uses the chain rule through the jet: d(fx)/du_g = fxx, and so on.
The paper's footnote 1 is why third partials suffice: M needs second partials (through V_w), the bias
and Psidot need third, and nothing here differentiates further (we assert it).
"""

import sympy as sp

JET_NAMES = ("f", "fx", "fy", "fxx", "fxy", "fyy", "fxxx", "fxxy", "fxyy", "fyyy")
# partial of each jet entry with respect to x and to y (None: would need 4th partials)
_DX = {"f": "fx", "fx": "fxx", "fy": "fxy", "fxx": "fxxx", "fxy": "fxxy", "fyy": "fxyy"}
_DY = {"f": "fy", "fx": "fxy", "fy": "fyy", "fxx": "fxxy", "fxy": "fxyy", "fyy": "fyyy"}


class Jet:
    """The ten terrain symbols of one ground contact point, stored at jet[offset + k]."""

    def __init__(self, tag, offset):
        self.offset = offset
        self.sym = {n: sp.Symbol("%s_%s" % (n, tag), real=True) for n in JET_NAMES}

    def __getitem__(self, name):
        return self.sym[name]


class Coordinates:
    """Generalized coordinates q, rates qd, and the jets that depend on some of them.

    ground: list of (jet, index of u_g in q, index of v_g in q).
    """

    def __init__(self, names):
        self.names = list(names)
        self.q = [sp.Symbol(n, real=True) for n in names]
        self.qd = [sp.Symbol(n + "_dot", real=True) for n in names]
        self.ground = []

    @property
    def n(self):
        return len(self.q)

    def add_ground(self, jet, iu, iv):
        self.ground.append((jet, iu, iv))

    def partial(self, expr, k):
        """d expr / d q_k, with the terrain jets as functions of their contact's (u_g, v_g)."""
        out = sp.diff(expr, self.q[k])
        for jet, iu, iv in self.ground:
            if k not in (iu, iv):
                continue
            step = _DX if k == iu else _DY
            for name in JET_NAMES:
                s = jet[name]
                if not expr.has(s):
                    continue
                if name not in step:
                    raise ValueError("expression needs a 4th partial of the terrain (%s)" % s)
                out += sp.diff(expr, s) * jet[step[name]]
        return out

    def jacobian(self, vec):
        """d vec / d q as a (len(vec) x n) matrix."""
        return sp.Matrix([[self.partial(e, k) for k in range(self.n)] for e in vec])

    def time_derivative(self, expr):
        """d/dt of expr(q) along q' = qd (qd itself held fixed: the 'Jdot qd' product)."""
        return sum((self.partial(expr, k) * self.qd[k] for k in range(self.n)), sp.Integer(0))


def vee(S):
    """Axial vector of a skew-symmetric 3x3 matrix."""
    return sp.Matrix([S[2, 1], S[0, 2], S[1, 0]])


def skew(v):
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rot_x(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def ground_frame(jet):
    """Ground contact frame {1} (docs/design.md §2.4): orthonormal by Gram-Schmidt.

    The paper (Appendix A) uses {f_u/|f_u|, f_v/|f_v|, n}, which is not orthogonal where
    fx fy != 0; we keep x1 along f_u, take z1 = n and complete with y1 = z1 x x1.
    """
    fx, fy = jet["fx"], jet["fy"]
    x1 = sp.Matrix([1, 0, fx]) / sp.sqrt(1 + fx**2)
    z1 = sp.Matrix([-fx, -fy, 1]) / sp.sqrt(1 + fx**2 + fy**2)
    y1 = z1.cross(x1)
    return sp.Matrix.hstack(x1, y1, z1)


class RigidBody:
    """Pose (R, p) of a body as functions of q; mass m, body-frame inertia I (3x3)."""

    def __init__(self, name, R, p, mass, inertia):
        self.name, self.R, self.p, self.mass, self.inertia = name, R, p, mass, inertia

    def jacobians(self, coords):
        """J_v (3 x n): d p / d q;  J_w (3 x n): body angular velocity Omega = J_w qd."""
        Jv = coords.jacobian(self.p)
        RT = self.R.T
        cols = [vee(RT * self.R.applyfunc(lambda e, k=k: coords.partial(e, k))) for k in range(coords.n)]
        Jw = sp.Matrix.hstack(*cols)
        return Jv, Jw


def body_dynamics(coords, body, g):
    """Mass-matrix and bias contributions of one rigid body, in Jacobian (Kane / Newton-Euler) form.

    Lagrange's equations for a rigid body with V = J_v qd and body rate Omega = J_w qd give
        J_v^T m (J_v qdd + Jdot_v qd) + J_w^T (I (J_w qdd + Jdot_w qd) + Omega x I Omega) + dPE/dq,
    which is what the paper's C_ij (Christoffel symbols of M) and V_i = dPE/dq amount to, without
    differentiating M. PE = m g z (paper eq. 17).
    """
    Jv, Jw = body.jacobians(coords)
    qd = sp.Matrix(coords.qd)
    V = Jv * qd
    W = Jw * qd
    m, I = body.mass, body.inertia
    M = m * Jv.T * Jv + Jw.T * I * Jw
    jdv = V.applyfunc(coords.time_derivative)
    jdw = W.applyfunc(coords.time_derivative)
    h = m * Jv.T * jdv + Jw.T * (I * jdw + W.cross(I * W)) + m * g * Jv[2, :].T
    ke = sp.Rational(1, 2) * (m * V.dot(V) + W.dot(I * W))
    pe = m * g * body.p[2]
    return M, h, ke, pe, Jv, Jw
