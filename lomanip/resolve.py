"""One pure resolution step: a scenario (its YAML, the bases it extends, the ``--set`` overrides) and its robot's
model -> the *resolved* scenario that every run, plan and study is built from.

The layers, lowest first:

1. the robot layer (``robot_layer``): what the robot model gives each scenario field it fills when the scenario
   leaves it empty (``ROBOT_FIELDS``) -- the robot's name, its mass (its URDF's), the CoM height, the step limits'
   feet widths, the single-support ZMP's inward offset, the soles' CoP region, the fall height (from ``standing``),
   and the ZMP lag rho of (15) at the controller period (from ``zmp_lag``);
2. the scenario file, over the bases it extends (``base:``);
3. the ``--set`` overrides;

and, derived last, the feet midpoint an object the robot follows puts the feet at. ``resolve`` returns a new config
(it never changes the one it is given) in which every one of these fields holds the value the run uses, and whose
``robot_layer`` section records which fields came from which robot at which period: a run's config.yaml is the
resolved scenario, so it says which mass, CoM height or rho the run had, and resolving it again for another robot or
period gives those fields the new robot's values (a field changed since keeps its value). Resolving a resolved
scenario gives it back unchanged.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

from lomanip.config.models import RobotModel
from lomanip.config.paths import MODELS_DIR, find_model, is_model_path
from lomanip.config.scenario import (ROBOT_FIELDS, ScenarioConfig, absolute_models, load_scenario,
                                    resolve_scenario_path)
from lomanip.config.schema import ConfigError
from lomanip.ik import TASK_KINDS
from lomanip.objects import make_object
from lomanip.objects.registry import KINDS
from lomanip.overrides import apply_overrides
from lomanip.robot.model import DEFAULT_ROBOT, load_robot_model
from lomanip.robot.urdf import urdf_mass


def _robot_model(name: str) -> RobotModel:
    try:
        return load_robot_model(name or DEFAULT_ROBOT)
    except ConfigError as e:
        raise ConfigError(f"robot.name: {e}") from None


def scenario_robot(cfg: ScenarioConfig) -> RobotModel:
    """The model of the scenario's robot (``robot.name``; "": the default robot); a ConfigError naming the field."""
    return _robot_model(cfg.robot.name)


def robot_layer(model: RobotModel, name: str, period: float) -> dict:
    """What the robot model ``name`` gives each field of ``ROBOT_FIELDS``, at the controller period ``period`` (the
    ZMP lag rho is identified per period; None when the model has no table)."""
    stand = model.standing
    return {
        "robot.name": name,
        "robot.mass": urdf_mass(model),
        "robot.sole_half_length": stand.sole_half_length,
        "robot.sole_half_width": stand.sole_half_width,
        "plan.com_height": stand.com_height,
        "plan.footsteps.limits.nominal_width": stand.feet_width,
        "plan.footsteps.limits.min_width": stand.min_feet_width,
        "plan.footsteps.zmp_inward_offset": stand.zmp_inward_offset,
        "sim.fall_height": stand.fall_height,
        "st.zmp_lag_rho": model.zmp_lag_rho(period) if model.zmp_lag else None,
    }


def _section(cfg, path: str):
    *parents, name = path.split(".")
    obj = cfg
    for p in parents:
        obj = getattr(obj, p)
    return obj, name


def _release(cfg: ScenarioConfig) -> None:
    """The fields a previous resolution took from a robot model and that still hold that model's values (as its
    ``robot_layer`` records) are empty again, on ``cfg`` (a copy: ``resolve``'s)."""
    taken = cfg.robot_layer
    if not taken.fields:
        return
    try:
        model = load_robot_model(taken.name or DEFAULT_ROBOT)
    except ConfigError as e:
        raise ConfigError(f"robot_layer.name: the robot model a previous resolution took values from: {e}") from None
    before = robot_layer(model, taken.name, taken.period)
    for path in taken.fields:
        section, field = _section(cfg, path)
        if getattr(section, field) == before[path]:
            setattr(section, field, ROBOT_FIELDS[path])


def _record_model_files(cfg: ScenarioConfig) -> None:
    """A model named by a name that is found outside the package's models/ (in ``$LOMANIP_MODEL_PATH``'s folders)
    is recorded by its path, on ``cfg`` (``resolve``'s copy), so that the resolved scenario says which file it
    used and runs the same without the variable. A name the package has, and a path, stay as they are."""
    kind = KINDS.get(cfg.object.kind)
    refs = [(cfg.robot, "name", cfg.robot.name or DEFAULT_ROBOT)]
    if kind is not None and kind.model_schema is not None:
        refs.append((cfg.object, "model", cfg.object.model or kind.default_model))
    for section, field, ref in refs:
        path = find_model(ref) if not is_model_path(ref) else None
        if path is not None and path.parent != MODELS_DIR:
            setattr(section, field, str(path.resolve()))


def resolve(cfg: ScenarioConfig) -> ScenarioConfig:
    """The resolved scenario of ``cfg`` (see the module docstring): a new config, validated, ``cfg`` unchanged."""
    out = copy.deepcopy(cfg)
    _release(out)
    _record_model_files(out)
    name = out.robot.name or DEFAULT_ROBOT
    layer = robot_layer(scenario_robot(out), name, out.controller.period)
    taken = []
    for path, unset in ROBOT_FIELDS.items():
        section, field = _section(out, path)
        if getattr(section, field) == unset:
            if layer[path] is None:
                raise ConfigError(f"{path}: must be set (in [1, 1e4] rad/s): robot model {name!r} has no zmp_lag "
                                  "table to take it from")
            setattr(section, field, layer[path])
            taken.append(path)
    out.robot_layer.name, out.robot_layer.period, out.robot_layer.fields = name, out.controller.period, taken
    out.validate()
    for i, task in enumerate(out.ik.tasks):  # the kind now; its frame and params once the robot is built
        if task.kind not in TASK_KINDS:
            raise ConfigError(f"ik.tasks[{i}].kind: must be one of the IK task kinds {sorted(TASK_KINDS)}, got "
                              f"{task.kind!r}")
    obj = make_object(out)
    start = obj.start_midpoint() if obj is not None else None
    if start is not None:  # the feet start behind the object the robot follows
        out.plan.midpoint = [float(start[0]), float(start[1]), math.degrees(start[2])]
    return out


def load_resolved(scenario: str | Path, sets=(), duration: float | None = None) -> ScenarioConfig:
    """The resolved scenario of a scenario name (in diagrams/) or YAML path, with the ``--set`` assignments ``sets``
    (a model file's relative path in them relative to the current directory) and, when given, the duration ``duration`` [s]: what ``lomanip run`` and ``lomanip plan`` run."""
    cfg = apply_overrides(load_scenario(resolve_scenario_path(str(scenario))), list(sets))
    absolute_models(cfg, Path.cwd())  # a model file set by a relative path: relative to the current directory
    if duration is not None:
        cfg.duration = duration
        try:
            cfg.validate()
        except ConfigError as e:
            raise ConfigError(f"--duration {duration:g}: {e}") from e
    return resolve(cfg)
