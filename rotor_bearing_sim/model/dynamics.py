"""Real-time dynamics: the nonlinear 5-DOF rotor on its bearings, integrated by a compiled
fixed-step RK4.

    M q̈ + G(Ωs) q̇ + Σ_b T_bᵀ [F_b(T_b q, T_b q̇, ψc) − F_b(0)] = F_u(φs) + m g + F_static
                                                                 + T(L_cut)ᵀ W

(Eqs 17, 18, 30–31, 52, 56–58). F_b is the elastic + damping load of bearing b on its outer ring
from :mod:`.kernel`; its preload reaction F_b(0) is balanced inside the bearing arrangement, so
q = 0 is the preloaded, externally unloaded state. F_b(0), the housing sensors' reference
F^b_d(0) and the rest state (static equilibrium) are the healthy bearings', whatever the
faults: a fault set at the start and one set at run time give the same run. The shaft angle
φs = ∫Ωs dt and each cage angle ψc = (Ωc/Ωs)·φs are integrated, so a speed change between
batches is continuous.
``contact_model: quasi_linear`` replaces the bracket by K^cg(q, ψc) q + D^cg(q, ψc) q̇ (Eq 67),
``coupling: diagonal`` by the diagonals (K_inc, D_inc); ``cage_rotation: false`` freezes ψc = 0
(the standard formulation, K_std).

Bearing faults (``bearings.<name>.faults``) offset the balls' deformations in the kernel at every
RK4 stage (:func:`.kernel.fault_offsets`); cage slip (a band-limited, seeded fraction ε of each
cage's speed, :class:`.faults.CageSlip`) is integrated into the cage angles, ψc = (Ωc/Ωs) φs +
∫ε Ωc dt. Housing accelerometers (``config.AccelerometerConfig``) are linear resonators, one
per structural mode, m_h ẍ_k + c_k ẋ_k + k_k x_k = Σ_b τ_b w_b (F^b_d − F^b_d(0)), integrated in
the same RK4 stages, each driven by the bearing loads of that stage through its transmission
paths (gains τ_b, load-zone modulation w_b at the sample's angles); the reading Σ_k g_k ẍ_k
gets the sensor's noise and the acquisition's interference (:mod:`.acquisition`). The housing
does not act back on the rotor.

One call of :meth:`Simulator.run` advances a batch of output samples entirely in compiled code
and writes every sample into preallocated arrays. The wrench and speed are held within a batch.
"""
from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..config import (
    SENSOR_DIRECTIONS,
    AccelerometerConfig,
    BearingFaults,
    ConfigError,
    SpindleConfig,
)
from ..errors import DivergenceError
from . import kernel
from .acquisition import Acquisition
from .array_views import borrowed
from .equilibrium import quasi_linear_equilibrium, static_equilibrium
from .faults import CageSlip, without_faults
from .kernel import (
    FASTMATH,
    JIT,
    P_CAGE,
    P_POS,
    all_fault_offsets,
    bearing_load,
    bearing_offsets,
    converged_sum,
    fault_offsets,
    inertial_rotor_load,
    max_deformation,
    race_spall_offsets,
    rotor_load,
    stepping_sum,
    to_bearing,
)
from .rotor import Rotor, shaft_speed


def spall_contact(faults: BearingFaults, ball_count: int, bearing: int
                  ) -> tuple[int, float] | None:
    """Where bearing ``bearing``'s spall meets its contacts, for the sensors' load-zone
    modulation: (row of the integrator's angles ``trig`` the contact turns with, −1 fixed;
    its angle there, rad) of the first spall of outer race (fixed at ψ_d), inner race (φs +
    ψ_d) and ball (the spalled ball's ψ_j = ψc + 2π(j − 1)/Nb); None without a spall."""
    if faults.outer_race.active:
        return -1, math.radians(faults.outer_race.position_deg)
    if faults.inner_race.active:
        return 0, math.radians(faults.inner_race.position_deg)
    if faults.ball.active:
        return 1 + bearing, 2.0 * math.pi * (faults.ball.index - 1) / ball_count
    return None

# layout of the system vector
SYS_INV_M = 0  # 5 entries: 1/m, 1/m, 1/m, 1/I_d, 1/I_d
SYS_OMEGA = 5  # Ωs, rad/s
SYS_GYRO = 6  # Ωs I_p, N·m·s
SYS_UNB_A = 7  # m Ωs² μa, N
SYS_UNB_B = 8  # m Ωs² μb, N
SYS_CAGE = 9  # 1: cage rotates
SYS_DIAG = 10  # 1: diagonal coupling
SYS_MAXDEF = 11  # divergence bound on a ball deformation, m
SYS_LOAD = 12  # 5 entries: constant generalised load (gravity, static force, wrench), N, N·m
SYS_N = 17

# layout of a housing resonator row: one structural mode of a sensor (config.AccelerometerConfig)
H_SENSOR = 0  # the sensor's index (its column of the readings)
H_DIRECTION = 1  # load component d: 0 x, 1 y, 2 z
H_OMEGA2 = 2  # ω_k² = k_k/m_h, 1/s²
H_2ZW = 3  # 2 ζ_k ω_k = c_k/m_h, 1/s
H_INV_MASS = 4  # 1/m_h, 1/kg
H_GAIN = 5  # the mode's gain g_k in the reading
H_STEP = 6  # 4 entries: the RK4 step's state matrix Φ (row-major), see housing_step
H_FORCING = 10  # 8 entries: the RK4 step's weights (x, v) of the stage forcings 1…4, s², s
H_N = 18

# layout of a transmission path (resonator row r, bearing b): w = τ (1 + m cos(θ + Δ)), θ the
# angle of trig row PATH_ANGLE (the spall contact turns with the shaft or a cage; −1: fixed)
PATH_GAIN = 0  # τ
PATH_COS = 1  # m cos Δ, Δ = (contact angle at θ = 0) − ψ_s
PATH_SIN = 2  # m sin Δ
PATH_ANGLE = 3  # row of the integrator's angles ``trig``, or −1
PATH_N = 4

#: the rotor-bearing system and its sensors, as the compiled integrator takes them:
#: ``sv`` the system vector (``SYS_*``, updated in place with the speed and loads), the
#: bearings' ``params``, ``rings`` and preload reactions ``preload`` F^b(0) (nb × 5), the
#: transformations ``tmat`` T_b (nb × 5 × 5), the housing resonator rows ``sens`` (n_r × H_N),
#: their transmission paths ``paths`` (n_r × nb × PATH_N) and each outer ring's load at q = 0
#: ``ring_preload`` (nb × 5, the part of the loads the sensors do not see)
System = namedtuple("System", ("sv", "params", "rings", "preload", "tmat", "sens", "paths",
                               "ring_preload"))
