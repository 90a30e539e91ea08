verdict: shallow_water
effect:
  shallow_water:
    depth_m: 13.6
coefficients:
  Nr: -0.0023
ship: s175.yaml
manoeuvre:
  kind: turning
  rudder_deg: -20
  speed_kn: 10.0
  duration_s: 900.0
  depth_m: 13.6
  heading_deg: 250.0
  dt_s: 1.0
noise:
  gps: 1.0
  heading: 0.1
  rudder: 0.1
  rpm: 0.2
  speed: 0.03
  yaw_rate: 0.005
seed: 40
params: Yv,Nr,Yr,Nv
