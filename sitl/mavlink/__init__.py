"""MAVLink 2 over UDP: the only package that imports pymavlink.

``transport`` moves datagrams, ``link`` turns them into messages (codec,
signing, .tlog), ``services`` answer one protocol each (heartbeat, command,
mission, param, telemetry, ...) by *returning* the messages they want sent,
and ``vehicle`` routes between them and the simulation.
"""
