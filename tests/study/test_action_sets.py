"""The car's action set as a comparison setting (``actions``: ``sim.actions.ACTION_SETS``): a
study with ``actions = "three_in_place"`` (three actions, the pure turns on the spot: the
study's "a pure turn covers no distance") trains and tests both learners on that set, records
it, and its saved agents play, race and load as agents of that set."""

import json
import re
import shutil

import numpy as np
import pytest

import sim
from qlearn import QConfig, QLearner
from sim.actions import ACTION_SETS, STUDY_ACTIONS, THREE_ACTIONS, action_set, action_set_name
from study.agents import AgentFileError, load_agent
from study.evaluate import run_episodes
from study.q_state import STUDY_STATE
from tests.study.budgets import TINY_COMPARE

THREE = TINY_COMPARE + 'actions = "three_in_place"\nlaps = 1\n'
"""A tiny study on three actions. One lap per test: a greedy table that turns on the spot
drives until the time limit, which grows with the laps."""
SET = ACTION_SETS["three_in_place"]


def write(path, text: str):
    path.write_text(text, encoding="utf-8")
    return path


def test_the_named_action_sets_are_the_study_s_six_and_the_three():
    assert list(ACTION_SETS) == ["study", "three", "study_in_place", "three_in_place"]
    assert ACTION_SETS["study"] == STUDY_ACTIONS and ACTION_SETS["three"] == THREE_ACTIONS
    for name in ("study", "three"):  # the same actions, the pure turns made turns on the spot
        moved, still = ACTION_SETS[name], ACTION_SETS[f"{name}_in_place"]
        assert [(a.turn, a.accel) for a in moved] == [(a.turn, a.accel) for a in still]
        assert [a.moves for a in still] == [not (a.turn and not a.accel) for a in moved]
    assert sim.ACTION_SETS is ACTION_SETS
    assert action_set("three") is THREE_ACTIONS and action_set_name(list(THREE_ACTIONS)) == "three"
    assert action_set_name(THREE_ACTIONS[:2]) is None
    with pytest.raises(ValueError, match="unknown action set 'four'; known: study, three, "):
        action_set("four")


def test_the_default_keeps_old_presets_and_their_reports_on_six_actions():
    from dataclasses import asdict

    from study.presets import COMPARE_PRESETS, ComparePreset

    for preset in COMPARE_PRESETS.values():
        assert preset.actions == "study"
        old = {k: v for k, v in asdict(preset).items() if k != "actions"}  # an old run.json's
        assert ComparePreset(**old) == preset


def test_a_bad_action_set_in_a_config_file_is_refused_naming_the_key(tmp_path, capsys, run_cli):
    path = write(tmp_path / "bad.toml", 'actions = "four"\n')
    out = tmp_path / "out"
    assert run_cli(["compare", "--config", path, "--jobs", 1, "--out", out]) == 2
    err = capsys.readouterr().err
    for needle in (f"{path}: ", "actions must be one of", "'study'", "'three'", "got 'four'"):
        assert needle in err
    assert not out.exists()


# -- end to end: a three-action comparison ------------------------------------------------------


@pytest.fixture(scope="module")
def three_study(tmp_path_factory, run_cli):
    """A finished tiny ``study compare --config`` with ``actions = "three_in_place"``."""
    folder = tmp_path_factory.mktemp("three")
    out = folder / "cmp"
    argv = ["compare", "--config", write(folder / "three.toml", THREE), "--jobs", 1, "--out", out]
    assert run_cli(argv) == 0
    return out


def run_folder(study, learner):
    return study / "runs" / f"{learner}-map1_loop-s0"


@pytest.mark.slow
def test_a_three_action_study_trains_both_learners_on_three_actions(three_study):
    from neatlite.config import Config
    from neatlite.genome import Genome
    from neatlite.nn import BatchNetwork

    q_run = run_folder(three_study, "qlearn")
    for name in ("qtable.npz", "qtable_best.npz"):
        table = QLearner.load(q_run / name)
        assert table.q.shape == STUDY_STATE.state_shape + (3,)
        assert table.action_names == [a.name for a in SET]
        assert table.metadata["action_set"] == "three_in_place"
    neat_run = run_folder(three_study, "neat")
    config = Config.from_file(neat_run / "config.ini")
    assert config.genome_config.num_outputs == 3
    assert config.genome_config.output_keys == [0, 1, 2]
    for name in ("best_genome.json", "last_genome.json"):
        genome = Genome.load(neat_run / name, config)  # checks its outputs against the config
        assert BatchNetwork.create([genome], config).activate(np.zeros((1, 5))).shape == (1, 3)


