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
``offsets[b, j]`` from the fault tables of :mod:`.faults` at the angles and time of a call (a
healthy bearing's offsets stay 0). o_j does not depend on q^b, so K^b and D^b keep their forms.

A bearing is a row of a float64 parameter array (columns: the ``P_*`` constants), of a
``rings`` array (2 × Nb per bearing: cos φ_j, sin φ_j) and of an ``offsets`` array (Nb per
bearing: o_j, m).
"""
from __future__ import annotations

import math
from collections import namedtuple
from typing import Any

import numpy as np
from numba import njit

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
N_PARAMS = 10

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

# IEEE semantics kept (no 'nnan'/'ninf'): the divergence guard must see NaN and infinity
FASTMATH = {"contract", "arcp", "reassoc", "nsz", "afn"}
# numpy error model: a float division is not guarded by a ZeroDivisionError branch, so the ball
# loop vectorises (a zero S_j cannot occur: S_j ≥ S_o cos α_o − |x| ...; the guard sees NaN)
JIT: dict[str, Any] = {"cache": True, "error_model": "numpy"}


def ring_offsets(ball_count: int) -> np.ndarray:
    """(2, Nb): cos φ_j and sin φ_j of the ball offsets φ_j = 2π(j−1)/Nb."""
    phi = 2.0 * math.pi * np.arange(ball_count) / ball_count
    return np.ascontiguousarray(np.stack([np.cos(phi), np.sin(phi)]))


def new_work(n_bearings: int, ball_count: int) -> np.ndarray:
    """Per-ball deformations δ_j left by :func:`bearing_load` (n_bearings × Nb, m)."""
    return np.zeros((n_bearings, ball_count))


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
    all take it from here. A fault's per-ball offset o_j = offsets[b, j] enters here and
    nowhere else, δ_j = S_j − S_o − λ_j + w_j + ΔD_j (docs/conventions.md, "Faults and sensors");
    it does not depend on q^b, so ∂δ_j/∂q^b = e_j and the forms of K^b and D^b stay as they
    are."""
    c, s = _ball_angle(rings, b, j, cos_psi, sin_psi)
    sr = x * c + y * s + sr0
    sa = z + sa0 + rm * (tx * s - ty * c)
    big_s = np.sqrt(sr * sr + sa * sa)
    inv_s = 1.0 / big_s
    return c, s, sr * inv_s, sa * inv_s, big_s, big_s - so + offsets[b, j]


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
    """offsets[b, j] = −λ_j + w_j + ΔD_j (m) of every ball of bearing b at cage angle ψc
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
        offsets[b, j] = deviations[b, j]
    for race in range(2):  # outer: e^{iψc}; inner: e^{i(ψc − φs)}
        zc = cos_psi if race == 0 else cos_psi * cos_phi + sin_psi * sin_phi
        zs = sin_psi if race == 0 else sin_psi * cos_phi - cos_psi * sin_phi
        for m in range(wavy.shape[2]):
            order = int(wavy[b, race, m, 0])
            if order == 0:
                break
            pc, ps = _power(zc, zs, order)  # Re(e^{il(ψc…)} A e^{i(lφ_j + ψ_l)})
            for j in range(n):
                offsets[b, j] += pc * wavy[b, race, m, 1 + j] - ps * wavy[b, race, m,
                                                                            1 + nbmax + j]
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
        offsets[b, j] = 0.0
    _race_spalls(spalls, offsets, b, n, psi, phi, t)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _race_spalls(spalls, offsets, b, n, psi, phi, t):
    """offsets[b, j] −= λ_j of the race spalls of bearing b (n balls) at cage angle ``psi``,
    shaft angle ``phi`` (rad) and time t (s) (:func:`fault_offsets`)."""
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
            offsets[b, j] -= _spall_drop(spalls, b, k, w, lam, arc * (nearest + m - rel))
            j += 1


@njit(**JIT, fastmath=FASTMATH)
def _ball_spall(spalls, offsets, b, phi, t):
    """offsets[b, j] −= λ of the spall on ball j (:func:`fault_offsets`); compiled apart, as
    it is rare."""
    w, lam = _spall_size(spalls, b, PART_BALL, t)
    j = int(spalls[b, PART_BALL, SP_BALL])
    theta = spalls[b, PART_BALL, SP_ANGLE] + spalls[b, PART_BALL, SP_SPIN] * phi
    turns = theta / (2.0 * math.pi)
    outer = turns - math.floor(turns + 0.5)  # θ_b − 0 and θ_b − π in (−½, ½] turns
    inner = turns - 0.5 - math.floor(turns)
    arc = 2.0 * math.pi * spalls[b, PART_BALL, SP_RADIUS]
    offsets[b, j] -= (_spall_drop(spalls, b, PART_BALL, w, lam, arc * outer)
                      + _spall_drop(spalls, b, PART_BALL, w, lam, arc * inner))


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
        work[b, j] = delta
    return fx, fy, fz, mx, my


@njit(**JIT)
def bearing_load(params, rings, offsets, work, b, qb, qdb, cos_psi, sin_psi, psid, load, stiff,
                 damp, want_matrices):
    """Load on the outer ring of bearing ``b``, and optionally K^b and D^b.

    params: (nb, N_PARAMS) parameter vectors (``P_*``); rings: (nb, 2, ≥Nb) ball offsets;
    offsets: (nb, ≥Nb) the fault offsets o_j (m; :func:`fault_offsets`, 0 if healthy);
    work: (nb, ≥Nb), left holding each ball's deformation δ_j (m; read by
    :func:`max_deformation`); qb, qdb: bearing displacement and velocity q^b, q̇^b (5; m, rad,
    m/s, rad/s); cos_psi, sin_psi: of the cage angle ψc; psid: dψc/dt (rad/s; 0 with the cage
    frozen). Writes ``load`` (5: Fx, Fy, Fz, Mx, My, N and N·m, elastic + damping) and, if
    ``want_matrices``, ``stiff`` = K^b and ``damp`` = D^b (5×5, SI).
    """
    f = _bearing_sum(params, rings, offsets, work, b, qb[0], qb[1], qb[2], qb[3], qb[4], qdb[0],
                     qdb[1], qdb[2], qdb[3], qdb[4], cos_psi, sin_psi, psid)
    for i in range(5):
        load[i] = f[i]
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


@njit(**JIT)
def max_deformation(params, work, b):
    """Largest ball deformation max_j δ_j (m) of bearing b's last :func:`bearing_load` call
    (negative if no ball touches; NaN if the state was not finite)."""
    dmax = work[b, 0]
    for j in range(1, int(params[b, P_NB])):
        d = work[b, j]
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
