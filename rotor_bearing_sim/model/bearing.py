"""An angular contact ball bearing: geometry, Hertz constant, preload, kinematics, and its
load, stiffness K^b and damping D^b through the compiled kernel (:mod:`.kernel`).

Frames, signs and the meaning of a load follow docs/conventions.md: F^b is the load the shaft's
motion produces on the outer ring, in X_s Y_s Z_s, as [Fx, Fy, Fz, Mx, My] (N, N·m).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from ..config import BearingConfig, ConfigError, ModelOptions
from ..frequencies import CharacteristicFrequencies
from . import kernel
from .faults import fault_tables
from .hertz import combined_constant, raceway_constants


class Bearing:
    """One bearing built from its configuration; immutable.

    Attributes (SI): ``free_contact_angle`` α_o (rad), ``unloaded_distance`` S_o = B D_b,
    ``hertz_constant`` K̄ (N/m^n), ``preload_contact_angle`` α_p (rad), ``preload_deflection``
    w_o (m), ``cage_ratio`` Ωc/Ωs, ``params`` (the kernel's parameter vector), ``faults``
    (the kernel's fault tables of ``config.faults``; random quantities from ``seed``, the
    global faults.seed). With faults, the loads depend on the shaft angle φs and the time t
    (spall growth) too.
    """

    def __init__(self, config: BearingConfig, options: ModelOptions = ModelOptions(),
                 seed: int = 0):
        self.config = config
        self.name = config.name
        self.position = config.position
        self.exponent = kernel.HERTZ_EXPONENT
        db = config.ball_diameter
        self.total_curvature = (config.inner_groove_radius + config.outer_groove_radius - db) / db
        self.unloaded_distance = self.total_curvature * db
        if config.diametral_clearance > 0.0:  # Section 2.3
            self.free_contact_angle = math.acos(
                1.0 - config.diametral_clearance / (2.0 * self.unloaded_distance))
        else:
            self.free_contact_angle = math.radians(config.contact_angle_deg)
        if config.hertz_constant > 0.0:
            self.hertz_constant = config.hertz_constant
        else:
            k_i, k_o = raceway_constants(db, config.pitch_diameter, config.inner_groove_radius,
                                         config.outer_groove_radius, self.free_contact_angle,
                                         config.youngs_modulus, config.poisson_ratio)
            self.hertz_constant = combined_constant(k_i, k_o, self.exponent)
        self.preload_equation = options.preload_equation
        self.preload_contact_angle = self._preload_angle(config.preload)
        self.preload_deflection = self.unloaded_distance * math.sin(
            self.preload_contact_angle - self.free_contact_angle) / math.cos(
            self.preload_contact_angle)  # Eq 22
        self.cage_ratio = 0.5 * (1.0 - db * math.cos(self.free_contact_angle)
                                 / config.pitch_diameter)
        nb = config.ball_count
        p = np.zeros(kernel.N_PARAMS)
        p[kernel.P_RM] = config.pitch_diameter / 2.0
        p[kernel.P_SO] = self.unloaded_distance
        p[kernel.P_SA0] = self.unloaded_distance * math.sin(self.free_contact_angle)
        p[kernel.P_SR0] = self.unloaded_distance * math.cos(self.free_contact_angle)
        p[kernel.P_WO] = self.preload_deflection
        p[kernel.P_KBAR] = self.hertz_constant
        p[kernel.P_CV] = config.damping
        p[kernel.P_NB] = nb
        p[kernel.P_POS] = config.position
        p[kernel.P_CAGE] = self.cage_ratio
        p.setflags(write=False)
        self.params = p
        self.ring = kernel.ring_offsets(nb)
        self.ring.setflags(write=False)
        self.faults = fault_tables((self,), seed)

    def _preload_angle(self, preload: float) -> float:
        """α_p from Eq 23 (option 'paper': sin α_o as printed; default: sin α_p)."""
        a0 = self.free_contact_angle
        if preload <= 0.0:
            return a0
        so, kbar, n, nb = (self.unloaded_distance, self.hertz_constant, self.exponent,
                           self.config.ball_count)
        paper = self.preload_equation == "paper"

        def residual(ap: float) -> float:
            delta = so * (math.cos(a0) / math.cos(ap) - 1.0)
            return kbar * nb * delta ** n * (math.sin(a0) if paper else math.sin(ap)) - preload

        if paper and a0 == 0.0:
            raise ConfigError(f"parameter 'model.preload_equation' = 'paper': bearing "
                              f"'{self.name}' has a preload but a free contact angle of 0 "
                              "(sin α_o = 0 carries no axial load); use 'consistent'")
        hi = math.radians(89.9)
        if residual(hi) < 0.0:
            raise ConfigError(f"parameter 'bearings.{self.name}.preload' = {preload!r}: cannot "
                              "be carried (the contact angle would exceed 89.9°)")
        return brentq(residual, a0, hi, xtol=1e-15, rtol=1e-15)

    # --- kinematics -------------------------------------------------------------------------
    def frequencies(self, speed_rpm: float, contact_angle: float | None = None
                    ) -> CharacteristicFrequencies:
        """f_s, f_c, BPFO, BPFI, BSF (Hz) at ``speed_rpm`` with the formulas of docs/conventions.md
        at ``contact_angle`` (rad; default the free angle α_o, as the kernel's cage speed of
        Eq 19; :meth:`operating_frequencies` uses α_p)."""
        angle = self.free_contact_angle if contact_angle is None else contact_angle
        return CharacteristicFrequencies.from_geometry(
            speed_rpm / 60.0, self.config.ball_count, self.config.ball_diameter,
            self.config.pitch_diameter, angle)

    def operating_frequencies(self, speed_rpm: float) -> CharacteristicFrequencies:
        """The characteristic frequencies at the operating contact angle α_p of the preloaded
        bearing (docs/conventions.md: where fault bands are placed), Hz."""
        return self.frequencies(speed_rpm, self.preload_contact_angle)

    # --- loads ------------------------------------------------------------------------------
    def load(self, qb: ArrayLike, qdb: ArrayLike | None = None, cage_angle: float = 0.0,
             cage_rate: float = 0.0, shaft_angle: float = 0.0, time: float = 0.0) -> np.ndarray:
        """F^b on the outer ring (5: N, N·m) at bearing displacement q^b (m, rad), velocity
        q̇^b (m/s, rad/s; default 0), cage angle ψc (rad), cage rate dψc/dt (rad/s), and for
        the faults shaft angle φs (rad) and time t (s)."""
        return self.evaluate(qb, qdb, cage_angle, cage_rate, shaft_angle, time)[0]

    def stiffness(self, qb: ArrayLike, cage_angle: float = 0.0, shaft_angle: float = 0.0,
                  time: float = 0.0) -> np.ndarray:
        """K^b = ∂F_e^b/∂q^b (5×5, SI) at q^b, cage angle ψc (and φs, t for the faults)."""
        return self.evaluate(qb, None, cage_angle, 0.0, shaft_angle, time)[1]

    def damping(self, qb: ArrayLike, cage_angle: float = 0.0, shaft_angle: float = 0.0,
                time: float = 0.0) -> np.ndarray:
        """D^b = ∂F_d^b/∂q̇^b (5×5, SI) at q^b, cage angle ψc (and φs, t for the faults)."""
        return self.evaluate(qb, None, cage_angle, 0.0, shaft_angle, time)[2]

    def evaluate(self, qb: ArrayLike, qdb: ArrayLike | None = None, cage_angle: float = 0.0,
                 cage_rate: float = 0.0, shaft_angle: float = 0.0, time: float = 0.0
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """(F^b, K^b, D^b, max ball deformation δ_max in m) in one kernel call."""
        return self._evaluate(qb, qdb, cage_angle, cage_rate,
                              self.offsets(cage_angle, shaft_angle, time))

    def _evaluate(self, qb: ArrayLike, qdb: ArrayLike | None, cage_angle: float,
                  cage_rate: float, offsets: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """:meth:`evaluate` with the balls' fault offsets o_j given (1 × Nb, m)."""
        f = np.empty(5)
        k = np.empty((5, 5))
        d = np.empty((5, 5))
        work = kernel.new_work(1, self.config.ball_count)
        params, rings = self.params[None], self.ring[None]
        kernel.bearing_load(params, rings, offsets, work, 0, np.ascontiguousarray(qb, dtype=float),
                            np.zeros(5) if qdb is None else np.ascontiguousarray(qdb, dtype=float),
                            math.cos(cage_angle), math.sin(cage_angle), cage_rate, f, k, d, True)
        return f, k, d, kernel.max_deformation(params, work, 0)

    def offsets(self, cage_angle: float = 0.0, shaft_angle: float = 0.0, time: float = 0.0
                ) -> np.ndarray:
        """The balls' fault offsets o_j = −λ_j + w_j + ΔD_j (1 × Nb, m) at cage angle ψc,
        shaft angle φs (rad) and time t (s); zeros for a healthy bearing."""
        out = self.faults.offsets()
        trig = np.array([[math.cos(shaft_angle), math.sin(shaft_angle)],
                         [math.cos(cage_angle), math.sin(cage_angle)]])
        kernel.all_fault_offsets(self.params[None], self.ring[None], self.faults.data, out, trig,
                                 np.array([cage_angle]), np.zeros(1), 0.0, shaft_angle, time)
        return out

    def ball_states(self, qb: ArrayLike, cage_angle: float = 0.0, shaft_angle: float = 0.0,
                    time: float = 0.0) -> dict[str, np.ndarray]:
        """Per ball: ``angle`` ψ_j (rad), ``distance`` S_j (m), ``deformation`` δ_j (m),
        ``contact_angle`` α_j (rad), ``load`` P_j (N), ``in_contact`` (bool)."""
        out = np.empty((self.config.ball_count, 5))
        kernel.ball_states(self.params[None], self.ring[None],
                           self.offsets(cage_angle, shaft_angle, time), 0,
                           np.ascontiguousarray(qb, dtype=float), math.cos(cage_angle),
                           math.sin(cage_angle), out)
        return {"angle": out[:, 0], "distance": out[:, 1], "deformation": out[:, 2],
                "contact_angle": out[:, 3], "load": out[:, 4], "in_contact": out[:, 2] > 0.0}

    def potential_energy(self, qb: ArrayLike, cage_angle: float = 0.0, shaft_angle: float = 0.0,
                         time: float = 0.0) -> float:
        """Elastic energy stored in the ball contacts, Σ K̄ δ_j^{n+1}/(n+1) (J)."""
        delta = np.maximum(self.ball_states(qb, cage_angle, shaft_angle, time)["deformation"],
                           0.0)
        return float(self.hertz_constant * np.sum(delta ** (self.exponent + 1.0))
                     / (self.exponent + 1.0))

    def preload_load(self) -> np.ndarray:
        """F^b(0): the constant preload reaction at q^b = 0 (5, N and N·m) of the healthy
        bearing, whatever its faults: it is balanced inside the bearing arrangement
        (docs/conventions.md), so a fault acts as a load beyond it, the same whenever it
        appears."""
        return self._evaluate(np.zeros(5), None, 0.0, 0.0, self.faults.offsets())[0]
