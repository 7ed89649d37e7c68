"""Robot drivers behind small interfaces (arm, hand, camera), safe by default.

Every driver starts in dry-run (it records what it would send and sends nothing) until it is
built with ``dry_run=False``; ``Safety`` clamps every command to joint, velocity and workspace
limits, a heartbeat watchdog stops everything when the control loop falls silent, and any
exception inside ``Safety.guard()`` stops the robot before it propagates.
"""
