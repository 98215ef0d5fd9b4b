"""QConfig: the study's Table I, the documented decay reading, presets and strict validation."""

import warnings

import pytest

from qlearn import Discretizer, ExponentialDecay, LinearDecay, QConfig, QConfigError
from qlearn.config import FORMER_STATE_KEYS


def test_paper_preset_is_table_1():
    c = QConfig.paper()
    assert (c.train_episodes, c.test_episodes, c.max_steps) == (30_000, 100, 2000)
    assert (c.epsilon_start, c.epsilon_end) == (0.8, 0.001)
    assert (c.alpha_start, c.alpha_end, c.gamma) == (0.8, 0.4, 0.99)
    assert c == QConfig()


def test_paper_decay_reaches_the_floors_at_half_of_training():
    c = QConfig.paper()
    eps, alpha = c.epsilon_schedule(), c.alpha_schedule()
    assert isinstance(eps, ExponentialDecay) and c.decay_episodes == 15_000
    assert eps(0) == 0.8 and alpha(0) == 0.8
    assert eps(15_000) == pytest.approx(0.001) and alpha(15_000) == pytest.approx(0.4)
    assert eps(14_000) > 0.001 and alpha(14_000) > 0.4
    assert eps(29_999) == 0.001 and alpha(29_999) == 0.4


def test_linear_reading_and_other_fraction():
    c = QConfig(decay="linear", decay_fraction=1.0)
    eps = c.epsilon_schedule()
    assert isinstance(eps, LinearDecay) and eps.steps == 30_000
    assert eps(15_000) == pytest.approx((0.8 + 0.001) / 2)


def test_quick_preset_is_small():
    q = QConfig.quick()
    assert q.train_episodes * q.max_steps <= 300 * 500 and q.gamma == 0.99


def test_make_learner_carries_shape_schedules_and_discretizer():
    disc = Discretizer(0, 220, 11, dims=5)
    agent = QConfig.paper().make_learner(6, action_names=list("abcdef"), discretizer=disc)
    assert agent.q.shape == (11, 11, 11, 11, 11, 6)
    assert (agent.alpha, agent.epsilon, agent.gamma) == (0.8, 0.8, 0.99)
    assert agent.epsilon_schedule == QConfig().epsilon_schedule()
    assert agent.discretizer([0, 19.9, 20, 210, 500]) == (0, 0, 1, 10, 10)
    assert agent.metadata["qconfig"]["train_episodes"] == 30_000


def test_make_learner_takes_the_state_shape_from_the_problem():
    """QConfig holds no state: the table's shape is given (a gridworld's, here)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no deprecated path is taken
        agent = QConfig(seed=2).make_learner(4, state_shape=(4, 12))
    assert agent.q.shape == (4, 12, 4) and agent.discretizer is None
    assert not {"n_radars", "buckets", "radar_low", "radar_high"} & set(QConfig().to_dict())


def test_make_learner_needs_the_problem_s_state_shape():
    with pytest.raises(TypeError, match="state_shape= or discretizer="):
        QConfig().make_learner(2)


@pytest.mark.parametrize("field", FORMER_STATE_KEYS)
def test_a_former_radar_field_is_a_type_error_naming_its_new_home(field):
    value = {"n_radars": 3, "buckets": 4, "radar_low": 10.0, "radar_high": 50.0}[field]
    with pytest.raises(TypeError, match=rf"\['{field}'\].*study\.q_state\.RadarState"):
        QConfig(**{field: value})
    assert not hasattr(QConfig(), field)
    assert not hasattr(QConfig(), "state_shape") and not hasattr(QConfig(), "discretizer")


def test_an_old_saved_dict_with_the_radar_keys_still_loads_without_them():
    """A dict saved while the radar fields were QConfig's: those keys are skipped, quietly
    (the study reads them as the run's RadarState: tests/study/test_q_state.py)."""
    old = {**QConfig(gamma=0.9).to_dict(), "n_radars": 3, "buckets": 4, "radar_low": 0.0,
           "radar_high": 40.0}  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cfg = QConfig.from_dict(old)
    assert cfg == QConfig(gamma=0.9) and cfg.to_dict() == QConfig(gamma=0.9).to_dict()


def test_from_dict_round_trip_and_unknown_key():
    c = QConfig(gamma=0.9, seed=3)
    assert QConfig.from_dict(c.to_dict()) == c
    with pytest.raises(QConfigError, match=r"unknown key\(s\) \['epsilon_min'\].*epsilon_end"):
        QConfig.from_dict({"epsilon_min": 0.01})


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("train_episodes", "30000", "train_episodes must be int"),
        ("train_episodes", 0, "train_episodes must be >= 1"),
        ("gamma", 1.5, r"gamma must be in \[0.0, 1.0\]"),
        ("decay", "cosine", "decay must be"),
        ("epsilon_end", 0.9, "must not exceed"),
        ("alpha_end", 0.0, "exponential decay needs"),
    ],
)
def test_bad_fields_are_named(field, value, message):
    with pytest.raises(QConfigError, match=message):
        QConfig(**{field: value})


def test_table_lists_every_field():
    table = QConfig().table()
    assert "| epsilon_end | 0.001 |" in table and "| train_episodes | 30000 |" in table
    assert len(table.splitlines()) == 2 + len(QConfig().to_dict())
