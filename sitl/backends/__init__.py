"""Physics for other autopilots: this simulator's vehicle, launch and rocket under foreign firmware.

* :mod:`.ardupilot_json`: ArduPilot SITL's JSON backend (``arducopter --model JSON``).
"""
