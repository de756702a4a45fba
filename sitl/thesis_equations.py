"""The study's post-launch equations, exactly as printed, and as they really evaluate.

Source: the thesis in ``shared/seed`` (sections 3.2, 4 and 5).  Symbols:
``v_r`` the rocket's launch velocity (m/s), ``v_q0`` the quadcopter's velocity
right after launch, m_q = 4 kg, m_r = 1 kg, g = 9.81 m/s², h0 = 50 m.

Printed forms use the study's rounded coefficients (cos 30° → 0.87, g sin 30° →
4.91, F_r = 3.48 v_q0); they reproduce its Tables 4 and 8 to the 5 decimals
printed.  ``*_evaluated`` forms are what the study's own Eq. 48-50 give with
exact trigonometry; the simulator's ``thesis`` recoil model obeys those.

What is wrong here is documented beside each function; nothing is
"fixed" in this module: it is the study, for comparison.
"""

from __future__ import annotations

import cmath
import math
from typing import Sequence

M_Q_KG = 4.0
M_R_KG = 1.0
M_S_KG = 5.0
G_MPS2 = 9.81
H0_M = 50.0
#: The post-launch pitch of Eq. 52, in the study's convention (our +30°, nose up).
PITCH_AFTER_LAUNCH_STUDY_DEG = -30.0

#: The rocket velocities of Tables 5-7 and 9.
TABLE_VELOCITIES_MPS = tuple(55.0 + 0.5 * i for i in range(11))
TABLE_TIMES_S = tuple(float(t) for t in range(11))


def v_q0_squared(v_r: float, m_q: float = M_Q_KG, m_r: float = M_R_KG, g: float = G_MPS2,
                 h0: float = H0_M) -> float:
    """v_q0² from Eq. 37-38: m_r/m_q (2 g h0 + v_r²) − 2 g h0 (= v_r²/4 − 735.75)."""
    return m_r / m_q * (2.0 * g * h0 + v_r * v_r) - 2.0 * g * h0


def v_q0(v_r: float, m_q: float = M_Q_KG, m_r: float = M_R_KG, g: float = G_MPS2,
         h0: float = H0_M) -> float | complex:
    """The quadcopter's post-launch speed, Eq. 38 / 53; complex below the minimum.

    The study equates the two bodies' *energies* (Eq. 37).  Two bodies pushed
    apart conserve momentum, not energy.
    """
    s = v_q0_squared(v_r, m_q, m_r, g, h0)
    return math.sqrt(s) if s >= 0.0 else cmath.sqrt(s)


def min_launch_velocity(m_q: float = M_Q_KG, m_r: float = M_R_KG, g: float = G_MPS2,
                        h0: float = H0_M) -> float:
    """The v_r at which v_q0 = 0: √(2 g h0 (m_q/m_r − 1)) = √2943 = 54.2494 m/s.

    The study (section 4.2) rounds it to "≈ 55 m/s" and then brackets the
    bisection at 50 m/s, where Eq. 38 is complex.
    """
    return math.sqrt(2.0 * g * h0 * (m_q / m_r - 1.0))


def x_dot_printed(v_r: float) -> float | complex:
    """Eq. 55 / 64: ẋ' = 0.87 v_q0 (the study's f_vel)."""
    return 0.87 * v_q0(v_r)


def x_dot_evaluated(v_r: float) -> float | complex:
    """ẋ' = cos 30° v_q0: Eq. 55 with exact trigonometry (0.46 % below the printed)."""
    return math.cos(math.radians(30.0)) * v_q0(v_r)


def reaction_force_printed(v_r: float) -> float | complex:
    """Eq. 58: F_r = m_q ẋ' = 3.48 v_q0 (N).

    A mass times a velocity is a momentum (N·s), not a force:
    it acts like the momentum delivered over one second.
    """
    return 3.48 * v_q0(v_r)


