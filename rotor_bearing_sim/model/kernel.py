"""The compiled bearing force kernel: the one source of truth for the physics.

Everything that needs a bearing load, K^b or D^b — the integrator, the static equilibrium, the
modal analysis and the published K^cg — calls :func:`bearing_load` here. Compiled with numba
(nopython, cached).

Per ball j at the fixed-frame angle ψ_j = ψc + 2π(j−1)/Nb (Eqs 26–29, CONVENTIONS.md):

    S_a = z + w_o + r_m(θx sin ψ_j − θy cos ψ_j) + S_o sin α_o,
    S_r = x cos ψ_j + y sin ψ_j + S_o cos α_o,
    S_j = √(S_a² + S_r²),  δ_j = S_j − S_o,  P_j = K̄ δ_j^n  (δ_j > 0).

With g_r = ∂S_r/∂q^b, g_a = ∂S_a/∂q^b, e_j = cos α_j g_r + sin α_j g_a = ∇S_j and
u_j = −sin α_j g_r + cos α_j g_a, the load on the outer ring (Eqs 30–31, 56–58) and its
derivatives are

    F^b = Σ (P_j + D_j) e_j,   D_j = C_v dS_j/dt  (Eq 55, the total derivative, Eq 63),
    K^b = ∂F_e/∂q^b = Σ [n P_j/δ_j e_j e_jᵀ + P_j/S_j u_j u_jᵀ]     (Appendix A, corrected),
    D^b = ∂F_d/∂q̇^b = C_v Σ e_j e_jᵀ                                  (Appendix B, corrected).

The fixed-frame ball angle ψ_j equals the paper's Ω_c t + φ_j, so the rotating-frame algebra of
Eqs 33–51 reduces to the expressions above. Ball angles are advanced by a rotation (one cos/sin
pair per call, none per ball).

A bearing is described by a float64 parameter vector, indexed by the ``P_*`` constants.
"""
from __future__ import annotations

import numpy as np
from numba import njit

# parameter vector layout of one bearing
P_RM = 0  # pitch radius r_m, m
P_SO = 1  # unloaded centre distance S_o = B·D_b, m
P_SA0 = 2  # S_o sin α_o, m
P_SR0 = 3  # S_o cos α_o, m
P_WO = 4  # axial preload deflection w_o (Eq 22), m
P_KBAR = 5  # load-deflection constant K̄ (Eq 24), N/m^n
P_N = 6  # load exponent n
P_CV = 7  # ball contact damping C_v, N·s/m
P_NB = 8  # number of balls
P_CSTEP = 9  # cos(2π/Nb)
P_SSTEP = 10  # sin(2π/Nb)
P_POS = 11  # signed axial position L from the mass centre, m
P_CAGE = 12  # cage-to-shaft speed ratio Ωc/Ωs
N_PARAMS = 13


@njit(cache=True)
def _ball(p, qb, qdb, c, s, psid):
    """Geometry of the ball at angle ψ (cos c, sin s): (S_r, S_a, S, dS/dt)."""
    rm = p[P_RM]
    sr = qb[0] * c + qb[1] * s + p[P_SR0]
    sa = qb[2] + p[P_WO] + rm * (qb[3] * s - qb[4] * c) + p[P_SA0]
    big_s = np.sqrt(sr * sr + sa * sa)
    # dS_r/dt and dS_a/dt: shaft velocity plus the cage-rotation term ψ̇ ∂/∂ψ (Eq 63)
    dsr = qdb[0] * c + qdb[1] * s + psid * (-qb[0] * s + qb[1] * c)
    dsa = qdb[2] + rm * (qdb[3] * s - qdb[4] * c) + psid * rm * (qb[3] * c + qb[4] * s)
    dsdt = (sr * dsr + sa * dsa) / big_s
    return sr, sa, big_s, dsdt


