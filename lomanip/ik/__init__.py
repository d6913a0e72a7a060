"""The whole-body differential IK on the controller's own robot model (``solver``)."""

from lomanip.ik.solver import IkTargets, WholeBodyIK, feedback, integrate_configuration

__all__ = ["IkTargets", "WholeBodyIK", "feedback", "integrate_configuration"]