#: what the integrator updates in place: ``rotor`` (10: q, q̇), ``housing`` (n_r × 2: x_k,
#: ẋ_k of each resonator row), ``cage_phase`` (nb, rad: the angle the cages' slip added) and
#: its working arrays ``offsets`` (nb × 2 × Nb, the fault offsets o_j and their inner parts,
#: m) and ``work`` (:func:`.kernel.new_work`: δ_j, the ball centres and their tangents)
State = namedtuple("State", ("rotor", "housing", "cage_phase", "offsets", "work"))
#: one call's inputs: start time ``t0`` (s) and shaft angle ``phi0`` (rad), step ``h`` (s),
#: ``steps_per_sample``, cage ``rates`` (nb, rad/s), ``slip`` (n × nb, or 0 rows), and K^cg,
#: D^cg at the samples whose global index ``first`` + i is a multiple of ``every`` (> 0)
Batch = namedtuple("Batch", ("t0", "phi0", "h", "steps_per_sample", "rates", "slip", "every",
                             "first"))
#: one call's output arrays (n samples): ``t``, ``q``, ``qd``, ``qdd`` (n × 5), ``loads``
#: (n × nb × 5), ``acc`` (n × n_s), and ``k``, ``d`` (rows × 5 × 5: K^cg, D^cg)
Output = namedtuple("Output", ("t", "q", "qd", "qdd", "loads", "acc", "k", "d"))

#: Newton steps per ball with ball inertia at the RK4 step's last stage (a ball the vectorised
#: loop cannot step), from the centre the last stage predicts; the other stages take one chord
#: step each (:func:`.kernel.stepping_sum`; ``test_ball_inertia``: their error against fully
#: converged balls)
WARM_ITERATIONS = 1

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_CRUSHED = 2


