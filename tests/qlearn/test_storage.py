"""Saving and loading: round trip, bit-for-bit resume, atomic writes, corrupt and wrong files."""

import io
import json
import zipfile

import numpy as np
import pytest

from qlearn import Discretizer, ExponentialDecay, LinearDecay, QLearner, QTableFileError


def trained_agent(seed=0):
    agent = QLearner(
        (4, 3),
        2,
        alpha=0.3,
        gamma=0.95,
        epsilon=0.25,
        initial_value=0.5,
        seed=seed,
        action_names=["left", "right"],
        discretizer=Discretizer([0, 0], [1, 1], [4, 3]),
        metadata={"track": "oval"},
    )
    agent.epsilon_schedule = ExponentialDecay(0.8, 0.001, 0.99)
    agent.alpha_schedule = LinearDecay(0.8, 0.4, 100)
    agent.episodes_trained = 17
    rng = np.random.default_rng(1)
    for _ in range(200):
        s, s2 = tuple(rng.integers(0, [4, 3])), tuple(rng.integers(0, [4, 3]))
        agent.update(s, agent.act(s), float(rng.normal()), s2, False)
    return agent


def test_round_trip_keeps_table_parameters_and_metadata(tmp_path):
    agent = trained_agent()
    path = tmp_path / "agent.npz"
    agent.save(path)
    back = QLearner.load(path)
    assert np.array_equal(back.q, agent.q)
    assert back.state_shape == (4, 3) and back.n_actions == 2
    assert (back.alpha, back.gamma, back.epsilon) == (0.3, 0.95, 0.25)
    assert back.initial_value == 0.5
    assert back.action_names == ["left", "right"]
    assert back.discretizer == agent.discretizer
    np.testing.assert_array_equal(back.discretizer.edges[1], [0, 1 / 3, 2 / 3, 1])
    assert back.metadata == {"track": "oval"}
    assert back.epsilon_schedule == agent.epsilon_schedule
    assert back.alpha_schedule == agent.alpha_schedule
    assert (back.episodes_trained, back.updates) == (17, 200)


@pytest.mark.slow
def test_loaded_learner_continues_the_random_sequence_bit_for_bit(tmp_path):
    agent = trained_agent()
    agent.save(tmp_path / "a.npz")
    back = QLearner.load(tmp_path / "a.npz")
    assert [agent.act((1, 1)) for _ in range(5000)] == [back.act((1, 1)) for _ in range(5000)]
    reseeded = QLearner.load(tmp_path / "a.npz", seed=123)
    fresh = QLearner((4, 3), 2, alpha=0.3, gamma=0.95, epsilon=0.25, seed=123)
    fresh.q = reseeded.q.copy()
    assert [reseeded.act((0, 0)) for _ in range(100)] == [fresh.act((0, 0)) for _ in range(100)]


def test_save_is_atomic_and_leaves_no_temporary_files(tmp_path):
    path = tmp_path / "sub" / "agent.npz"
    trained_agent().save(path)
    first = path.read_bytes()
    agent = trained_agent()
    agent.metadata = {"bad": object()}  # not JSON: the save must fail before touching the file
    with pytest.raises(ValueError, match="JSON"):
        agent.save(path)
    assert path.read_bytes() == first
    assert sorted(p.name for p in path.parent.iterdir()) == ["agent.npz"]


def test_expected_shape_mismatch_is_reported(tmp_path):
    trained_agent().save(tmp_path / "a.npz")
    with pytest.raises(QTableFileError, match=r"state_shape \(4, 3\), expected \(11, 11\)"):
        QLearner.load(tmp_path / "a.npz", state_shape=(11, 11))
    with pytest.raises(QTableFileError, match="2 actions, expected 6"):
        QLearner.load(tmp_path / "a.npz", n_actions=6)


def test_missing_and_corrupt_files_raise_named_errors(tmp_path):
    with pytest.raises(QTableFileError, match="no such Q-table file"):
        QLearner.load(tmp_path / "nope.npz")
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"this is not a zip file")
    with pytest.raises(QTableFileError, match="garbage.npz: corrupt"):
        QLearner.load(garbage)
    good = tmp_path / "good.npz"
    trained_agent().save(good)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:300])
    with pytest.raises(QTableFileError, match="truncated.npz"):
        QLearner.load(truncated)
    other = tmp_path / "other.npz"
    np.savez(other, weights=np.zeros(3))
    with pytest.raises(QTableFileError, match="missing"):
        QLearner.load(other)


