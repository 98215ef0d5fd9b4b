"""The finished tiny runs of the study tests, shared here too."""

from tests.study.conftest import neat_run, q_run  # noqa: F401
