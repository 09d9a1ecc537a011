"""A plain Python/numpy reference implementation of the closed loop the two FMUs fly: the paper's
plant (eq. 1 with Table 1's parameters) and its ESO + adaptive RBF-network position law
(`eso_rbf`) with the allocation, command filters and attitude loop the controller FMU wraps
around it.

Written from the paper and from reading the Rust sources, to compute the same thing
independently (its own matrix exponential, its own Lyapunov solution, its own random numbers):

plant (plant_fmu/src/physics/dynamics.rs, plant.rs, payload.rs, wind.rs, rng.rs, grid.rs)
    eq. (1), erratum 1 (gravity outside the 1/m): z'' = cos(theta)cos(phi) u1/m - g + d3,
    u2, u3 forces entering as l/I u (erratum 12), u4 a torque; the paper's disturbance signals
    read as accelerations (erratum 2). Classical RK4 with 1e-4 s substeps on the absolute grid
    k*1e-4 s; the piecewise-constant disturbances (white-noise wind) taken at each substep's
    midpoint, the Case 2 payload signal at the stage times, both from `onset` on. The
    white-noise wind is reproduced exactly: SplitMix64 used as a counter-based hash of
    (seed, axis, hold-interval index), uniform in +-5 m/s^2, held 0.1 s.
controller (src/control/controller.rs, eso.rs, rbf.rs, eso_rbf.rs, lyapunov.rs, allocation.rs,
            command_filter.rs, attitude.rs, trajectory.rs; src/fmu.rs for the FMU's defaults)
    per axis: the one-parameter ESO (4) with beta = 3w, 3w^2, w^3 (w = 20 rad/s), discretised
    exactly (zero-order hold, the augmented-matrix exponential), integrating the nominal gain
    1/m times the force actually applied; the RBF network (19)-(20), 5 nodes with centres
    c_j = (c_j, c_j), c = -1 ... 1, width 3, initial weights the least-norm ones giving
    G_hat = 1/m at zero error; the law (21) with kp = 5, kd = 8; the adaptive law (22) per axis,
    Q^T Xi Theta = q Xi12 + qd Xi22 from the Lyapunov equation (29) with theta = I, updated
    semi-implicitly (weights first, then the control), projected onto
    G_hat in [0.5/m, 2/m] and with the weight norm capped at 100;
    the allocation: exact inversion of eq. (1)'s translational part for the desired yaw, with the
    vertical minimum 1 N, the tilt limit 0.61 rad and the thrust limits 0 ... 30 N;
    second-order command filters (w 40 rad/s, zeta 1, exact ZOH) on the desired angles; the
    feedback-linearising attitude PD (w 20 rad/s, zeta 1) with the nominal inertias, outputs
    clamped at +-1000 (the FMU's u2_max ... u4_max).

The trajectory is the paper's Case 2 helix x = 5 sin(t/3), y = 5 cos(t/3), z = 0.8 t.

Timing of the loop, as the co-simulation master runs it at the 1 ms communication step: at
t_k = k h the plant's state is measured, the controller samples it and its output is held
while the plant integrates over [t_k, t_k + h).
"""

from __future__ import annotations

import math

import numpy as np

# ---- Table 1 -------------------------------------------------------------------------------
M = 1.2  # kg
G = 9.8  # m/s^2
L = 0.16  # m
IX = 1.7e-2  # kg m^2
IY = 1.7e-2
IZ = 2.8e-2

DT = 1e-3  # controller sample period and communication step, s
SUBSTEP = 1e-4  # plant RK4 step, s

MASK64 = (1 << 64) - 1


def expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a Taylor series (no SciPy needed)."""
    a = np.asarray(a, dtype=float)
    n = a.shape[0]
    norm = float(np.max(np.sum(np.abs(a), axis=1)))
    s = max(0, math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0
    b = a / 2.0**s
    term = np.eye(n)
    out = np.eye(n)
    for k in range(1, 40):
        term = term @ b / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def zoh(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of x' = A x + B u: (Phi, Gamma)."""
    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = a
    aug[:n, n:] = b
    e = expm(aug * dt)
    return e[:n, :n], e[:n, n:]


