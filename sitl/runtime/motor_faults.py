"""A motor-driven rocket's launch faults as physics: a short burn, a rocket stuck in its tube,
a misaligned thrust (drawn by :mod:`.launch_faults`; applied by the simulation).  Pure."""

from __future__ import annotations

from dataclasses import replace

from sitl.physics.motor import Motor
from sitl.physics.recoil import tube as tube_model
from sitl.physics.recoil.recoil_common import RecoilForce
from sitl.physics.rocket_flight import RocketBody
from sitl.physics.vehicle_params import VehicleParams
from sitl.runtime.launch_faults import FaultDraw


def with_motor(vehicle: VehicleParams, motor: Motor) -> VehicleParams:
    """``vehicle`` with another motor in its rocket (the rocket's mass follows the motor's)."""
    r = vehicle.rocket
    assert r.motor is not None
    return replace(vehicle, rocket=replace(r, motor=motor, mass_kg=r.mass_kg - r.motor.total_kg + motor.total_kg))


def launch_vehicle(vehicle: VehicleParams, fault: FaultDraw) -> VehicleParams:
    """The vehicle as this launch flies it: its motor cut short if the fault says so."""
    motor = vehicle.rocket.motor
    if motor is None or fault.burn_fraction >= 1.0:
        return vehicle
    return with_motor(vehicle, motor.cut_at(fault.burn_fraction * motor.burn_time_s))


def flight_body(vehicle: VehicleParams, fault: FaultDraw) -> RocketBody:
    """The free rocket's body, its thrust misaligned as the fault says."""
    body = tube_model.body_of(vehicle)
    if not fault.misalign_rad:
        return body
    return replace(body, thrust_misalign_rad=fault.misalign_rad, thrust_misalign_azimuth_rad=fault.misalign_azimuth_rad)


def stuck_thrust(vehicle: VehicleParams, hold_s: float, step_us: int) -> RecoilForce:
    """The motor's thrust on the vehicle while the rocket is stuck in the tube for ``hold_s``: along the
    tube (body-fixed: the rocket turns with the airframe), at the launcher's mount, one value a step."""
    motor = vehicle.rocket.motor
    assert motor is not None
    la = vehicle.launcher
    u = la.direction_frd()
    steps = max(1, -(-int(round(hold_s * 1e6)) // step_us))
    profile = []
    for k in range(steps):
        f = motor.thrust((k + 0.5) * step_us * 1e-6)
        profile.append(((f * u[0], f * u[1], f * u[2]), la.mount_frd_m))
    return RecoilForce(steps * step_us, la.mount_frd_m, profile=tuple(profile), profile_step_us=step_us,
                       profile_frd=True)
