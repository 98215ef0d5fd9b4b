"""The README's code must run as written, and its two set-up commands must match CI."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


@pytest.mark.slow
def test_python_snippet_runs_from_the_repository_root(tmp_path):
    block = re.search(r"## Use the pieces on their own\n.*?```python\n(.*?)```", README, re.S)
    assert block, "README lost its Python snippet"
    script = tmp_path / "snippet.py"
    script.write_text(block.group(1) + "\nassert winner.fitness > 3.0 and len(history) == 500\n")
    env = dict(os.environ, SDL_VIDEODRIVER="dummy", MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(script)], cwd=ROOT, env=env, capture_output=True, text=True,
        timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]


def test_ci_runs_the_readme_test_command_verbatim():
    commands = re.findall(r"```\n(python3 -m venv .*?)\n```", README)
    assert len(commands) >= 2, "README must open with the main-job and the test commands"
    assert "study compare" in commands[0]
    assert commands[1] in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