@pytest.mark.slow
def test_a_three_action_study_tests_its_agents_driving_three_actions(
    three_study, read_csv, read_json
):
    for learner in ("qlearn", "neat"):
        run = run_folder(three_study, learner)
        rows = read_csv(run / "test_episodes.csv")
        assert {r["reading"] for r in rows} == {"validated", "last"}
        assert len([r for r in rows if r["reading"] == "validated"]) == 2  # test_episodes
        # the oracle: the saved agent driven on a car of three actions gives the same episodes
        agent = load_agent(run / ("qtable_best.npz" if learner == "qlearn" else "best_genome.json"))
        assert agent.actions == SET  # NEAT's from its summary.json: THREE_ACTIONS has 3 too
        again = run_episodes(agent, sim.load_track("map1_loop"), 2, laps=1, jitter=10.0, seed=0)
        validated = [r for r in rows if r["reading"] == "validated"]
        assert [float(r["score"]) for r in validated] == [e.score for e in again]
        assert read_json(run / "result.json")["test"]["episodes"] == 2
        assert read_csv(run / "curve.csv")  # the budget points were tested too


@pytest.mark.slow
def test_a_three_action_study_records_and_reports_its_action_set(three_study, tmp_path, read_json):
    from study.compare import report_from_folder

    text = (three_study / "compare.toml").read_text(encoding="utf-8")
    assert 'actions = "three_in_place"' in text
    assert read_json(three_study / "run.json")["preset"]["actions"] == "three_in_place"
    report = (three_study / "report.md").read_text(encoding="utf-8")
    assert "| actions | three_in_place |" in report
    assert "| a pure turn covers no distance | a pure turn turns on the spot |" in report
    # a folder made before the setting existed (no `actions` in its run.json) reports six
    old = tmp_path / "old"
    shutil.copytree(three_study, old)
    info = read_json(old / "run.json")
    del info["preset"]["actions"]
    (old / "run.json").write_text(json.dumps(info), encoding="utf-8")
    (old / "compare.toml").unlink()
    report = report_from_folder(old, tmp_path / "report")
    assert "| actions | study |" in report.read_text(encoding="utf-8")


@pytest.mark.slow
@pytest.mark.parametrize("learner", ["qlearn", "neat"])
def test_study_play_drives_a_three_action_agent_with_three_actions(
    three_study, learner, tmp_path, capsys, run_cli
):
    run = run_folder(three_study, learner)
    steps = 24  # 7 GIF frames (every 4th step): encoding them is most of the test
    assert run_cli(["play", "--agent", run, "--map", "map1_loop", "--record",
                    tmp_path / "x.gif", "--max-steps", steps]) == 0  # fmt: skip
    m = re.search(r"(\w+) agent on map1_loop: (\d+) steps .*?distance (\d+) px",
                  capsys.readouterr().out)  # fmt: skip
    assert m and m.group(1) == learner
    # the oracle: the agent stepped by hand on a RaceEnv of three actions
    agent = load_agent(run)
    env = sim.RaceEnv("map1_loop", actions=SET, max_steps=steps)
    obs, info = env.reset()
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(agent.act(obs))
        done = terminated or truncated
    assert (m.group(2), m.group(3)) == (str(info["steps"]), f"{info['distance']:.0f}")


@pytest.mark.slow
def test_a_three_action_agent_races_the_wall_follower_each_as_alone(three_study):
    from study.evaluate import drive
    from study.race import load_racers, run_race

    racers = load_racers([str(run_folder(three_study, "qlearn")), "wall"])
    track = sim.load_track("map1_loop")
    result = run_race(racers, track, laps=1, max_steps=150, record=False)
    pose = [(track.start.x, track.start.y, track.start.angle)]
    for i, racer in enumerate(racers):
        (alone,) = drive(racer.agent.act_batch, track, pose, laps=1, limit=150,
                         actions=racer.agent.actions)  # fmt: skip
        assert result.info["distance"][i] == alone.distance
        assert result.info["steps"][i] == alone.steps


# -- saved agents ------------------------------------------------------------------------------


def saved_table(path, actions, **metadata):
    names = [a.name for a in actions]
    agent = QConfig().make_learner(len(names), names, 0, discretizer=STUDY_STATE.discretizer())
    agent.metadata.update(radar_state=STUDY_STATE.to_dict(), **metadata)
    agent.save(path)
    return path


def test_a_saved_table_drives_the_action_set_it_was_trained_on(tmp_path):
    three = load_agent(saved_table(tmp_path / "three.npz", THREE_ACTIONS, action_set="three"))
    assert three.actions == THREE_ACTIONS
    unnamed = load_agent(saved_table(tmp_path / "unnamed.npz", THREE_ACTIONS))  # by its names
    assert unnamed.actions == THREE_ACTIONS
    six = load_agent(saved_table(tmp_path / "six.npz", STUDY_ACTIONS))  # a table made before
    assert six.actions == STUDY_ACTIONS
    assert set(three.act_batch(np.full((4, 5), 100.0))) <= {0, 1, 2}


