"""Bad object input through the command line (tests/cli_contract.py): a field the object's kind does not use, an
inertia that is not a body's, a body too light or small for its grasp, a bobbin that cannot be built, a cart with no
floor under it, a cart turning faster than the feet can follow. Each exits 2 with one line naming the field (or the
file) and writes nothing."""

import pytest
import yaml

from cli_contract import assert_refused, write_files
from lomanip.config import MODELS_DIR

CART = "[2, 0.65, 0, 0], [4, 0.78, 0, 0]"


def _model(name: str, **changes) -> str:
    data = yaml.safe_load((MODELS_DIR / f"{name}.yaml").read_text())
    data.update(changes)
    return yaml.safe_dump(data)


FILES = {
    "bobbin_core_model.yaml": _model("bobbin", core_radius=0.7),  # wider than its 0.55 m flanges
    "cart_grasp_model.yaml": _model("cart", grasp_points=[[-0.35, 0.3, 1.2], [-0.35, -0.3, 1.0]]),  # above the bar
    "cart_grasp.yaml": f"description: x\nobject: {{kind: cart, model: cart_grasp_model.yaml, waypoints: [{CART}]}}\n",
    "bobbin_core.yaml": ("description: x\nobject: {kind: bobbin, model: bobbin_core_model.yaml, follow_distance: 0.9, "
                         "waypoints: [[2, 0.9, 0, 0], [4, 1.0, 0, 0]]}\n"),
    "bobbin_params.yaml": ("description: x\nobject: {kind: bobbin, follow_distance: 0.9, params: {core_radius: 0.6}, "
                           "waypoints: [[2, 0.9, 0, 0], [4, 1.0, 0, 0]]}\n"),
    "cart_no_region.yaml": (f"description: x\nobject: {{kind: cart, waypoints: [{CART}]}}\n"
                            "floor: {regions: [{name: far, center: [10.0, 0.0], size: [2.0, 2.0], friction: 0.1}]}\n"),
    # a diagonal that passes Ixx + Iyy >= Izz, principal moments [0.1, 0.1, 2.8] that do not
    "box_products.yaml": "description: x\nobject: {kind: box, actual: {inertia: [1, 1, 1, 0.9, 0.9, 0.9]}}\n",
    "none_waypoints.yaml": f"description: x\nobject: {{waypoints: [{CART}]}}\n",
}

