"""The escape-free fast path of the JPK ``.properties`` parser against the general grammar
(``java.util.Properties.load``: the key up to the first unescaped ``=``, ``:`` or blank)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from tapgrowth.io import jpk

# every character that matters to the grammar, no backslash (the fast path's domain)
_CHARS = st.sampled_from(list("ab.-_=: \t\f#!0\u00e9xyz"))
_LINES = st.lists(st.text(_CHARS, max_size=30), max_size=12)


def _general(text: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for line in jpk._logical_lines(text):
        m = jpk._KEY_RE.match(line)
        assert m is not None
        out[jpk._unescape(m.group(1), "")] = jpk._unescape(line[m.end() :], "")
    return out


@settings(max_examples=200, deadline=None)
@given(lines=_LINES, newline=st.sampled_from(["\n", "\r\n", "\r"]))
def test_fast_path_equals_the_general_grammar(lines: list[str], newline: str) -> None:
    text = newline.join(lines)
    assert jpk.parse_properties(text) == _general(text)
    assert jpk.parse_properties(text.encode("latin-1")) == _general(text)


def test_known_lines() -> None:
    text = "#c\n  key = value \nk2:v2\nk3 v3\n!x\nk4\n=v5\nk6==v6\n"
    assert jpk.parse_properties(text) == {
        "key": "value ",
        "k2": "v2",
        "k3": "v3",
        "k4": "",
        "": "v5",
        "k6": "=v6",
    }
