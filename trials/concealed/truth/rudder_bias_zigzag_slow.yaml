verdict: rudder_bias
effect:
  rudder_bias:
    offset_deg: 2.5
coefficients:
  Yv: -0.012
ship: s175.yaml
manoeuvre:
  kind: zigzag
  rudder_deg: 10
  zigzag_deg: 10
  speed_kn: 8.0
  duration_s: 1200.0
  heading_deg: 137.0
  dt_s: 1.0
noise:
  gps: 1.0
  heading: 0.1
  rudder: 0.1
  rpm: 0.2
  speed: 0.03
  yaw_rate: 0.005
seed: 41
params: Yv,Nr,Yr,Nv
