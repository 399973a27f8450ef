"""The robot arm: model as data, kinematics, inverse kinematics, collision, and the arm problem.

>>> from armplan.robot import load_robot, fk
>>> m = load_robot()                     # fanuc_r2000ic_165f, joint values in FANUC convention (rad)
>>> fk(m, [0, 0, 0, 0, 0, 0])[6, :3, 3]  # flange in fanuc_world, metres  # doctest: +SKIP
array([1.807, 0.   , 1.3  ])
"""
from __future__ import annotations

from .collision import ArmCollision
from .ik import IKResult, PositionIK, ik, ik_dls, ik_position
from .kinematics import fk, flange_pose, jacobian, sigma_min
from .model import Capsules, Chain, RobotModel, bundled_robots, load_robot, robot_from_dict
from .worldrobot import world_joint_ends, world_robot

__all__ = ["ArmCollision", "IKResult", "PositionIK", "ik", "ik_dls", "ik_position", "Capsules", "Chain", "RobotModel", "bundled_robots", "fk", "flange_pose", "jacobian", "load_robot",
           "robot_from_dict", "sigma_min", "world_joint_ends", "world_robot"]
