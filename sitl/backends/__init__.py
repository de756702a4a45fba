"""Physics for other autopilots: this simulator's vehicle, launch and rocket under foreign firmware.

* :mod:`.ardupilot_json`: ArduPilot SITL's JSON backend (``arducopter --model JSON``);
* :mod:`.arducopter`: the real ArduCopter SITL binary, found and run (for the tests, the
  comparison of the two autopilots and the parity harness), and our backend as a process.
"""
