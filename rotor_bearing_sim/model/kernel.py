"""The compiled bearing force kernel: the one source of truth for the physics.

Everything that needs a bearing load, K^b or D^b — the integrator, the static equilibrium, the
modal analysis and the published K^cg — calls :func:`bearing_load` here. Compiled with numba
(nopython, cached).

Per ball j at the fixed-frame angle ψ_j = ψc + φ_j, φ_j = 2π(j−1)/Nb (Eqs 26–29,
docs/conventions.md):

    S_a = z + w_o + r_m(θx sin ψ_j − θy cos ψ_j) + S_o sin α_o,
    S_r = x cos ψ_j + y sin ψ_j + S_o cos α_o,
    S_j = √(S_a² + S_r²),  δ_j = S_j − S_o,  P_j = K̄ δ_j^n  (δ_j > 0, else 0; n = 3/2).

With g_r = ∂S_r/∂q^b, g_a = ∂S_a/∂q^b, e_j = cos α_j g_r + sin α_j g_a = ∇S_j and
u_j = −sin α_j g_r + cos α_j g_a, the load on the outer ring (Eqs 30–31, 56–58) and its
derivatives are

    F^b = Σ (P_j + D_j) e_j,   D_j = C_v dS_j/dt  (Eq 55; the total derivative, with the
                                                   cage-rotation term of Eq 63),
    K^b = ∂F_e/∂q^b = Σ [n P_j/δ_j e_j e_jᵀ + P_j/S_j u_j u_jᵀ]     (Appendix A, corrected),
    D^b = ∂F_d/∂q̇^b = C_v Σ e_j e_jᵀ                                  (Appendix B, corrected).

As in Eq 55 the damping acts wherever the ball is in contact (δ_j > 0), whatever the sign of
dS_j/dt: a separating ball may briefly pull (P_j + D_j < 0; on the SKF 6002 rotor about 1 % of
contacts, down to −0.09 N). The fixed-frame ball angle ψ_j is the paper's Ω_c t + φ_j, so the
rotating-frame algebra of Eqs 33–51 reduces to the expressions above. Ball angles come from the
cage angle by a rotation of the fixed offsets (cos φ_j, sin φ_j): one cos/sin pair per call,
none per ball, and a ball loop without branches that the compiler vectorises.

Each of these is written once, as an inlined function, and the three ball loops (the force
:func:`_bearing_sum`, the matrices :func:`_matrices`, :func:`ball_states`) are built from them:
:func:`_contact` is a ball's contact geometry (ψ_j, α_j, S_j, δ_j), :func:`_ball_load` the load
law, :func:`_along` the vectors e_j, u_j and the ball's load in q^b space. A fault model changes
δ_j in :func:`_contact` only (see there); the load law and everything built on it follow.

A fault enters as a per-ball offset of the deformation, δ_j = S_j − S_o + o_j with
o_j = −λ_j + w_j + ΔD_j (docs/conventions.md, "Faults and sensors"): :func:`fault_offsets` fills
``offsets[b, 0, j]`` from the fault tables of :mod:`.faults` at the angles and time of a call (a
healthy bearing's offsets stay 0), and the part on the inner contact, o_i (an inner-race spall
or waviness, the inner contact of a ball spall, half a diameter deviation), in
``offsets[b, 1, j]``: with ball inertia δ_i takes o_i and δ_o the rest o_j − o_i. o_j does not
depend on q^b, so K^b and D^b keep their forms.

With the balls' inertia (``model.ball_inertia`` centrifugal or gyroscopic, ``P_MODE`` > 0) each
ball sits in its own quasi-static equilibrium between the two curvature centres
(:mod:`.ball_equilibrium`: Jones-Harris, outer-race control, separate inner and outer
deformations and contact angles), solved per ball (:func:`stepping_sum` in the stepping loop:
a Newton step at the RK4 step's last stage, chord steps at the others; :func:`converged_ball`
elsewhere); the bearing transmits the inner contacts' loads,
F^b = Σ (Q_i + D_j) e_i with e_i the inner contact's direction, and K^b is its exact tangent
with every ball re-solved (per-ball condensation, :func:`_inertial_sum`). Without it
(``P_MODE`` 0, the paper's model) the ball loops above run unchanged. At Ωs = 0 the two agree
(the ball on the line S, δ split in the ratio of the Hertz constants).

A bearing is a row of a float64 parameter array (columns: the ``P_*`` constants), of a
``rings`` array (2 × Nb per bearing: cos φ_j, sin φ_j), of an ``offsets`` array (2 × Nb per
bearing: o_j and its inner part o_i, m) and of a ``work`` array (:func:`new_work`).
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from . import ball_equilibrium as ball
from .array_views import borrowed_flat
from .kernel_options import FASTMATH, JIT

# parameter vector layout of one bearing
P_RM = 0  # pitch radius r_m, m
P_SO = 1  # unloaded centre distance S_o = B·D_b, m
P_SA0 = 2  # S_o sin α_o, m
P_SR0 = 3  # S_o cos α_o, m
P_WO = 4  # axial preload deflection w_o (Eq 22), m
P_KBAR = 5  # load-deflection constant K̄ (Eq 24), N/m^n
P_CV = 6  # ball contact damping C_v, N·s/m
P_NB = 7  # number of balls
P_POS = 8  # signed axial position L from the mass centre, m
P_CAGE = 9  # cage-to-shaft speed ratio Ωc/Ωs
P_MODE = 10  # ball inertia: 0 none (the paper's model), 1 centrifugal, 2 gyroscopic
P_RI = 11  # inner groove centre to ball centre unloaded, (f_i − ½)D_b, m
P_RO = 12  # outer groove centre to ball centre unloaded, (f_o − ½)D_b, m
P_KI = 13  # inner contact's load-deflection constant K̄_i, N/m^1.5
P_KO = 14  # outer contact's K̄_o, N/m^1.5
P_DB = 15  # ball diameter D_b, m
P_GAMMA = 16  # γ' = D_b/d_m
P_FC = 17  # ½ m d_m: F_c = P_FC ω_c², kg·m
P_JB = 18  # the ball's polar moment of inertia J = m D_b²/10 (0 without M_g), kg·m²
N_PARAMS = 19

#: the ball-inertia modes, by their ``P_MODE`` value
BALL_INERTIA = ("none", "centrifugal", "gyroscopic")

#: the fault tables of a set of bearings as the compiled kernels take them (built by
#: :func:`.faults.fault_tables`): ``faulted`` (nb: 1 if a fault offsets the balls),
#: ``deviations`` ΔD_j (nb × Nb, m), ``spalls`` (nb × 3 parts × SP_N), ``waviness``
#: (nb × 2 races × L orders × (1 + 2 Nb))
FaultArrays = namedtuple("FaultArrays", ("faulted", "deviations", "spalls", "waviness"))

# the rows of a bearing's spall table: its parts, in the order of config.SPALL_PARTS
PART_OUTER_RACE, PART_INNER_RACE, PART_BALL = 0, 1, 2
# the columns of a spall row
SP_DEPTH = 0  # depth, m (0: no spall)
SP_WIDTH = 1  # arc width when its growth starts, m
SP_GROWTH = 2  # width growth, m/s
SP_MAXW = 3  # largest width, m (0: no limit)
SP_HALF_SINE = 4  # 1: half-sine profile, 0: rectangular
SP_RADIUS = 5  # radius of the arc: R_o, R_i or D_b/2, m
SP_DB = 6  # ball diameter D_b, m
SP_BALL = 7  # ball spall: its ball's index j
SP_ANGLE = 8  # race spall: the angle ψ_d of its centre; ball spall: its initial spin angle; rad
SP_SPIN = 9  # ball spall: spin angle per shaft angle, BSF/f_s
SP_PITCHES = 10  # race spall: balls per rad of the race, Nb/2π
SP_ARC_PITCH = 11  # race spall: arc length between two balls' contacts, 2π R/Nb, m
SP_START = 12  # time its growth starts (the spall was set), s
SP_N = 13

#: load–deflection exponent n of a ball (point) contact, P = K̄ δ^n (Eq 29)
HERTZ_EXPONENT = 1.5



def ring_offsets(ball_count: int) -> np.ndarray:
    """(2, Nb): cos φ_j and sin φ_j of the ball offsets φ_j = 2π(j−1)/Nb."""
    phi = 2.0 * math.pi * np.arange(ball_count) / ball_count
    return np.ascontiguousarray(np.stack([np.cos(phi), np.sin(phi)]))


#: the balls a bearing's row of the working array holds (the largest ``ball_count``): a
#: constant row length, so that the compiler sees the stepping loop's rows apart
BALLS_MAX = 200
#: the rows of work[b] (:func:`new_work`) beyond the ball centres and marks, left by the
#: stepping loop: each ball's S (S_r, S_a, m) at its last stage; from its last solve
#: X = R_V⁻¹ R_S (dV/dS = −X) and R_V⁻¹ (2×2 row-major each), n_i, n_o and F_c, ∂F_c/∂α_i,
#: ∂F_c/∂α_o, f, ∂f/∂α_i, ∂f/∂α_o there (f = −2M_g/D_b, N)
W_BASE = 4
W_X = 6
W_JINV = 10
W_NI = 14
W_NO = 16
W_KIN = 18
W_ROWS = 24


def new_work(n_bearings: int, ball_count: int) -> np.ndarray:
    """The kernel's per-ball working array (n_bearings × ``W_ROWS`` × ``BALLS_MAX``):
    work[b, 0] the deformations δ_j (m) left by :func:`bearing_load`, work[b, 1:3] each ball's
    centre (V_r, V_a, m) from the outer groove's curvature centre with ball inertia (the next
    solve's start; V_r ≤ 0: not known yet), work[b, 3] the stepping loop's mark of the balls it
    stepped (1) or left to :func:`step_ball` (0), work[b, 4:24] what its stages between two
    solves take (``W_BASE`` …)."""
    if ball_count > BALLS_MAX:
        raise ValueError(f"new_work: {ball_count} balls, at most {BALLS_MAX}")
    return np.zeros((n_bearings, W_ROWS, BALLS_MAX))


@njit(**JIT, inline="always")
def _constants(params, b):
    """(r_m, S_o, S_o sin α_o + w_o, S_o cos α_o, K̄, C_v) of bearing b."""
    return (params[b, P_RM], params[b, P_SO], params[b, P_SA0] + params[b, P_WO],
            params[b, P_SR0], params[b, P_KBAR], params[b, P_CV])


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _ball_angle(rings, b, j, cos_psi, sin_psi):
    """(cos ψ_j, sin ψ_j) of ball j at cage angle ψc: ψ_j = ψc + φ_j, by rotation."""
    return (cos_psi * rings[b, 0, j] - sin_psi * rings[b, 1, j],
            sin_psi * rings[b, 0, j] + cos_psi * rings[b, 1, j])


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _contact(rings, offsets, b, j, cos_psi, sin_psi, x, y, z, tx, ty, rm, sa0, sr0, so):
    """Contact geometry of ball j of bearing b at cage angle ψc (cos_psi, sin_psi) and
    q^b = (x, y, z, tx, ty) (Eqs 25–28), with the constants of :func:`_constants`:
    (cos ψ_j, sin ψ_j, cos α_j, sin α_j, S_j m, δ_j m).

    The one place a ball's deformation δ_j is formed: the force, K^b, D^b and the ball states
    all take it from here. A fault's per-ball offset o_j = offsets[b, 0, j] enters here and
    nowhere else, δ_j = S_j − S_o − λ_j + w_j + ΔD_j (docs/conventions.md, "Faults and sensors");
    it does not depend on q^b, so ∂δ_j/∂q^b = e_j and the forms of K^b and D^b stay as they
    are."""
    c, s = _ball_angle(rings, b, j, cos_psi, sin_psi)
    sr = x * c + y * s + sr0
    sa = z + sa0 + rm * (tx * s - ty * c)
    big_s = np.sqrt(sr * sr + sa * sa)
    inv_s = 1.0 / big_s
    return c, s, sr * inv_s, sa * inv_s, big_s, big_s - so + offsets[b, 0, j]


def spall_extent(width: float, growth_rate: float, max_width: float, depth: float,
                 ball_diameter: float, elapsed: float) -> tuple[float, float]:
    """(w, λ_max) of a spall ``elapsed`` s after its growth started: the arc width
    w = min(width + growth_rate · elapsed, max_width) (no limit if max_width is 0) and the
    depth a ball reaches, λ_max = min(depth, D_b/2 − √(D_b²/4 − w²/4)) (docs/conventions.md,
    "Faults and sensors"), m. Plain Python here (the twin's diagnostics, the dataset's
    labels); compiled into the kernels as :func:`_spall_extent`."""
    w = width + growth_rate * elapsed
    if max_width > 0.0 and w > max_width:
        w = max_width
    wc = w if w < ball_diameter else ball_diameter
    lam = 0.5 * ball_diameter - math.sqrt(0.25 * (ball_diameter * ball_diameter - wc * wc))
    return w, lam if lam < depth else depth


_spall_extent = njit(**JIT, fastmath=FASTMATH, inline="always")(spall_extent)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _spall_size(spalls, b, k, t):
    """(w, λ_max) of spall k of bearing b at time t (s), m (:func:`spall_extent`)."""
    return _spall_extent(spalls[b, k, SP_WIDTH], spalls[b, k, SP_GROWTH], spalls[b, k, SP_MAXW],
                         spalls[b, k, SP_DEPTH], spalls[b, k, SP_DB], t - spalls[b, k, SP_START])


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _spall_drop(spalls, b, k, w, lam, arc):
    """Depth λ (m) of spall k of bearing b (width w, depth λ_max = lam, m) under a contact
    ``arc`` m from its centre: rectangular λ = λ_max, half-sine λ = λ_max sin(π s/w) =
    λ_max cos(π arc/w), s = arc + w/2; 0 outside the width."""
    if not abs(arc) < 0.5 * w:
        return 0.0
    if spalls[b, k, SP_HALF_SINE] != 0.0:
        return lam * math.cos(math.pi * arc / w)
    return lam


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _power(c, s, n):
    """(cos nθ, sin nθ) from (cos θ, sin θ), n ≥ 1, by repeated squaring."""
    rc, rs = 1.0, 0.0
    while n > 0:
        if n & 1:
            rc, rs = rc * c - rs * s, rc * s + rs * c
        c, s = c * c - s * s, 2.0 * c * s
        n >>= 1
    return rc, rs


@njit(**JIT, fastmath=FASTMATH, inline="always")
def fault_offsets(params, rings, fd, offsets, b, cos_psi, sin_psi, psi, cos_phi, sin_phi, phi,
                  t):
    """offsets[b, 0, j] = −λ_j + w_j + ΔD_j (m) of every ball of bearing b at cage angle ψc
    (cos_psi, sin_psi and ``psi`` rad), shaft angle φs (cos_phi, sin_phi and ``phi`` rad) and
    time t (s).

    ΔD_j the ball's diameter deviation; w_j = Σ_l A_l cos(l ψ_j + ψ_l) on the outer race and
    Σ_l A_l cos(l θ_j + ψ_l), θ_j = ψ_j − φs, on the inner race; λ_j the depth of a spall
    under the ball: an outer-race spall at the fixed-frame angle ψ_d, an inner-race spall at
    φs + ψ_d (an arc of w/R_o, w/R_i), a spall on ball j at spin angle θ_b = θ_b0 + (BSF/f_s)
    φs, met by the outer race at θ_b ≡ 0 and by the inner race at θ_b ≡ π (an arc of
    2w/D_b). docs/conventions.md, "Faults and sensors". A race spall is looked for under the balls
    nearest its centre only (found from the angles, no per-ball test)."""
    deviations, spalls, wavy = fd.deviations, fd.spalls, fd.waviness
    n = int(params[b, P_NB])
    nbmax = (wavy.shape[3] - 1) // 2
    for j in range(n):
        offsets[b, 0, j] = deviations[b, j]
        offsets[b, 1, j] = 0.5 * deviations[b, j]  # half the diameter on either contact
    for race in range(2):  # outer: e^{iψc}; inner: e^{i(ψc − φs)}
        zc = cos_psi if race == 0 else cos_psi * cos_phi + sin_psi * sin_phi
        zs = sin_psi if race == 0 else sin_psi * cos_phi - cos_psi * sin_phi
        for m in range(wavy.shape[2]):
            order = int(wavy[b, race, m, 0])
            if order == 0:
                break
            pc, ps = _power(zc, zs, order)  # Re(e^{il(ψc…)} A e^{i(lφ_j + ψ_l)})
            for j in range(n):
                w = pc * wavy[b, race, m, 1 + j] - ps * wavy[b, race, m, 1 + nbmax + j]
                offsets[b, 0, j] += w
                offsets[b, 1, j] += race * w
    _race_spalls(spalls, offsets, b, n, psi, phi, t)
    if spalls[b, PART_BALL, SP_DEPTH] > 0.0:
        _ball_spall(spalls, offsets, b, phi, t)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def race_spall_offsets(params, rings, fd, offsets, b, cos_psi, sin_psi, psi, cos_phi, sin_phi,
                       phi, t):
    """:func:`fault_offsets` of a bearing whose only faults that offset the balls are race
    spalls (no diameter deviations, waviness or ball spall): the same offsets, compiled
    without the code of the others (``FaultTables.race_spalls_only``)."""
    spalls = fd.spalls
    n = int(params[b, P_NB])
    for j in range(n):
        offsets[b, 0, j] = 0.0
        offsets[b, 1, j] = 0.0
    _race_spalls(spalls, offsets, b, n, psi, phi, t)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _race_spalls(spalls, offsets, b, n, psi, phi, t):
    """offsets[b, 0, j] −= λ_j of the race spalls of bearing b (n balls) at cage angle
    ``psi``, shaft angle ``phi`` (rad) and time t (s) (:func:`fault_offsets`; an inner-race
    spall's in offsets[b, 1, j] too)."""
    for k in range(2):  # race spalls
        if spalls[b, k, SP_DEPTH] <= 0.0:
            continue
        # the centre ψ_d (outer), φs + ψ_d (inner) relative to ψc, in ball pitches 2π/Nb
        rel = (spalls[b, k, SP_ANGLE] - psi + (phi if k == PART_INNER_RACE else 0.0)) * spalls[
            b, k, SP_PITCHES]
        nearest = math.floor(rel + 0.5)  # ball j sits at ψc + j·2π/Nb
        arc = spalls[b, k, SP_ARC_PITCH]
        w, lam = _spall_size(spalls, b, k, t)
        reach = int(0.5 * w / arc) + 1
        j = int(nearest - n * math.floor(nearest / n)) - reach  # the first ball looked at
        for m in range(-reach, reach + 1):
            j += n if j < 0 else (-n if j >= n else 0)
            drop = _spall_drop(spalls, b, k, w, lam, arc * (nearest + m - rel))
            offsets[b, 0, j] -= drop
            offsets[b, 1, j] -= k * drop  # PART_INNER_RACE = 1
            j += 1


@njit(**JIT, fastmath=FASTMATH)
def _ball_spall(spalls, offsets, b, phi, t):
    """offsets[b, 0, j] −= λ of the spall on ball j, its inner contact's part in
    offsets[b, 1, j] too (:func:`fault_offsets`); compiled apart, as it is rare."""
    w, lam = _spall_size(spalls, b, PART_BALL, t)
    j = int(spalls[b, PART_BALL, SP_BALL])
    theta = spalls[b, PART_BALL, SP_ANGLE] + spalls[b, PART_BALL, SP_SPIN] * phi
    turns = theta / (2.0 * math.pi)
    outer = turns - math.floor(turns + 0.5)  # θ_b − 0 and θ_b − π in (−½, ½] turns
    inner = turns - 0.5 - math.floor(turns)
    arc = 2.0 * math.pi * spalls[b, PART_BALL, SP_RADIUS]
    at_inner = _spall_drop(spalls, b, PART_BALL, w, lam, arc * inner)
    offsets[b, 0, j] -= _spall_drop(spalls, b, PART_BALL, w, lam, arc * outer) + at_inner
    offsets[b, 1, j] -= at_inner


@njit(**JIT, fastmath=FASTMATH, inline="always")
def bearing_offsets(offsets_of, params, rings, fd, offsets, trig, cage, rates, dt, phi, t):
    """``offsets_of`` (:func:`fault_offsets` or :func:`race_spall_offsets`, chosen at compile
    time) of every faulted bearing; trig as in :func:`rotor_load`, trig[0] = (cos φs, sin φs);
    the cage angles cage[b] + rates[b]·dt (rad)."""
    for b in range(params.shape[0]):
        if fd.faulted[b] != 0.0:
            offsets_of(params, rings, fd, offsets, b, trig[1 + b, 0], trig[1 + b, 1],
                       cage[b] + rates[b] * dt, trig[0, 0], trig[0, 1], phi, t)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def all_fault_offsets(params, rings, fd, offsets, trig, cage, rates, dt, phi, t):
    """:func:`fault_offsets` of every faulted bearing (see :func:`bearing_offsets`)."""
    bearing_offsets(fault_offsets, params, rings, fd, offsets, trig, cage, rates, dt, phi, t)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _ball_load(delta, kbar):
    """The load law P_j = K̄ δ_j^n for δ_j > 0, else 0 (Eq 29, n = 3/2), N."""
    dp = delta if delta > 0.0 else 0.0
    return kbar * dp * np.sqrt(dp)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _along(a_r, a_a, c, s, rm):
    """a_r g_r + a_a g_a in q^b space, g_r = ∂S_r/∂q^b = [c, s, 0, 0, 0] and
    g_a = ∂S_a/∂q^b = [0, 0, 1, r_m s, −r_m c] (Eqs 26–27) at ball angle ψ (c = cos ψ,
    s = sin ψ): with (cos α_j, sin α_j) the direction e_j = ∇S_j of a ball's load (Eqs 30–31)."""
    return a_r * c, a_r * s, a_a, a_a * rm * s, -a_a * rm * c


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _bearing_sum(params, rings, offsets, work, b, x, y, z, tx, ty, vx, vy, vz, wx, wy, cos_psi,
                 sin_psi, psid):
    """Σ over the balls of bearing b of (P_j + D_j) e_j: the load on its outer ring (Fx, Fy,
    Fz, Mx, My) at q^b = (x, y, z, tx, ty), q̇^b = (vx, ..., wy). Leaves δ_j in work[b]."""
    rm, so, sa0, sr0, kbar, cv = _constants(params, b)
    fx = 0.0
    fy = 0.0
    fz = 0.0
    mx = 0.0
    my = 0.0
    for j in range(int(params[b, P_NB])):  # no loop-carried state but the sums: vectorised
        c, s, ca, sn, big_s, delta = _contact(rings, offsets, b, j, cos_psi, sin_psi, x, y, z,
                                              tx, ty, rm, sa0, sr0, so)
        # dS/dt = cos α dS_r/dt + sin α dS_a/dt, with the cage term ψ̇ ∂/∂ψ (Eq 63)
        dsr = vx * c + vy * s + psid * (y * c - x * s)
        dsa = vz + rm * (wx * s - wy * c) + psid * rm * (tx * c + ty * s)
        contact = 1.0 if delta > 0.0 else 0.0
        q_ball = _ball_load(delta, kbar) + contact * cv * (ca * dsr + sn * dsa)
        f = _along(q_ball * ca, q_ball * sn, c, s, rm)  # (P_j + D_j) e_j
        fx += f[0]
        fy += f[1]
        fz += f[2]
        mx += f[3]
        my += f[4]
        work[b, 0, j] = delta
    return fx, fy, fz, mx, my


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _ball_constants(params, b):
    """(r_i, r_o, K̄_i, K̄_o, γ', D_b, ½ m d_m, J) of bearing b (``P_RI`` … ``P_JB``)."""
    return (params[b, P_RI], params[b, P_RO], params[b, P_KI], params[b, P_KO],
            params[b, P_GAMMA], params[b, P_DB], params[b, P_FC], params[b, P_JB])


@njit(**JIT, fastmath=FASTMATH)
def _converge(params, b, sr, sa, vr, va, w2, oi, oo):
    """Newton from V = (vr, va) to the ball's equilibrium, each step halved until the
    residual falls: (V_r, V_a, the equations there, converged: |R| ≤ 1e-9 of the loads)."""
    ri, ro, ki, ko, gamma, db, fcc, jb = _ball_constants(params, b)
    ev = ball.ball_equations(sr, sa, vr, va, w2, oi, oo, ri, ro, ki, ko, gamma, db, fcc, jb)
    norm = ev[0] * ev[0] + ev[1] * ev[1]
    tol = ball.STEP_TOLERANCE * ro
    for _ in range(ball.MAX_ITERATIONS):
        step_r, step_a = ball.newton_step(ev)
        if not (abs(step_r) + abs(step_a) < ro):  # a singular or wild step: this start fails
            break
        t = 1.0
        trial = ev
        for _ in range(40):
            trial = ball.ball_equations(sr, sa, vr + t * step_r, va + t * step_a, w2, oi, oo,
                                        ri, ro, ki, ko, gamma, db, fcc, jb)
            if trial[0] * trial[0] + trial[1] * trial[1] < norm:
                break
            t *= 0.5
        vr += t * step_r
        va += t * step_a
        ev = trial
        norm = trial[0] * trial[0] + trial[1] * trial[1]
        if abs(step_r) + abs(step_a) <= tol:
            break
    scale = ball.RESIDUAL_TOLERANCE * (ev[13] + ev[16] + ev[19]) + 1e-12
    return vr, va, ev, norm <= scale * scale


@njit(**JIT, fastmath=FASTMATH)
def _solve_full(params, b, sr, sa, vr, va, vr_o, w2, oi, oo, warm):
    """A ball's equilibrium to convergence (:func:`converged_ball`): from (vr, va) if ``warm``,
    else from the outer-only position (V*_r = vr_o, 0) at speed, else from the static split,
    until one converges; (V_r, V_a, the equations there). Compiled apart: the stepping loop
    takes the fixed steps."""
    ri, ro, ki, ko, gamma, _, fcc, _ = _ball_constants(params, b)
    line_r, line_a = vr, va
    ok = False
    if warm:
        vr, va, ev, ok = _converge(params, b, sr, sa, line_r, line_a, w2, oi, oo)
        line_r, line_a = ball.start(sr, sa, w2, oi, oo, ri, ro, ki, ko, gamma, fcc)[1:3]
    if not ok and w2 > 0.0:
        vr, va, ev, ok = _converge(params, b, sr, sa, vr_o, 0.0, w2, oi, oo)
    if not ok:
        vr, va, ev, ok = _converge(params, b, sr, sa, line_r, line_a, w2, oi, oo)
    return vr, va, ev


@njit(**JIT, fastmath=FASTMATH)
def converged_ball(params, offsets, work, b, j, sr, sa, w2, iterations):
    """Ball j as :func:`step_ball` takes it, solved to convergence (``iterations`` unused): from
    the last position (if known), else from the outer-only position at speed, else from the
    static split, until one converges (:func:`_solve_full`); the step returned is 0."""
    ri, ro, ki, ko, gamma, db, fcc, jb = _ball_constants(params, b)
    oi = offsets[b, 1, j]
    oo = offsets[b, 0, j] - oi
    contact, vr, va, vr_o = ball.start(sr, sa, w2, oi, oo, ri, ro, ki, ko, gamma, fcc)
    warm = work[b, 1, j] > 0.0
    if not contact:
        vr = vr_o
        va = 0.0
        ev = ball.ball_equations(sr, sa, vr, va, w2, oi, oo, ri, ro, ki, ko, gamma, db, fcc, jb)
    else:
        if warm:
            vr = work[b, 1, j]
            va = work[b, 2, j]
        vr, va, ev = _solve_full(params, b, sr, sa, vr, va, vr_o, w2, oi, oo, warm)
    work[b, 1, j] = vr
    work[b, 2, j] = va
    return contact, ev, 0.0, 0.0


@njit(**JIT, fastmath=FASTMATH, inline="always")
def step_ball(params, offsets, work, b, j, sr, sa, w2, iterations):
    """Ball j of bearing b at curvature-centre separation (sr, sa) (m) and ω² = w2, in the
    stepping loop: ``iterations`` Newton steps (:mod:`.ball_equilibrium`) from its last
    position work[b, 1:3, j] (else from :func:`.ball_equilibrium.start`); stores the new V
    there. Returns (in contact, the equations at the last V evaluated, the last step ΔV_r,
    ΔV_a): the load is linearised over that step, f ≈ Q_i n_i − H_i ΔV. From a last position
    that still presses on the outer race no contact test is needed: off the inner race Q_i
    and H_i are 0, and the contact comes back continuously. A step of ``ball.JUMP`` or more
    (a spall's edge under the ball) is not taken: the ball is solved to convergence
    (:func:`converged_ball`)."""
    ri, ro, ki, ko, gamma, db, fcc, jb = _ball_constants(params, b)
    oi = offsets[b, 1, j]  # the fault offsets on either race
    oo = offsets[b, 0, j] - oi
    contact = True
    vr = work[b, 1, j]
    va = work[b, 2, j]
    ev = ball.ball_equations(sr, sa, vr, va, w2, oi, oo, ri, ro, ki, ko, gamma, db, fcc, jb)
    if not (vr > 0.0 and ev[24] > 0.0):  # no last position pressing on the outer race
        contact, vr, va, vr_o = ball.start(sr, sa, w2, oi, oo, ri, ro, ki, ko, gamma, fcc)
        if not contact:
            vr = vr_o
            va = 0.0
        ev = ball.ball_equations(sr, sa, vr, va, w2, oi, oo, ri, ro, ki, ko, gamma, db, fcc, jb)
    dr = 0.0
    da = 0.0
    if contact:
        for it in range(iterations):
            dr, da = ball.newton_step(ev)
            if not abs(dr) + abs(da) < ball.JUMP:  # a fault's edge, a lost contact: solve
                return converged_ball(params, offsets, work, b, j, sr, sa, w2, 0)
            vr += dr
            va += da
            if it + 1 < iterations:
                ev = ball.ball_equations(sr, sa, vr, va, w2, oi, oo, ri, ro, ki, ko, gamma, db,
                                         fcc, jb)
                dr = 0.0
                da = 0.0
        contact = ev[23] > 0.0
    work[b, 1, j] = vr
    work[b, 2, j] = va
    return contact, ev, dr, da


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _ball_rate(c, s, x, y, tx, ty, vx, vy, vz, wx, wy, psid, rm):
    """dS/dt = (dS_r/dt, dS_a/dt) (m/s) of the ball at angle (c, s) at q^b = (x, y, ·, tx, ty),
    q̇^b = (vx, …, wy), with the cage term ψ̇ ∂/∂ψ (Eq 63)."""
    return (vx * c + vy * s + psid * (y * c - x * s),
            vz + rm * (wx * s - wy * c) + psid * rm * (tx * c + ty * s))


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _ball_loads(qi, ci, si, hi_rr, hi_ra, hi_aa, qo, co, so, ho_rr, ho_ra, ho_aa, touching, dr,
                da, c, s, x, y, tx, ty, vx, vy, vz, wx, wy, psid, rm, cv):
    """One ball's share of :func:`_inertial_sum`'s ten numbers from its contacts (Q_i, n_i,
    H_i, Q_o, n_o, H_o: :func:`.ball_equilibrium.balance`) at its last centre and the Newton
    step (dr, da) taken from there (m): (Q_i + D_j) n_i − H_i ΔV on the shaft, (Q_o + D_j) n_o
    + H_o ΔV on the outer ring, each along ``_along`` at ball angle (c, s); D_j = C_v n_i·dS/dt
    with the cage term (:func:`_ball_rate`) if ``touching`` the inner race."""
    dsr, dsa = _ball_rate(c, s, x, y, tx, ty, vx, vy, vz, wx, wy, psid, rm)
    qd_ball = cv * (ci * dsr + si * dsa) if touching else 0.0
    q_i = qi + qd_ball
    fi = _along(q_i * ci - hi_rr * dr - hi_ra * da, q_i * si - hi_ra * dr - hi_aa * da, c, s,
                rm)
    q_o = qo + qd_ball
    fo = _along(q_o * co + ho_rr * dr + ho_ra * da, q_o * so + ho_ra * dr + ho_aa * da, c, s,
                rm)
    return (fi[0], fi[1], fi[2], fi[3], fi[4], fo[0], fo[1], fo[2], fo[3], fo[4])


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _ev_loads(ev, dr, da, c, s, x, y, tx, ty, vx, vy, vz, wx, wy, psid, rm, cv):
    """:func:`_ball_loads` from the ball's equations ``ev``."""
    return _ball_loads(ev[13], ev[14], ev[15], ev[10], ev[11], ev[12], ev[16], ev[17], ev[18],
                       ev[25], ev[26], ev[27], ev[23] > 0.0, dr, da, c, s, x, y, tx, ty, vx, vy,
                       vz, wx, wy, psid, rm, cv)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _solved_ball(solve, params, rings, offsets, work, b, j, x, y, z, tx, ty, vx, vy, vz, wx, wy,
                 cos_psi, sin_psi, psid, w2, iterations):
    """Ball j of bearing b at q^b = (x, …, ty), q̇^b = (vx, …, wy), solved by ``solve``
    (:func:`step_ball` or :func:`converged_ball`) at ω² = w2: (in contact, its equations, its
    share of :func:`_inertial_sum`'s ten numbers, zeros off contact); leaves its deformation
    (δ_i + δ_o, or the gap's negative off contact) in work[b, 0, j]."""
    rm, so, sa0, sr0, kbar, cv = _constants(params, b)
    c, s = _ball_angle(rings, b, j, cos_psi, sin_psi)
    sr = x * c + y * s + sr0
    sa = z + sa0 + rm * (tx * s - ty * c)
    contact, ev, dr, da = solve(params, offsets, work, b, j, sr, sa, w2, iterations)
    if not contact:
        work[b, 0, j] = math.sqrt(sr * sr + sa * sa) - so + offsets[b, 0, j]
        return False, ev, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    work[b, 0, j] = ev[23] + ev[24]
    return True, ev, _ev_loads(ev, dr, da, c, s, x, y, tx, ty, vx, vy, vz, wx, wy, psid, rm, cv)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _chord_sum(params, rings, offsets, w, at, x, y, z, tx, ty, vx, vy, vz, wx, wy, cos_psi,
               sin_psi, psid, b):
    """:func:`stepping_sum` between two stages that solve the balls: each ball from the centre
    its last stage predicts, V = V − X (S − S_last), one chord step ΔV = −R_V⁻¹ R with R_V⁻¹, X
    and F_c, f linear in α_i, α_o from its last solve; its loads as :func:`_ball_loads`, the
    new V and S left for the next stage, δ_i + δ_o in work[b, 0]. ``w`` is the working array
    flat, bearing b's rows from ``at``. Returns the ten numbers and whether every ball was
    stepped at that solve and moved less than ``ball.JUMP`` (else the stage must solve)."""
    rm, so, sa0, sr0, kbar, cv = _constants(params, b)
    ri, ro, ki, ko, gamma, db, fcc, jb = _ball_constants(params, b)
    m = BALLS_MAX
    fx = 0.0
    fy = 0.0
    fz = 0.0
    mx = 0.0
    my = 0.0
    ox = 0.0
    oy = 0.0
    oz = 0.0
    omx = 0.0
    omy = 0.0
    missed = 0.0
    for j in range(int(params[b, P_NB])):  # no branches: vectorised
        c, s = _ball_angle(rings, b, j, cos_psi, sin_psi)
        sr = x * c + y * s + sr0
        sa = z + sa0 + rm * (tx * s - ty * c)
        er = sr - w[at + W_BASE * m + j]
        ea = sa - w[at + (W_BASE + 1) * m + j]
        vr = w[at + m + j] - w[at + W_X * m + j] * er - w[at + (W_X + 1) * m + j] * ea
        va = w[at + 2 * m + j] - w[at + (W_X + 2) * m + j] * er - w[at + (W_X + 3) * m + j] * ea
        oi = offsets[b, 1, j]
        inv_li, ci, si, di, qi, kqi, inv_lo, co, so_, do, qo, kqo = ball.contacts(
            sr, sa, vr, va, oi, offsets[b, 0, j] - oi, ri, ro, ki, ko)
        # F_c, f at α_i, α_o from their last solve's (sin of the angles' changes)
        dai = si * w[at + W_NI * m + j] - ci * w[at + (W_NI + 1) * m + j]
        dao = so_ * w[at + W_NO * m + j] - co * w[at + (W_NO + 1) * m + j]
        k = at + W_KIN * m + j
        fc = w[k] + w[k + m] * dai + w[k + 2 * m] * dao
        gm = w[k + 3 * m] + w[k + 4 * m] * dai + w[k + 5 * m] * dao
        res_r, res_a, hi_rr, hi_ra, hi_aa, ho_rr, ho_ra, ho_aa = ball.balance(
            inv_li, ci, si, qi, kqi, inv_lo, co, so_, qo, kqo, fc, gm)
        k = at + W_JINV * m + j
        dr = -(w[k] * res_r + w[k + m] * res_a)
        da = -(w[k + 2 * m] * res_r + w[k + 3 * m] * res_a)
        near = (abs(er) + abs(ea) < ball.JUMP) & (abs(dr) + abs(da) < ball.JUMP)
        missed += 0.0 if near & (w[at + 3 * m + j] == 1.0) else 1.0
        w[at + j] = di + do
        w[at + m + j] = vr + dr
        w[at + 2 * m + j] = va + da
        w[at + W_BASE * m + j] = sr
        w[at + (W_BASE + 1) * m + j] = sa
        f = _ball_loads(qi, ci, si, hi_rr, hi_ra, hi_aa, qo, co, so_, ho_rr, ho_ra, ho_aa,
                        di > 0.0, dr, da, c, s, x, y, tx, ty, vx, vy, vz, wx, wy, psid, rm, cv)
        fx += f[0]
        fy += f[1]
        fz += f[2]
        mx += f[3]
        my += f[4]
        ox += f[5]
        oy += f[6]
        oz += f[7]
        omx += f[8]
        omy += f[9]
    return (fx, fy, fz, mx, my, ox, oy, oz, omx, omy), missed == 0.0


@njit(**JIT, fastmath=FASTMATH, inline="always")
def stepping_sum(params, rings, offsets, work, b, x, y, z, tx, ty, vx, vy, vz, wx, wy,
                  cos_psi, sin_psi, psid, omega, iterations, solve):
    """:func:`_inertial_sum` with :func:`step_ball` (no matrices), for the stepping loop.

    Unless ``solve``, a chord step per ball (:func:`_chord_sum`) if its last solve allows. Else
    one Newton step per ball from the centre its last stage predicts, V − X (S − S_last), in a
    loop without branches (vectorised) that leaves what the chord steps take (``W_BASE`` …); a
    ball that step cannot take
    (no last centre pressing on the outer race, a step of ``ball.JUMP`` or more, a singular
    R_V) is marked in work[b, 3] and taken by :func:`step_ball` (``iterations`` Newton steps,
    or a converged solve) after it. work is indexed flat, with the constant row length
    ``BALLS_MAX`` (a borrowed view, :mod:`.array_views`): the compiler then needs no run-time
    test that its rows do not overlap."""
    w = borrowed_flat(work)
    m = BALLS_MAX
    at = b * W_ROWS * m
    if not solve:
        f, valid = _chord_sum(params, rings, offsets, w, at, x, y, z, tx, ty, vx, vy, vz, wx,
                              wy, cos_psi, sin_psi, psid, b)
        if valid:
            return f
    rm, so, sa0, sr0, kbar, cv = _constants(params, b)
    ri, ro, ki, ko, gamma, db, fcc, jb = _ball_constants(params, b)
    w2 = omega * omega
    fx = 0.0
    fy = 0.0
    fz = 0.0
    mx = 0.0
    my = 0.0
    ox = 0.0
    oy = 0.0
    oz = 0.0
    omx = 0.0
    omy = 0.0
    n = int(params[b, P_NB])
    for j in range(n):
        c, s = _ball_angle(rings, b, j, cos_psi, sin_psi)
        sr = x * c + y * s + sr0
        sa = z + sa0 + rm * (tx * s - ty * c)
        oi = offsets[b, 1, j]
        oo = offsets[b, 0, j] - oi
        er = sr - w[at + W_BASE * m + j]
        ea = sa - w[at + (W_BASE + 1) * m + j]
        vr = w[at + m + j] - w[at + W_X * m + j] * er - w[at + (W_X + 1) * m + j] * ea
        va = w[at + 2 * m + j] - w[at + (W_X + 2) * m + j] * er - w[at + (W_X + 3) * m + j] * ea
        ev = ball.ball_equations(sr, sa, vr, va, w2, oi, oo, ri, ro, ki, ko, gamma, db, fcc, jb)
        inv = 1.0 / (ev[2] * ev[5] - ev[3] * ev[4])
        dr = -(ev[5] * ev[0] - ev[3] * ev[1]) * inv  # ΔV = −R_V⁻¹ R
        da = -(-ev[4] * ev[0] + ev[2] * ev[1]) * inv
        good = (vr > 0.0) & (ev[24] > 0.0) & (abs(dr) + abs(da) < ball.JUMP)
        k = 1.0 if good else 0.0
        w[at + 3 * m + j] = k
        w[at + m + j] = vr + dr if good else w[at + m + j]
        w[at + 2 * m + j] = va + da if good else w[at + 2 * m + j]
        w[at + W_BASE * m + j] = sr
        w[at + (W_BASE + 1) * m + j] = sa
        w[at + W_X * m + j] = (ev[5] * ev[6] - ev[3] * ev[8]) * inv * k  # X = R_V⁻¹ R_S
        w[at + (W_X + 1) * m + j] = (ev[5] * ev[7] - ev[3] * ev[9]) * inv * k
        w[at + (W_X + 2) * m + j] = (ev[2] * ev[8] - ev[4] * ev[6]) * inv * k
        w[at + (W_X + 3) * m + j] = (ev[2] * ev[9] - ev[4] * ev[7]) * inv * k
        w[at + W_JINV * m + j] = ev[5] * inv * k  # R_V⁻¹
        w[at + (W_JINV + 1) * m + j] = -ev[3] * inv * k
        w[at + (W_JINV + 2) * m + j] = -ev[4] * inv * k
        w[at + (W_JINV + 3) * m + j] = ev[2] * inv * k
        w[at + W_NI * m + j] = ev[14]
        w[at + (W_NI + 1) * m + j] = ev[15]
        w[at + W_NO * m + j] = ev[17]
        w[at + (W_NO + 1) * m + j] = ev[18]
        w[at + W_KIN * m + j] = ev[19]
        w[at + (W_KIN + 1) * m + j] = ev[28]
        w[at + (W_KIN + 2) * m + j] = ev[29]
        w[at + (W_KIN + 3) * m + j] = ev[30]
        w[at + (W_KIN + 4) * m + j] = ev[31]
        w[at + (W_KIN + 5) * m + j] = ev[32]
        in_contact = ev[23] > 0.0
        gap = math.sqrt(sr * sr + sa * sa) - so + offsets[b, 0, j]
        w[at + j] = ev[23] + ev[24] if in_contact else gap
        f = _ev_loads(ev, dr, da, c, s, x, y, tx, ty, vx, vy, vz, wx, wy, psid, rm, cv)
        use = good & in_contact
        fx += f[0] if use else 0.0
        fy += f[1] if use else 0.0
        fz += f[2] if use else 0.0
        mx += f[3] if use else 0.0
        my += f[4] if use else 0.0
        ox += f[5] if use else 0.0
        oy += f[6] if use else 0.0
        oz += f[7] if use else 0.0
        omx += f[8] if use else 0.0
        omy += f[9] if use else 0.0
    for j in range(n):  # the balls the loop above left
        if work[b, 3, j] == 1.0:
            continue
        _, _, f = _solved_ball(step_ball, params, rings, offsets, work, b, j, x, y, z, tx, ty,
                               vx, vy, vz, wx, wy, cos_psi, sin_psi, psid, w2, iterations)
        fx += f[0]
        fy += f[1]
        fz += f[2]
        mx += f[3]
        my += f[4]
        ox += f[5]
        oy += f[6]
        oz += f[7]
        omx += f[8]
        omy += f[9]
    return fx, fy, fz, mx, my, ox, oy, oz, omx, omy


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _inertial_sum(solve, params, rings, offsets, work, b, x, y, z, tx, ty, vx, vy, vz, wx, wy,
                  cos_psi, sin_psi, psid, omega, iterations, stiff, damp, want_matrices):
    """:func:`_bearing_sum` with the balls' inertia (``P_MODE`` > 0): each ball in its own
    equilibrium (``solve``: :func:`step_ball` or :func:`converged_ball`, chosen at compile
    time). Returns the load the shaft's motion produces through
    the inner contacts, Σ (Q_i + D_j) e_i along e_i = cos α_i g_r + sin α_i g_a (the shaft
    receives its negative), D_j = C_v e_i·q̇^b (with the cage term, as there), then the load
    on the outer ring Σ (Q_o + D_j) e_o of the same form at α_o (docs/conventions.md): ten
    numbers. If ``want_matrices`` K^b = Σ Gᵀ H_i (I + R_V⁻¹ R_S) G (G = [g_r; g_a], the balls
    re-solved), the tangent of the first, and D^b = C_v Σ e_i e_iᵀ into stiff, damp. Leaves
    δ_i + δ_o in work[b, 0]."""
    rm, so, sa0, sr0, kbar, cv = _constants(params, b)
    w2 = omega * omega
    fx = 0.0
    fy = 0.0
    fz = 0.0
    mx = 0.0
    my = 0.0
    ox = 0.0
    oy = 0.0
    oz = 0.0
    omx = 0.0
    omy = 0.0
    if want_matrices:
        for i in range(5):
            for k in range(5):
                stiff[i, k] = 0.0
                damp[i, k] = 0.0
    for j in range(int(params[b, P_NB])):
        contact, ev, f = _solved_ball(solve, params, rings, offsets, work, b, j, x, y, z, tx, ty,
                                      vx, vy, vz, wx, wy, cos_psi, sin_psi, psid, w2, iterations)
        if not contact:
            continue
        fx += f[0]
        fy += f[1]
        fz += f[2]
        mx += f[3]
        my += f[4]
        ox += f[5]
        oy += f[6]
        oz += f[7]
        omx += f[8]
        omy += f[9]
        if want_matrices and ev[23] > 0.0:
            c, s = _ball_angle(rings, b, j, cos_psi, sin_psi)
            hrr, hra, haa = ev[10], ev[11], ev[12]
            ci, si = ev[14], ev[15]
            # K_j = H_i (I + R_V⁻¹ R_S), 2×2 in (r, a)
            det = ev[2] * ev[5] - ev[3] * ev[4]
            x_rr = (ev[5] * ev[6] - ev[3] * ev[8]) / det
            x_ra = (ev[5] * ev[7] - ev[3] * ev[9]) / det
            x_ar = (-ev[4] * ev[6] + ev[2] * ev[8]) / det
            x_aa = (-ev[4] * ev[7] + ev[2] * ev[9]) / det
            k_rr = hrr * (1.0 + x_rr) + hra * x_ar
            k_ra = hrr * x_ra + hra * (1.0 + x_aa)
            k_ar = hra * (1.0 + x_rr) + haa * x_ar
            k_aa = hra * x_ra + haa * (1.0 + x_aa)
            gr = _along(1.0, 0.0, c, s, rm)
            ga = _along(0.0, 1.0, c, s, rm)
            e = _along(ci, si, c, s, rm)
            for i in range(5):
                for k in range(5):
                    stiff[i, k] += (gr[i] * (k_rr * gr[k] + k_ra * ga[k])
                                    + ga[i] * (k_ar * gr[k] + k_aa * ga[k]))
                    damp[i, k] += cv * e[i] * e[k]
    return fx, fy, fz, mx, my, ox, oy, oz, omx, omy


@njit(**JIT)
def bearing_load(params, rings, offsets, work, b, qb, qdb, cos_psi, sin_psi, psid, omega,
                 iterations, load, ring, stiff, damp, want_matrices):
    """Load of bearing ``b`` (the shaft receives its negative), the load on its outer ring,
    and optionally K^b and D^b.

    params: (nb, N_PARAMS) parameter vectors (``P_*``); rings: (nb, 2, ≥Nb) ball offsets;
    offsets: (nb, 2, ≥Nb) the fault offsets o_j and their inner parts o_i (m;
    :func:`fault_offsets`, 0 if healthy);
    work: (nb, 3, ≥Nb) the per-ball working array (:func:`new_work`: left holding each
    ball's deformation δ_j, m, read by :func:`max_deformation`; with ball inertia each ball's
    centre, the next call's start); qb, qdb: bearing displacement and velocity q^b, q̇^b (5; m,
    rad, m/s, rad/s); cos_psi, sin_psi: of the cage angle ψc; psid: dψc/dt (rad/s; 0 with the
    cage frozen); omega: the shaft speed Ωs (rad/s; the balls' inertia); iterations: Newton
    steps per ball (0: solve to convergence). Writes ``load`` (5: Fx, Fy, Fz, Mx, My, N and
    N·m, elastic + damping; through the inner contacts with ball inertia), ``ring`` (5: the
    load on the outer ring, :func:`_inertial_sum`; ``load`` without ball inertia) and, if
    ``want_matrices``, ``stiff`` = K^b = ∂load/∂q^b and ``damp`` = D^b (5×5, SI).
    """
    if params[b, P_MODE] != 0.0:
        if iterations > 0:
            f = _inertial_sum(step_ball, params, rings, offsets, work, b, qb[0], qb[1], qb[2],
                              qb[3], qb[4], qdb[0], qdb[1], qdb[2], qdb[3], qdb[4], cos_psi,
                              sin_psi, psid, omega, iterations, stiff, damp, want_matrices)
        else:
            f = _inertial_sum(converged_ball, params, rings, offsets, work, b, qb[0], qb[1],
                              qb[2], qb[3], qb[4], qdb[0], qdb[1], qdb[2], qdb[3], qdb[4],
                              cos_psi, sin_psi, psid, omega, 0, stiff, damp, want_matrices)
        for i in range(5):
            load[i] = f[i]
            ring[i] = f[5 + i]
        return
    f = _bearing_sum(params, rings, offsets, work, b, qb[0], qb[1], qb[2], qb[3], qb[4], qdb[0],
                     qdb[1], qdb[2], qdb[3], qdb[4], cos_psi, sin_psi, psid)
    for i in range(5):
        load[i] = f[i]
        ring[i] = f[i]
    if want_matrices:
        _matrices(params, rings, offsets, b, qb, cos_psi, sin_psi, stiff, damp)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def rotor_load(params, rings, offsets, work, q, qd, trig, cage_rates, preload, loads):
    """Σ_b T_bᵀ [F_b(T_b q, T_b q̇) − F_b(0)]: the bearings' load at the mass centre beyond the
    balanced preload (5-tuple, N and N·m; the shaft receives its negative). loads[b] = F_b, the
    total load on each outer ring. trig[1 + b] = (cos ψc, sin ψc) of bearing b; cage_rates[b] =
    dψc/dt (rad/s)."""
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    g3 = 0.0
    g4 = 0.0
    for b in range(params.shape[0]):
        pos = params[b, P_POS]
        f = _bearing_sum(params, rings, offsets, work, b, q[0] + pos * q[4], q[1] - pos * q[3],
                         q[2], q[3], q[4], qd[0] + pos * qd[4], qd[1] - pos * qd[3], qd[2],
                         qd[3], qd[4], trig[1 + b, 0], trig[1 + b, 1], cage_rates[b])
        for i in range(5):
            loads[b, i] = f[i]
        fx = f[0] - preload[b, 0]
        fy = f[1] - preload[b, 1]
        g0 += fx
        g1 += fy
        g2 += f[2] - preload[b, 2]
        g3 += f[3] - preload[b, 3] - pos * fy  # T(L)ᵀ F: Mx − L Fy
        g4 += f[4] - preload[b, 4] + pos * fx  # My + L Fx
    return g0, g1, g2, g3, g4


@njit(**JIT, fastmath=FASTMATH, inline="always")
def converged_sum(params, rings, offsets, work, b, x, y, z, tx, ty, vx, vy, vz, wx, wy,
                   cos_psi, sin_psi, psid, omega, iterations, solve):
    """:func:`_inertial_sum` with every ball solved to convergence (no matrices; the
    arguments of :func:`stepping_sum`, ``iterations`` and ``solve`` unused)."""
    return _inertial_sum(converged_ball, params, rings, offsets, work, b, x, y, z, tx, ty, vx,
                         vy, vz, wx, wy, cos_psi, sin_psi, psid, omega, 0, work[b], work[b],
                         False)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def inertial_rotor_load(summed, params, rings, offsets, work, q, qd, trig, cage_rates, omega,
                        iterations, solve, preload, loads):
    """:func:`rotor_load` with the balls' inertia, at shaft speed ``omega`` rad/s: each
    bearing's balls summed by ``summed`` (:func:`stepping_sum`, ``iterations`` Newton steps
    per ball it cannot step itself, the balls solved if ``solve``, or :func:`converged_sum`):
    the generalised load from the
    inner contacts beyond ``preload`` (their F_b(0)), loads[b] the load on each outer ring."""
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    g3 = 0.0
    g4 = 0.0
    for b in range(params.shape[0]):
        pos = params[b, P_POS]
        f = summed(params, rings, offsets, work, b, q[0] + pos * q[4], q[1] - pos * q[3], q[2],
                   q[3], q[4], qd[0] + pos * qd[4], qd[1] - pos * qd[3], qd[2], qd[3], qd[4],
                   trig[1 + b, 0], trig[1 + b, 1], cage_rates[b], omega, iterations, solve)
        for i in range(5):
            loads[b, i] = f[5 + i]
        fx = f[0] - preload[b, 0]
        fy = f[1] - preload[b, 1]
        g0 += fx
        g1 += fy
        g2 += f[2] - preload[b, 2]
        g3 += f[3] - preload[b, 3] - pos * fy  # T(L)ᵀ F: Mx − L Fy
        g4 += f[4] - preload[b, 4] + pos * fx  # My + L Fx
    return g0, g1, g2, g3, g4


#: the columns of :func:`ball_state_rows`
BALL_STATE_COLUMNS = ("psi", "alpha_i", "alpha_o", "q_i", "q_o", "centrifugal_force",
                      "gyroscopic_moment", "cage_speed_ratio", "ball_spin_ratio", "delta_i",
                      "delta_o", "v_r", "v_a")


@njit(**JIT)
def ball_state_rows(params, rings, offsets, work, b, qb, cos_psi, sin_psi, omega, out):
    """Per ball of bearing b at q^b, cage angle ψc and shaft speed ``omega`` (rad/s), balls
    solved to convergence: the rows of :data:`BALL_STATE_COLUMNS` (ψ_j, α_i, α_o rad; Q_i, Q_o,
    F_c N; M_g N·m; ω_c/ω, |ω_R|/ω; δ_i, δ_o, V_r, V_a m). Without ball inertia (``P_MODE``
    0) the ball sits on the line S: α_i = α_o = α_j, Q_i = Q_o = P_j, δ split as the static
    K̄_i δ_i^{3/2} = K̄_o δ_o^{3/2}, F_c = M_g = 0, ratios from the kinematics at α_j."""
    rm, so, sa0, sr0, kbar, _ = _constants(params, b)
    w2 = omega * omega if params[b, P_MODE] != 0.0 else 0.0
    gamma = params[b, P_GAMMA]
    for j in range(int(params[b, P_NB])):
        c, s = _ball_angle(rings, b, j, cos_psi, sin_psi)
        sr = qb[0] * c + qb[1] * s + sr0
        sa = qb[2] + sa0 + rm * (qb[3] * s - qb[4] * c)
        out[j, 0] = math.atan2(s, c)
        if params[b, P_MODE] == 0.0:
            _, _, ca, sn, big_s, delta = _contact(rings, offsets, b, j, cos_psi, sin_psi, qb[0],
                                                  qb[1], qb[2], qb[3], qb[4], rm, sa0, sr0, so)
            p = _ball_load(delta, kbar)
            alpha = math.atan2(sn, ca)
            kin = ball.kinematics(ca, sn, ca, sn, gamma)
            share = 1.0 / (1.0 + (params[b, P_KO] / params[b, P_KI]) ** (2.0 / 3.0))
            lo = params[b, P_RO] + share * delta
            row = (alpha, alpha, p, p, 0.0, 0.0, kin[0], kin[1], delta - share * delta,
                   share * delta, lo * ca, lo * sn)
        else:
            contact, ev, _, _ = converged_ball(params, offsets, work, b, j, sr, sa, w2, 0)
            qi = ev[13] if contact else 0.0
            row = (math.atan2(ev[15], ev[14]), math.atan2(ev[18], ev[17]), qi, ev[16], ev[19],
                   ev[20] if contact else 0.0, ev[21], ev[22], ev[23], ev[24], work[b, 1, j],
                   work[b, 2, j])
        for k in range(12):
            out[j, 1 + k] = row[k]


@njit(**JIT)
def max_deformation(params, work, b):
    """Largest ball deformation max_j δ_j (m) of bearing b's last :func:`bearing_load` call
    (negative if no ball touches; NaN if the state was not finite)."""
    dmax = work[b, 0, 0]
    for j in range(1, int(params[b, P_NB])):
        d = work[b, 0, j]
        if d > dmax or d != d:
            dmax = d
    return dmax


@njit(**JIT)
def _matrices(params, rings, offsets, b, qb, cos_psi, sin_psi, stiff, damp):
    """K^b = Σ [n P/δ e eᵀ + P/S u uᵀ] and D^b = C_v Σ e eᵀ over the balls in contact."""
    rm, so, sa0, sr0, kbar, cv = _constants(params, b)
    n = HERTZ_EXPONENT
    for i in range(5):
        for k in range(5):
            stiff[i, k] = 0.0
            damp[i, k] = 0.0
    for j in range(int(params[b, P_NB])):
        c, s, ca, sn, big_s, delta = _contact(rings, offsets, b, j, cos_psi, sin_psi, qb[0],
                                              qb[1], qb[2], qb[3], qb[4], rm, sa0, sr0, so)
        if delta <= 0.0:
            continue
        pj = _ball_load(delta, kbar)
        e = _along(ca, sn, c, s, rm)
        u = _along(-sn, ca, c, s, rm)  # the normal to e in the plane of g_r, g_a
        kn = n * pj / delta
        kg = pj / big_s
        for i in range(5):  # symmetric: the upper triangle, mirrored below
            for k in range(i, 5):
                stiff[i, k] += kn * e[i] * e[k] + kg * u[i] * u[k]
                damp[i, k] += cv * e[i] * e[k]
    for i in range(5):
        for k in range(i):
            stiff[i, k] = stiff[k, i]
            damp[i, k] = damp[k, i]


@njit(**JIT)
def ball_states(params, rings, offsets, b, qb, cos_psi, sin_psi, out):
    """Per ball of bearing b at cage angle ψc: rows (ψ_j rad, S_j m, δ_j m, α_j rad, P_j N)."""
    rm, so, sa0, sr0, kbar, _ = _constants(params, b)
    for j in range(int(params[b, P_NB])):
        c, s, ca, sn, big_s, delta = _contact(rings, offsets, b, j, cos_psi, sin_psi, qb[0],
                                              qb[1], qb[2], qb[3], qb[4], rm, sa0, sr0, so)
        out[j, 0] = math.atan2(s, c)
        out[j, 1] = big_s
        out[j, 2] = delta
        out[j, 3] = math.atan2(sn, ca)
        out[j, 4] = _ball_load(delta, kbar)


@njit(**JIT)
def to_bearing(pos, q, qb):
    """q^b = T(L) q (Eq 52): T = I₅ with T[0,4] = L, T[1,3] = −L."""
    qb[0] = q[0] + pos * q[4]
    qb[1] = q[1] - pos * q[3]
    qb[2] = q[2]
    qb[3] = q[3]
    qb[4] = q[4]


def transformation(pos: float) -> np.ndarray:
    """T(L) of Eq 52 as a 5×5 matrix (L signed: +L_r right, −L_l left, m)."""
    t = np.eye(5)
    t[0, 4] = pos
    t[1, 3] = -pos
    return t
