"""Flight software: parameters, control cascade, modes, missions, failsafes, launch.

No I/O and no MAVLink types; time is passed in.
"""