# ---- the trajectory --------------------------------------------------------------------------


def case2_reference(t: float):
    """The Case 2 helix: [(pos, vel, acc) for x, y, z], desired yaw 0."""
    w = 1.0 / 3.0
    s, c = math.sin(w * t), math.cos(w * t)
    return (
        (5.0 * s, 5.0 * w * c, -5.0 * w * w * s),
        (5.0 * c, -5.0 * w * s, -5.0 * w * w * c),
        (0.8 * t, 0.8, 0.0),
    ), 0.0


# ---- the controller ------------------------------------------------------------------------


class EsoRbfAxis:
    """The paper's law on one axis: ESO (4), RBF network (19)-(20), law (21), adaptive law (22)."""

    def __init__(
        self,
        gravity: float,
        omega_o=20.0,
        kp=5.0,
        kd=8.0,
        gamma=1000.0,
        nodes=5,
        span=1.0,
        width=3.0,
        g_min=0.5 / M,
        g_max=2.0 / M,
        w_norm_max=100.0,
        discretisation="zoh",
    ) -> None:
        self.gravity = gravity  # g on z (the weight is part of the lumped disturbance), else 0
        self.b0 = 1.0 / M  # nominal gain G of eq. (3)
        self.kp, self.kd, self.gamma = kp, kd, gamma
        self.g_min, self.g_max, self.w_norm_max = g_min, g_max, w_norm_max
        b1, b2, b3 = 3.0 * omega_o, 3.0 * omega_o**2, omega_o**3
        a = np.array([[-b1, 1.0, 0.0], [-b2, 0.0, 1.0], [-b3, 0.0, 0.0]])
        b = np.array([[b1, 0.0], [b2, self.b0], [b3, 0.0]])
        if discretisation == "zoh":
            self.phi, self.gam = zoh(a, b, DT)
        elif discretisation == "euler":  # forward Euler, only to show the comparison's power
            self.phi, self.gam = np.eye(3) + a * DT, b * DT
        else:
            raise ValueError(f"unknown discretisation {discretisation!r}")
        # Eq. (29) with theta = I for rho = [[0, 1], [-kp, -kd]]: solving the 2x2 Lyapunov
        # equation by hand gives Xi12 = 1/(2 kp), Xi22 = (1 + 2 Xi12)/(2 kd).
        self.xi12 = 1.0 / (2.0 * kp)
        self.xi22 = (1.0 + 2.0 * self.xi12) / (2.0 * kd)
        self.centres = [-span + 2.0 * span * j / (nodes - 1) for j in range(nodes)]
        self.inv_two_b2 = 1.0 / (2.0 * width * width)
        self.w = [0.0] * nodes
        self.h = [0.0] * nodes

    def basis(self, q: float, qd: float) -> float:
        """h(x) of eq. (20) for x = [q, qd] (stored); returns ||h||^2."""
        n2 = 0.0
        for j, c in enumerate(self.centres):
            d0, d1 = q - c, qd - c
            hj = math.exp(-(d0 * d0 + d1 * d1) * self.inv_two_b2)
            self.h[j] = hj
            n2 += hj * hj
        return n2

    def output(self) -> float:
        """G_hat = W^T h, eq. (19)."""
        return sum(w * h for w, h in zip(self.w, self.h))

    def clamp(self, g: float) -> float:
        return self.g_min if math.isnan(g) else min(max(g, self.g_min), self.g_max)

    def reset(self, pos: float) -> None:
        self.z = [pos, 0.0, -self.gravity]
        n2 = self.basis(0.0, 0.0)
        self.w = [self.b0 * h / n2 for h in self.h]
        self.last_y = pos

    def update(self, pos: float, ref) -> float:
        """Eqs. (17)-(22) for one sample: the virtual force along this axis (N)."""
        x_d, v_d, a_d = ref
        z = self.z
        q = x_d - pos  # eq. (17), the measured position
        qd = v_d - z[1]  # with the ESO's velocity
        n2 = self.basis(q, qd)
        g_raw = self.output()
        v = -z[2] + a_d + self.kp * q + self.kd * qd
        s = q * self.xi12 + qd * self.xi22  # Q^T Xi Theta
        g_now = self.clamp(g_raw)
        # Adaptive law (22), semi-implicit: W' = -gamma (Q^T Xi Theta) h u with the u of the
        # current weights, applied first; then projection of G_hat onto [g_min, g_max].
        scale = -DT * self.gamma * s * (v / g_now)
        g = g_raw
        if scale != 0.0 and math.isfinite(scale):
            self.w = [w + scale * h for w, h in zip(self.w, self.h)]
            g = self.output()
        norm2 = sum(w * w for w in self.w)
        if norm2 > self.w_norm_max**2:
            f = self.w_norm_max / math.sqrt(norm2)
            self.w = [w * f for w in self.w]
            g = self.output()
        if n2 >= 1e-4:
            gc = self.clamp(g)
            if gc != g:
                self.w = [w + (gc - g) / n2 * h for w, h in zip(self.w, self.h)]
                g = self.output()
        g = self.clamp(g)
        self.last_y = pos
        return v / g  # eq. (21)

    def applied(self, u_applied: float) -> None:
        """The ESO step over the coming sample with the measurement and the applied force."""
        z, p, g = self.z, self.phi, self.gam
        y = self.last_y
        self.z = [
            p[i, 0] * z[0] + p[i, 1] * z[1] + p[i, 2] * z[2] + g[i, 0] * y + g[i, 1] * u_applied for i in range(3)
        ]


