"""The whole-body differential IK on the controller's own robot model: the solver (``solver``), its tasks
(``tasks``: the interface and the built-in ones), the kinds config can add (``registry``: ``register_task``) and the
shipped added kinds (``frame_tasks``: ``frame_height``, ``frame_position``).

A new kind is an ``IkTask`` subclass registered with ``@register_task`` and named in ``ik.tasks``::

    @register_task
    class ElbowHeight(IkTask):
        kind = "elbow_height"
        ...
"""

from lomanip.ik.registry import TASK_KINDS, build_tasks, register_task
from lomanip.ik.solver import IkTargets, WholeBodyIK, integrate_configuration
from lomanip.ik.tasks import IkTask, TickTargets, feedback
from lomanip.ik import frame_tasks  # noqa: F401 (registers the shipped kinds)

__all__ = ["IkTargets", "IkTask", "TASK_KINDS", "TickTargets", "WholeBodyIK", "build_tasks", "feedback",
           "integrate_configuration", "register_task"]
