# pre-commit (https://pre-commit.com): `pip install pre-commit && pre-commit install` once, in
# the project's venv (`pip install -e '.[test]'` brings ruff). The hooks run the venv's ruff, the
# version the test extra pins and .ci/run uses, so a commit is checked exactly as CI checks it.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