class CommandFilter:
    """x'' = w^2 (r - x) - 2 zeta w x', exact ZOH; returns value, rate, acceleration."""

    def __init__(self, omega=40.0, zeta=1.0) -> None:
        self.w, self.zeta = omega, zeta
        a = np.array([[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]])
        b = np.array([[0.0], [omega * omega]])
        self.phi, self.gam = zoh(a, b, DT)
        self.x = self.v = 0.0

    def reset(self, value: float) -> None:
        self.x, self.v = value, 0.0

    def step(self, r: float):
        x, v, w = self.x, self.v, self.w
        out = (x, v, w * w * (r - x) - 2.0 * self.zeta * w * v)
        p, g = self.phi, self.gam
        self.x = p[0, 0] * x + p[0, 1] * v + g[0, 0] * r
        self.v = p[1, 0] * x + p[1, 1] * v + g[1, 0] * r
        return out


def wrap_pi(a: float) -> float:
    if -math.pi <= a < math.pi:
        return a
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Controller:
    """Three EsoRbfAxis laws, the allocation, the command filters and the attitude loop."""

    MAX_TILT = 0.61  # rad
    U1_MIN, U1_MAX = 0.0, 30.0  # N
    FZ_MIN = 1.0  # N
    ATT_OMEGA, ATT_ZETA = 20.0, 1.0
    U234_MAX = 1e3

    def __init__(self, reference=case2_reference, discretisation="zoh") -> None:
        self.reference = reference
        self.laws = [EsoRbfAxis(gr, discretisation=discretisation) for gr in (0.0, 0.0, G)]
        self.filters = [CommandFilter(), CommandFilter(), CommandFilter()]
        self.kp = self.ATT_OMEGA**2
        self.kd = 2.0 * self.ATT_ZETA * self.ATT_OMEGA
        self.started = False

    def allocate(self, f, psi_d):
        """Exact inversion of u1 b3(phi, theta, psi_d) = F, with the limits."""
        fx, fy, fz = f
        fz = max(fz, self.FZ_MIN)
        h = math.hypot(fx, fy)
        h_max = fz * math.tan(self.MAX_TILT)
        if h > h_max:
            fx, fy = fx * h_max / h, fy * h_max / h
        norm = math.sqrt(fx * fx + fy * fy + fz * fz)
        u1 = min(max(norm, self.U1_MIN), self.U1_MAX)
        sp, cp = math.sin(psi_d), math.cos(psi_d)
        phi_d = math.asin(min(max((fx * sp - fy * cp) / norm, -1.0), 1.0))
        theta_d = math.atan2(fx * cp + fy * sp, fz)
        return u1, phi_d, theta_d

    def sample(self, t: float, meas) -> tuple[float, float, float, float]:
        """meas = (x, y, z, phi, theta, psi, phi_dot, theta_dot, psi_dot) -> (u1, u2, u3, u4)."""
        x, y, z, phi, theta, psi, p, q, r = meas
        axes, psi_d = self.reference(t)
        pos = (x, y, z)
        if not self.started:
            for law, pp in zip(self.laws, pos):
                law.reset(pp)
            for fl, a in zip(self.filters, (phi, theta, psi)):
                fl.reset(a)
            self.started = True
        f = [law.update(pp, ref) for law, pp, ref in zip(self.laws, pos, axes)]
        u1, phi_d, theta_d = self.allocate(f, psi_d)
        # The force the thrust really produces at the measured attitude goes to the observers.
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        sps, cps = math.sin(psi), math.cos(psi)
        b3 = (cf * cps * st + sf * sps, cf * st * sps - cps * sf, ct * cf)
        for law, b in zip(self.laws, b3):
            law.applied(u1 * b)
        psi_now = self.filters[2].x
        cmd = [
            self.filters[0].step(phi_d),
            self.filters[1].step(theta_d),
            self.filters[2].step(psi_now + wrap_pi(psi_d - psi_now)),
        ]
        acc = []
        for i, (ang, rate) in enumerate(zip((phi, theta, psi), (p, q, r))):
            e = cmd[i][0] - ang
            if i == 2:
                e = wrap_pi(e)
            acc.append(cmd[i][2] + self.kd * (cmd[i][1] - rate) + self.kp * e)
        # Feedback linearisation of eq. (1)'s rotational part with the nominal inertias.
        u2 = IX / L * (acc[0] - q * r * (IY - IZ) / IX)
        u3 = IY / L * (acc[1] - p * r * (IZ - IX) / IY)
        u4 = IZ * (acc[2] - p * q * (IX - IY) / IZ)
        lim = self.U234_MAX
        return u1, min(max(u2, -lim), lim), min(max(u3, -lim), lim), min(max(u4, -lim), lim)


