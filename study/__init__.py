"""The comparative study, end to end: the one place that wires ``sim``, ``neatlite`` and
``qlearn`` together.

Commands (``study --help``): ``qlearn`` (the study's Q-learner, Table I), ``neat`` (neatlite on
BatchRace, Table II), ``compare`` (both on every map at equal environment-step budgets, with a
Markdown report and its conclusion), ``play`` (watch or record a saved agent), ``maps`` (the
bundled maps and their aspects).
"""

__version__ = "0.1.0"