@dataclass(frozen=True)
class Samples:
    """One batch of output samples (N rows).

    ``t`` (N, s); ``q``, ``qd``, ``qdd`` (N×5: m, rad and their rates); ``bearing_loads``
    (N×nb×5: total load on each outer ring including preload, N and N·m); when requested,
    ``stiffness`` and ``damping`` (M×5×5 K^cg, D^cg, SI) at the rows ``matrix_rows`` (M) of
    the batch, else None; ``accelerometers`` (N × n_s, m/s²: the housing sensors' readings,
    columns in the order of ``Simulator.accelerometer_names``).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    bearing_loads: np.ndarray
    stiffness: np.ndarray | None = None
    damping: np.ndarray | None = None
    matrix_rows: np.ndarray | None = None
    accelerometers: np.ndarray | None = None


@njit(**JIT)
def _congruence_add(tmat, b, x, out):
    """out += T_bᵀ X T_b (5×5 matrix products, Eqs 53 and 66; the zeros of T are skipped)."""
    for i in range(5):
        for j in range(5):
            acc = 0.0
            for k in range(5):
                if tmat[b, k, i] != 0.0:
                    row = 0.0
                    for m in range(5):
                        if tmat[b, m, j] != 0.0:
                            row += x[k, m] * tmat[b, m, j]
                    acc += tmat[b, k, i] * row
            out[i, j] += acc


@njit(**JIT)
def _angles(phi, sv, params, cage_phase, trig, cage):
    """trig[0] = (cos φs, sin φs), trig[1 + b] = (cos ψc, sin ψc) and cage[b] = ψc (rad) of
    bearing b, ψc = (Ωc/Ωs) φs + cage_phase[b] (the angle the cage's slip added, rad)."""
    trig[0, 0] = math.cos(phi)
    trig[0, 1] = math.sin(phi)
    rotating = sv[SYS_CAGE] != 0.0
    for b in range(params.shape[0]):
        psi = params[b, P_CAGE] * phi + cage_phase[b] if rotating else 0.0
        cage[b] = psi
        trig[1 + b, 0] = math.cos(psi)
        trig[1 + b, 1] = math.sin(psi)


@njit(**JIT)
def _copy_angles(src, dst):
    for i in range(src.shape[0]):
        dst[i, 0] = src[i, 0]
        dst[i, 1] = src[i, 1]


@njit(**JIT)
def _rotate(trig, rot, out):
    """out = trig with every angle advanced by the angles of ``rot`` (no sin/cos)."""
    for i in range(trig.shape[0]):
        c, s = trig[i, 0], trig[i, 1]
        out[i, 0] = c * rot[i, 0] - s * rot[i, 1]
        out[i, 1] = s * rot[i, 0] + c * rot[i, 1]


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _rhs(restoring, q, qd, trig, rates, sv, params, rings, offsets, preload, tmat, work, mats,
         loads, qdd, solve):
    """q̈ at (q, q̇), the angles ``trig`` (see :func:`_angles`) and cage rates ``rates``
    (rad/s) and fault offsets ``offsets`` (nb×2×Nb, m); fills ``loads`` (nb×5, total on the
    outer rings). ``restoring`` is the bearing
    model (:func:`_nonlinear_load` or :func:`_quasi_linear_load`, chosen at compile time);
    ``mats``: 5×5×5 scratch for the quasi-linear model (K^b, D^b, K^cg, D^cg, vectors);
    ``solve``: with ball inertia, whether the balls take a Newton step (the RK4 step's last
    stage) or a chord step (the others; :func:`.kernel.stepping_sum`)."""
    g = restoring(q, qd, trig, rates, sv, params, rings, offsets, preload, tmat, work, mats,
                  loads, solve)
    cphi = trig[0, 0]
    sphi = trig[0, 1]
    qdd[0] = (sv[SYS_LOAD] + sv[SYS_UNB_A] * cphi - sv[SYS_UNB_B] * sphi - g[0]) * sv[SYS_INV_M]
    qdd[1] = ((sv[SYS_LOAD + 1] + sv[SYS_UNB_A] * sphi + sv[SYS_UNB_B] * cphi - g[1])
              * sv[SYS_INV_M + 1])
    qdd[2] = (sv[SYS_LOAD + 2] - g[2]) * sv[SYS_INV_M + 2]
    qdd[3] = (sv[SYS_LOAD + 3] - sv[SYS_GYRO] * qd[4] - g[3]) * sv[SYS_INV_M + 3]
    qdd[4] = (sv[SYS_LOAD + 4] + sv[SYS_GYRO] * qd[3] - g[4]) * sv[SYS_INV_M + 4]


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _nonlinear_load(q, qd, trig, rates, sv, params, rings, offsets, preload, tmat, work, mats,
                    loads, solve):
    """Σ_b T_bᵀ [F_b(T_b q, T_b q̇, ψc) − F_b(0)] from the ball forces (Eqs 25–32, 55–59)."""
    return rotor_load(params, rings, offsets, work, q, qd, trig, rates, preload, loads)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _inertial_load(q, qd, trig, rates, sv, params, rings, offsets, preload, tmat, work, mats,
                   loads, solve):
    """:func:`_nonlinear_load` with the balls' inertia at the shaft speed: each ball's
    equilibrium warm-started from the last stage's, a Newton step if ``solve``, else a chord
    step (:func:`.kernel.stepping_sum`, :func:`.kernel.inertial_rotor_load`)."""
    return inertial_rotor_load(stepping_sum, params, rings, offsets, work, q, qd, trig, rates,
                               sv[SYS_OMEGA], WARM_ITERATIONS, solve, preload, loads)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _converged_inertial_load(q, qd, trig, rates, sv, params, rings, offsets, preload, tmat,
                             work, mats, loads, solve):
    """:func:`_inertial_load` with every ball solved to convergence (the reference)."""
    return inertial_rotor_load(converged_sum, params, rings, offsets, work, q, qd, trig, rates,
                               sv[SYS_OMEGA], 0, True, preload, loads)


@njit(**JIT, inline="always")
def _quasi_linear_load(q, qd, trig, rates, sv, params, rings, offsets, preload, tmat, work, mats,
                       loads, solve):
    """K^cg(q, ψc) q + D^cg(q, ψc) q̇ (Eq 67; diagonals only with diagonal coupling), and each
    bearing's load F_b(0) + K^b q^b + D^b q̇^b."""
    kb, db, kcg, dcg, vec = mats[0], mats[1], mats[2], mats[3], mats[4]
    qb, qdb, fb, g = vec[0], vec[1], vec[2], vec[3]
    kcg[:, :] = 0.0
    dcg[:, :] = 0.0
    for b in range(params.shape[0]):
        to_bearing(params[b, P_POS], q, qb)
        to_bearing(params[b, P_POS], qd, qdb)
        bearing_load(params, rings, offsets, work, b, qb, qdb, trig[1 + b, 0], trig[1 + b, 1],
                     rates[b], sv[SYS_OMEGA], WARM_ITERATIONS, fb, fb, kb, db, True)
        _congruence_add(tmat, b, kb, kcg)
        _congruence_add(tmat, b, db, dcg)
        for i in range(5):
            acc = preload[b, i]
            for k in range(5):
                acc += kb[i, k] * qb[k] + db[i, k] * qdb[k]
            loads[b, i] = acc
    diag = sv[SYS_DIAG] != 0.0
    g[:] = 0.0
    for i in range(5):
        for k in range(5):
            if not diag or i == k:
                g[i] += kcg[i, k] * q[k] + dcg[i, k] * qd[k]
    return g[0], g[1], g[2], g[3], g[4]


@njit(**JIT)
def _max_deformation(params, work):
    dmax = -np.inf
    for b in range(params.shape[0]):
        d = max_deformation(params, work, b)
        if d > dmax or d != d:
            dmax = d
    return dmax


@njit(**JIT)
def _matrices_at(q, trig, sv, params, rings, offsets, tmat, work, kout, dout, damping, mats):
    """K^cg and, if ``damping``, D^cg (5×5) at q and the angles ``trig`` (see
    :func:`_angles`); ``mats``: 5×5×5 scratch (K^b, D^b, vectors in its last slice)."""
    kb, db, vec = mats[0], mats[1], mats[4]
    qb, zero, fb = vec[0], vec[1], vec[2]
    zero[:] = 0.0
    kout[:, :] = 0.0
    dout[:, :] = 0.0
    for b in range(params.shape[0]):
        to_bearing(params[b, P_POS], q, qb)
        bearing_load(params, rings, offsets, work, b, qb, zero, trig[1 + b, 0], trig[1 + b, 1],
                     0.0, sv[SYS_OMEGA], 0, fb, fb, kb, db, True)
        _congruence_add(tmat, b, kb, kout)
        if damping:
            _congruence_add(tmat, b, db, dout)
    if sv[SYS_DIAG] != 0.0:
        for i in range(5):
            for k in range(5):
                if i != k:
                    kout[i, k] = 0.0
                    dout[i, k] = 0.0


def housing_step(omega2: float, two_zeta_omega: float, inv_mass: float, h: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """One classical RK4 step of h s of a housing resonator y = (x_h, ẋ_h), ẏ = A y + B f,
    A = [[0, 1], [−ω_h², −2ζ_h ω_h]], B = [0, 1/m_h], f the load of each stage less F^b_d(0),
    written out: y ← Φ y + Σ_k Γ_k f_k with Φ = Σ_{i≤4} (hA)^i/i! and (stage times t, t + h/2,
    t + h/2, t + h)

        Γ_1 = h/6 (I + hA + (hA)²/2 + (hA)³/4) B,   Γ_2 = h/6 (2I + hA + (hA)²/2) B,
        Γ_3 = h/6 (2I + hA) B,                      Γ_4 = h/6 B,

    the same RK4 as the rotor's stages, linear in y and f: no stage states. Returns Φ (2×2)
    and Γ (4×2: rows Γ_k)."""
    a = np.array([[0.0, 1.0], [-omega2, -two_zeta_omega]]) * h
    eye = np.eye(2)
    a2 = a @ a
    a3 = a2 @ a
    phi = eye + a + a2 / 2.0 + a3 / 6.0 + a3 @ a / 24.0
    b = np.array([0.0, inv_mass]) * (h / 6.0)
    gamma = np.stack([(eye + a + a2 / 2.0 + a3 / 4.0) @ b, (2.0 * eye + a + a2 / 2.0) @ b,
                      (2.0 * eye + a) @ b, b])
    return phi, gamma


@njit(**JIT, fastmath=FASTMATH, inline="always")
def path_gains(paths, trig, gains):
    """gains[r, b] = τ (1 + m cos(θ + Δ)): the transmission of bearing b's load to resonator
    row r at the angles ``trig`` (see :func:`_angles`; ``paths``: the ``PATH_*`` columns)."""
    for r in range(paths.shape[0]):
        for b in range(paths.shape[1]):
            row = int(paths[r, b, PATH_ANGLE])
            c = trig[row, 0] if row >= 0 else 1.0
            s = trig[row, 1] if row >= 0 else 0.0
            gains[r, b] = paths[r, b, PATH_GAIN] * (
                1.0 + paths[r, b, PATH_COS] * c - paths[r, b, PATH_SIN] * s)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _housing_forcing(sens, dirs, gains, loads, preload, k, force, gx, gv):
    """Add stage k's (0…3) load to the housings' step: gx[r] += Γ_k,x f_k, gv[r] += Γ_k,v f_k
    (:func:`housing_step`; stage 0 sets them), f_k = Σ_b gains[r, b] (F^b_d − F^b_d(0)) from
    ``loads`` (nb×5) and ``preload`` (each outer ring's load at q = 0) at d = dirs[r], also
    left in force[r]."""
    for r in range(sens.shape[0]):
        d = dirs[r]
        f = 0.0
        for b in range(loads.shape[0]):
            f += gains[r, b] * (loads[b, d] - preload[b, d])
        force[r] = f
        wx = sens[r, H_FORCING + 2 * k] * f
        wv = sens[r, H_FORCING + 2 * k + 1] * f
        gx[r] = wx if k == 0 else gx[r] + wx
        gv[r] = wv if k == 0 else gv[r] + wv


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _predict(out_x, out_v, x, v, c, dx, dv):
    """An RK4 stage's state: out_x = x + c dx, out_v = v + c dv."""
    for m in range(x.shape[0]):
        out_x[m] = x[m] + c * dx[m]
        out_v[m] = v[m] + c * dv[m]


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _stage(restoring, k, c, q, qd, vq, aq, qs, qds, acc, trig, rates, sv, params, rings,
           offsets, preload, tmat, work, mats, loads, sens, ring_preload, dirs, gains, force, gx,
           gv, solve):
    """RK4 stage k (1…3) at the angles ``trig``: the rotor at (qs, qds) = (q + c vq,
    q̇ + c aq), its q̈ into ``acc``; its bearing loads into the housings' step (gx, gv; see
    :func:`_rhs`, :func:`_housing_forcing`)."""
    _predict(qs, qds, q, qd, c, vq, aq)
    _rhs(restoring, qs, qds, trig, rates, sv, params, rings, offsets, preload, tmat, work, mats,
         loads, acc, solve)
    _housing_forcing(sens, dirs, gains, loads, ring_preload, k, force, gx, gv)


@njit(**JIT, fastmath=FASTMATH, inline="always")
def _integrate(restoring, offsets_of, system, fd, st, batch, out):
    """Advance the state ``st`` (:data:`State`; updated in place) of ``system``
    (:data:`System`) by len(out.t) samples of ``batch.steps_per_sample`` RK4 steps of
    ``batch.h`` seconds from time t0 and shaft angle φs = phi0 (:data:`Batch`), into ``out``
    (:data:`Output`).

    Sample i is the state at t0 + i·steps_per_sample·h, before the steps that follow it. The
    angles are exact (sin/cos) at each sample and advanced by rotation within it. The four
    stages are written out: no array views are made in the loop. K^cg and D^cg are written to
    out.k, out.d at the samples whose global index (first + i) is a multiple of ``every``;
    D^cg only if out.d has rows (else K^cg alone, two congruences fewer).

    The arrays the stages take are borrowed views (:mod:`.array_views`): no reference counting
    in the loop.

    Faults: before each stage the faulted bearings' ball offsets (``fd``, the
    :data:`.kernel.FaultArrays`; ``offsets_of``: :func:`.kernel.fault_offsets` or, for race
    spalls alone, :func:`.kernel.race_spall_offsets`, chosen at compile time) are set in
    st.offsets. Cage slip: batch.slip (n_samples × nb, or 0 rows for none) is each cage's
    speed fraction ε over sample i, the cage turning at Ωc (1 + ε) within it; st.cage_phase
    the angle slip has added. Housing sensors: system.sens (a row per mode), st.housing
    integrated in the same RK4 stages, driven by the bearing loads of each stage through the
    rows' paths (system.paths, their gains taken at each sample's angles); out.acc (n × n_s, or
    n·steps_per_sample × n_s for the reading at every step), holding each sensor's noise on
    entry, gets Σ_k g_k ẍ_k added.
    On a failure st.rotor is the last good state, at the returned time (the start of the
    failing step). Returns (status, samples completed, time of the failure or end, ball
    deformation).
    """
    # borrowed views of the arguments (their caller holds them for the call): never return one,
    # store one, or borrow an array allocated here (numba frees a local after its last use)
    sv, params, rings, preload = (borrowed(system.sv), borrowed(system.params),
                                  borrowed(system.rings), borrowed(system.preload))
    tmat, sens, paths, ring_preload = (borrowed(system.tmat), borrowed(system.sens),
                                       borrowed(system.paths), borrowed(system.ring_preload))
    state, housing, cage_phase = borrowed(st.rotor), borrowed(st.housing), borrowed(st.cage_phase)
    offsets, work = borrowed(st.offsets), borrowed(st.work)
    t0, phi0, h, steps_per_sample, _, _, every, first = batch
    rates, slip = borrowed(batch.rates), borrowed(batch.slip)
    fd = kernel.FaultArrays(borrowed(fd.faulted), borrowed(fd.deviations), borrowed(fd.spalls),
                            borrowed(fd.waviness))
    out_t, out_q, out_qd, out_qdd = (borrowed(out.t), borrowed(out.q), borrowed(out.qd),
                                     borrowed(out.qdd))
    out_loads, out_acc, out_k, out_d = (borrowed(out.loads), borrowed(out.acc), borrowed(out.k),
                                        borrowed(out.d))
    nb = params.shape[0]
    ns = sens.shape[0]
    faulted = False
    for b in range(nb):
        faulted = faulted or fd.faulted[b] != 0.0
    slipping = slip.shape[0] > 0 and sv[SYS_CAGE] != 0.0
    damping = out_d.shape[0] > 0  # D^cg recorded with K^cg, or K^cg alone
    mats = np.empty((5, 5, 5))
    work_k = np.empty_like(work)  # K^cg's working array
    kout = np.empty((5, 5))
    dout = np.empty((5, 5))
    loads = np.empty((nb, 5))
    trig_a = np.empty((nb + 1, 2))  # angles at t, t + h/2, t + h
    trig_b = np.empty((nb + 1, 2))
    trig_c = np.empty((nb + 1, 2))
    rot = np.empty((nb + 1, 2))
    cage = np.empty(nb)  # cage angles at the sample, rad
    rates_now = rates.copy()
    omega = sv[SYS_OMEGA]
    half = 0.5 * h
    _angles(omega * half, sv, params, np.zeros(nb), rot, cage)  # rotation by half a step
    turn = rot.copy()
    q = state[:5].copy()
    qd = state[5:].copy()
    q2 = np.empty(5)
    qd2 = np.empty(5)
    q3 = np.empty(5)
    qd3 = np.empty(5)
    q4 = np.empty(5)
    qd4 = np.empty(5)
    a1 = np.empty(5)
    a2 = np.empty(5)
    a3 = np.empty(5)
    a4 = np.empty(5)
    hx = housing[:, 0].copy()  # the housings' x_h, ẋ_h
    hv = housing[:, 1].copy()
    dirs = np.empty(ns, dtype=np.int64)  # each row's load component d
    cols = np.empty(ns, dtype=np.int64)  # each row's sensor
    for m in range(ns):
        dirs[m] = int(sens[m, H_DIRECTION])
        cols[m] = int(sens[m, H_SENSOR])
    gains = np.empty((ns, nb))  # the paths' gains over the sample (path_gains)
    force = np.empty(ns)  # each row's forcing at the step's first stage, N
    gx = np.empty(ns)  # the housings' step: Σ_k Γ_k f_k (housing_step)
    gv = np.empty(ns)
    maxdef = sv[SYS_MAXDEF]
    n_samples = out_t.shape[0]
    # readings per sample: 1, or every step's (out.acc of n × steps_per_sample rows)
    per_sample = out_acc.shape[0] // n_samples if n_samples > 0 else 1
    sixth = h / 6.0
    step = 0
    j = 0  # rows of out_k, out_d written
    for i in range(n_samples):
        if slipping:  # the half-step rotation of the cage, by ε Ωc h/2 more (|ε| ≪ 1: series)
            for b in range(nb):
                rates_now[b] = rates[b] * (1.0 + slip[i, b])
                d = rates[b] * slip[i, b] * half
                d2 = d * d
                c = 1.0 - 0.5 * d2 * (1.0 - d2 / 12.0)
                sn = d * (1.0 - d2 / 6.0 * (1.0 - 0.05 * d2))
                rot[1 + b, 0] = turn[1 + b, 0] * c - turn[1 + b, 1] * sn
                rot[1 + b, 1] = turn[1 + b, 1] * c + turn[1 + b, 0] * sn
        for k in range(steps_per_sample):
            t = t0 + step * h
            phi = phi0 + omega * (t - t0)
            if k == 0:
                _angles(phi, sv, params, cage_phase, trig_a, cage)
                path_gains(paths, trig_a, gains)
                if faulted and i == 0:  # else the offsets of the last stage, at this time
                    bearing_offsets(offsets_of, params, rings, fd, offsets, trig_a, cage,
                                    rates_now, 0.0, phi, t)
            else:
                _copy_angles(trig_c, trig_a)
            _rhs(restoring, q, qd, trig_a, rates_now, sv, params, rings, offsets, preload, tmat,
                 work, mats, loads, a1, False)
            _housing_forcing(sens, dirs, gains, loads, ring_preload, 0, force, gx, gv)
            dmax = _max_deformation(params, work)
            if k < per_sample:
                row = i * per_sample + k
                for m in range(ns):  # g_k ẍ_k, ẍ_k = f/m_h − ω_k² x_k − 2ζ_k ω_k ẋ_k
                    out_acc[row, cols[m]] += sens[m, H_GAIN] * (
                        force[m] * sens[m, H_INV_MASS] - sens[m, H_OMEGA2] * hx[m]
                        - sens[m, H_2ZW] * hv[m])
            if k == 0:
                out_t[i] = t
                for m in range(5):
                    out_q[i, m] = q[m]
                    out_qd[i, m] = qd[m]
                    out_qdd[i, m] = a1[m]
                for b in range(nb):
                    for m in range(5):
                        out_loads[i, b, m] = loads[b, m]
                if every > 0 and (first + i) % every == 0:
                    work_k[...] = work  # the balls solved apart: an output leaves no trace
                    _matrices_at(q, trig_a, sv, params, rings, offsets, tmat, work_k, kout,
                                 dout, damping, mats)
                    for m in range(5):
                        for n in range(5):
                            out_k[j, m, n] = kout[m, n]
                            if damping:
                                out_d[j, m, n] = dout[m, n]
                    j += 1
            if not dmax <= maxdef:
                state[:5] = q
                state[5:] = qd
                housing[:, 0] = hx
                housing[:, 1] = hv
                status = STATUS_CRUSHED if dmax > maxdef else STATUS_NONFINITE
                return status, i + (k > 0), t, dmax
            _rotate(trig_a, rot, trig_b)
            _rotate(trig_b, rot, trig_c)
            if faulted:
                bearing_offsets(offsets_of, params, rings, fd, offsets, trig_b, cage,
                                rates_now, (k + 0.5) * h, phi + omega * half, t + half)
            _stage(restoring, 1, half, q, qd, qd, a1, q2, qd2, a2, trig_b, rates_now, sv,
                   params, rings, offsets, preload, tmat, work, mats, loads, sens, ring_preload,
                   dirs, gains, force, gx, gv, False)
            _stage(restoring, 2, half, q, qd, qd2, a2, q3, qd3, a3, trig_b, rates_now, sv,
                   params, rings, offsets, preload, tmat, work, mats, loads, sens, ring_preload,
                   dirs, gains, force, gx, gv, False)
            if faulted:
                bearing_offsets(offsets_of, params, rings, fd, offsets, trig_c, cage,
                                rates_now, (k + 1.0) * h, phi + omega * h, t + h)
            _stage(restoring, 3, h, q, qd, qd3, a3, q4, qd4, a4, trig_c, rates_now, sv, params,
                   rings, offsets, preload, tmat, work, mats, loads, sens, ring_preload, dirs,
                   gains, force, gx, gv, True)
            finite = True
            for m in range(5):  # the new state goes to q2, qd2 first: q, qd stay the last good
                q2[m] = q[m] + sixth * (qd[m] + 2.0 * qd2[m] + 2.0 * qd3[m] + qd4[m])
                qd2[m] = qd[m] + sixth * (a1[m] + 2.0 * a2[m] + 2.0 * a3[m] + a4[m])
                finite = finite and math.isfinite(q2[m]) and math.isfinite(qd2[m])
            if not finite:
                state[:5] = q
                state[5:] = qd
                housing[:, 0] = hx
                housing[:, 1] = hv
                return STATUS_NONFINITE, i + (k > 0), t, dmax
            for m in range(5):
                q[m] = q2[m]
                qd[m] = qd2[m]
            for m in range(ns):
                x = sens[m, H_STEP] * hx[m] + sens[m, H_STEP + 1] * hv[m] + gx[m]
                hv[m] = sens[m, H_STEP + 2] * hx[m] + sens[m, H_STEP + 3] * hv[m] + gv[m]
                hx[m] = x
            step += 1
        if slipping:
            for b in range(nb):
                cage_phase[b] += params[b, P_CAGE] * omega * slip[i, b] * steps_per_sample * h
    state[:5] = q
    state[5:] = qd
    housing[:, 0] = hx
    housing[:, 1] = hv
    return STATUS_OK, n_samples, t0 + step * h, 0.0


@njit(**JIT, fastmath=FASTMATH)
def _integrate_nonlinear(system, fd, st, batch, out):
    """:func:`_integrate` with the nonlinear ball forces, compiled as one loop."""
    return _integrate(_nonlinear_load, fault_offsets, system, fd, st, batch, out)


@njit(**JIT, fastmath=FASTMATH)
def _integrate_race_spalls(system, fd, st, batch, out):
    """:func:`_integrate_nonlinear` when race spalls are the only faults that offset the balls
    (``FaultTables.race_spalls_only``; any cage slip and sensors): the same results, without
    the code of the rare faults in every stage, whose register pressure alone slows the
    stepping loop by about a tenth."""
    return _integrate(_nonlinear_load, race_spall_offsets, system, fd, st, batch, out)


@njit(**JIT, fastmath=FASTMATH)
def _integrate_ball_inertia(system, fd, st, batch, out):
    """:func:`_integrate` with the nonlinear ball forces and the balls' inertia
    (``model.ball_inertia`` centrifugal or gyroscopic; any faults)."""
    return _integrate(_inertial_load, fault_offsets, system, fd, st, batch, out)


@njit(**JIT, fastmath=FASTMATH)
def _integrate_quasi_linear(system, fd, st, batch, out):
    """:func:`_integrate` with the quasi-linear restoring force (Eq 67)."""
    return _integrate(_quasi_linear_load, fault_offsets, system, fd, st, batch, out)


@njit(**JIT, inline="always")
def _derivative(restoring, system, fd, st, phi, t, rates, out):
    """d/dt [q, q̇] at the state st.rotor, shaft angle φs and time t (for reference
    integrators and tests). Inlined into one entry per restoring force: a cached entry taking
    the force as an argument breaks numba's cache index (its key holds a weak reference to
    the function)."""
    sv, params, rings, preload, tmat, _, _, _ = system
    state, _, cage_phase, offsets, work = st
    nb = params.shape[0]
    loads = np.empty((nb, 5))
    trig = np.empty((nb + 1, 2))
    qdd = np.empty(5)
    cage = np.empty(nb)
    _angles(phi, sv, params, cage_phase, trig, cage)
    all_fault_offsets(params, rings, fd, offsets, trig, cage, rates, 0.0, phi, t)
    _rhs(restoring, state[:5].copy(), state[5:].copy(), trig, rates, sv, params, rings, offsets,
         preload, tmat, work, np.empty((5, 5, 5)), loads, qdd, True)
    out[:5] = state[5:]
    out[5:] = qdd


@njit(**JIT)
def _derivative_nonlinear(system, fd, st, phi, t, rates, out):
    """:func:`_derivative` with the nonlinear ball forces."""
    _derivative(_nonlinear_load, system, fd, st, phi, t, rates, out)


@njit(**JIT)
def _derivative_ball_inertia(system, fd, st, phi, t, rates, out):
    """:func:`_derivative` with the nonlinear ball forces and the balls' inertia, every ball
    solved to convergence."""
    _derivative(_converged_inertial_load, system, fd, st, phi, t, rates, out)


@njit(**JIT)
def _derivative_quasi_linear(system, fd, st, phi, t, rates, out):
    """:func:`_derivative` with the quasi-linear restoring force (Eq 67)."""
    _derivative(_quasi_linear_load, system, fd, st, phi, t, rates, out)


class Simulator:
    """The twin's time stepper. Holds the state (q, q̇ at the mass centre), simulation time
    ``time`` (s), shaft angle ``shaft_angle`` φs (rad), ``speed_rpm`` and the cutting ``wrench``
    [Fx, Fy, Fz, Mx, My] (N, N·m, at the cutting nose).

    The bearings' faults come from the configuration (``bearings.<name>.faults``); the
    housing ``accelerometers`` (:class:`~rotor_bearing_sim.config.AccelerometerConfig`;
    default the configuration's ``sensors``, ``()`` for none) are integrated alongside the
    rotor, their noise and interference seeded by faults.seed; ``housing_state`` (n_r × 2)
    holds x_k (m) and ẋ_k (m/s) of each structural mode, the sensors' modes in order."""

    def __init__(self, config: SpindleConfig, rotor: Rotor | None = None,
                 accelerometers: Sequence[AccelerometerConfig] | None = None):
        self.config = config
        for spec in config.bearings:
            if spec.preload_mode != "rigid":  # the stepping loop holds each ring's offset w_o
                raise ConfigError(f"parameter 'bearings.{spec.name}.preload_mode' = "
                                  f"{spec.preload_mode!r}: the time integration takes 'rigid' "
                                  "preloads only (a spring preload is for the static and modal "
                                  "analyses)")
        self.rotor = rotor if rotor is not None else Rotor(config)
        r = self.rotor
        sim = config.simulation
        self.step = sim.step
        self.steps_per_sample = sim.steps_per_sample
        self.sample_rate = sim.sample_rate
        nbmax = max(b.config.ball_count for b in r.bearings)
        rings = np.zeros((len(r.bearings), 2, nbmax))
        for i, b in enumerate(r.bearings):
            rings[i, :, :b.config.ball_count] = b.ring
        preload = np.array(r.preload_loads)  # F^b(0) at the speed (with ball inertia)
        self._work = kernel.new_work(len(r.bearings), nbmax)
        self._slip: CageSlip | None = None
        self._use_faults(r)
        seed = config.faults.seed
        self.accelerometers = tuple(config.sensors if accelerometers is None
                                    else accelerometers)
        self.accelerometer_names = tuple(a.name for a in self.accelerometers)
        #: (sensor index, its configuration, mode) of each housing resonator row
        self._modes = [(i, a, mode) for i, a in enumerate(self.accelerometers)
                       for mode in a.modes]
        sensors = self._sensor_table()
        self.housing_state = np.zeros((len(self._modes), 2))
        self._acquisition = Acquisition(self.accelerometers, config.acquisition,
                                        self.sample_rate, self.steps_per_sample, seed)
        sv = np.zeros(SYS_N)
        sv[SYS_INV_M:SYS_INV_M + 5] = 1.0 / np.diag(r.mass_matrix())
        quasi = config.model.contact_model == "quasi_linear"
        inertial = config.model.ball_inertia != "none"
        self._derivative = (_derivative_quasi_linear if quasi else _derivative_ball_inertia
                            if inertial else _derivative_nonlinear)
        sv[SYS_CAGE] = config.model.cage_rotation
        sv[SYS_DIAG] = config.model.coupling == "diagonal"
        sv[SYS_MAXDEF] = sim.max_ball_deformation
        # params, preloads: copies whose cage ratios and loads follow the speed with ball inertia
        self._system = System(sv, np.array(r.params), rings, preload,
                              np.ascontiguousarray(r.transformations), sensors,
                              self._sensor_paths(r), np.array(r.ring_preload_loads_at()))
        self._wrench = np.zeros(5)
        self._speed_rpm = 0.0
        self._cage_phase = np.zeros(len(r.bearings))
        self.time = 0.0
        self.shaft_angle = 0.0
        self.speed_rpm = config.speed_rpm
        self._update_load()
        self.sample_index = 0
        self.state = np.zeros(10)
        # the healthy bearings' rest state: a fault acts on it the same whenever it is set
        healthy = self._healthy = (Rotor(without_faults(r.config))
                                   if any(b.faults.any for b in r.config.bearings) else r)
        if sim.initial_state == "zero":
            self.equilibrium = np.zeros(5)
        elif quasi:  # at rest in its own (Eq 67) equilibrium, not the nonlinear one
            self.equilibrium = quasi_linear_equilibrium(healthy, coupling=config.model.coupling)
        else:
            self.equilibrium = static_equilibrium(healthy)
        self.reset()

    def _use_faults(self, rotor: Rotor) -> None:
        """The fault tables and cage slip of ``rotor``'s bearings (a slip process already
        running keeps its state), and the stepping loop for them: the nonlinear model with
        race spalls alone takes the loop compiled without the rare faults' code."""
        self._faults = rotor.faults.data
        self._offsets = rotor.faults.offsets()
        if self.config.model.contact_model == "quasi_linear":
            self._integrator = _integrate_quasi_linear
        elif self.config.model.ball_inertia != "none":
            self._integrator = _integrate_ball_inertia
        elif rotor.faults.race_spalls_only:
            self._integrator = _integrate_race_spalls
        else:
            self._integrator = _integrate_nonlinear
        fractions = rotor.faults.cage_slip
        if not np.any(fractions > 0.0):
            self._slip = None
        elif self._slip is None:
            self._slip = CageSlip(fractions, self.steps_per_sample * self.step,
                                  rotor.config.faults.seed)
        else:
            self._slip.fractions = fractions

    def set_faults(self, config: SpindleConfig) -> None:
        """Take the bearing faults (``bearings.<name>.faults``) of ``config`` from the next
        sample on; the state, time and angles run on. A growing spall of a bearing whose faults
        change grows from now on (its width is ``width`` at the current time); the others keep
        growing as they did. ValueError if the bearings differ in more than their faults."""
        if without_faults(config).bearings != without_faults(self.config).bearings:
            raise ValueError("set_faults: the bearings differ in more than their faults")
        before = self.config.bearings
        starts = self._faults.spalls[:, :, kernel.SP_START].copy()
        self.config = replace(self.config, bearings=config.bearings)
        self.rotor = Rotor(self.config)
        self._use_faults(self.rotor)
        self._system.paths[...] = self._sensor_paths(self.rotor)
        for i, (old, new) in enumerate(zip(before, config.bearings)):
            self._faults.spalls[i, :, kernel.SP_START] = (starts[i] if old.faults == new.faults
                                                          else self.time)
        self._solve_balls()

    def spall_widths(self, bearing: str) -> dict[str, float]:
        """{part: w}: the arc width (m) of each spall of bearing ``bearing`` now, a growing one
        grown since its faults were set (:func:`.kernel.spall_extent`)."""
        sizes = self.rotor.faults.spall_sizes(self.rotor.bearing_names.index(bearing), self.time)
        return {part: w for part, (w, _) in sizes.items()}

    # --- inputs ---------------------------------------------------------------------------
    @property
    def speed_rpm(self) -> float:
        return self._speed_rpm

    @speed_rpm.setter
    def speed_rpm(self, rpm: float) -> None:
        r = self.rotor
        w = shaft_speed(rpm)
        self._speed_rpm = float(rpm)
        sv = self._system.sv
        sv[SYS_OMEGA] = w
        sv[SYS_GYRO] = w * r.inertia_polar
        sv[SYS_UNB_A] = r.mass * w * w * r.config.rotor.eccentricity_a
        sv[SYS_UNB_B] = r.mass * w * w * r.config.rotor.eccentricity_b
        sys = self._system
        if r.config.model.ball_inertia != "none":  # the cage ratios and preloads change
            ratio = r.cage_ratios_at(rpm)
            if r.cage_rotation:  # ψc runs on continuously from the old ratio to the new
                self._cage_phase += (sys.params[:, P_CAGE] - ratio) * self.shaft_angle
            sys.params[:, P_CAGE] = ratio
            sys.preload[:] = r.preload_loads_at(rpm)
            sys.ring_preload[:] = r.ring_preload_loads_at(rpm)
        self._rates = (sys.params[:, P_CAGE] * w if r.cage_rotation
                       else np.zeros(len(r.bearings)))

    @property
    def wrench(self) -> np.ndarray:
        return self._wrench.copy()

    @wrench.setter
    def wrench(self, w: ArrayLike) -> None:
        """Cutting wrench [Fx, Fy, Fz, Mx, My] (N, N·m) at the cutting nose, spindle frame."""
        self._wrench = np.asarray(w, dtype=float)[:5].copy()
        self._update_load()

    def _update_load(self) -> None:
        self._system.sv[SYS_LOAD:SYS_LOAD + 5] = (self.rotor.static_load()
                                                  + self.rotor.wrench_load(self._wrench))

    def _sensor_table(self) -> np.ndarray:
        """The integrator's housing resonator rows (n_r × H_N, see ``H_*``): one per mode of
        each sensor."""
        table = np.zeros((len(self._modes), H_N))
        for r, (i, a, mode) in enumerate(self._modes):
            omega = 2.0 * math.pi * mode.frequency
            table[r, H_SENSOR] = i
            table[r, H_DIRECTION] = SENSOR_DIRECTIONS.index(a.direction)
            table[r, H_OMEGA2] = omega * omega
            table[r, H_2ZW] = 2.0 * mode.damping_ratio * omega
            table[r, H_INV_MASS] = 1.0 / a.mass
            table[r, H_GAIN] = mode.gain
            phi, gamma = housing_step(table[r, H_OMEGA2], table[r, H_2ZW],
                                      table[r, H_INV_MASS], self.step)
            table[r, H_STEP:H_STEP + 4] = phi.ravel()
            table[r, H_FORCING:H_FORCING + 8] = gamma.ravel()
        return table

    def _sensor_paths(self, rotor: Rotor) -> np.ndarray:
        """The resonator rows' transmission paths from every bearing (n_r × nb × PATH_N, see
        ``PATH_*``): gain 1 from the sensor's own bearing and ``cross_gain`` from the others,
        modulated by the angle of each bearing's spall contact (:func:`spall_contact`)."""
        names = rotor.bearing_names
        paths = np.zeros((len(self._modes), len(names), PATH_N))
        paths[:, :, PATH_ANGLE] = -1.0
        contacts = [spall_contact(b.config.faults, b.config.ball_count, k)
                    for k, b in enumerate(rotor.bearings)]
        for r, (_, a, _) in enumerate(self._modes):
            for b, name in enumerate(names):
                paths[r, b, PATH_GAIN] = 1.0 if name == a.bearing else a.cross_gain
                contact = contacts[b]
                if contact is not None and a.path_modulation > 0.0:
                    row, angle = contact
                    paths[r, b, PATH_COS] = a.path_modulation * math.cos(angle - a.angle)
                    paths[r, b, PATH_SIN] = a.path_modulation * math.sin(angle - a.angle)
                    paths[r, b, PATH_ANGLE] = row
        return paths

    # --- state ----------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial state (the healthy bearings' static equilibrium, or zero), at
        rest, the housings at their static deflection under the healthy loads; time runs on
        from the next sample's time on the output grid (after a divergence between two
        samples)."""
        next_time = self.sample_index * self.steps_per_sample * self.step
        self.shaft_angle += self._system.sv[SYS_OMEGA] * (next_time - self.time)
        self.time = next_time
        self.state[:5] = self.equilibrium
        self.state[5:] = 0.0
        self._solve_balls()
        if self._modes:
            sys = self._system
            loads = self._healthy.evaluate(self.equilibrium, None, self.shaft_angle,
                                           self._speed_rpm).ring_loads
            gains = np.empty((len(self._modes), len(self.rotor.bearings)))
            path_gains(sys.paths, self._trig(), gains)
            d = sys.sens[:, H_DIRECTION].astype(int)
            force = np.einsum("rb,rb->r", gains, (loads - sys.ring_preload)[:, d].T)
            self.housing_state[:, 0] = force * sys.sens[:, H_INV_MASS] / sys.sens[:, H_OMEGA2]
            self.housing_state[:, 1] = 0.0

    def _solve_balls(self) -> None:
        """With ball inertia, every ball solved afresh at the state (the stepping loop's start,
        the same whatever the balls' history)."""
        if self.config.model.ball_inertia != "none":
            self._work[:] = 0.0
            self._matrices(self._work)

    @property
    def cage_angles(self) -> np.ndarray:
        """ψc of each bearing (rad), with the angle its cage slip added."""
        if not self.rotor.cage_rotation:
            return np.zeros(len(self.rotor.bearings))
        return self._system.params[:, P_CAGE] * self.shaft_angle + self._cage_phase

    def _trig(self) -> np.ndarray:
        """The angles at the current time, as the integrator's ``trig``."""
        trig = np.empty((len(self.rotor.bearings) + 1, 2))
        _angles(self.shaft_angle, self._system.sv, self._system.params, self._cage_phase, trig,
                np.empty(len(self.rotor.bearings)))
        return trig

    def _state(self) -> State:
        """The arrays the integrator updates in place, as its :data:`State`."""
        return State(self.state, self.housing_state, self._cage_phase, self._offsets,
                     self._work)

    def run(self, n_samples: int, matrices_every: int = 0, damping: bool = True) -> Samples:
        """Advance ``n_samples`` output samples; returns them (the first is the current state).

        ``matrices_every`` > 0 also records K^cg and D^cg (K^cg alone if not ``damping``:
        ``Samples.damping`` is then None) at every sample whose running index (counted since
        construction, see ``sample_index``) is a multiple of it; 1 = every sample. Raises
        :class:`DivergenceError` (state left at the last good step; the samples completed
        before it in ``.samples``)."""
        n = int(n_samples)
        every = int(matrices_every)
        nb = len(self.rotor.bearings)
        t = np.empty(n)
        q = np.empty((n, 5))
        qd = np.empty((n, 5))
        qdd = np.empty((n, 5))
        loads = np.empty((n, nb, 5))
        rows = (np.flatnonzero((self.sample_index + np.arange(n)) % every == 0) if every > 0
                else np.empty(0, dtype=np.int64))
        k = np.empty((rows.size, 5, 5))
        d = np.empty_like(k) if damping else np.empty((0, 5, 5))
        per_sample = self._acquisition.readings_per_sample
        acc = np.zeros((n * per_sample, len(self.accelerometers))) if per_sample > 1 \
            else self._acquisition.noise(n)
        t_start, phi_start = self.time, self.shaft_angle
        slip = self._slip.next(n) if self._slip is not None else np.zeros((0, nb))
        status, done, t_end, dmax = self._integrator(
            self._system, self._faults, self._state(),
            Batch(float(self.time), float(self.shaft_angle), self.step, self.steps_per_sample,
                  self._rates, slip, every, self.sample_index),
            Output(t, q, qd, qdd, loads, acc, k, d))
        if per_sample > 1:  # the anti-aliasing filter, then the noise at the output rate
            acc = self._acquisition.decimate(acc[:done * per_sample]) + self._acquisition.noise(
                done)
        acc = acc[:done]
        self._acquisition.apply(acc, t[:done], phi_start + self._system.sv[SYS_OMEGA]
                                * (t[:done] - t_start))
        self.shaft_angle += self._system.sv[SYS_OMEGA] * (t_end - self.time)
        self.time = t_end
        self.sample_index += done
        m = int(np.searchsorted(rows, done))  # matrix rows among the completed samples
        out = Samples(t[:done], q[:done], qd[:done], qdd[:done], loads[:done],
                      k[:m] if every > 0 else None, d[:m] if every > 0 and damping else None,
                      rows[:m] if every > 0 else None, acc)
        if status == STATUS_CRUSHED:
            raise DivergenceError(f"diverged at t = {t_end:.6f} s: a ball deformation of "
                                  f"{dmax:.3g} m exceeds simulation.max_ball_deformation = "
                                  f"{self._system.sv[SYS_MAXDEF]:.3g} m", t_end, out)
        if status == STATUS_NONFINITE:
            raise DivergenceError(f"diverged at t = {t_end:.6f} s: the state is no longer "
                                  "finite (reduce the step or the load)", t_end, out)
        return out

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """(K^cg, D^cg) at the current state (5×5 each, SI); the state, the balls' included,
        stays as it was."""
        return self._matrices(self._work.copy())

    def _matrices(self, work: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`matrices` with the balls solved in ``work`` (the kernel's working array)."""
        kout = np.empty((5, 5))
        dout = np.empty((5, 5))
        trig = self._trig()
        sys = self._system
        all_fault_offsets(sys.params, sys.rings, self._faults, self._offsets, trig,
                          self.cage_angles, np.zeros(len(self.rotor.bearings)), 0.0,
                          self.shaft_angle, self.time)
        _matrices_at(self.state[:5].copy(), trig, sys.sv, sys.params, sys.rings, self._offsets,
                     sys.tmat, work, kout, dout, True, np.empty((5, 5, 5)))
        return kout, dout

    def derivative(self, t: float, y: ArrayLike) -> np.ndarray:
        """d/dt [q, q̇] at time t (s) from the current time and shaft angle, state y (10)."""
        out = np.empty(10)
        phi = self.shaft_angle + self._system.sv[SYS_OMEGA] * (t - self.time)
        st = self._state()._replace(rotor=np.ascontiguousarray(y, dtype=float),
                                    work=self._work.copy())
        self._derivative(self._system, self._faults, st, phi, t, self._rates, out)
        return out

    def energy(self, y: ArrayLike | None = None) -> float:
        """Mechanical energy (J) of state y (default: current): kinetic + bearing potential
        − work of the preload and of the constant load. Conserved without damping and
        unbalance with the cage frozen (a check of the integrator)."""
        y = self.state if y is None else np.asarray(y, dtype=float)
        q, qd = y[:5], y[5:]
        r = self.rotor
        kinetic = 0.5 * qd @ r.mass_matrix() @ qd
        qb = r.bearing_displacements(q)
        angles = self.cage_angles
        potential = sum(b.potential_energy(qb[i], angles[i], self.shaft_angle, self.time)
                        - r.preload_loads[i] @ qb[i] for i, b in enumerate(r.bearings))
        return float(kinetic + potential - self._system.sv[SYS_LOAD:SYS_LOAD + 5] @ q)
