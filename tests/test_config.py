"""Scenario configs: every shipped YAML loads; bad values and --set keys fail naming the field."""

import pytest

from lomanip.config import DIAGRAMS_DIR, ConfigError, load_scenario, resolve_scenario_path
from lomanip.overrides import apply_overrides


@pytest.mark.parametrize("path", sorted(DIAGRAMS_DIR.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenarios_load(path):
    cfg = load_scenario(path)
    assert cfg.description, f"{path.name} needs a one-line description"


@pytest.mark.parametrize(
    "yaml,match",
    [
        ("duration: -1", r"^duration: must be > 0"),
        ("pg: {kappa: zero}", r"pg\.kappa: must be 'model' or 'one'"),
        ("pg: {R: 0}", r"pg\.R: must be > 0"),
        ("plan: {footsteps: {kind: hop}}", r"plan\.footsteps\.kind: must be one of"),
        ("plan: {footsteps: {double_support_ratio: 1.5}}", r"double_support_ratio: must be in \(0, 1\)"),
        ("plan: {footsteps: {swing_window: [0.8, 0.2]}}", r"plan\.footsteps\.swing_window: must be \[start, end\]"),
        ("plan: {footsteps: {swing_profile: linear}}", r"plan\.footsteps\.swing_profile: must be one of \['cubic', 'quintic'\]"),
        ("plan: {left_hand: {position: [0, 1]}}", r"plan\.left_hand\.position: must be 3 finite numbers"),
        (
            "plan: {right_hand: {reference: {levels: [{time: 2, ramp: 1}, {time: 2.5}]}}}",
            r"plan\.right_hand\.reference\.levels\[1\]\.time",
        ),
        ("qp: {cost_point: toe}", r"qp\.cost_point: must be 'sole' or 'ankle'"),
        ("pg: {horizon: 2.0, bogus: 1}", r"bogus"),
        ("pg: {horizon: fast}", r"could not convert"),
    ],
)
def test_bad_values_are_rejected_naming_the_field(yaml, match):
    with pytest.raises(ConfigError, match=match):
        load_scenario(data=yaml)


def test_overrides():
    cfg = load_scenario(resolve_scenario_path("plan_demo"))
    out = apply_overrides(cfg, ["pg.kappa=one", "plan.left_hand.position=[0.1, 0.2, 0.9]", "duration=3"])
    assert out.pg.kappa == "one" and out.plan.left_hand.position == [0.1, 0.2, 0.9] and out.duration == 3.0
    assert cfg.pg.kappa == "model"  # the original is untouched
    with pytest.raises(ConfigError, match=r"unknown key 'kapa' in pg; allowed: \['dt'"):
        apply_overrides(cfg, ["pg.kapa=one"])
    with pytest.raises(ConfigError, match=r"pg\.hand_wrenches: must be 'use' or 'ignore'"):
        apply_overrides(cfg, ["pg.hand_wrenches=maybe"])
    with pytest.raises(ConfigError, match="unknown scenario 'nope'"):
        resolve_scenario_path("nope")
