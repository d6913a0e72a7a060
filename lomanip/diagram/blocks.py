"""Blocks of a diagram under one name each (the system's name, its log prefix and its label in the picture), and
the logging of the signals each block declares (its class attributes ``LOGGED``, and ``LOGGED_FULL`` for
``sim.log: full``)."""

from __future__ import annotations

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Multiplexer

from lomanip.config.scenario import ScenarioConfig, dump_scenario
from lomanip.logs import Log, versions
from lomanip.robot.model import load_robot_model
from lomanip.systems.bundle import as_block
from lomanip.systems.logger import TickLogger


class Blocks:
    """The named blocks added to ``builder``: ``add(name, system)`` (wrapped by ``as_block``), then wire by name with
    ``out(name, port)`` / ``inp(name, port)`` / ``connect``. ``systems[name]`` is the block's own system."""

    def __init__(self, builder: DiagramBuilder):
        self.builder = builder
        self.systems: dict = {}
        self.owners: dict = {}

    def add(self, name: str, system):
        owner = as_block(name, system)
        self.builder.AddSystem(owner)
        self.systems[name], self.owners[name] = system, owner
        return system

    def out(self, name: str, port: str):
        return self.owners[name].GetOutputPort(port)

    def inp(self, name: str, port: str):
        return self.owners[name].GetInputPort(port)

    def connect(self, src: tuple[str, str], dst: tuple[str, str]) -> None:
        self.builder.Connect(self.out(*src), self.inp(*dst))


def logged_signals(system, full: bool) -> tuple[str, ...]:
    """The signals ``system`` declares for the log."""
    return tuple(getattr(system, "LOGGED", ())) + (tuple(getattr(system, "LOGGED_FULL", ())) if full else ())


def add_logging(blocks: Blocks, period: float, full: bool = False, extra: dict | None = None,
                ports: dict | None = None) -> TickLogger:
    """One TickLogger recording, at ``period``, every signal the blocks declare (``extra``: name -> more signals;
    ``ports``: channel name -> an output port of a system that is not a block, e.g. the plant's). The signals reach it
    through one C++ Multiplexer, so a tick costs one Python input evaluation."""
    sizes, sources = {}, []
    for key, port in (ports or {}).items():
        sizes[key] = port.size()
        sources.append(port)
    for name, system in blocks.systems.items():
        for signal in logged_signals(system, full) + tuple((extra or {}).get(name, ())):
            key = f"{name}.{signal}"
            if key in sizes:
                continue
            port = blocks.out(name, signal)
            sizes[key] = port.size()
            sources.append(port)
    builder = blocks.builder
    mux = builder.AddNamedSystem("log_signals", Multiplexer(list(sizes.values())))
    for i, port in enumerate(sources):
        builder.Connect(port, mux.get_input_port(i))
    logger = builder.AddNamedSystem("logger", TickLogger(sizes, period))
    builder.Connect(mux.get_output_port(0), logger.get_input_port())
    return logger


def collect_log(logger: TickLogger, meta: dict, context=None) -> Log:
    """The logger's rows (of the simulation ``context`` belongs to, when given) as a Log."""
    time, channels = logger.data(context)
    return Log(time=time, channels=channels, meta=meta)


def run_meta(cfg: ScenarioConfig, kind: str, robot=None) -> dict:
    """What a log records besides its channels: the resolved config, versions, the sole CoP region (and with
    ``robot``, a lomanip.robot.Robot, its actuators' joints and effort limits, in the order of ``plant.actuation``)."""
    extra = {} if robot is None else {"actuators": {
        "joints": list(robot.joint_names),
        "effort_limits": [robot.plant.get_joint_actuator(i).effort_limit()
                          for i in robot.plant.GetJointActuatorIndices(robot.instance)],
    }}
    return extra | {
        "kind": kind,
        "description": cfg.description,
        "config": dump_scenario(cfg),
        "versions": versions(load_robot_model(cfg.robot.name).urdf.distribution),
        "sole": {"half_length": cfg.robot.sole_half_length, "half_width": cfg.robot.sole_half_width},
    }
