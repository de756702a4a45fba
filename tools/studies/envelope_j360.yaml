# The go/no-go envelope of the default vehicle with the J360 motor: wind speed against
# the direction it comes from.  Safe: the vehicle recovers and the rocket lands within
# 4 km of home.  Each cell stops once its 95 % interval is 0.1 wide.
#   python tools/launch_envelope.py tools/studies/envelope_j360.yaml --out runs/envelope_j360
name: envelope-j360
runs: 400                      # at most, per cell
seed: 360
vehicle: j360
scenario: hover50
max_duration_s: 20
batch: 20
launch:
  velocity_mps: 0              # 0: the motor fires it (the tube's exit speed is its result)
environment:
  turbulence_mps: 1.0
faults:                        # the launcher's tolerances, as the rocket leaves the tube
  speed_sd_pct: 3.0
  pointing_sd_deg: 2.0
range: {radius_m: 4000}
stop_when: {ci_width: 0.1}
sweep:
  environment.wind_speed_mps: [0, 3, 6, 9, 12]
  environment.wind_from_deg: [0, 90, 180, 270]
