# KVLCC2, 7.00 m model (scale 1:45.714), MMG standard method (3 DOF).
# Coefficients: Yasukawa & Yoshimura (2015), J. Mar. Sci. Technol. 20:37-52, Tables 1-3
# (doi:10.1007/s00773-014-0293-y).  Geometry disagreements between public sources are
# resolved in favour of the 2015 paper: propeller diameter D_P = 0.216 m (not 0.204 m) and
# movable rudder area A_R = 0.0539 m^2 (not 0.0654 m^2).
# Self-propulsion: at 1.179 m/s (Fn 0.142, SIMMAN 2020 case 1.2) these coefficients give
# n = 11.85 rps (du/dt = 0); some public test files use 17.95 rps, which is implausible.
# That is the model's self-propulsion point: the 35-deg turn gives advance 3.08 L, tactical
# diameter 3.12 L, 7 % below the paper's own MMG simulation (3.31 / 3.36 L).  At the ship's
# self-propulsion point (model towed by the ITTC-1957 skin-friction correction: R'_0 seen by
# the propeller 0.0148, 10.14 rps) the same coefficients give 3.33 / 3.37 L; the paper's
# text on its simulation condition was not available, so R0 stays the paper's 0.022
# (tests/models/test_mmg_kvlcc2_loading.py).
# Rudder rate 15.68 deg/s (SIMMAN).  Water density: only the mass ratio matters
# (mass = rho * displacement), so rho does not change the dynamics.
name: KVLCC2 (L7 model)
model: mmg
description: >
  KRISO very large crude carrier KVLCC2, 7 m model (MOERI/NMRI captive tests), MMG
  standard-method coefficient set of Yasukawa & Yoshimura (2015).
references:
  - Yasukawa, H. and Yoshimura, Y. (2015). Introduction of MMG standard method for ship maneuvering predictions. J. Mar. Sci. Technol. 20, 37-52. doi:10.1007/s00773-014-0293-y
  - SIMMAN 2020 workshop, KVLCC2 case 1.2 (L 7.000 m, Fn 0.142, rudder rate 15.68 deg/s).
particulars:
  Lpp_m: 7.00
  B_m: 1.27
  T_m: 0.46
  displacement_m3: 3.27
  CB: 0.810
  xG_m: 0.25                # 0.25 m forward of midship (x'_G = 0.0357)
  kzz_m: 1.75               # 0.25 Lpp (2015 paper; SIMMAN quotes 0.24 Lpp)
  rho_kgpm3: 1000.0
  scale: 45.714
  design_speed_kn: 2.292    # 1.179 m/s, Fn 0.142
  nominal_rpm: 711.0        # 11.85 rps, self-propulsion at 1.179 m/s
  D_P_m: 0.216              # 2015 paper (another source: 0.204)
  A_R_m2: 0.0539            # 2015 paper (another source: 0.0654)
  H_R_m: 0.345              # eta = D_P / H_R = 0.626
rudder:
  max_deg: 35.0
  rate_degps: 15.68
  time_constant_s: 0.1      # fast model servo; engine needs dt <= 2.7 T
propulsion:
  max_rpm: 1200.0
  time_constant_s: 0.0
coefficients:
  R0: 0.022
  Xvv: -0.040
  Xvr: 0.002
  Xrr: 0.011
  Xvvvv: 0.771
  Yv: -0.315
  Yr: 0.083
  Yvvv: -1.607
  Yvvr: 0.379
  Yvrr: -0.391
  Yrrr: 0.008
  Nv: -0.137
  Nr: -0.049
  Nvvv: -0.030
  Nvvr: -0.294
  Nvrr: 0.055
  Nrrr: -0.013
  mx: 0.022
  my: 0.223
  Jz: 0.011
  tP: 0.220
  wP0: 0.40
  k0: 0.2931
  k1: -0.2753
  k2: -0.1385
  C1: 2.0
  C2_plus: 1.6              # beta_P > 0
  C2_minus: 1.1             # beta_P < 0
  xP: -0.48
  tR: 0.387
  aH: 0.312
  xH: -0.464
  xR: -0.5
  gammaR_minus: 0.395       # beta_R < 0
  gammaR_plus: 0.640        # beta_R > 0
  lR: -0.710
  epsilon: 1.09
  kappa: 0.50
  f_alpha: 2.747
