"""The characteristic frequencies of an angular contact ball bearing in closed form, from the
geometry of the configuration alone: an independent reference for the tests (the kinematics of
Harris, Rolling Bearing Analysis, as written in docs/conventions.md)."""
from __future__ import annotations

import math


def contact_angle(bearing) -> float:
    """Free contact angle α_o, rad: from the diametral clearance P_d if given,
    cos α_o = 1 − P_d / (2 B D_b) with B = (r_i + r_o)/D_b − 1; else the configured angle."""
    if bearing.diametral_clearance > 0.0:
        d = bearing.ball_diameter
        b = (bearing.inner_groove_radius + bearing.outer_groove_radius) / d - 1.0
        return math.acos(1.0 - bearing.diametral_clearance / (2.0 * b * d))
    return math.radians(bearing.contact_angle_deg)


def bearing_lines(bearing, speed_rpm: float, angle: float | None = None) -> dict[str, float]:
    """f_s, f_c, f_o (BPFO), bpfi, bsf in Hz at the contact angle ``angle`` (rad; default the
    free angle α_o)."""
    f_s = speed_rpm / 60.0
    angle = contact_angle(bearing) if angle is None else angle
    g = bearing.ball_diameter * math.cos(angle) / bearing.pitch_diameter
    f_c = 0.5 * f_s * (1.0 - g)
    nb = bearing.ball_count
    return {"f_s": f_s, "f_c": f_c, "f_o": nb * f_c, "bpfi": nb * (f_s - f_c),
            "bsf": bearing.pitch_diameter / (2.0 * bearing.ball_diameter) * f_s * (1.0 - g * g)}


def axial_preload(bearing, angle: float, hertz_constant: float) -> float:
    """The axial force Nb K̄ δ^1.5 sin α that a bearing's balls carry at contact angle ``angle``
    (rad), δ = S_o (cos α_o / cos α − 1), S_o = (r_i + r_o − D_b) (Eq 23, consistent form): at the
    operating angle α_p it equals the preload."""
    so = bearing.inner_groove_radius + bearing.outer_groove_radius - bearing.ball_diameter
    delta = so * (math.cos(contact_angle(bearing)) / math.cos(angle) - 1.0)
    return bearing.ball_count * hertz_constant * delta ** 1.5 * math.sin(angle)
