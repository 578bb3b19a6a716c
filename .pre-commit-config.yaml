# pre-commit hooks: `pip install -e '.[dev]' pre-commit && pre-commit install`.  Local hooks run the
# tools of the active environment (the dev extra), with pyproject.toml's settings, so they
# agree with .ci/run.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check
        language: system
        types: [python]
      - id: mypy
        name: mypy (the package; pyproject.toml's files)
        entry: mypy
        language: system
        pass_filenames: false
        types: [python]
      - id: codegen-check
        name: kernels/_generated.py is current
        entry: python -m sleigh_mj.kernels.codegen --check
        language: system
        pass_filenames: false
        files: ^sleigh_mj/kernels/
