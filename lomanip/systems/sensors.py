"""ForceTorqueSensor: 6-axis force/torque readings from the plant's joint reaction forces.

For a weld joint J with parent P and child C, Drake's ``get_reaction_forces_output_port()`` gives F_CJc_Jc: the spatial
force the parent applies on the child at the child's joint frame Jc, expressed in Jc. The sensor convention is the
wrench the *environment* applies on the robot through the sensor, i.e. on the child side: for the massless sensor
links carrying the sole contact or the hand loads, that is -F_CJc_Jc (what acts on the child is balanced by what the
parent applies). A foot sensor reads the ground reaction on the foot; a wrist sensor the load on the hand.

Output ports: one per sensor, ``<name>`` 6 = (torque, force) in the sensor (child joint) frame, about its origin. All
sensors are read from one evaluation of the reaction forces.
"""

from __future__ import annotations

from lomanip.systems.block import Block


class ForceTorqueSensor(Block):
    def __init__(self, plant, joints: dict):
        """``joints``: sensor name -> weld Joint of ``plant`` whose child link is the sensor link."""
        super().__init__()
        self.declare(outputs={name: 6 for name in joints}, depends=("inputs",), views={"outputs": "array"},
                     abstract_inputs={"reaction_forces": plant.get_reaction_forces_output_port().Allocate()})
        self._reactions = self.abstract_inputs["reaction_forces"]
        # each sensor's joint, and where its torque and force go in the outputs
        self._sensors = []
        for name, joint in joints.items():
            sl = self.output_layouts["outputs"][name]
            self._sensors.append((int(joint.index()), slice(sl.start, sl.start + 3), slice(sl.start + 3, sl.stop)))

    def calc(self, context, u, x, y):
        reactions = self._reactions.Eval(context)
        out = y.array
        for index, torque, force in self._sensors:
            F = reactions[index]
            out[torque] = -F.rotational()
            out[force] = -F.translational()