# (id, argv, what the one line must name)
CASES = [
    # every field given takes effect or is refused
    ("obj-bobbin-size", ["run", "bobbin_rolling", "--set", "object.actual.size=[1, 1, 1]"],
     "object.actual.size: a bobbin does not use it"),
    ("obj-box-expected-friction", ["run", "carry_box", "--set", "object.expected.friction=0.3"],
     "object.expected.friction: a box does not use it"),
    ("obj-cart-expected-inertia", ["run", "cart_pushing", "--set", "object.expected.inertia=[1, 1, 1, 0, 0, 0]"],
     "object.expected.inertia: a cart does not use it"),
    ("obj-box-waypoints", ["run", "carry_box", "--set", "object.waypoints=[[0, 0, 0, 0], [1, 1, 0, 0]]"],
     "object.waypoints: a box does not use it"),
    ("obj-cart-offset", ["plan", "cart_pushing", "--set", "object.offset=[0.5, 0, 1, 0, 0, 0]"],
     "object.offset: a cart does not use it"),
    ("obj-bobbin-force-ramp", ["run", "bobbin_rolling", "--set", "object.force_ramp=2"],
     "object.force_ramp: a bobbin does not use it"),
    ("obj-none-mass", ["run", "stand", "--set", "object.actual.mass=5"],
     "object.actual.mass: there is no object to use it"),
    ("obj-none-waypoints", ["plan", "y/none_waypoints.yaml"], "object.waypoints: there is no object to use it"),
    ("obj-bobbin-unknown-param", ["plan", "bobbin_rolling", "--set", "object.params={radius: 0.5}"],
     "object.params.radius: unknown field"),
    # inertia, mass and size: a body Drake accepts, that the grasp holds stably
    ("obj-inertia-triangle", ["run", "carry_box", "--set", "object.actual.inertia=[1, 1, 10, 0, 0, 0]"],
     "object.actual.inertia: must satisfy the triangle inequality"),
    ("obj-inertia-negative", ["plan", "carry_box", "--set", "object.actual.inertia=[-1, 1, 1, 0, 0, 0]"],
     "object.actual.inertia: must be positive definite"),
    ("obj-inertia-products", ["run", "y/box_products.yaml"], "object.actual.inertia: must satisfy the triangle"),
    ("obj-box-nanometre", ["run", "carry_box", "--set", "object.actual.size=[1e-9, 1e-9, 1e-9]"],
     "object.actual.size: grasp point 0 [0, 0.2, 0] must be on the surface of the [1e-09, 1e-09, 1e-09] m box"),
    ("obj-box-tiny-inertia", ["plan", "carry_box", "--set", "object.actual.inertia=[0.002, 0.002, 0.002, 0, 0, 0]"],
     "object.actual.inertia: the grasp cannot hold this box stably: on its smallest principal inertia 0.002 kg m^2"),
    ("obj-box-feather", ["run", "carry_box", "--set", "object.actual.mass=0.01"],
     "object.actual.mass: the grasp cannot hold this box stably"),
    ("obj-box-grasp-off", ["run", "carry_box", "--set", "object.actual.size=[0.3, 0.2, 0.3]"],
     "object.actual.size: grasp point 0 [0, 0.2, 0] must be on the surface"),
    ("obj-cart-com-outside", ["run", "cart_pushing", "--set", "object.actual.com=[2, 0, 0.3]"],
     "object.actual.com: the CoM must lie inside the cart's box (the model's box_center, the size): point 0 "
     "[2, 0, 0.3] is 1.150 m outside"),
    # a bobbin that can be built
    ("obj-bobbin-core", ["plan", "bobbin_rolling", "--set", "object.params={core_radius: 0.6}"],
     "object.params.core_radius: must be less than flange_radius 0.55 m"),
    ("obj-bobbin-core-file", ["run", "y/bobbin_params.yaml"], "object.params.core_radius: must be less than"),
    ("obj-bobbin-model-core", ["run", "y/bobbin_core.yaml"], "bobbin_core_model.yaml: core_radius: must be less than"),
    ("obj-bobbin-flanges-overlap", ["plan", "bobbin_rolling", "--set", "object.params={flange_thickness: 0.5}"],
     "object.params.flange_thickness: must be less than flange_spacing"),
    ("obj-bobbin-rims-past-handles", ["run", "bobbin_rolling", "--set", "object.params={flange_radius: 0.8}"],
     "object.params.flange_radius: must be less than the handles' distance 0.750 m"),
    ("obj-bobbin-flange-range", ["plan", "bobbin_rolling", "--set", "object.params={flange_radius: 3}"],
     "object.params.flange_radius: must be a finite number in [0.05, 2] m"),
    ("obj-cart-model-grasp", ["plan", "y/cart_grasp.yaml"],
     "cart_grasp_model.yaml: grasp_points: must be on the handle bar (handle_center, handle_length, handle_radius): "
     "point 0 [-0.35, 0.3, 1.2] is 0.185 m outside"),
    # a floor under the cart
    ("obj-cart-no-region", ["run", "y/cart_no_region.yaml"],
     "floor.regions: no floor region or terrain under the cart's floor contact 0 at [0.68, 0.37] m when the cart is "
     "at [x, y, yaw_deg] [0.65, 0.0, 0.0] (t = 0 s)"),
    ("obj-cart-region-moved", ["run", "cart_pushing", "--set", "floor.regions[0].center=[5, 5]"], "floor.regions: no"),
    ("obj-cart-off-the-end", ["plan", "cart_pushing", "--set", "object.waypoints=[[2, 0.65, 0, 0], [40, 5.5, 0, 0]]"],
     "floor.regions: no floor region or terrain under the cart's floor contact 2 at [5.504, 0.37] m"),
    # turning: whole turns are turns, the error names the waypoint with its rate and the feet's
    ("obj-cart-two-turns", ["plan", "cart_pushing", "--set", "object.waypoints=[[2, 0.65, 0, 0], [4, 0.65, 0, 720]]"],
     "object.waypoints[1]: the cart moves too fast for the feet to follow (up to 0 m/s and 540 deg/s from waypoint 0; "
     "the feet follow at most 0.15 m/s and 12.5 deg/s)"),
    ("obj-cart-380", ["run", "cart_pushing", "--set", "object.waypoints=[[2, 0.65, 0, 0], [4, 0.65, 0, 380]]"],
     "object.waypoints[1]: the cart moves too fast for the feet to follow (up to 0 m/s and 285 deg/s"),
    ("obj-cart-20", ["plan", "cart_pushing", "--set", "object.waypoints=[[2, 0.65, 0, 0], [4, 0.65, 0, 20]]"],
     "object.waypoints[1]: the cart moves too fast for the feet to follow (up to 0 m/s and 15 deg/s"),
    ("obj-cart-starts-turned", ["run", "cart_pushing", "--set",
                                "object.waypoints=[[2, 0.65, 0, 380], [4, 0.65, 0, 400]]"],
     "object.waypoints[1]: the cart moves too fast"),
]


@pytest.fixture(scope="module")
def objdir(tmp_path_factory):
    """A folder with the scenario and model files of the cases."""
    root = tmp_path_factory.mktemp("cli_objects")
    write_files(root / "y", FILES)
    return root


@pytest.mark.parametrize("argv,names", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_object_input_exits_2_with_one_line_and_touches_nothing(objdir, argv, names, capfd):
    assert_refused(objdir, argv, names, capfd)
