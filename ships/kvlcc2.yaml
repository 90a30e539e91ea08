# KVLCC2 full scale (Lpp 320 m), MMG standard method (3 DOF): the 7.00 m model's
# coefficient set (ships/kvlcc2_l7.yaml; Yasukawa & Yoshimura 2015, J. Mar. Sci. Technol.
# 20:37-52, Tables 1-3)
# Froude-scaled by lambda = 45.714 with no scale-effect correction (R'_0, w_P0 as measured on
# the model): it reproduces the model's manoeuvres in ship lengths.  Full-scale particulars
# of the 2015 paper: Lpp 320, B 58, d 20.8 m, displacement 312,600 m^3, x_G 11.2 m,
# D_P 9.86 m, A_R 112.5 m^2 (the 2015 values; other sources' 0.204 m / 0.0654 m^2 model
# values would scale to 9.33 m / 136.7 m^2).  Rudder span 0.345 m * 45.714 = 15.77 m.
# Speed 1.179 m/s * sqrt(45.714) = 7.97 m/s = 15.5 kn; propeller 11.85 rps / sqrt(45.714)
# = 1.753 rps = 105.2 rpm (model self-propulsion point, Froude-scaled).  Rudder rate
# 15.68 deg/s / sqrt(45.714) = 2.32 deg/s; servo time constant 0.1 s * sqrt(45.714) = 0.68 s.
name: KVLCC2 (full scale)
model: mmg
description: >
  KRISO very large crude carrier KVLCC2 at full scale, MMG coefficient set of Yasukawa &
  Yoshimura (2015) Froude-scaled from the 7 m model.
references:
  - Yasukawa, H. and Yoshimura, Y. (2015). Introduction of MMG standard method for ship maneuvering predictions. J. Mar. Sci. Technol. 20, 37-52. doi:10.1007/s00773-014-0293-y
particulars:
  Lpp_m: 320.0
  B_m: 58.0
  T_m: 20.8
  displacement_m3: 312600.0
  CB: 0.810
  xG_m: 11.2
  kzz_m: 80.0               # 0.25 Lpp
  rho_kgpm3: 1025.0
  scale: 1.0
  design_speed_kn: 15.5
  nominal_rpm: 105.2
  D_P_m: 9.86
  A_R_m2: 112.5
  H_R_m: 15.77
rudder:
  max_deg: 35.0
  rate_degps: 2.32
  time_constant_s: 0.68
propulsion:
  max_rpm: 180.0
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
