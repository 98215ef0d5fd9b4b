"""The tiny budgets every test of ``study/`` runs with: command-line arguments for
``study qlearn`` and ``study neat``, and a ``study compare`` config file.

A module, not fixtures: tests use them while pytest collects, before any fixture exists (in
``@pytest.mark.parametrize`` arguments, and at module level to build their own constants from
them, as ``TINY_COMPARE + ...``)."""

Q_RUN_ARGS = ["--episodes", "30", "--max-steps", "200", "--test-episodes", "2"]
"""The budget of the ``q_run`` fixture, which draws its figures."""
Q_ARGS = [*Q_RUN_ARGS, "--no-figures"]
"""The budget of the tests' other Q-learning runs: without figures (``q_run``'s are checked)."""
NEAT_RUN_ARGS = ["--pop", "10", "--max-steps", "200"]
"""The budget of the ``neat_run`` fixture, which draws its figures."""
NEAT_ARGS = [*NEAT_RUN_ARGS, "--no-figures"]
"""The budget of the tests' other NEAT runs: without figures (they cost about a third of a
short run; ``neat_run``'s are checked)."""
TINY_COMPARE = """\
maps = ["map1_loop"]
seeds = 1
step_budget = 2000
test_episodes = 2
cross_episodes = 1
neat_pop = 10
max_steps = 300
run_figures = false
curve_points = 3
validation_episodes = 2
curve_episodes = 1
"""
"""A ``study compare`` config file small enough for an end-to-end test (one map, one seed),
without the runs' own figures (the report draws its own), testing at 3 budget points (the
first, one between and the last) on 2 validation poses and 1 curve pose, not the study's 9,
5 and 3: the anytime tests are most of a tiny run's training time."""
