"""Blocks of a diagram under one name each (the system's name, its log prefix and its label in the picture), wired by
signal name, and the logging of the signals each block declares (its class attributes ``LOGGED``, and
``LOGGED_FULL`` for ``sim.log: full``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Multiplexer

from lomanip.config.scenario import ScenarioConfig, dump_scenario
from lomanip.logs import Log, versions
from lomanip.robot.model import load_robot_model
from lomanip.systems.block import as_block
from lomanip.systems.logger import TickLogger


# names the builders give systems they add after the blocks (those added before are found in the builder)
RESERVED_NAMES = ("logger", "log_signals", "applied_forces")


@dataclass
class BlockSpec:
    """A block to add to a diagram: its ``name`` (its system's name, its log prefix, its label in the picture), its
    ``system`` (a ``lomanip.systems.block.Block``, or any Drake system with named ports), where each of its inputs
    comes from (``inputs`` {input port: "block.signal"}) and the inputs of other blocks it feeds instead of what fed
    them (``feeds`` {"block.input": "this block's output"}: e.g. an estimate the stabilizer reads in place of the
    estimator's)."""

    name: str
    system: object
    inputs: dict = field(default_factory=dict)
    feeds: dict = field(default_factory=dict)


class Blocks:
    """The named blocks of a diagram being built. ``add(name, system, inputs)`` adds a block (its face,
    ``as_block``) and says where its inputs come from, as "block.signal" (a signal of a block added before or after)
    or an OutputPort; ``wire`` says it for more inputs of a block (replacing what fed them); ``source(name, port)``
    names a signal of a system that is not a block (the plant's), e.g. "plant.robot_state"; ``connect()`` wires every
    input once all are added: an unknown signal, or an input of a block that nothing feeds, is an error naming it.
    ``systems[name]`` is a block's own system, ``faces[name]`` its named ports."""

    def __init__(self, builder: DiagramBuilder):
        self.builder = builder
        self.systems: dict = {}
        self.faces: dict = {}
        self._sources: dict = {}
        self._wires: dict[tuple[str, str], object] = {}

    def add(self, name: str, system, inputs: dict | None = None):
        if not name or "." in name or name in RESERVED_NAMES or self.builder.HasSubsystemNamed(name):
            raise ValueError(f"a block's name must be non-empty, without '.', and not a system's of the diagram "
                             f"({list(RESERVED_NAMES)}, the plant's, ...); got {name!r}")
        if name in self.faces:
            raise ValueError(f"a block named {name!r} is in the diagram already")
        face = as_block(name, system)
        self.builder.AddSystem(face)
        self.systems[name], self.faces[name] = system, face
        self.wire(name, inputs or {})
        return system

    def add_spec(self, spec: BlockSpec):
        """Add the block ``spec`` describes, with its inputs and the inputs it feeds."""
        self.add(spec.name, spec.system, spec.inputs)
        for target, signal in spec.feeds.items():
            block, _, port = target.partition(".")
            if block not in self.faces:
                raise ValueError(f"{spec.name}: feeds {target!r}: no block {block!r} (blocks: {sorted(self.faces)})")
            self.wire(block, {port: signal if "." in signal else f"{spec.name}.{signal}"})
        return spec.system

    def wire(self, block: str, inputs: dict) -> None:
        """The inputs of the block ``block``: {input port: "block.signal" or an OutputPort}, replacing what was to
        feed them."""
        for port, src in inputs.items():
            self._wires[(block, port)] = src

    def source(self, name: str, port) -> None:
        """Name ``port`` (an OutputPort of a system that is not a block) as the signal ``name``."""
        self._sources[name] = port

    def out(self, signal: str):
        """The output port of ``signal`` ("block.signal", or a name given to ``source``)."""
        if signal in self._sources:
            return self._sources[signal]
        block, _, name = signal.partition(".")
        face = self.faces.get(block)
        if face is None or not face.HasOutputPort(name):
            have = sorted(self.faces) if face is None else [face.get_output_port(i).get_name()
                                                            for i in range(face.num_output_ports())]
            raise ValueError(f"no signal {signal!r} in the diagram ({'blocks' if face is None else block}: {have})")
        return face.GetOutputPort(name)

    def inp(self, block: str, port: str):
        face = self.faces[block]
        if not face.HasInputPort(port):
            have = [face.get_input_port(i).get_name() for i in range(face.num_input_ports())]
            raise ValueError(f"block {block!r} has no input {port!r} (it has {have})")
        return face.GetInputPort(port)

    def connect(self) -> None:
        """Wire every input given to ``add`` and ``wire`` (once; called when every block is in). Every input of
        every block must then be fed."""
        for (block, port), src in self._wires.items():
            self.builder.Connect(src if not isinstance(src, str) else self.out(src), self.inp(block, port))
        self._wires.clear()
        loose = [f"{name}.{face.get_input_port(i).get_name()}" for name, face in self.faces.items()
                 for i in range(face.num_input_ports()) if not self.builder.IsConnectedOrExported(face.get_input_port(i))]
        if loose:
            raise ValueError(f"inputs that nothing feeds: {loose} (wire them: Blocks.add(name, system, inputs))")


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
            port = blocks.out(key)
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
