"""The control cascade: position → velocity → attitude → rate → torque → motors."""
