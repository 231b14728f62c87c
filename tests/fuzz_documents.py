"""Hypothesis building blocks of the file-loader fuzz tests (tests/project/test_fuzz_*.py):
nested YAML-like values and a value set at a key path of a document."""

from __future__ import annotations

from hypothesis import strategies as st


def nested(scalars: st.SearchStrategy) -> st.SearchStrategy:
    """``scalars`` and lists / mappings of them, up to six leaves."""
    return st.recursive(
        scalars,
        lambda inner: st.one_of(
            st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=6), inner, max_size=3)
        ),
        max_leaves=6,
    )


def set_at(d, path, value) -> None:
    """``d[path[0]][path[1]]… = value``, creating missing mappings; a path through a scalar or
    past a list's end is left alone."""
    node = d
    for k in path[:-1]:
        if isinstance(node, dict):
            node = node.setdefault(k, {})
        elif isinstance(node, list) and isinstance(k, int) and k < len(node):
            node = node[k]
        else:
            return
        if not isinstance(node, (dict, list)):
            return
    last = path[-1]
    if isinstance(node, dict):
        node[last] = value
    elif isinstance(node, list) and isinstance(last, int) and last < len(node):
        node[last] = value
