"""``python -m ehfls_tune`` — the same command line as ``ehfls-tune``."""

from .cli import main

__all__ = []

if __name__ == "__main__":  # pragma: no cover
    main(prog_name="ehfls-tune")
