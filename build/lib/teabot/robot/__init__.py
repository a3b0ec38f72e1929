"""The YuMi: its model as data (:mod:`.model`, re-exported here), the grasp assist
(:mod:`.grasp`) and the motion layer (:mod:`.motion`: mink IK, servos in the physics loop).

``from teabot import robot`` gives the model's names: ``robot.ARMS``, ``robot.pose``,
``robot.ArmIndex``, ...
"""

from teabot.robot.model import *  # noqa: F401,F403 - the robot's facts, one hop from teabot.robot
from teabot.robot.model import __all__  # noqa: F401