# ---- the plant -------------------------------------------------------------------------------


def mix64(z: int) -> int:
    """The SplitMix64 finaliser."""
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return z ^ (z >> 31)


class WhiteNoiseWind:
    """The paper's wind d_w: per axis uniform in +-amplitude, held over `hold` s from `onset`,
    sample k of axis a the k-th output of a SplitMix64 stream keyed by (seed, 0x100 + a)."""

    GAMMA = 0x9E3779B97F4A7C15

    def __init__(self, seed=1, amplitude=5.0, onset=25.0, hold=0.1) -> None:
        s = mix64((seed & MASK64) ^ 0x6A09E667F3BCC909)
        self.bases = [mix64((s + (0x0100 + a) * 0xD1B54A32D192ED03) & MASK64) for a in range(3)]
        self.amplitude, self.onset, self.hold = amplitude, onset, hold

    def at(self, t: float):
        k = grid_index(t, self.onset, self.hold)
        if k < 0:
            return (0.0, 0.0, 0.0)
        out = []
        for base in self.bases:
            bits = mix64((base + (k & MASK64) * self.GAMMA) & MASK64)
            u = (bits >> 11) * (1.0 / (1 << 53))
            out.append(self.amplitude * (2.0 * u - 1.0))
        return tuple(out)


def grid_index(t: float, origin: float, period: float) -> int:
    """Index of the grid interval containing t, a time within 1e-9 (relative) of a grid point
    counting as on it (plant_fmu/src/physics/grid.rs)."""
    r = (t - origin) / period
    n = math.copysign(math.floor(abs(r) + 0.5), r)
    tol = min(1e-9 * max(abs(r), 1.0), 1e-3)
    return int(n) if abs(r - n) <= tol else math.floor(r)


def reached(t: float, t0: float) -> bool:
    return t >= t0 - 1e-9 * max(abs(t0), abs(t), 1e-3)


def case2_payload(t: float):
    """The paper's Case 2 payload signals d_q, m/s^2."""
    return (
        -1.5 * math.sin(0.2 * t) + 0.7 * math.cos(0.6 * t),
        2.0 * math.sin(t),
        2.0 * math.cos(0.3 * t),
    )


