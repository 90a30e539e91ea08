trial:
  ship: ships/s175.yaml
  manoeuvre: zigzag
  notes: synthetic trial with one concealed effect (trials/generate_concealed.py)