@pytest.mark.parametrize(
    "actions, metadata, needle",
    [(THREE_ACTIONS[:2], {}, "2 actions are no action set the car drives"),
     (STUDY_ACTIONS, {"action_set": "three"}, "6 actions (three) are no action set"),
     (THREE_ACTIONS, {"action_set": "four"}, "unknown action set 'four'; known: study, three,")],
)  # fmt: skip
def test_a_table_of_no_known_action_set_is_refused_naming_it(actions, metadata, needle, tmp_path):
    path = saved_table(tmp_path / "t.npz", actions, **metadata)
    with pytest.raises(AgentFileError, match=re.escape(f"{path}: {needle}")):
        load_agent(path)


@pytest.mark.slow
def test_the_q_trainers_agree_with_three_actions(tmp_path):
    """The study's reference trainer (``run_qlearning``) and the fused one (``train_q_batch``)
    make the same three-action run, file for file."""
    from study.fastq.runs import train_q_batch
    from study.q_run import run_qlearning

    track = sim.load_track("map1_loop")
    cfg = QConfig(train_episodes=40, test_episodes=2, max_steps=150, seed=1)
    common = dict(step_budget=3000, progress=False, reward="progress", actions=THREE_ACTIONS)
    (tmp_path / "ref").mkdir()
    (tmp_path / "fused").mkdir()
    run_qlearning(track, tmp_path / "ref", cfg=cfg, **common)
    train_q_batch(track, [tmp_path / "fused"], [cfg], threads=1, **common)
    for name in ("qtable.npz", "train.csv", "test.csv"):
        assert (tmp_path / "ref" / name).read_bytes() == (tmp_path / "fused" / name).read_bytes()
    assert QLearner.load(tmp_path / "ref" / "qtable.npz").q.shape[-1] == 3


@pytest.mark.slow
def test_a_folder_made_before_the_setting_still_resumes(three_study, tmp_path, read_json, run_cli):
    """A study folder from before ``compare.toml`` and ``actions`` (its run.json's preset has no
    ``actions`` key) resumes: the missing key is the default, not a changed setting."""
    old = tmp_path / "old"
    shutil.copytree(three_study, old)
    info = read_json(old / "run.json")
    del info["preset"]["actions"]
    config = write(tmp_path / "six.toml", THREE.replace('actions = "three_in_place"\n', ""))
    info["args"]["config"] = str(config)  # the file it was made with, before `actions`
    (old / "run.json").write_text(json.dumps(info), encoding="utf-8")
    (old / "compare.toml").unlink()
    results = read_json(old / "results.json")
    assert run_cli(["compare", "--jobs", 1, "--resume", old]) == 0
    assert read_json(old / "results.json") == results
    assert "| actions | study |" in (old / "report.md").read_text(encoding="utf-8")


def saved_genome(folder, summary: str | None):
    """A genome of the paper preset's six outputs, with ``summary`` as its summary.json."""
    from neatlite import Population
    from study.presets import preset_neat_config

    folder.mkdir()
    config = preset_neat_config("paper")
    next(iter(Population(config, seed=0).population.values())).save(folder / "best_genome.json")
    if summary is not None:
        (folder / "summary.json").write_text(summary, encoding="utf-8")
    return folder / "best_genome.json"


@pytest.mark.slow
def test_a_saved_genome_drives_the_action_set_its_run_summary_names(tmp_path):
    """Six outputs fit two sets (``study`` and ``study_in_place``): the run's summary.json
    says which; a genome without one (saved before runs named their set) drives the six."""
    named = saved_genome(tmp_path / "named", json.dumps({"action_set": "study_in_place"}))
    assert load_agent(named).actions == ACTION_SETS["study_in_place"]
    assert load_agent(saved_genome(tmp_path / "none", None)).actions == STUDY_ACTIONS
    old = saved_genome(tmp_path / "old", json.dumps({"generations": 3}))
    assert load_agent(old).actions == STUDY_ACTIONS
    wrong = saved_genome(tmp_path / "wrong", json.dumps({"action_set": "three"}))
    with pytest.raises(AgentFileError, match="6 actions \\(three\\) are no action set"):
        load_agent(wrong)
    for text in ("{not json", "[1, 2]"):
        bad = saved_genome(tmp_path / f"bad{len(text)}", text)
        with pytest.raises(AgentFileError, match=re.escape(str(bad.with_name("summary.json")))):
            load_agent(bad)
