"""The ``momentum`` recoil model: linear momentum exchanged at the launcher mount.

The rocket leaves at ``v_rel`` relative to the launcher along its axis ``u``.
Of the rocket's momentum gain, a share ``f`` (the recoil fraction) is pushed off
the launcher; the rest comes from its exhaust.  Newton's third law on the
launcher push ``J`` and the relative velocity give::

    J = v_rel · f m_r m_q / (m_q + f m_r)
    Δv_quad = −J/m_q u          Δω_quad = I_q⁻¹ (r × (−J u))
    Δv_rocket = J/(f m_r) u     (the exhaust carries −J (1/f − 1) u)

so the momentum of quadcopter + rocket + exhaust is conserved exactly, and
with ``f = 1`` (a gun) that of quadcopter + rocket alone.  The mount ``r`` is
offset from the centre of mass, so the push also kicks the pitch.  With a
pulse duration the launcher push is a constant world-fixed force ``−J u / T``
at the mount for ``T`` seconds instead of an impulse.  Every velocity is
feasible.
"""

from __future__ import annotations

from sitl.core.frames import Vec3, body_to_ned, cross
from sitl.physics.model import VehicleState
from sitl.physics.vehicle_params import VehicleParams
from sitl.physics.recoil.recoil_common import (
    LaunchSettings,
    RecoilForce,
    Refusal,
    Separation,
    norm,
    split_bodies,
)
from sitl.physics.rigid_body import invert3
from sitl.physics.rocket_ballistic import RocketState

NAME = "momentum"
SUMMARY = "momentum exchange at the launcher mount, a recoil fraction of it on the airframe, over a pulse"


def check(rocket_speed_mps: float, settings: LaunchSettings, state: VehicleState,
          params: VehicleParams) -> Refusal | None:
    """Any velocity the generic checks let through can be launched."""
    return None


def separate(state: VehicleState, rocket_speed_mps: float, settings: LaunchSettings,
             params: VehicleParams, dt_us: int) -> Separation:
    """Separate by the momentum exchange of the module docstring."""
    b = split_bodies(state, params)
    u_frd = params.launcher.direction_frd()
    u_ned = body_to_ned(state.q_wxyz, u_frd)
    m_q, m_r, f = params.quad_mass_kg, params.rocket.mass_kg, settings.recoil_fraction
    j = rocket_speed_mps * f * m_r * m_q / (m_q + f * m_r)
    v_r = b.rocket_vel_ned_mps
    rocket = RocketState(b.rocket_pos_ned_m, _add(v_r, _scale(u_ned, j / (f * m_r))))
    dv = _scale(u_ned, -j / m_q)
    r = params.launcher.mount_frd_m
    pulse_us = int(round(settings.pulse_duration_s * 1e6))
    v_q = b.quad_vel_ned_mps
    if pulse_us < dt_us:
        # An impulse: apply it now.
        i_inv = invert3(params.quad_inertia_kgm2)
        dl = cross(r, _scale(u_frd, -j))
        dw = tuple(sum(i_inv[i][k] * dl[k] for k in range(3)) for i in range(3))
        quad = VehicleState(b.quad_pos_ned_m, _add(v_q, dv), state.q_wxyz,
                            _add(state.omega_frd_radps, dw), state.rotor_radps, False)  # type: ignore[arg-type]  # a vector built by a generator: mypy sees tuple[float, ...]
        recoil = None
    else:
        quad = VehicleState(b.quad_pos_ned_m, v_q, state.q_wxyz, state.omega_frd_radps, state.rotor_radps, False)
        recoil = RecoilForce(pulse_us, r, force_ned_n=_scale(u_ned, -j / settings.pulse_duration_s))
    return Separation(settings, quad, rocket, recoil, 0, None, dv, j, j * (1.0 / f - 1.0), norm(dv))


def _scale(v: Vec3, k: float) -> Vec3:
    return (v[0] * k, v[1] * k, v[2] * k)


def _add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])
