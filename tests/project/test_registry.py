"""The registries' shared rule (ehfls_tune/registry.py): a name is registered once."""

from __future__ import annotations

import pytest

from ehfls_tune.registry import add_named


def test_a_name_is_registered_once_unless_replaced():
    table: dict = {}
    a, b = object(), object()
    assert add_named(table, "x", a, "widget", KeyError) is a
    assert add_named(table, "x", a, "widget", KeyError) is a  # the same item again: fine
    with pytest.raises(KeyError, match=r"widget 'x' is already registered; pass replace=True"):
        add_named(table, "x", b, "widget", KeyError)
    assert table == {"x": a}
    assert add_named(table, "x", b, "widget", KeyError, replace=True) is b
    assert table == {"x": b}
