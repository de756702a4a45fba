"""Parity measured, not read: the same MAVLink conversation with the real ArduCopter and with ours.

:mod:`.vehicles` starts the two on private loopback ports (ArduCopter SITL on its own
``--model quad``, and ``sitl``), :mod:`.probes` drives each through the same scripted
conversation with pymavlink and writes down what it answered (its *observations*),
:mod:`.compare` holds one vehicle's observations against the other's, key by key
(identical / different / only one has it), :mod:`.kept` lists the differences we keep on
purpose, each with its reason, and :mod:`.report` writes the result as Markdown and JSON.
``tools/parity.py`` is the command line; ``tests/e2e/test_parity.py`` runs it in CI and fails
on a difference the kept list does not explain.
"""