class Plant:
    """Eq. (1), state [x, y, z, vx, vy, vz, phi, theta, psi, phi', theta', psi'], RK4 at 1e-4 s."""

    def __init__(self, payload=False, wind=False, onset=25.0, seed=1, x0=None) -> None:
        self.s = np.zeros(12) if x0 is None else np.array(x0, dtype=float)
        self.k = 0  # substep grid index
        self.payload, self.onset = payload, onset
        self.wind = WhiteNoiseWind(seed=seed, onset=onset) if wind else None

    @staticmethod
    def rhs(s: np.ndarray, u, d) -> np.ndarray:
        x, y, z, vx, vy, vz, phi, th, psi, p, q, r = s
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(th), math.cos(th)
        sp, cp = math.sin(psi), math.cos(psi)
        u1, u2, u3, u4 = u
        return np.array(
            [
                vx,
                vy,
                vz,
                (cf * cp * st + sf * sp) * u1 / M + d[0],
                (cf * st * sp - cp * sf) * u1 / M + d[1],
                ct * cf * u1 / M - G + d[2],
                p,
                q,
                r,
                q * r * (IY - IZ) / IX + L / IX * u2,
                p * r * (IZ - IX) / IY + L / IY * u3,
                p * q * (IX - IY) / IZ + u4 / IZ,
            ]
        )

    def outputs(self):
        """The measured state (no sensor noise): x, y, z, phi, theta, psi and the rates."""
        s = self.s
        return (s[0], s[1], s[2], s[6], s[7], s[8], s[9], s[10], s[11])

    def step(self, u, h=DT) -> None:
        """Holds u over h (a whole number of substeps)."""
        for _ in range(round(h / SUBSTEP)):
            ta, tb = self.k * SUBSTEP, (self.k + 1) * SUBSTEP
            hs = tb - ta
            tm = ta + 0.5 * hs
            # Piecewise-constant disturbance at the substep's midpoint; the payload signal at
            # the stage times, from the onset (decided at the midpoint).
            w = self.wind.at(tm) if self.wind is not None else (0.0, 0.0, 0.0)
            on = self.payload and reached(tm, self.onset)

            def d(t, on=on, w=w):  # bound now: called within this substep only
                if not on:
                    return w
                dq = case2_payload(t)
                return (w[0] + dq[0], w[1] + dq[1], w[2] + dq[2])

            da, dm, db = d(ta), d(tm), d(tb)
            s = self.s
            k1 = self.rhs(s, u, da)
            k2 = self.rhs(s + 0.5 * hs * k1, u, dm)
            k3 = self.rhs(s + 0.5 * hs * k2, u, dm)
            k4 = self.rhs(s + hs * k3, u, db)
            self.s = s + hs / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
            self.k += 1


# ---- the closed loop -------------------------------------------------------------------------


def fly(duration: float, payload=False, wind=False, onset=25.0, seed=1, x0=None, discretisation="zoh"):
    """Flies Case 2 for `duration` s at the 1 ms step; `x0` is the plant's initial state and
    `discretisation` the ESO's ("zoh" as the controller FMU, or "euler").

    Returns a dict of arrays: `time` (k h, k = 0 ... n), the plant's outputs at those times
    (`x` ... `psi_dot`) and the controller's outputs `u1` ... `u4` computed at them (the last
    one held, as the master records it)."""
    n = int(round(duration / DT))
    plant = Plant(payload=payload, wind=wind, onset=onset, seed=seed, x0=x0)
    ctrl = Controller(discretisation=discretisation)
    ys = np.empty((n + 1, 9))
    us = np.empty((n + 1, 4))
    u = (0.0, 0.0, 0.0, 0.0)
    for k in range(n):
        t = k * DT
        y = plant.outputs()
        u = ctrl.sample(t, y)
        ys[k] = y
        us[k] = u
        plant.step(u)
    ys[n] = plant.outputs()
    us[n] = u
    names = ["x", "y", "z", "phi", "theta", "psi", "phi_dot", "theta_dot", "psi_dot"]
    out = {"time": np.arange(n + 1) * DT}
    out.update({name: ys[:, i] for i, name in enumerate(names)})
    out.update({f"u{i + 1}": us[:, i] for i in range(4)})
    return out
