# pre-commit install   (once per clone; then every `git commit` runs these on the staged files)
# pre-commit run --all-files
repos:
  - repo: https://github.com/pre-commit/pre-commit-hooks
    rev: v6.0.0
    hooks:
      - id: trailing-whitespace
        exclude: ^(results|tests/data|benchmarks/out)/
      - id: end-of-file-fixer
        exclude: ^(results|tests/data|benchmarks/out)/   # committed outputs stay byte for byte
      - id: check-yaml
      - id: check-toml
      - id: check-added-large-files
        args: ["--maxkb=2048"]        # results/*/trials.csv are kept under 2 MB
      - id: check-merge-conflict
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.5                      # the same version as the dev extra in pyproject.toml
    hooks:
      - id: ruff-check
      - id: ruff-format
