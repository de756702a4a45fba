"""Pure physics: rigid body, rotors, ground contact, integrator, launch.

Nothing in this package does I/O, reads a clock, logs, or draws random numbers.
"""
