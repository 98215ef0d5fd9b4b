"""The fixtures of the study tests that the reliability tests use too: the CLI entry point and
the finished tiny runs."""

from tests.study.conftest import neat_run, q_run, run_cli  # noqa: F401
