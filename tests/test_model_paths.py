"""Model files outside the package: a robot or object model given by a path (relative to the scenario file that
gives it, or to the current directory on ``--set``), or by a name in the folders of ``$LOMANIP_MODEL_PATH``; and a
robot's URDF beside its model file. Paths inside a model never leave its distribution or its folder."""

import json
import shutil
from pathlib import Path

import pytest
import yaml

from lomanip.cli import main
from lomanip.config import MODELS_DIR
from lomanip.config.paths import MODEL_PATH_ENV, find_model, model_dirs
from lomanip.logs import Log
from lomanip.resolve import load_resolved
from lomanip.robot import load_robot_model, urdf_mass, urdf_path
from robot_acceptance import check_stand, skip_unless_installed


@pytest.mark.slow
@skip_unless_installed("g1")
def test_a_robot_model_file_outside_the_package_runs_stand(tmp_path, monkeypatch, capfd):
    """A copy of models/g1.yaml in a temporary folder, named by its path: ``lomanip run stand`` stands the G1 10 s
    (the robot acceptance's stand check), and config.yaml records the file and the G1's mass."""
    mine = tmp_path / "robots" / "my_g1.yaml"
    mine.parent.mkdir()
    shutil.copy(MODELS_DIR / "g1.yaml", mine)
    monkeypatch.chdir(tmp_path)
    assert main(["run", "stand", "--set", "robot.name=robots/my_g1.yaml", "--out", "run", "--no-plot", "--quiet"]) == 0
    capfd.readouterr()
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    check_stand(Log.load(tmp_path / "run" / "log.npz"), metrics)
    config = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())
    assert config["robot"]["name"] == str(mine)  # absolute: the run folder can be read from anywhere
    g1_mass = urdf_mass(load_robot_model("g1"))
    assert 30.0 < g1_mass < 40.0 and config["robot"]["mass"] == pytest.approx(g1_mass, abs=1e-9)


def test_a_scenario_files_model_paths_are_relative_to_its_folder(tmp_path, monkeypatch):
    """A scenario in one folder extends one in another; each names a model file beside itself. Each path is taken
    from the folder of the file that gives it, wherever the command runs."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    shutil.copy(MODELS_DIR / "jvrc1.yaml", tmp_path / "a" / "robot.yaml")
    shutil.copy(MODELS_DIR / "cart.yaml", tmp_path / "b" / "trolley.yaml")
    (tmp_path / "a" / "base.yaml").write_text("base: cart_pushing\nrobot: {name: robot.yaml}\n")
    (tmp_path / "b" / "top.yaml").write_text("base: ../a/base.yaml\nobject: {model: ./trolley.yaml}\n")
    monkeypatch.chdir(tmp_path / "a")  # neither file's folder
    cfg = load_resolved(tmp_path / "b" / "top.yaml")
    assert cfg.robot.name == str(tmp_path / "a" / "robot.yaml")
    assert cfg.object.model == str(tmp_path / "b" / "trolley.yaml")
    assert cfg.robot.mass == pytest.approx(urdf_mass(load_robot_model("jvrc1")))


def test_a_set_model_path_is_relative_to_the_current_directory(tmp_path, monkeypatch):
    shutil.copy(MODELS_DIR / "cart.yaml", tmp_path / "trolley.yaml")
    monkeypatch.chdir(tmp_path)
    cfg = load_resolved("cart_pushing", ["object.model=trolley.yaml"])
    assert cfg.object.model == str(tmp_path / "trolley.yaml")


def test_the_model_search_path_comes_before_the_package(tmp_path, monkeypatch):
    """``$LOMANIP_MODEL_PATH`` folders are searched in order, then models/: a user's ``jvrc1.yaml`` shadows the
    package's, and a name only the user has is found."""
    first, second = tmp_path / "first", tmp_path / "second"
    first.mkdir()
    second.mkdir()
    data = yaml.safe_load((MODELS_DIR / "jvrc1.yaml").read_text())
    data["standing"]["com_height"] = 0.8  # distinguishable from the package's 0.825 m
    (first / "jvrc1.yaml").write_text(yaml.safe_dump(data))
    shutil.copy(MODELS_DIR / "jvrc1.yaml", second / "heavy_jvrc.yaml")
    monkeypatch.setenv(MODEL_PATH_ENV, f"{first}:{second}")
    assert model_dirs() == [first, second, MODELS_DIR]
    assert find_model("jvrc1") == first / "jvrc1.yaml"
    assert find_model("heavy_jvrc") == second / "heavy_jvrc.yaml"
    assert find_model("cart") == MODELS_DIR / "cart.yaml"
    shadowed = load_resolved("stand")
    assert shadowed.plan.com_height == pytest.approx(0.8)
    assert shadowed.robot.name == str(first / "jvrc1.yaml")  # the resolved scenario says which file it used
    mine = load_resolved("carry_box", ["robot.name=heavy_jvrc"])
    assert mine.plan.com_height == pytest.approx(0.825) and mine.robot.name == str(second / "heavy_jvrc.yaml")
    assert mine.object.model == ""  # the box's model is the package's: the name stays
    monkeypatch.delenv(MODEL_PATH_ENV)
    assert find_model("heavy_jvrc") is None


def test_a_urdf_beside_its_model_file(tmp_path):
    """``urdf.file``: a robot without a Python distribution brings its URDF in its model file's folder."""
    src = urdf_path(load_robot_model("jvrc1"))
    (tmp_path / "urdf").mkdir()
    shutil.copy(src, tmp_path / "urdf" / "robot.urdf")
    data = yaml.safe_load((MODELS_DIR / "jvrc1.yaml").read_text())
    data["urdf"] = {"file": "urdf/robot.urdf"}
    (tmp_path / "mine.yaml").write_text(yaml.safe_dump(data))
    model = load_robot_model(str(tmp_path / "mine.yaml"))
    assert urdf_path(model) == tmp_path / "urdf" / "robot.urdf"
    assert urdf_mass(model) == pytest.approx(urdf_mass(load_robot_model("jvrc1")))


def test_a_symlink_cannot_lead_a_urdf_out_of_its_folder(tmp_path):
    from lomanip.config.schema import ConfigError

    outside = tmp_path / "outside.urdf"
    shutil.copy(urdf_path(load_robot_model("jvrc1")), outside)
    (tmp_path / "model").mkdir()
    (tmp_path / "model" / "robot.urdf").symlink_to(outside)
    data = yaml.safe_load((MODELS_DIR / "jvrc1.yaml").read_text())
    data["urdf"] = {"file": "robot.urdf"}
    (tmp_path / "model" / "linked.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="urdf.file: 'robot.urdf' leads out of the model file's folder"):
        urdf_path(load_robot_model(str(tmp_path / "model" / "linked.yaml")))


def test_model_names_are_listed_from_every_folder(tmp_path, monkeypatch, capfd):
    """The error for an unknown name lists the names of every model folder, and the variable that adds folders."""
    (tmp_path / "zz_robot.yaml").write_text("{}\n")
    monkeypatch.setenv(MODEL_PATH_ENV, str(tmp_path))
    assert main(["plan", "stand", "--set", "robot.name=nope"]) == 2
    err = capfd.readouterr().err
    assert "zz_robot" in err and "jvrc1" in err and MODEL_PATH_ENV in err
    assert Path(tmp_path).name in err  # the folder is named
