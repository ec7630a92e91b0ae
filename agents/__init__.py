"""Controllers: functions from observations to wheel commands.

Controllers never reach into the simulator; what a robot knows comes
through its observation, as on a real robot.
"""