def _rewrite(src, dst, **replace):
    with np.load(src) as data:
        arrays = {k: data[k] for k in data.files}
    arrays.update(replace)
    np.savez(dst, **arrays)


def test_table_inconsistent_with_its_header_is_rejected(tmp_path):
    src = tmp_path / "a.npz"
    trained_agent().save(src)
    _rewrite(src, tmp_path / "b.npz", q=np.zeros((4, 4, 2)))
    with pytest.raises(QTableFileError, match="declared shape"):
        QLearner.load(tmp_path / "b.npz")
    _rewrite(src, tmp_path / "c.npz", q=np.full((4, 3, 2), np.nan))
    with pytest.raises(QTableFileError, match="finite"):
        QLearner.load(tmp_path / "c.npz")
    with np.load(src) as data:
        meta = json.loads(str(data["meta"]))
    meta["alpha"] = 7.0
    _rewrite(src, tmp_path / "d.npz", meta=np.array(json.dumps(meta)))
    with pytest.raises(QTableFileError, match="invalid metadata.*alpha"):
        QLearner.load(tmp_path / "d.npz")
    _rewrite(src, tmp_path / "e.npz", meta=np.array("{not json"))
    with pytest.raises(QTableFileError, match="corrupt"):
        QLearner.load(tmp_path / "e.npz")


def test_file_is_a_plain_npz_without_pickles(tmp_path):
    trained_agent().save(tmp_path / "a.npz")
    with zipfile.ZipFile(tmp_path / "a.npz") as z:
        assert sorted(z.namelist()) == ["meta.npy", "q.npy", "uniforms.npy"]
    with np.load(tmp_path / "a.npz", allow_pickle=False) as data:
        assert data["q"].shape == (4, 3, 2)


def test_equal_learners_saved_at_other_times_give_equal_bytes(tmp_path, monkeypatch):
    """A zip entry records a timestamp; a file's is fixed (as numpy's own ``savez`` writes it),
    so a resumed run that ends with the same table writes the same bytes, whatever the clock."""
    trained_agent().save(tmp_path / "a.npz")
    later = (2031, 5, 6, 7, 8, 10, 0, 0, 0)
    monkeypatch.setattr("time.localtime", lambda *_: later)
    trained_agent().save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    with zipfile.ZipFile(tmp_path / "a.npz") as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_DEFLATED}


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("uniforms", np.zeros((3, 2)), r"field 'uniforms' has shape \(3, 2\), expected 1 dim"),
        ("uniforms", np.zeros(3, dtype=np.int64), r"field 'uniforms' has dtype int64"),
        ("uniforms", np.full(5000, 0.5), r"field 'uniforms' holds 5000 numbers, more than one"),
        ("uniforms", np.array([0.5, 1.5]), r"field 'uniforms' must hold numbers in \[0, 1\)"),
        ("q", np.zeros((4, 3, 2), dtype=np.int32), r"field 'q' has dtype int32"),
        ("meta", np.zeros(2), r"field 'meta' has dtype float64"),
        ("meta", np.array(["{}", "{}"]), r"field 'meta' has shape \(2,\), expected 0 dim"),
    ],
)
def test_a_field_of_the_wrong_shape_or_dtype_is_refused_at_load(tmp_path, field, value, message):
    src, bad = tmp_path / "a.npz", tmp_path / "bad.npz"
    trained_agent().save(src)
    _rewrite(src, bad, **{field: value})
    with pytest.raises(QTableFileError, match=rf"bad\.npz: {message}"):
        QLearner.load(bad)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("episodes_trained", "many", "'episodes_trained': episodes_trained must be an integer"),
        ("updates", -3, "'updates': updates must be an integer >= 0"),
        ("rng", {"bit_generator": "PCG64", "state": "x"}, "'rng': invalid PCG64 state"),
        ("rng", {"bit_generator": "Evil", "state": {}}, "'rng': unknown bit generator 'Evil'"),
        ("epsilon_schedule", {"kind": "Sudden"}, "'epsilon_schedule': unknown schedule kind"),
        ("discretizer", {"low": 0}, "'discretizer'"),
        ("action_names", ["only one"], "1 action_names given for 2 actions"),
        ("metadata", [1, 2], "'metadata': metadata must be a JSON object"),
    ],
)
def test_a_header_field_of_the_wrong_type_is_refused_naming_it(tmp_path, key, value, message):
    src, bad = tmp_path / "a.npz", tmp_path / "bad.npz"
    trained_agent().save(src)
    with np.load(src) as data:
        meta = json.loads(str(data["meta"]))
    meta[key] = value
    _rewrite(src, bad, meta=np.array(json.dumps(meta)))
    with pytest.raises(QTableFileError, match=rf"bad\.npz: invalid metadata.*{message}"):
        QLearner.load(bad)


