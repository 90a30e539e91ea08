# Esso 190,000 dwt tanker, Van Berlekom & Goddard (1972) model.
# Coefficients: the MSS toolbox set (Fossen, VESSELS/tanker.m, Lauvdal 1994, rev. 2005).
# Rudder limits as in Tran et al. (2014) trials: 35 deg; rate 2.33 deg/s (MSS).
name: Esso 190,000 dwt tanker
model: vbg_tanker
description: >
  Fully loaded VLCC, Van Berlekom & Goddard (1972) three-degree-of-freedom model with
  shallow-water terms, as implemented in the MSS toolbox (tanker.m, Lauvdal 1994, rev. 2005).
references:
  - Van Berlekom, W.B. and Goddard, T.A. (1972). Maneuvering of large tankers. Trans. SNAME 80.
  - Fossen, T.I. (2011). Handbook of Marine Craft Hydrodynamics and Motion Control. Wiley (MSS tanker.m).
  - Tran, Ouahsine, Hissel, Sergent (2014). Identification of hydrodynamic coefficients from sea trials. TRA 2014.
particulars:
  Lpp_m: 304.8
  B_m: 47.17
  T_m: 18.46
  displacement_m3: 220000.0
  CB: 0.83
  design_speed_kn: 16.0
  nominal_rpm: 80.0
  rho_kgpm3: 1025.0
rudder:
  max_deg: 35.0
  rate_degps: 2.33
  time_constant_s: 1.0      # MSS: d(delta)/dt = sat(delta_c - delta, rate), i.e. 1 s servo
propulsion:
  max_rpm: 80.0
  time_constant_s: 50.0     # Tm
coefficients:
  # propulsion and rudder inflow
  t: 0.22
  cun: 0.605
  cnn: 38.2
  Tuu: -0.00695
  Tun: -0.00063
  Tnn: 0.0000354
  # inertia and Coriolis
  m11: 1.050
  m22: 2.020
  m33: 0.1232
  d11: 2.020
  d22: -0.752
  d33: -0.231
  # surge
  Xuu: -0.0377
  Xvv: 0.3
  Xccdd: -0.093
  Xccbd: 0.152
  Xuuz: -0.0061
  Xvrz: 0.387
  Xvvzz: 0.0125
  Xudotz: -0.05
  # sway
  YT: 0.04
  Yvv: -2.400
  Yuv: -1.205
  Yccd: 0.208
  Yccbbd: -2.16
  Yurz: 0.182
  Yvvz: -1.5
  Yuvz: 0.0
  Yccbbdz: -0.191
  Yvdotz: -0.387
  # yaw
  NT: -0.02
  Nvr: -0.300
  Nuv: -0.451
  Nccd: -0.098
  Nccbbd: 0.688
  Nurz: -0.047
  Nvrz: -0.120
  Nuvz: -0.241
  Nccbbdz: 0.344
  Nrdotz: -0.0045