@njit(cache=True)
def bearing_load(p, qb, qdb, cos_psi, sin_psi, psid, load, stiff, damp, want_matrices):
    """Load on the outer ring of one bearing, and optionally K^b and D^b.

    p: parameter vector (``P_*``); qb, qdb: bearing displacement and velocity q^b, q̇^b (5, SI);
    cos_psi, sin_psi: of the cage angle ψc (angle of ball 1), psid: dψc/dt (rad/s; 0 with the cage
    frozen). Writes ``load`` (5: Fx, Fy, Fz, Mx, My, N and N·m, elastic + damping) and, if
    ``want_matrices``, ``stiff`` = K^b (N/m ...) and ``damp`` = D^b (N·s/m ...), 5×5.
    Returns the largest ball deformation max_j δ_j (m; negative if no ball touches).
    """
    rm = p[P_RM]
    so = p[P_SO]
    kbar = p[P_KBAR]
    n = p[P_N]
    cv = p[P_CV]
    nb = int(p[P_NB])
    cstep = p[P_CSTEP]
    sstep = p[P_SSTEP]
    for i in range(5):
        load[i] = 0.0
    if want_matrices:
        for i in range(5):
            for k in range(5):
                stiff[i, k] = 0.0
                damp[i, k] = 0.0
    c = cos_psi
    s = sin_psi
    dmax = -1.0e300
    e = np.empty(5)
    u = np.empty(5)
    for _ in range(nb):
        sr, sa, big_s, dsdt = _ball(p, qb, qdb, c, s, psid)
        delta = big_s - so
        if delta > dmax:
            dmax = delta
        if delta > 0.0:
            ca = sr / big_s
            sa_ = sa / big_s
            pj = kbar * delta ** n
            q_total = pj + cv * dsdt
            # e = ∇S = cos α g_r + sin α g_a ; g_r = [c, s, 0, 0, 0], g_a = [0, 0, 1, rm s, -rm c]
            e[0] = ca * c
            e[1] = ca * s
            e[2] = sa_
            e[3] = sa_ * rm * s
            e[4] = -sa_ * rm * c
            for i in range(5):
                load[i] += q_total * e[i]
            if want_matrices:
                u[0] = -sa_ * c
                u[1] = -sa_ * s
                u[2] = ca
                u[3] = ca * rm * s
                u[4] = -ca * rm * c
                kn = n * pj / delta
                kg = pj / big_s
                for i in range(5):
                    for k in range(5):
                        stiff[i, k] += kn * e[i] * e[k] + kg * u[i] * u[k]
                        damp[i, k] += cv * e[i] * e[k]
        # next ball: rotate (c, s) by 2π/Nb
        c, s = c * cstep - s * sstep, s * cstep + c * sstep
    return dmax


@njit(cache=True)
def ball_states(p, qb, cos_psi, sin_psi, out):
    """Per-ball state at cage angle ψc: rows (ψ_j rad, S_j m, δ_j m, α_j rad, P_j N)."""
    nb = int(p[P_NB])
    c = cos_psi
    s = sin_psi
    zero = np.zeros(5)
    for j in range(nb):
        sr, sa, big_s, _ = _ball(p, qb, zero, c, s, 0.0)
        delta = big_s - p[P_SO]
        out[j, 0] = np.arctan2(s, c)
        out[j, 1] = big_s
        out[j, 2] = delta
        out[j, 3] = np.arctan2(sa, sr)
        out[j, 4] = p[P_KBAR] * delta ** p[P_N] if delta > 0.0 else 0.0
        c, s = c * p[P_CSTEP] - s * p[P_SSTEP], s * p[P_CSTEP] + c * p[P_SSTEP]


@njit(cache=True)
def to_bearing(pos, q, qb):
    """q^b = T(L) q (Eq 52): T = I₅ with T[0,4] = L, T[1,3] = −L."""
    qb[0] = q[0] + pos * q[4]
    qb[1] = q[1] - pos * q[3]
    qb[2] = q[2]
    qb[3] = q[3]
    qb[4] = q[4]


@njit(cache=True)
def add_to_mass_centre(pos, fb, scale, out):
    """out += scale · T(L)ᵀ F^b (the generalised force at the mass centre of a bearing load)."""
    out[0] += scale * fb[0]
    out[1] += scale * fb[1]
    out[2] += scale * fb[2]
    out[3] += scale * (fb[3] - pos * fb[1])
    out[4] += scale * (fb[4] + pos * fb[0])


def transformation(pos: float) -> np.ndarray:
    """T(L) of Eq 52 as a 5×5 matrix (L signed: +L_r right, −L_l left, m)."""
    t = np.eye(5)
    t[0, 4] = pos
    t[1, 3] = -pos
    return t
