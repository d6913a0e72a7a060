"""lomanip.logs.Log: channels by block and signal, the structured accessors of the packed and per-limb channels, and
a log that survives copy, pickling and a save/load round trip."""

import copy
import pickle

import numpy as np
import pytest

from lomanip.layouts import FEET, HANDS, HAND_WRENCH_WIDTH, pack_hand_wrenches
from lomanip.logs import Log, LogBlock

N = 5


def small_log(with_hands: bool = False):
    """A log of every channel kind; with ``with_hands``, also the hand wrenches it packs (positions, moments,
    forces)."""
    rng = np.random.default_rng(0)
    t = np.arange(N) * 0.005
    positions, moments, forces = (rng.normal(size=(N, len(HANDS), 3)) for _ in range(3))
    ch = {
        "est.zmp": rng.normal(size=(N, 2)),
        "est.hand_wrenches": np.stack([pack_hand_wrenches(positions[k], moments[k], forces[k]) for k in range(N)]),
        "my_block.signal": rng.normal(size=(N, 1)),
        "nested.inner.value": rng.normal(size=(N, 3)),
    }
    for i, foot in enumerate(FEET):
        ch[f"ref.{foot}_foot_pose"] = np.full((N, 6), float(i))
        ch[f"est.{foot}_sole_pose"] = np.full((N, 6), 10.0 + i)
    for i, hand in enumerate(HANDS):
        ch[f"ref.{hand}_hand_wrench"] = np.tile(np.arange(6.0) + 100 * i, (N, 1))
        ch[f"ref.{hand}_hand_pose"] = np.full((N, 6), 20.0 + i)
    log = Log(time=t, channels=ch, meta={"kind": "closed_loop"})
    return (log, (positions, moments, forces)) if with_hands else log


def test_a_channel_by_block_and_signal_is_the_channel_by_name():
    log = small_log()
    assert log.est.zmp is log["est.zmp"]
    assert log.my_block.signal is log["my_block.signal"]  # any block, a user's too
    assert log.nested.inner.value is log["nested.inner.value"]
    assert isinstance(log.est, LogBlock) and log.block("est").zmp is log.est.zmp
    assert log.blocks == ["est", "my_block", "nested", "ref"]
    assert "zmp" in log.est.signals and "zmp" in dir(log.est) and "est" in dir(log)


def test_a_missing_block_or_signal_is_an_attribute_error_naming_what_the_log_has():
    log = small_log()
    with pytest.raises(AttributeError, match=r"no block 'pgg'; its blocks: \['est', 'my_block'"):
        log.pgg
    with pytest.raises(AttributeError, match=r"block 'est' has no signal 'zmpp'; its signals: \[.*'zmp'"):
        log.est.zmpp
    with pytest.raises(AttributeError, match="no block 'pg'"):
        log.block("pg")
    assert not hasattr(log, "__array__") and not hasattr(log.est, "__len__")
    with pytest.raises(KeyError, match="no channel 'est.zmpp'"):
        log["est.zmpp"]


def test_the_measured_hand_wrenches_unpack_per_hand():
    log, packed = small_log(with_hands=True)
    positions, moments, forces = log.hand_wrenches()
    for got, want in zip((positions, moments, forces), packed):
        assert got.shape == (N, len(HANDS), 3)
        np.testing.assert_array_equal(got, want)
    flat = log.est.hand_wrenches.reshape(N, len(HANDS), HAND_WRENCH_WIDTH)
    np.testing.assert_array_equal(forces, flat[:, :, 6:9])


def test_the_per_limb_channels_stack_in_the_layouts_order():
    log = small_log()
    moments, forces = log.planned_hand_wrenches()
    assert moments.shape == forces.shape == (N, len(HANDS), 3)
    for i, hand in enumerate(HANDS):
        np.testing.assert_array_equal(moments[:, i], log[f"ref.{hand}_hand_wrench"][:, :3])
        np.testing.assert_array_equal(forces[:, i], log[f"ref.{hand}_hand_wrench"][:, 3:])
        np.testing.assert_array_equal(log.hand_poses()[:, i], log[f"ref.{hand}_hand_pose"])
    for i, foot in enumerate(FEET):
        np.testing.assert_array_equal(log.foot_poses()[:, i], log[f"ref.{foot}_foot_pose"])
        np.testing.assert_array_equal(log.sole_poses()[:, i], log[f"est.{foot}_sole_pose"])
    with pytest.raises(AttributeError, match="has no signal 'left_foot_pose'"):
        log.foot_poses("est")


@pytest.mark.parametrize("clone", [copy.copy, copy.deepcopy, lambda x: pickle.loads(pickle.dumps(x))],
                         ids=["copy", "deepcopy", "pickle"])
def test_a_log_and_a_block_survive_copy_and_pickling(clone):
    log = small_log()
    other = clone(log)
    np.testing.assert_array_equal(other.est.zmp, log.est.zmp)
    assert other.meta == log.meta
    block = clone(log.est)
    np.testing.assert_array_equal(block.zmp, log.est.zmp)


def test_a_saved_log_reads_the_same(tmp_path):
    log = small_log()
    loaded = Log.load(log.save(tmp_path / "log.npz"))
    np.testing.assert_array_equal(loaded.ref.left_foot_pose, log.ref.left_foot_pose)
    np.testing.assert_array_equal(loaded.hand_wrenches()[2], log.hand_wrenches()[2])


def test_a_log_whose_channel_was_changed_after_it_was_written_is_refused(tmp_path):
    """The log records each channel's width when written: a file whose channel was cut later is a ConfigError
    naming it (plotting it once indexed past its columns: exit 1)."""
    from lomanip.config.schema import ConfigError

    path = small_log().save(tmp_path / "log.npz")
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["ch/nested.inner.value"] = arrays["ch/nested.inner.value"][:, :1]
    np.savez(path, **arrays)
    with pytest.raises(ConfigError, match=r"channel 'nested.inner.value' has 1 columns, but 3 when the log was"):
        Log.load(path)
