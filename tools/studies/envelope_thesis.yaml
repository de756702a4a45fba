# The go/no-go envelope of the thesis model: launch velocity against the open-loop window
# (the thesis holds the motors for 10 s).  Safe: the vehicle recovers and the rocket lands
# within 250 m of home.  The launcher scatters the rocket's speed by 5 % (1 sigma).
#   python tools/launch_envelope.py tools/studies/envelope_thesis.yaml --out runs/envelope_thesis
name: envelope-thesis
runs: 400
seed: 54
vehicle: thesis
scenario: hover50
max_duration_s: 30
batch: 20
launch:
  velocity_mps: 60
  model: thesis
faults:
  speed_sd_pct: 5.0
range: {radius_m: 250}
stop_when: {ci_width: 0.1}
sweep:
  launch.velocity_mps: [55, 60, 70, 80]
  launch.thesis_window_s: [1, 2, 4, 8]