def test_an_npz_bomb_is_refused_before_any_allocation(tmp_path):
    src = tmp_path / "a.npz"
    trained_agent().save(src)
    with np.load(src) as data:
        arrays = {k: data[k] for k in data.files}
    bomb = tmp_path / "bomb.npz"
    np.savez(bomb, meta=arrays["meta"], uniforms=arrays["uniforms"])
    with zipfile.ZipFile(bomb, "a") as z:  # q claims 8 * 10**12 bytes: 8 TB of zeros
        header = {"descr": "<f8", "fortran_order": False, "shape": (10**6, 10**6)}
        buffer = io.BytesIO()
        np.lib.format.write_array_header_1_0(buffer, header)
        z.writestr("q.npy", buffer.getvalue() + b"\0" * 64)
    with pytest.raises(QTableFileError, match=r"bomb\.npz: field 'q' of shape \(1000000, 1000000\) "
                       r"takes the file to 8,000,000,000,000 bytes decompressed, above "
                       r"the limit of 1,073,741,824 \(pass max_bytes= or set "
                       r"\$QLEARN_MAX_LOAD_BYTES"):  # fmt: skip
        QLearner.load(bomb)


@pytest.mark.slow
def test_a_real_compressed_bomb_is_refused_without_reading_it(tmp_path, monkeypatch):
    import tracemalloc

    agent = QLearner((500, 500), 8, alpha=0.5, gamma=0.9, epsilon=0.1, seed=0)  # 16 MB of zeros
    agent.save(tmp_path / "big.npz")
    assert (tmp_path / "big.npz").stat().st_size < 100_000  # it compresses to almost nothing
    tracemalloc.start()
    with pytest.raises(QTableFileError, match="above the limit of 1,000,000"):
        QLearner.load(tmp_path / "big.npz", max_bytes=1_000_000)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 2_000_000  # the 16 MB table was never allocated
    monkeypatch.setenv("QLEARN_MAX_LOAD_BYTES", "1000000")
    with pytest.raises(QTableFileError, match="above the limit of 1,000,000"):
        QLearner.load(tmp_path / "big.npz")
    monkeypatch.setenv("QLEARN_MAX_LOAD_BYTES", str(20 * 2**20))
    assert QLearner.load(tmp_path / "big.npz").q.shape == (500, 500, 8)
    monkeypatch.setenv("QLEARN_MAX_LOAD_BYTES", "lots")
    with pytest.raises(ValueError, match=r"\$QLEARN_MAX_LOAD_BYTES must be a positive integer"):
        QLearner.load(tmp_path / "big.npz")


def test_a_file_written_before_the_stream_block_was_recorded_still_loads(tmp_path):
    agent = trained_agent()
    agent.save(tmp_path / "a.npz")
    with np.load(tmp_path / "a.npz") as data:
        meta = json.loads(str(data["meta"]))
    del meta["rng"]["block"]  # the layout of files written before this change
    _rewrite(tmp_path / "a.npz", tmp_path / "old.npz", meta=np.array(json.dumps(meta)))
    back = QLearner.load(tmp_path / "old.npz")
    assert back.uniforms.state() == agent.uniforms.state()
    assert [back.act((1, 1)) for _ in range(500)] == [agent.act((1, 1)) for _ in range(500)]
