trial:
  ship: ships/s175.yaml
  manoeuvre: turning
  notes: synthetic trial with one concealed effect (trials/generate_concealed.py)
