# The study's vehicle (the thesis's Tables 2-3): a 4 kg quadcopter
# carrying a 1 kg rocket, 5 kg in all, hovering at 50 m.  Units are in the key
# names; every key is checked (an unknown or missing key is an error).
schema_version: 1
name: default
description: >-
  The study's 4 kg quadcopter with a 1 kg rocket; momentum recoil with
  physically argued defaults (a vehicle flown from a ground station must
  survive the launch).  The study's own recoil model: vehicle 'thesis'.

quadcopter:
  mass_kg: 4.0                    # Table 3, m_q
  # Eq. 59-60: I = m_q (a² + b²)/12 with a = b = 0.3 m → 0.06 kg·m² on every axis.
  inertia_kgm2: {xx: 0.06, yy: 0.06, zz: 0.06}
  # The study gives a 0.3 m x 0.3 m body but no arm length.  A 5 kg quad with
  # thrust-to-weight 2 needs about 15-inch propellers; those need a 0.6 m
  # motor-to-motor diagonal (a Tarot 650-class frame), so 0.30 m from the
  # centre to each motor.  The study's lever arm L is 0.30 · sin 45° = 0.212 m.
  arm_length_m: 0.30
  crash_speed_mps: 3.0            # touchdown faster than this is reported as a crash

# 15x5 propeller on a 400 KV motor with a 6S pack.  Static thrust
# T = C_T ρ n² D⁴ with C_T ≈ 0.10, D = 0.381 m, ρ = 1.204 kg/m³, and power
# coefficient C_P ≈ 0.04 (typical of APC/T-Motor 15-inch data) give, per rotor:
#   k_a = C_T ρ D⁴ / (2π)² = 6.4e-5 N/(rad/s)²
#   k_m = C_P ρ D⁵ / (2π)³ = 1.55e-6 N·m/(rad/s)²   (k_m/k_a = 0.024 m)
# At 625 rad/s (5970 rpm, about 70 % of the motor's no-load speed on 22.2 V)
# one rotor makes 25.0 N, so four make 100 N: thrust-to-weight 2.04 at 5 kg.
# Hover at 5 kg needs 438 rad/s per rotor (49 % of full thrust), 4 kg 392 rad/s.
rotor:
  thrust_coeff_n_per_radps2: 6.4e-5
  torque_coeff_nm_per_radps2: 1.55e-6
  time_constant_s: 0.05           # spin-up lag of a 15-inch propeller
  max_speed_radps: 625.0

rocket:
  mass_kg: 1.0                    # Table 3, m_r
  length_m: 0.6                   # a 50 mm x 0.6 m airframe: its inertia, as a slender rod
  drag_area_m2: 0.00098           # C_d·A = 0.5 · π (0.025 m)²; ballistic flight after launch

launcher:
  # The rail sits under the frame, on the centre line, 5 cm below the
  # quadcopter's centre of mass, pointing along the nose (+x, the study's launch
  # axis).  Its offset is what turns the recoil into a nose-down pitch kick.
  mount_frd_m: [0.0, 0.0, 0.05]
  elevation_deg: 0.0
  recoil:
    model: momentum
    # A rocket motor pushes on its exhaust, not on the launcher (unlike a gun).
    # What the airframe feels is rail friction and the part of the blast that a
    # deflector catches: 5 % of the rocket's momentum.  At 60 m/s that is a
    # 2.96 N·s push, 0.74 m/s of recoil and a 2.5 rad/s pitch kick the
    # autopilot can absorb.  1.0 is a gun (the full momentum exchange).
    recoil_fraction: 0.05
    pulse_duration_s: 0.05        # the push lasts while the rocket is on the rail
    thesis_window_s: 10.0         # open-loop window of the 'thesis' model (the study's 10 s)

