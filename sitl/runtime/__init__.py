"""Time and the simulation loop; no sockets (the MAVLink layer plugs in from outside)."""
