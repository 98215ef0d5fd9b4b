"""``study compare --reuse DIR``: another comparison's finished runs that this one would make
the same are copied, not retrained; a run whose learner reads a changed key is trained again,
and the copy equals what training it again gives."""

import pytest

from tests.study.budgets import TINY_COMPARE
from tests.wall_clock import without_seconds

TINY = TINY_COMPARE.replace("curve_points = 3", "curve_points = 2").replace(
    "validation_episodes = 2", "validation_episodes = 1"
)


@pytest.fixture
def compare(tmp_path, run_cli):
    """``compare(name, text, *extra)``: ``study compare`` run to the end with the config file
    ``text`` (saved as ``<name>.toml``) into ``tmp_path / name``, which it returns."""

    def run(name, text, *extra):
        config = tmp_path / f"{name}.toml"
        config.write_text(text, encoding="utf-8")
        out = tmp_path / name
        assert run_cli(["compare", "--config", config, "--jobs", 1, "--out", out, *extra]) == 0
        return out

    return run


def run_files(run):
    return {p.relative_to(run): p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_reuse_copies_the_runs_of_the_learner_whose_keys_did_not_change(
    capsys, monkeypatch, read_json, compare, run_cli
):
    first = compare("first", TINY)
    neat, q = "runs/neat-map1_loop-s0", "runs/qlearn-map1_loop-s0"
    other_q = TINY + "q_decay_fraction = 0.3\n"  # Q-learning's key: NEAT's runs are the same
    second = compare("second", other_q, "--reuse", first)
    assert "1 finished runs reused" in capsys.readouterr().out
    assert run_files(second / neat) == run_files(first / neat)  # copied
    assert read_json(second / q / "qconfig.json") != read_json(first / q / "qconfig.json")
    fresh = compare("fresh", other_q)  # the oracle: the same study trained anew
    for name in (f"{neat}/result.json", "results.json"):
        assert without_seconds(read_json(fresh / name)) == without_seconds(read_json(second / name))
    assert "--reuse" in (second / "report.md").read_text(encoding="utf-8")

    import study.compare

    def stop(job):  # reusing happens before any run starts: nothing to train for this check
        raise KeyboardInterrupt

    monkeypatch.setattr(study.compare, "run_one", stop)
    config, both = first.parent / "both.toml", first.parent / "both"
    config.write_text(TINY.replace("max_steps = 300", "max_steps = 250"), encoding="utf-8")
    argv = ["compare", "--config", config, "--jobs", 1, "--out", both, "--reuse", first]
    assert run_cli(argv) == 130  # stopped at its first run
    assert "0 finished runs reused" in capsys.readouterr().out  # a key both learners read
    assert not list((both / "runs").rglob("result.json"))  # no run folder was copied


def test_reuse_names_a_folder_that_is_not_a_comparison(tmp_path, capsys, run_cli):
    config = tmp_path / "c.toml"
    config.write_text(TINY, encoding="utf-8")
    (tmp_path / "nothing").mkdir()
    argv = ["compare", "--config", config, "--jobs", 1, "--out", tmp_path / "out"]
    assert run_cli([*argv, "--reuse", tmp_path / "nothing"]) == 2
    assert str(tmp_path / "nothing") in capsys.readouterr().err
