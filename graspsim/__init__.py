"""graspsim: glove-driven grasp planning and physics grasp trials on PyBullet."""

__version__ = "0.1.0"
