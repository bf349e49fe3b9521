# Horizontal unbalanced rigid rotor on SKF 6002 deep groove ball bearings with radial clearance:
# the paper's Table 4 (Tiwari et al. [50]), simulated in Section 3.3.1 (Fig. 7, Table 5).
# SI units; degrees only in *_deg. Parameters not listed take the schema defaults.
#
# Table 4 describes a two-DOF (x, y) rotor; the schema is the five-DOF rigid rotor, so it sits
# here on two identical bearings placed symmetrically about the mass centre: the lateral
# translation then decouples from the tilt (K15 = K24 = 0) and the x, y response is the
# two-DOF one. Total weight W = 6 N, shared by the two bearings.
#
# Radial clearance: diametral_clearance S_d = 6 um gives the free contact angle
# alpha_o = arccos(1 - S_d/(2 S_o)) = 10.18 deg (Section 2.3). With no preload and no axial
# load the static equilibrium settles at z = -S_o sin(alpha_o) (-33.7 um), where the loaded
# balls run at alpha = 0 and each ball's deformation is x cos(psi) + y sin(psi) - 3 um: Tiwari's
# delta = x cos + y sin - gamma_0 with gamma_0 = 3 um.
#
# Kinematics: Eq 20 with this alpha_o gives f_c = 13.344 Hz and f_o = 120.10 Hz; Table 5's
# f_o = 119.617 Hz uses Table 4's Omega_c = Omega_s R_i/(R_i + R_o), i.e. alpha = 0 (0.4 % apart).
spindle_sim:
  ros__parameters:
    speed_rpm: 2000.0              # Table 4: shaft speed (f_s = 33.333 Hz)
    rotor:
      mass: 0.6116207951070336     # Table 4: weight W = 6 N, m = W/9.81
      inertia_diametral: 0.009876083078491334  # ASSUMED: uniform steel shaft of 15 mm (the 6002 bore) x 0.44 m with this mass, m(3r^2 + L^2)/12; Table 4 gives none
      inertia_polar: 1.720183486238532e-5      # ASSUMED: the same shaft, m r^2/2
      gravity: [0.0, -9.81, 0.0]   # horizontal rotor, "constant vertical load" W [50]
      eccentricity_a: 3.354617738918251e-5  # Table 4: unbalance force 0.15 W = 0.9 N = m Omega_s^2 mu_a at 2000 rpm
      eccentricity_b: 0.0          # ASSUMED: the unbalance phase is arbitrary; mu_a alone sets its 0.9 N magnitude
      static_force: [0.0, 0.0, 0.0, 0.0, 0.0]  # the only constant load is the weight
      cutting_nose_position: 0.0   # PLACEHOLDER: no cutting nose on this test rotor
    simulation:
      steps_per_sample: 32         # the ball damping switches on and off with each intermittent
                                   # contact, where fixed-step RK4 loses an order: a 1.2 us step
                                   # keeps it within 1e-3 of DOP853 (test_dynamics)
    bearings:
      names: [left, right]         # ASSUMED: two identical bearings (see above)
      left:
        position: -0.2             # ASSUMED: near the ends of the 0.44 m shaft, symmetric about the mass centre
        ball_count: 9              # Table 4: Nb
        ball_diameter: 0.00476     # Table 4: D_b = R_o - R_i = 14.13 - 9.37 mm
        pitch_diameter: 0.0235     # Table 4: d_m = R_i + R_o = 23.5 mm
        inner_groove_radius: 0.0024752  # ASSUMED: 0.52 D_b, a usual deep-groove conformity; Table 4 gives none (with K-bar given, it only sets S_o = B D_b)
        outer_groove_radius: 0.0024752  # ASSUMED: as inner_groove_radius
        contact_angle_deg: 0.0     # deep groove bearing: the free contact angle follows from the clearance
        diametral_clearance: 6.0e-6  # Table 4: radial clearance 3 um per side (Tiwari's gamma_0), see above
        preload: 0.0               # deep groove bearing, not preloaded
        youngs_modulus: 208.0e+9   # unused: hertz_constant is given
        poisson_ratio: 0.3         # unused: hertz_constant is given
        hertz_constant: 7.055e+9   # Table 4: spring constant K-bar
        damping: 200.0             # Table 4: bearing damping C_v per ball contact (Eq 55)
      right:
        position: 0.2              # ASSUMED: mirror of the left bearing
        ball_count: 9
        ball_diameter: 0.00476
        pitch_diameter: 0.0235
        inner_groove_radius: 0.0024752
        outer_groove_radius: 0.0024752
        contact_angle_deg: 0.0
        diametral_clearance: 6.0e-6
        preload: 0.0
        youngs_modulus: 208.0e+9
        poisson_ratio: 0.3
        hertz_constant: 7.055e+9
        damping: 200.0
