"""The IK task kinds that config can add (``ik.tasks``): ``register_task`` makes an ``IkTask`` subclass the kind its
``kind`` names; ``build_tasks`` gives a config's task set on a robot (the built-in tasks, then the added ones), every
bad entry a ``ConfigError`` naming its YAML path (``ik.tasks[i].kind``, ``.frame``, ``.name``, ``.params.<field>``)."""

from __future__ import annotations

from lomanip.config.controller import IkConfig, IkTaskConfig
from lomanip.config.schema import ConfigError, join, section_data, undeclared_numeric_fields
from lomanip.ik.tasks import IkTask, builtin_tasks
from lomanip.layouts import FEET, HANDS

TASK_KINDS: dict[str, type[IkTask]] = {}


def register_task(cls: type[IkTask]) -> type[IkTask]:
    """Make ``cls`` the task kind named ``cls.kind`` (a class decorator). Its ``params_schema``, if any, must give
    every number a range (lomanip.config.schema's helpers)."""
    if not cls.kind:
        raise ValueError(f"{cls.__name__}.kind must name the task kind")
    if cls.params_schema is not None and undeclared_numeric_fields(cls.params_schema):
        raise ValueError(f"{cls.__name__}.params_schema: numbers without a range: "
                         f"{undeclared_numeric_fields(cls.params_schema)}")
    TASK_KINDS[cls.kind] = cls
    return cls


def named_frames(robot) -> dict:
    """The frames every robot has, by the names the IK gives them: ``base`` (the floating base's body frame),
    ``torso``, ``left_sole``, ``right_sole``, ``left_gripper``, ``right_gripper``."""
    return {"base": robot.base_body.body_frame(), "torso": robot.torso_frame,
            **{f"{s}_sole": robot.sole_frames[s] for s in FEET},
            **{f"{s}_gripper": robot.gripper_frames[s] for s in HANDS}}


def robot_frame(robot, name: str, path: str):
    """The frame ``name`` of the robot: one of ``named_frames`` or a body or frame name of its model instance;
    ConfigError at ``path`` naming them (the bodies, then the frames other than joint frames) if there is none."""
    plant = robot.plant
    named = named_frames(robot)
    if name in named:
        return named[name]
    if name and plant.HasFrameNamed(name, robot.instance):
        return plant.GetFrameByName(name, robot.instance)
    bodies = [plant.get_body(i).name() for i in plant.GetBodyIndices(robot.instance)]
    joint_frames = {f.name() for j in plant.GetJointIndices(robot.instance)
                    for f in (plant.get_joint(j).frame_on_parent(), plant.get_joint(j).frame_on_child())}
    frames = [plant.get_frame(i).name() for i in plant.GetFrameIndices(robot.instance)]
    others = sorted(set(frames) - set(bodies) - joint_frames - set(named))
    raise ConfigError(f"{path}: must name one of the robot's frames {list(named)} or a body or frame of its model "
                      f"({sorted(bodies) + others}), got {name!r}")


def make_task(entry: IkTaskConfig, robot, path: str) -> IkTask:
    """The task of the config entry ``entry`` (at YAML path ``path``) on the control robot ``robot``."""
    cls = TASK_KINDS.get(entry.kind)
    if cls is None:
        raise ConfigError(f"{join(path, 'kind')}: must be one of the IK task kinds {sorted(TASK_KINDS)}, got "
                          f"{entry.kind!r}")
    if cls.needs_frame:
        frame = robot_frame(robot, entry.frame, join(path, "frame"))
    elif entry.frame:
        raise ConfigError(f"{join(path, 'frame')}: a {cls.kind} task acts on no frame, got {entry.frame!r}")
    else:
        frame = None
    where = join(path, "params")
    given = dict(entry.params)
    if cls.params_schema is None:
        if given:
            raise ConfigError(f"{where}: a {cls.kind} task takes no params, got {sorted(given)}")
        params = None
    else:
        params = cls.params_schema(**section_data(cls.params_schema, given, where)).validate(where)
    task = cls(entry.name or entry.kind, entry.weight, entry.gain, frame=frame, params=params)
    if task.size <= 0 and cls.add_to_qp is IkTask.add_to_qp:
        raise ValueError(f"{cls.__name__} has no rows (size) and adds no terms of its own (add_to_qp)")
    return task


def build_tasks(cfg: IkConfig, robot, path: str = "ik") -> list[IkTask]:
    """The IK's task set on the control robot ``robot``: the built-in tasks of ``cfg`` then those ``cfg.tasks`` adds,
    in order; ``path`` is the YAML path of ``cfg``. An added task's name must differ from every other task's (two tasks
    of one kind need names)."""
    tasks = builtin_tasks(cfg, robot)
    names = {t.name for t in tasks}
    for i, entry in enumerate(cfg.tasks):
        where = f"{join(path, 'tasks')}[{i}]"
        task = make_task(entry, robot, where)
        if task.name in names:
            raise ConfigError(f"{where}.name: the IK already has a task named {task.name!r} (tasks of one kind "
                              f"need names of their own); taken: {sorted(names)}")
        names.add(task.name)
        tasks.append(task)
    return tasks
