"""Scenario configs: every shipped YAML loads; every number has a finite range checked with its YAML path; bad
values, bad files and plans that cannot be followed fail naming the field; ``--set`` sets exactly one field."""

import copy
import dataclasses

import pytest

from lomanip.config import DIAGRAMS_DIR, ConfigError, load_scenario, resolve_scenario_path
from lomanip.config.models import RobotModel
from lomanip.config.loading import load_model
from lomanip.config.plan import SWING_PROFILES as SCHEMA_SWING_PROFILES
from lomanip.config.scenario import ScenarioConfig
from lomanip.config.schema import Range, undeclared_numeric_fields
from lomanip.footsteps import SWING_PROFILES
from lomanip.objects import KINDS
from lomanip.objects.box import BoxModel
from lomanip.objects.cart import CartModel
from lomanip.overrides import apply_overrides
from lomanip.resolve import load_resolved, resolve
from lomanip.robot import load_robot_model, urdf_mass


@pytest.mark.parametrize("path", sorted(DIAGRAMS_DIR.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenarios_load(path):
    cfg = load_scenario(path)
    assert cfg.description, f"{path.name} needs a one-line description"


def test_every_number_of_every_schema_has_a_finite_range():
    schemas = [ScenarioConfig, RobotModel] + [s for k in KINDS.values() for s in (k.model_schema, k.params_schema) if s]
    for schema in schemas:
        assert undeclared_numeric_fields(schema) == [], schema.__name__
    with pytest.raises(TypeError):
        Range(0.0, float("inf"))


def test_the_shipped_models_load_validated():
    assert load_model(RobotModel, "jvrc1").feet["left"].body
    assert load_model(CartModel, "cart").mass == 10.0 and load_model(BoxModel, "box").mass == 5.0


def test_the_schema_names_the_swing_profiles_the_footsteps_implement():
    assert set(SCHEMA_SWING_PROFILES) == set(SWING_PROFILES)


def test_defaults_are_valid_and_validation_does_not_change_them():
    cfg = ScenarioConfig()
    before = dataclasses.asdict(cfg)
    assert cfg.validate() is cfg and dataclasses.asdict(cfg) == before


@pytest.mark.parametrize(
    "yaml,match",
    [
        ("duration: -1", r"^duration: must be a finite number in \(0, 600\] s, got -1"),
        ("duration: .inf", r"^duration: must be a finite number"),
        ("robot: {mass: .nan}", r"^robot\.mass: must be a finite number in \[0, 1000\] kg"),
        ("robot: {mass: 0.5}", r"^robot\.mass: must be 0 \(from the model\) or in \[1, 1000\] kg"),
        ("pg: {kappa: zero}", r"pg\.kappa: must be one of \['model', 'one'\]"),
        ("pg: {R: 0}", r"pg\.R: must be a finite number in \[1e-12, 1000\]"),
        ("pg: {horizon: 0.01}", r"pg\.horizon: must be >= 10 controller\.period = 0\.02 s"),
        ("plan: {footsteps: {kind: hop}}", r"plan\.footsteps\.kind: must be one of"),
        ("plan: {footsteps: {double_support_ratio: 1.5}}", r"double_support_ratio: must be a finite number in \(0, 1\)"),
        ("plan: {footsteps: {step_duration: .inf}}", r"plan\.footsteps\.step_duration: must be a finite number in "
                                                      r"\[0\.1, 10\] s"),
        ("plan: {footsteps: {swing_window: [0.8, 0.2]}}", r"plan\.footsteps\.swing_window: must be \[start, end\]"),
        ("plan: {footsteps: {swing_profile: linear}}", r"swing_profile: must be one of \['cubic', 'quintic'\]"),
        ("plan: {footsteps: {num_steps: 1.5}}", r"^plan\.footsteps\.num_steps: expected an integer, got 1\.5"),
        ("plan: {footsteps: {steps: [{foot: left}, {foot: middle}]}}", r"plan\.footsteps\.steps\[1\]\.foot"),
        ("plan: {footsteps: {segments: [[0.1, 0, 0], [0.1, 0]]}}", r"plan\.footsteps\.segments\[1\]: must be 3 numbers"),
        ("plan: {footsteps: {limits: {min_width: 0.3, nominal_width: 0.21}}}", r"plan\.footsteps\.limits\.min_width: must be <= "
                                                          r"nominal_width"),
        ("plan: {footsteps: {zmp_inward_offset: 0.05}}\nrobot: {sole_half_width: 0.04}", r"plan\.footsteps\.zmp_inward_offset: must be < "
                                                         r"robot\.sole_half_width"),
        ("plan: {left_hand: {position: [0, 1]}}", r"plan\.left_hand\.position: must be a list of 3 numbers"),
        ("plan: {left_hand: {position: [0, 1, .inf]}}", r"plan\.left_hand\.position\[2\]: must be a finite number"),
        (
            "plan: {right_hand: {reference: {levels: [{time: 2, ramp: 1}, {time: 2.5}]}}}",
            r"plan\.right_hand\.reference\.levels\[1\]\.time: must be >= the previous level's end 3 s",
        ),
        ("plan: {right_hand: {disturbance: {sinusoids: [{period: 0}]}}}",
         r"plan\.right_hand\.disturbance\.sinusoids\[0\]\.period"),
        ("qp: {cost_point: toe}", r"qp\.cost_point: must be one of \['sole', 'ankle'\]"),
        ("damping: {cop_admittance: 1}", r"damping\.cop_admittance: must be a finite number in \[0, 0\.1\]"),
        ("hand_impedance: {mass: [1, 2, 3]}", r"hand_impedance\.mass: must be a list of 6 numbers"),
        ("ik: {velocity_limit_scale: 0}", r"ik\.velocity_limit_scale: must be a finite number in \(0, 1\]"),
        ("st: {gamma_limit: -0.1}", r"st\.gamma_limit"),
        ("sim: {time_step: 0.0015}", r"sim\.time_step: must divide controller\.period = 0\.002 s"),
        ("sim: {floor_friction: .inf}", r"sim\.floor_friction: must be a finite number in \(0, 10\]"),
        ("sim: {loads: [{point: [0, 0, 100]}]}", r"sim\.loads\[0\]\.point\[2\]"),
        ("controller: {period: 0.0005}\nsim: {time_step: 0.0005}\nduration: 200", r"duration: must be <= 300000 controller ticks"),
        ("analysis: {force_phases: [{name: a, start: 3, end: 2}]}", r"analysis\.force_phases\[0\]: needs start < end"),
        ("object: {kind: cart, waypoints: [[0, 0, 0, 0], [-1, 0, 0, 0]]}", r"object\.waypoints\[1\]\[0\]: must be a finite"),
        ("object: {kind: cart, waypoints: [[1, 0, 0, 0], [1, 1, 0, 0]]}", r"object\.waypoints\[1\]\[0\]: times must "
                                                                           r"increase"),
        ("object: {model: ../models/cart}", r"object\.model: must name a model file \(a path to an existing \.yaml file\)"),
        ("object: {actual: {friction: 2.5}}", r"object\.actual\.friction: must be a finite number in \[0, 2\]"),
        ("plan: {left_hand: {frame: pelvis}}", r"plan\.left_hand\.frame: must be one of \['world', 'midpoint', 'object'\]"),
        ("robot: {name: nobody}", r"robot\.name: must name a model file in models/"),
        ("pg: {dt: 0.005}", r"^pg\.dt: unknown field \(it is controller\.period now\)"),
        ("pg: {horizon: 2.0, bogus: 1}", r"^pg\.bogus: unknown field; pg has \['horizon'"),
        ("pg: {horizon: fast}", r"^pg\.horizon: expected a number, got 'fast'"),
        ("plan: {midpoint: 1}", r"^plan\.midpoint: expected a list of numbers, got 1"),
        ("description: 3", r"^description: expected a string, got 3"),
        ("sim: {loads: {body: PELVIS_S}}", r"^sim\.loads: expected a list of sections"),
        ("duration: [1, 2", r"YAML syntax error at line 1"),
        ("- a\n- b", r"must be a YAML mapping of fields, got a list"),
    ],
)
def test_bad_values_are_rejected_naming_the_field(yaml, match):
    with pytest.raises(ConfigError, match=match):
        load_scenario(data=yaml)


def test_a_bad_file_is_named(tmp_path):
    with pytest.raises(ConfigError, match=r"nope\.yaml: no such file"):
        load_scenario(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(b"duration: \xff\xfe\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: cannot be read"):
        load_scenario(bad)
    (tmp_path / "dir.yaml").mkdir()
    with pytest.raises(ConfigError, match=r"dir\.yaml: not a file"):
        resolve_scenario_path(str(tmp_path / "dir.yaml"))
    with pytest.raises(ConfigError, match="unknown scenario 'nope'"):
        resolve_scenario_path("nope")


def test_overrides_set_one_field_each():
    cfg = load_scenario(resolve_scenario_path("plan_demo"))
    out = apply_overrides(cfg, ["pg.kappa=one", "plan.left_hand.position=[0.1, 0.2, 0.9]", "duration=3",
                                "pg.R=1e-7", "description=a: b, c"])
    assert out.pg.kappa == "one" and out.plan.left_hand.position == [0.1, 0.2, 0.9] and out.duration == 3.0
    assert out.pg.R == 1e-7 and out.description == "a: b, c"
    assert cfg.pg.kappa == "model" and cfg.duration != 3.0  # the original is untouched
    # everything else is as it was
    assert dataclasses.replace(out, description=cfg.description, duration=cfg.duration, pg=cfg.pg,
                               plan=dataclasses.replace(out.plan, left_hand=cfg.plan.left_hand)) == cfg
    cart = load_scenario(resolve_scenario_path("cart_pushing"))
    out = apply_overrides(cart, ["floor.regions[1].friction=0.3", "object.waypoints[2][0]=16.5", "object.actual.mass=20"])
    assert out.floor.regions[1].friction == 0.3 and out.object.waypoints[2][0] == 16.5 and out.object.actual.mass == 20
    assert out.floor.regions[0] == cart.floor.regions[0] and cart.object.actual.mass is None


def test_overrides_add_or_replace_a_mappings_entry():
    """``--set SECTION.MAPPING.KEY=VALUE`` sets that entry alone (the others kept); the mapping's own rules (its
    value type, the kind's allowed keys) still apply."""
    bobbin = load_scenario(resolve_scenario_path("bobbin_rolling"))
    out = apply_overrides(bobbin, ["object.params.flange_radius=0.7", "object.params.core_radius=0.2"])
    assert out.object.params == {**bobbin.object.params, "flange_radius": 0.7, "core_radius": 0.2}
    assert "flange_radius" not in bobbin.object.params
    with pytest.raises(ConfigError, match=r"object\.params\.flange_radius: expected a number, got 'wide'"):
        apply_overrides(bobbin, ["object.params.flange_radius=wide"])
    with pytest.raises(ConfigError, match=r"object\.params has no entry 'flange_radius'"):
        apply_overrides(bobbin, ["object.params.flange_radius.x=1"])


@pytest.mark.parametrize("item,match", [
    ("st.k_p=1.5, k_i: 7", r"--set st\.k_p=1\.5, k_i: 7: st\.k_p: expected a number, got \{'1\.5, k_i': 7\}"),
    ("pg.kapa=one", r"unknown key 'kapa' in pg; allowed: \['horizon'"),
    ("pg.hand_wrenches=maybe", r"pg\.hand_wrenches: must be one of \['use', 'ignore'\]"),
    ("plan.midpoint=1", r"--set plan\.midpoint=1: plan\.midpoint: expected a list of numbers, got 1"),
    ("robot.mass=.inf", r"robot\.mass: must be a finite number"),
    ("st.force_error_compensation=maybe", r"expected true or false"),
    ("plan.footsteps=3", r"--set plan\.footsteps: is a section; set one of its fields"),
    ("plan.footsteps.num_steps=2.5", r"expected an integer, got 2\.5"),
    ("st.k_p=[1", r"not one YAML value"),
    ("controller.period", r"expected KEY=VALUE"),
    ("controller..period=1", r"'' is not a field name"),
    ("controller.period[0]=1", r"controller\.period is not a list"),
    ("floor.regions[5].friction=0.1", r"floor\.regions has 3 entries, no \[5\]"),
    ("sim.loads=[{body: PELVIS_S, pint: [0, 0, 0]}]", r"sim\.loads\[0\]\.pint: unknown field"),
])
def test_bad_overrides_name_the_key(item, match):
    cfg = load_scenario(resolve_scenario_path("cart_pushing"))
    with pytest.raises(ConfigError, match=match):
        apply_overrides(cfg, [item])


def test_robot_dependent_fields_take_the_robot_models_values_and_are_checked_then():
    given = load_scenario(data="description: x")
    kept = copy.deepcopy(given)
    cfg = resolve(given)
    assert given == kept  # resolution is pure: the config it was given is unchanged
    assert given.plan.com_height is None and given.robot.sole_half_width is None and given.robot.mass == 0.0
    model = load_robot_model(cfg.robot.name)
    stand = model.standing
    assert cfg.robot.name == "jvrc1" and cfg.robot.mass == urdf_mass(model) > 60.0
    assert cfg.plan.com_height == stand.com_height
    assert cfg.plan.footsteps.limits.nominal_width == stand.feet_width
    assert (cfg.robot.sole_half_length, cfg.robot.sole_half_width) == (stand.sole_half_length, stand.sole_half_width)
    assert cfg.st.zmp_lag_rho == model.zmp_lag_rho(cfg.controller.period) > 0.0
    assert resolve(cfg) == cfg  # a resolved scenario resolves to itself
    bad = load_scenario(data="plan: {footsteps: {zmp_inward_offset: 0.05}}")  # nothing to compare it with yet
    with pytest.raises(ConfigError, match=r"plan\.footsteps\.zmp_inward_offset: must be < robot\.sole_half_width"):
        resolve(bad)


def test_a_scenario_extends_its_base(tmp_path):
    """``base: NAME``: the base's fields with the file's on top, mappings merged key by key, other values replaced."""
    child = tmp_path / "child.yaml"
    child.write_text("base: test_case_1\nrobot: {name: g1}\nplan: {hand_force_scale: 0.5, footsteps: {num_steps: 3}}\n")
    cfg = load_scenario(child)
    base = load_scenario(resolve_scenario_path("test_case_1"))
    assert cfg.robot.name == "g1" and cfg.plan.hand_force_scale == 0.5
    assert cfg.plan.footsteps.num_steps == 3
    assert cfg.plan.footsteps.step_duration == base.plan.footsteps.step_duration  # merged, not replaced
    assert cfg.plan.left_hand == base.plan.left_hand and cfg.analysis == base.analysis
    grand = tmp_path / "grand.yaml"
    grand.write_text(f"base: {child}\nduration: 5.0\n")
    assert load_scenario(grand).robot.name == "g1" and load_scenario(grand).duration == 5.0
    loop = tmp_path / "loop.yaml"
    loop.write_text(f"base: {loop}\n")
    with pytest.raises(ConfigError, match=r"base: .* extends itself"):
        load_scenario(loop)
    with pytest.raises(ConfigError, match=r"unknown scenario 'nope'"):
        load_scenario(data="base: nope")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.yaml").write_text("base: stand\nduration: 3.0\n")
    (tmp_path / "sub" / "rel.yaml").write_text("base: b.yaml\nrobot: {name: talos}\n")  # beside the extending file
    rel = load_scenario(tmp_path / "sub" / "rel.yaml")
    assert (rel.duration, rel.robot.name) == (3.0, "talos")
    (tmp_path / "sub" / "broken.yaml").write_text("base: stand\ncontroller: {period: 7}\n")
    (tmp_path / "sub" / "on_broken.yaml").write_text("base: broken.yaml\n")
    with pytest.raises(ConfigError, match=r"on_broken\.yaml: base: .*broken\.yaml: controller\.period: must be"):
        load_scenario(tmp_path / "sub" / "on_broken.yaml")
    typo = tmp_path / "typo.yaml"
    typo.write_text("base: stand\nplan: {com_hieght: 0.7}\n")
    with pytest.raises(ConfigError, match=r"typo\.yaml: plan\.com_hieght: unknown field"):
        load_scenario(typo)


def test_set_robot_name_moves_a_scenario_to_that_robot():
    cfg = load_resolved("step_in_place", ["robot.name=g1"])
    stand = load_robot_model("g1").standing
    assert cfg.plan.com_height == stand.com_height != load_robot_model("jvrc1").standing.com_height
    assert cfg.plan.footsteps.limits.nominal_width == stand.feet_width
    assert cfg.plan.footsteps.zmp_inward_offset == stand.zmp_inward_offset
    assert cfg.robot.sole_half_width == stand.sole_half_width