battery:
  cells: 6                        # 6S LiPo, 22.2 V nominal
  capacity_mah: 10000.0           # about 1.3 kg of the 4 kg: ~20 min of hover
  internal_resistance_ohm: 0.015
  power_efficiency: 0.75          # motor x ESC, electrical to shaft
  avionics_current_a: 0.5

# The autopilot's tune for this airframe, where it is not ArduCopter's default.  The same values
# fly the real ArduCopter on this vehicle (ardupilot/rocket_quad.parm, with ArduPilot's
# copter.parm beneath it; tests/unit/test_rocket_quad_parm.py keeps the two in step).
params:
  # ArduPilot's SITL quads fly yaw at 0.3 / 0.02 (copter.parm); ArduCopter's default 0.18 / 0.018
  # turns this 0.06 kg·m² airframe 180 deg in 4.5 s instead of 3.6 s.
  ATC_RAT_YAW_P: 0.3
  ATC_RAT_YAW_I: 0.02
  # The 6S 10 Ah pack (BATT_CAPACITY is taken from battery: below): warn at 3.5 V a cell or
  # 1.5 Ah left and come home, land at 3.3 V a cell or 0.5 Ah.
  BATT_LOW_VOLT: 21.0
  BATT_LOW_MAH: 1500
  BATT_FS_LOW_ACT: 2
  BATT_CRT_VOLT: 19.8
  BATT_CRT_MAH: 500
  BATT_FS_CRT_ACT: 1
  # A 5 kg vehicle with a rocket under it flies its missions at 5 m/s (ArduCopter's default 10).
  WPNAV_SPEED: 500
  # Return home when the ground station's heartbeat stops (ArduCopter's default is off).
  FS_GCS_ENABLE: 1

environment:
  gravity_mps2: 9.81              # Table 2
  air_density_kgm3: 1.204         # Table 2: 101.325 kPa, 20 °C
  wind_ned_mps: [0.0, 0.0, 0.0]   # Table 2: no wind

# Aerodynamics (the study has none: vehicle 'thesis' turns them off).  They act
# on the velocity relative to the air, so wind (SIM_WIND_*) pushes the vehicle.
#
# Airframe (parasitic) drag, F = -½ ρ C_d A |v| v per body axis, with
# ρ = 1.204 kg/m³ and C_d ≈ 1.0 for these bluff parts (1.1 seen from above):
#   front (x): body 0.30 x 0.12 m = 0.036 m², arms at 45° 4 x 0.30 x 0.025 x 0.71
#              = 0.021 m², motors 4 x 0.04 x 0.04 = 0.006 m², rocket nose 0.002 m²
#              → A ≈ 0.065 m², ½ ρ C_d A = 0.039 N/(m/s)²
#   side (y):  the same with the rocket's 0.6 x 0.05 m flank instead of its nose
#              → A ≈ 0.093 m², 0.056 N/(m/s)²
#   top (z):   body 0.09 m², arms 0.03 m², rocket 0.03 m² → 0.15 m², C_d 1.1
#              → 0.099 N/(m/s)²  (the propeller discs are the rotor drag below)
# Rotor drag (the H-force and induced drag, RotorPy's k_d and k_z): F = -ω k v
# per rotor.  Scaling RotorPy's Hummingbird (k_d = 1.19e-4 with k_a = 5.57e-6,
# R = 0.0635 m) by the blade-element form k_d ∝ k_a / R to k_a = 6.4e-5 and
# R = 0.19 m gives k_d = 4.6e-4 N/(rad/s·m/s); k_z keeps its ratio k_z/k_d = 1.95.
# In hover at 5 kg (438 rad/s) the four rotors add 0.81 N per m/s of airspeed.
aero:
  linear_drag_frd_n_per_mps: [0.0, 0.0, 0.0]
  quadratic_drag_frd_n_per_mps2: [0.039, 0.056, 0.099]
  rotor_drag_xy_n_per_radps_mps: 4.6e-4
  rotor_drag_z_n_per_radps_mps: 9.0e-4
