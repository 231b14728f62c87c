"""The rule the toolkit's registries share (controllers in ``control/registry.py``,
searches in ``tuning/search_registry.py``): a name is registered once, unless the caller
asks to replace it."""

from __future__ import annotations

__all__ = ["add_named"]


def add_named(table: dict, name: str, item, kind: str, error: type[Exception], replace: bool = False):
    """Put ``item`` in ``table`` under ``name`` (returns it); ``error`` when the name is taken
    by another item and not ``replace``."""
    if name in table and not replace and table[name] is not item:
        raise error(f"{kind} {name!r} is already registered; pass replace=True")
    table[name] = item
    return item