def reaction_force_evaluated(v_r: float, m_q: float = M_Q_KG) -> float | complex:
    """F_r = m_q cos 30° v_q0 with exact trigonometry (N)."""
    return m_q * x_dot_evaluated(v_r)


def x_ddot_printed(v_r: float) -> float | complex:
    """Eq. 61 / 65: ẍ' = −4.91 − 0.75 v_q0 (the study's f_acc)."""
    return -4.91 - 0.75 * v_q0(v_r)


def x_ddot_evaluated(v_r: float, m_q: float = M_Q_KG, g: float = G_MPS2) -> float | complex:
    """Eq. 48 with φ = ψ = 0, θ = −30°, F = m_q g, F_r = m_q cos30° v_q0.

    ẍ' = (F sin θ − F_r cos θ)/m_q = −g/2 − cos²30° v_q0 = −4.905 − 0.75 v_q0.
    The minus sign needs the thrust tilted *back*, toward the recoil (θ = −30°
    in the study's z-up frame is nose up), while its text says the nose pitches
    down.
    """
    th = math.radians(PITCH_AFTER_LAUNCH_STUDY_DEG)
    f_r = reaction_force_evaluated(v_r, m_q)
    return (m_q * g * math.sin(th) - f_r * math.cos(th)) / m_q


def z_ddot_printed(v_r: float) -> float | complex:
    """Eq. 63 as printed: z̈' = 0.46 v_q0 − 1.31."""
    return 0.46 * v_q0(v_r) - 1.31


def z_ddot_evaluated(v_r: float, m_q: float = M_Q_KG, g: float = G_MPS2) -> float | complex:
    """Eq. 50 evaluated: (F cos θ + F_r sin θ)/m_q − g = −1.314 − 0.433 v_q0.

    Not the printed +0.46 v_q0 − 1.31: the reaction force's
    vertical component points down.
    """
    th = math.radians(PITCH_AFTER_LAUNCH_STUDY_DEG)
    f_r = reaction_force_evaluated(v_r, m_q)
    return (m_q * g * math.cos(th) + f_r * math.sin(th)) / m_q - g


def f_vel(v_r: float) -> float | complex:
    """The dichotomy's velocity function, Eq. 64 (= :func:`x_dot_printed`)."""
    return x_dot_printed(v_r)


def f_acc(v_r: float) -> float | complex:
    """The dichotomy's acceleration function, Eq. 65 (= :func:`x_ddot_printed`)."""
    return x_ddot_printed(v_r)


# Tables 5, 6, 7, 9.  They do not follow from Eq. 55 or 61.  They match a body
# starting from rest with the constant acceleration a = f_vel(v_r) / m_s, as if
# the velocity of Eq. 64 were a force divided by the 5 kg system mass, and
# Table 7 is the *specific* energy g h0 + v²/2 (J/kg) printed as joules.

def table_acceleration(v_r: float) -> float:
    """Table 9: a = f_vel(v_r) / m_s (m/s²), constant in time."""
    return float(f_vel(v_r).real) / M_S_KG


def table_velocity(v_r: float, t_s: float) -> float:
    """Table 6: v = a t (m/s)."""
    return table_acceleration(v_r) * t_s


def table_displacement(v_r: float, t_s: float) -> float:
    """Table 5: δ = a t² / 2 (m)."""
    return 0.5 * table_acceleration(v_r) * t_s * t_s


def table_energy(v_r: float, t_s: float) -> float:
    """Table 7: ε = g h0 + v²/2 (J/kg, printed as "joules")."""
    return G_MPS2 * H0_M + 0.5 * table_velocity(v_r, t_s) ** 2


def table_rows(fn, velocities: Sequence[float] = TABLE_VELOCITIES_MPS,
               times: Sequence[float] = TABLE_TIMES_S) -> list[list[float]]:
    """Rows ``[t, fn(v1, t), fn(v2, t), ...]`` in the layout of Tables 5-7 and 9."""
    return [[t, *(fn(v, t) for v in velocities)] for t in times]
