# S-175 container ship, Son & Nomoto (1982) 4-DOF model (surge, sway, roll, yaw).
# Coefficients and particulars exactly as in Fossen's MSS toolbox, VESSELS/container.m
# (Lauvdal 1994; my' = 0.007049 per the 2001 revision; wake equation per the 2022 correction),
# after Son & Nomoto (1982).  Prime system of Son & Nomoto: mass 1/2 rho L^3, inertia 1/2 rho L^5,
# force 1/2 rho L^2 U^2, moment 1/2 rho L^3 U^2, lengths by L.
# container.m limits the rudder to 10 deg and 5 deg/s; real ships use 35 deg (kept here,
# with the MSS rate).  The mass follows from the displacement (m' = 0.00792 as published).
# Shaft dynamics of container.m: T_m = 5.65/n [s] (n in rps) -> about 5 s near 67 rpm.
name: S-175 container ship (Son & Nomoto 1982)
model: mmg4
description: >
  ITTC S-175 container ship at d = 8.5 m (trim: dF 8.0 m, dA 9.0 m), 4-DOF coupled
  steering and rolling model of Son & Nomoto (1982) with GM = 0.3 m.
references:
  - Son, K.H. and Nomoto, K. (1982). On the coupled motion of steering and rolling of a high speed container ship. Naval Architect of Ocean Engineering 20, 73-83 (J.S.N.A. Japan 150, 1981).
  - Fossen, T.I. MSS toolbox, VESSELS/container.m (Lauvdal 1994, rev. 2001, 2022).
  - Seo, M.-G. and Kim, Y. (2011). Numerical analysis on ship maneuvering coupled with ship motion in waves. Ocean Eng. 38, 1934-1945 (4-DOF MMG equations, eq. 14).
particulars:
  Lpp_m: 175.0
  B_m: 25.40
  T_m: 8.50
  T_fore_m: 8.00
  T_aft_m: 9.00
  displacement_m3: 21222.0
  xG_m: 0.0
  GM_m: 0.30
  KG_m: 10.09               # KM 10.39 - GM 0.30 (KB 4.6154)
  kyy_m: 42.0               # pitch radius of gyration 0.24 L, the ITTC S-175 value (wave added resistance)
  rho_kgpm3: 1025.0
  design_speed_kn: 13.6     # nominal speed 7 m/s
  nominal_rpm: 66.85        # steady 7.0 m/s with these coefficients (see tests)
  D_P_m: 6.533
  A_R_m2: 33.0376
  H_R_m: 7.7583             # sqrt(Lambda A_R), rudder aspect ratio Lambda = 1.8219
rudder:
  max_deg: 35.0
  rate_degps: 5.0
  time_constant_s: 1.0
propulsion:
  max_rpm: 160.0
  time_constant_s: 5.0
coefficients:
  # surge
  Xuu: -0.0004226
  Xvr: -0.00311
  Xrr: 0.00020
  Xphiphi: -0.00020
  Xvv: -0.00386
  # sway
  Yv: -0.0116
  Yr: 0.00242
  Yp: 0.0
  Yphi: -0.000063
  Yvvv: -0.109
  Yrrr: 0.00177
  Yvvr: 0.0214
  Yvrr: -0.0405
  Yvvphi: 0.04605
  Yvphiphi: 0.00304
  Yrrphi: 0.009325
  Yrphiphi: -0.001368
  # roll
  Kv: 0.0003026
  Kr: -0.000063
  Kp: -0.0000075
  Kphi: -0.000021
  Kvvv: 0.002843
  Krrr: -0.0000462
  Kvvr: -0.000588
  Kvrr: 0.0010565
  Kvvphi: -0.0012012
  Kvphiphi: -0.0000793
  Krrphi: -0.000243
  Krphiphi: 0.00003569
  # yaw
  Nv: -0.0038545
  Nr: -0.00222
  Np: 0.000213
  Nphi: -0.0001424
  Nvvv: 0.001492
  Nrrr: -0.00229
  Nvvr: -0.0424
  Nvrr: 0.00156
  Nvvphi: -0.019058
  Nvphiphi: -0.0053766
  Nrrphi: -0.0038592
  Nrphiphi: 0.0024195
  # inertia (m' = 0.00792 from the displacement)
  mx: 0.000238
  my: 0.007049
  Ix: 0.0000176
  Jx: 0.0000034
  Iz: 0.000456
  Jz: 0.000419
  alphay: 0.05
  lx: 0.0313
  ly: 0.0313
  # propeller: K_T = 0.527 - 0.455 J
  tP: 0.175
  wP0: 0.184
  tau: 1.09
  xP: -0.526
  cpv: 0.0
  cpr: 0.0
  k0: 0.527
  k1: -0.455
  # rudder
  gamma: 0.088
  cRr: -0.156
  cRrrr: -0.275
  cRrrv: 1.96
  cRX: 0.71
  aH: 0.237
  xH: -0.48
  xR: -0.5
  zR: 0.033
  kappa: 0.631
  epsilon: 0.921
  f_alpha: 2.74276063       # 6.13 Lambda / (Lambda + 2.25), Lambda = 1.8219
