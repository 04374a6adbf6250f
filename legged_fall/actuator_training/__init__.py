"""Offline tooling of the leg actuator network: the drive rig that logs the SEA drive, the log format, the fit with
its closed-loop stability penalty, and the response analysis. The run-time drive models are in legged_fall.actuators.
"""
