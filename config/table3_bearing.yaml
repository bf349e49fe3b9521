# The ball bearing of Kiskiniva [44]: the paper's Table 3, used in Section 3.2 (Fig. 6): a
# constant vertical displacement e_y = -0.061 mm (q^b = [0, -6.1e-5, 0, 0, 0]) while the shaft
# turns at 400 rad/s; F_x^b varies at the ball-pass frequency f_o = Nb f_c = 230.625 Hz.
# SI units; degrees only in *_deg. Parameters not listed take the schema defaults.
#
# ONE BEARING, TWO ENTRIES: the schema describes a rigid rotor, which needs at least two
# bearings at different positions. Bearing 'test' is the Table 3 bearing (the CLIs use the first
# name unless --bearing says otherwise); 'support' is an identical copy that only completes the
# rotor. The rotor values are placeholders and matter only if this file is given to spindle_modes.
#
# Clearance: Table 3 gives no contact angle or clearance. The paper quotes f_c = 25.625 Hz at
# Omega_s = 400 rad/s; with d_m = R_i + R_o = 65 mm, Eq 20 gives that cage speed for
# cos(alpha_o) = 0.99786, alpha_o = 3.747 deg, i.e. S_d = 2 S_o (1 - cos alpha_o) = 2.138 um with
# S_o = r_i + r_o - D_b = 0.5 mm. (alpha_o = 0 would give f_o = 230.505 Hz; the raceway radii
# taken literally, S_d = 2 (R_o - R_i - D_b) = 20 um, would give alpha_o = 11.48 deg and
# f_o = 231.62 Hz.)
spindle_sim:
  ros__parameters:
    speed_rpm: 3819.718634205488   # Table 3: Omega_s = 400 rad/s = 400 * 60 / (2 pi) rpm
    rotor:
      mass: 5.5                    # PLACEHOLDER: the Table 6 rotor; not part of Section 3.2
      inertia_diametral: 0.05177   # PLACEHOLDER: as mass
      inertia_polar: 0.0044        # PLACEHOLDER: as mass
      cutting_nose_position: 0.0   # PLACEHOLDER: no cutting nose in a bearing test
    bearings:
      names: [test, support]       # 'test' = Table 3 bearing, 'support' = identical copy (see above)
      test:
        position: -0.05            # PLACEHOLDER: Section 3.2 displaces the bearing itself
        ball_count: 9              # Table 3: Nb
        ball_diameter: 0.0127      # Table 3: D_b
        pitch_diameter: 0.065      # Table 3: d_m = R_i + R_o = 26.145 + 38.855 mm
        inner_groove_radius: 0.0066  # Table 3: r_i
        outer_groove_radius: 0.0066  # Table 3: r_o
        contact_angle_deg: 0.0     # set by diametral_clearance (Section 2.3)
        diametral_clearance: 2.138e-6  # ASSUMED: chosen so that f_c = 25.625 Hz as the paper quotes (see above)
        preload: 0.0               # Section 3.2 imposes a displacement; no preload is mentioned
        youngs_modulus: 208.0e+9   # ASSUMED: bearing steel, Table 3 gives no material
        poisson_ratio: 0.3         # ASSUMED: bearing steel
        hertz_constant: 0.0        # 0 = K-bar from Hertz point-contact theory and Eq 24 (1.18e10 N/m^1.5)
        damping: 0.0               # Section 3.2 computes elastic forces only
      support:
        position: 0.05             # PLACEHOLDER: 0.1 m from 'test' so that the rotor schema is satisfied
        ball_count: 9
        ball_diameter: 0.0127
        pitch_diameter: 0.065
        inner_groove_radius: 0.0066
        outer_groove_radius: 0.0066
        contact_angle_deg: 0.0
        diametral_clearance: 2.138e-6
        preload: 0.0
        youngs_modulus: 208.0e+9
        poisson_ratio: 0.3
        hertz_constant: 0.0
        damping: 0.0
