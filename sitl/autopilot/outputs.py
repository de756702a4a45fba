"""The autopilot's outputs: four motors on SERVO1-4, auxiliary servos, relays, and the motor test.

Motors are reported as ArduCopter drives them, on SERVO1-4 in ArduCopter's
quad X order (motor 1 front right, 2 rear left, 3 front left, 4 rear right;
``MOT_PWM_MIN`` 1000 µs is stopped, 2000 µs full throttle).  SERVO5-16 hold
whatever DO_SET_SERVO last put there (1500 µs at start, as a neutral servo);
relays 0-5 are off until DO_SET_RELAY.  The launcher may be wired to one of
them (``LNCH_SERVO_CH``, ``LNCH_RELAY``; see :mod:`sitl.runtime.launcher`).

MAV_CMD_DO_MOTOR_TEST spins motors on the ground while disarmed, one at a
time in ArduCopter's numbering, for a set time, as ArduCopter's motor test.
"""

from __future__ import annotations

from dataclasses import dataclass

from sitl.autopilot.outcome import ACCEPTED, Outcome, denied, rejected

NUM_SERVOS = 16
NUM_MOTORS = 4
NUM_RELAYS = 6
PWM_MIN, PWM_MAX = 1000, 2000
#: The range DO_SET_SERVO accepts (µs).
SERVO_MIN_US, SERVO_MAX_US = 800, 2200
NEUTRAL_US = 1500
#: ArduCopter's quad X motor n (SERVOn, 1-based) is our rotor ARDUCOPTER_TO_ROTOR[n-1]
#: (ours: 0 front right, 1 front left, 2 rear left, 3 rear right; see sitl.physics.vehicle_params.FrameParams).
ARDUCOPTER_TO_ROTOR = (0, 2, 1, 3)
#: The longest motor test ArduCopter allows (s).
MOTOR_TEST_MAX_S = 600.0
#: MOTOR_TEST_THROTTLE_TYPE: percent, PWM, pilot's throttle stick.
THROTTLE_PERCENT, THROTTLE_PWM, THROTTLE_PILOT = 0, 1, 2


def pwm_to_throttle(pwm_us: float) -> float:
    """A motor's PWM (µs) as its throttle, 1000 µs → 0, 2000 µs → 1 (not clamped)."""
    return (pwm_us - PWM_MIN) / (PWM_MAX - PWM_MIN)


def throttle_to_pwm(throttle: float) -> int:
    """A motor throttle 0..1 as its PWM (µs)."""
    t = 0.0 if not throttle > 0.0 else min(throttle, 1.0)
    return int(round(PWM_MIN + (PWM_MAX - PWM_MIN) * t))


@dataclass
class MotorTest:
    """A motor test under way: rotor index now, throttle, when it ends, motors still to run."""

    rotor: int
    throttle: float
    end_us: int
    remaining: list[int]
    duration_us: int


class Outputs:
    """Servo and relay outputs (see the module docstring)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.servo_us = [NEUTRAL_US] * NUM_SERVOS
        self.relays = [False] * NUM_RELAYS
        self.motor_test: MotorTest | None = None

    def set_motors(self, throttles: tuple[float, ...], armed: bool) -> None:
        """Record the motor throttles (our rotor order) as SERVO1-4 PWM in ArduCopter's order."""
        spinning = armed or self.motor_test is not None
        for n in range(NUM_MOTORS):
            self.servo_us[n] = throttle_to_pwm(throttles[ARDUCOPTER_TO_ROTOR[n]]) if spinning else PWM_MIN

    def set_servo(self, channel: int, pwm_us: float) -> Outcome:
        """DO_SET_SERVO: channel 5-16 to ``pwm_us``."""
        if not (pwm_us == pwm_us and SERVO_MIN_US <= pwm_us <= SERVO_MAX_US):
            return denied(f"DO_SET_SERVO: {pwm_us} µs is outside {SERVO_MIN_US}..{SERVO_MAX_US}")
        if not NUM_MOTORS < channel <= NUM_SERVOS:
            return denied(f"DO_SET_SERVO: channel {channel} is not 5..{NUM_SERVOS} (SERVO1-4 drive the motors)")
        self.servo_us[channel - 1] = int(round(pwm_us))
        return ACCEPTED

    def set_relay(self, relay: int, on: bool) -> Outcome:
        """DO_SET_RELAY: relay 0-5 on or off."""
        if not 0 <= relay < NUM_RELAYS:
            return denied(f"DO_SET_RELAY: no relay {relay} (0..{NUM_RELAYS - 1})")
        self.relays[relay] = on
        return ACCEPTED

    def start_motor_test(self, motor: int, throttle_type: int, value: float, timeout_s: float, count: int,
                         now_us: int, pilot_throttle: float, armed: bool, landed: bool) -> Outcome:
        """MAV_CMD_DO_MOTOR_TEST: motor (1-based, ArduCopter order), throttle, seconds, motor count."""
        if armed or not landed:
            return rejected("Motor test: only on the ground and disarmed")
        if not 1 <= motor <= NUM_MOTORS:
            return denied(f"Motor test: no motor {motor} (1..{NUM_MOTORS})")
        if not (timeout_s == timeout_s and 0.0 < timeout_s <= MOTOR_TEST_MAX_S):
            return denied(f"Motor test: duration {timeout_s} s is not in (0, {MOTOR_TEST_MAX_S:g}]")
        if throttle_type == THROTTLE_PERCENT:
            throttle = value / 100.0
        elif throttle_type == THROTTLE_PWM:
            throttle = pwm_to_throttle(value)
        elif throttle_type == THROTTLE_PILOT:
            throttle = pilot_throttle
        else:
            return denied(f"Motor test: throttle type {throttle_type} not supported")
        if not (throttle == throttle and 0.0 <= throttle <= 1.0):
            return denied(f"Motor test: throttle {value} out of range")
        count = max(1, min(int(count) if count == count else 1, NUM_MOTORS - motor + 1))
        first = motor - 1
        rest = [ARDUCOPTER_TO_ROTOR[m] for m in range(first + 1, first + count)]
        duration_us = int(timeout_s * 1e6)
        self.motor_test = MotorTest(ARDUCOPTER_TO_ROTOR[first], throttle, now_us + duration_us, rest, duration_us)
        return ACCEPTED

    def motor_test_throttles(self, now_us: int) -> tuple[float, float, float, float] | None:
        """The motor test's throttles now (our rotor order), or None when no test runs."""
        t = self.motor_test
        if t is None:
            return None
        if now_us >= t.end_us:
            if not t.remaining:
                self.motor_test = None
                return None
            t.rotor, t.end_us = t.remaining.pop(0), now_us + t.duration_us
        out = [0.0, 0.0, 0.0, 0.0]
        out[t.rotor] = t.throttle
        return (out[0], out[1], out[2], out[3])
