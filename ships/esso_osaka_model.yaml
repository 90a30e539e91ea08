# Esso Osaka, 3.0 m free-running model of Osaka University (FRT-DS-ESSO data set,
# CC BY-NC-SA 4.0; Wakita et al. 2022, doi:10.1007/s00773-021-00867-1; Miyauchi et al. 2022,
# doi:10.1007/s00773-022-00889-3).  Scale 1:108.3 of the VLCC Esso Osaka.
# Particulars only: every MMG coefficient is estimated from them by the model
# (shipman.physics.estimation; the loader marks them as estimated).
# Rudder span from the rudder aspect ratio 1.539 of the NAOE-5thLab mmg-1p1r-simulator
# parameter file (H_R = sqrt(1.539 A_R)); rudder rate: the model's servo is fast
# (the 2.3 deg/s of a VLCC scaled by Froude, 2.3 * sqrt(108.3) = 24 deg/s).
# Outdoor pond: fresh water.  Speeds in the logs reach 0.3-0.55 m/s at 8-17 rps.
name: Esso Osaka (3 m model, FRT-DS-ESSO)
model: mmg
description: >
  Osaka University 3 m model of the VLCC Esso Osaka used for the FRT-DS-ESSO free-running
  data set (Inukai pond). Principal particulars only.
references:
  - Wakita, K. et al. (2022). J. Mar. Sci. Technol. 27. doi:10.1007/s00773-021-00867-1
  - Miyauchi, Y. et al. (2022). J. Mar. Sci. Technol. 27. doi:10.1007/s00773-022-00889-3
  - NAOE-5thLab, mmg-1p1r-simulator, MMG_params.csv (rudder aspect ratio 1.539).
particulars:
  Lpp_m: 3.0
  B_m: 0.489
  T_m: 0.201
  mass_kg: 244.6
  CB: 0.83
  xG_m: 0.094
  rho_kgpm3: 1000.0
  scale: 108.3
  design_speed_kn: 1.54     # 16 kn full scale, Froude-scaled (0.79 m/s)
  nominal_rpm: 600.0        # 10 rps, the turning runs of the data set
  D_P_m: 0.084
  A_R_m2: 0.0106
  H_R_m: 0.1277             # sqrt(1.539 * 0.0106)
windage:                    # measured projected areas of the model (FRT-DS-ESSO data set)
  ship_type: tanker
  AF_m2: 0.135
  AL_m2: 0.520
rudder:
  max_deg: 35.0
  rate_degps: 24.0
  time_constant_s: 0.1
propulsion:
  max_rpm: 1200.0
  time_constant_s: 0.0
