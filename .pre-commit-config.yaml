# pre-commit install   (then every commit is linted, formatted and type-checked as CI does)
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: system
        types: [python]
      - id: mypy
        name: mypy (neatlite, qlearn, sim)
        entry: python -m mypy
        language: system
        pass_filenames: false
        files: ^(neatlite|qlearn|sim)/
