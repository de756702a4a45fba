"""Gymnasium environments for launch recovery (optional: ``pip install -e '.[gym]'``).

Importing this package registers them::

    import gymnasium as gym
    import sitl.gym  # noqa: F401  (registers the environments)
    env = gym.make("rocket_quad_sitl/LaunchRecovery-v0")          # or Hover-v0
    # or without the import: gym.make("sitl.gym:rocket_quad_sitl/LaunchRecovery-v0")

The manual is ``docs/gym.md``.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from sitl.gym.env import HoverEnv, LaunchRecoveryEnv

__all__ = ["HoverEnv", "LaunchRecoveryEnv", "LAUNCH_RECOVERY_ID", "HOVER_ID"]

LAUNCH_RECOVERY_ID = "rocket_quad_sitl/LaunchRecovery-v0"
HOVER_ID = "rocket_quad_sitl/Hover-v0"

# Each environment truncates itself at its episode_s (its steps per episode depend on its rate),
# so no TimeLimit wrapper is added.
for _id, _entry in ((LAUNCH_RECOVERY_ID, "sitl.gym.env:LaunchRecoveryEnv"), (HOVER_ID, "sitl.gym.env:HoverEnv")):
    if _id not in registry:
        register(id=_id, entry_point=_entry)
