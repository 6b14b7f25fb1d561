"""A small, strict YAML-subset parser using only the standard library.

Used where PyYAML is not importable (an official Blender's bundled Python). It reads what recipes
and trajectory files need and gives the same data PyYAML's SafeLoader would:

- block mappings (``key: value``) and block sequences (``- item``, also ``- key: value`` and a
  sequence at the same indentation as its parent key), indentation with spaces;
- flow sequences ``[1, 2.5, x]`` and flow mappings ``{a: 1}``, nested, possibly over several lines;
- plain, 'single' and "double" quoted scalars on one line; ``#`` comments; one leading ``---``;
- plain scalars resolved as YAML 1.1 / PyYAML does: null (``~ null Null NULL`` or empty), bools
  (``true/false yes/no on/off`` in three casings), ints (``0b``, ``0x``, leading-0 octal, ``_``,
  sexagesimal ``1:30``) and floats (a ``.`` is required, exponents need a sign: ``1.0e+3``;
  ``1e3`` is a string, as in PyYAML; ``.inf``, ``.nan``).

Anything else (anchors, aliases, tags, block scalars ``|``/``>``, multi-line scalars, complex
keys, timestamps, merge keys, several documents, tabs in indentation) is refused with a
:class:`YAMLSubsetError` carrying the 1-based line. Duplicate keys are refused too.

``parse(text) -> (data, lines)``: ``lines`` maps a key path, e.g. ``('drones', 1, 'flight')``, to
the 1-based line of that mapping key (or of that sequence item's node); ``()`` is the root node.
"""

from __future__ import annotations

import re

__all__ = ["YAMLSubsetError", "parse", "resolve_plain"]

MAX_DIGITS = 30  # digits of a number: more is refused (Python refuses ints of over 4300 digits)


class YAMLSubsetError(ValueError):
    def __init__(self, message: str, line: int):
        super().__init__(f"line {line}: {message}")
        self.message = message
        self.line = line


# --- plain scalar resolution (YAML 1.1 types, as PyYAML's resolver/constructor) -------------

_BOOLS = {}
for _words, _value in ((("yes", "true", "on"), True), (("no", "false", "off"), False)):
    for _w in _words:
        for _form in (_w, _w.capitalize(), _w.upper()):
            _BOOLS[_form] = _value
_NULLS = {"", "~", "null", "Null", "NULL"}
_INT_RE = re.compile(
    r"[-+]?(?:0b[01_]+|0[0-7_]+|0|[1-9][0-9_]*|0x[0-9a-fA-F_]+|[1-9][0-9_]*(?::[0-5]?[0-9])+)")
_FLOAT_RE = re.compile(
    r"[-+]?[0-9][0-9_]*\.[0-9_]*(?:[eE][-+][0-9]+)?"
    r"|\.[0-9][0-9_]*(?:[eE][-+][0-9]+)?"
    r"|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*"
    r"|[-+]?\.(?:inf|Inf|INF)"
    r"|\.(?:nan|NaN|NAN)")
_TIMESTAMP_RE = re.compile(
    r"[0-9]{4}-[0-9]{2}-[0-9]{2}"
    r"|[0-9]{4}-[0-9]{1,2}-[0-9]{1,2}(?:[Tt]|[ \t]+)[0-9]{1,2}:[0-9]{2}:[0-9]{2}(?:\.[0-9]*)?"
    r"(?:[ \t]*(?:Z|[-+][0-9]{1,2}(?::[0-9]{2})?))?")


def _sexagesimal(text: str, kind):
    value, base = kind(0), 1
    for part in reversed(text.split(":")):
        value += kind(part) * base
        base *= 60
    return value


def _to_int(text: str) -> int:
    text = text.replace("_", "")
    sign = -1 if text[0] == "-" else 1
    text = text.lstrip("+-") if text[0] in "+-" else text
    if text == "0":
        return 0
    if text.startswith("0b"):
        return sign * int(text[2:], 2)
    if text.startswith("0x"):
        return sign * int(text[2:], 16)
    if text[0] == "0":
        return sign * int(text, 8)
    if ":" in text:
        return sign * _sexagesimal(text, int)
    return sign * int(text)


def _to_float(text: str) -> float:
    text = text.replace("_", "").lower()
    sign = -1.0 if text[0] == "-" else 1.0
    if text[0] in "+-":
        text = text[1:]
    if text == ".inf":
        return sign * float("inf")
    if text == ".nan":
        return float("nan")
    if ":" in text:
        return sign * _sexagesimal(text, float)
    return sign * float(text)


def resolve_plain(text: str, line: int = 0):
    """Value of a plain (unquoted) scalar, as PyYAML's SafeLoader resolves it."""
    if "\t" in text:
        raise YAMLSubsetError(_TAB, line)
    if text in _NULLS:
        return None
    if text in _BOOLS:
        return _BOOLS[text]
    number = _FLOAT_RE.fullmatch(text) or _INT_RE.fullmatch(text)
    if number and sum(c.isdigit() for c in text) > MAX_DIGITS:
        raise YAMLSubsetError(f"a number of more than {MAX_DIGITS} digits: {text[:20]!r}...", line)
    if _FLOAT_RE.fullmatch(text):
        return _to_float(text)
    if _INT_RE.fullmatch(text):
        return _to_int(text)
    if _TIMESTAMP_RE.fullmatch(text):
        raise YAMLSubsetError(f"timestamps are not supported, quote the value: {text!r}", line)
    if text == "<<":
        raise YAMLSubsetError(f"merge keys are not supported: {text!r}", line)
    if text == "=":
        raise YAMLSubsetError(f"the value key is not supported, quote it: {text!r}", line)
    return text


# --- the parser ---------------------------------------------------------------------------

_WS = " "  # PyYAML refuses tabs between tokens too
_TAB = "tabs are not allowed outside quoted strings, use spaces"
_FLOW_STOP = ",[]{}"
_ESCAPES = {"0": "\0", "a": "\a", "b": "\b", "t": "\t", "\t": "\t", "n": "\n", "v": "\v",
            "f": "\f", "r": "\r", "e": "\x1b", " ": " ", '"': '"', "/": "/", "\\": "\\",
            "N": "\x85", "_": "\xa0", "L": "\u2028", "P": "\u2029"}
_HEX_ESCAPES = {"x": 2, "u": 4, "U": 8}
_UNSUPPORTED_START = {
    "&": "anchors (&) are not supported", "*": "aliases (*) are not supported",
    "!": "tags (!) are not supported", "|": "block scalars (|) are not supported",
    ">": "block scalars (>) are not supported", "%": "directives (%) are not supported",
    "@": "'@' cannot start a plain value, quote it", "`": "'`' cannot start a plain value, quote it",
}


class _Parser:
    def __init__(self, text: str):
        if text.startswith("\ufeff"):
            text = text[1:]
        self.rows = [r[:-1] if r.endswith("\r") else r for r in text.split("\n")]
        self.lines: dict = {}
        self.keys_seen: dict = {}  # mapping path -> {key: line}, for duplicate keys

    # ---- rows
    def fail(self, message: str, row: int):
        raise YAMLSubsetError(message, row + 1)

    def blank(self, row: int) -> bool:
        stripped = self.rows[row].strip(_WS)
        return not stripped or stripped.startswith("#")

    def indent(self, row: int) -> int:
        text = self.rows[row]
        n = len(text) - len(text.lstrip(" "))
        if n < len(text) and text[n] == "\t":
            self.fail(_TAB, row)
        return n

    def next_row(self, row: int):
        """First non-blank row at or after ``row`` (None at the end)."""
        while row < len(self.rows):
            if not self.blank(row):
                self.indent(row)  # refuses tab indentation
                return row
            row += 1
        return None

    def rest_is_blank(self, row: int, col: int) -> bool:
        rest = self.rows[row][col:].lstrip(_WS)
        return not rest or rest.startswith("#")

    def expect_end(self, row: int, col: int, what: str):
        if not self.rest_is_blank(row, col):
            text = self.rows[row][col:].strip(" ")
            if text.startswith("\t"):
                self.fail(_TAB, row)
            if text.startswith(":"):
                self.fail("mapping values are not allowed here (a key must be on its own line)", row)
            self.fail(f"unexpected text after {what}: {text!r}", row)

    def is_dash(self, row: int, col: int) -> bool:
        text = self.rows[row]
        return col < len(text) and text[col] == "-" and (col + 1 == len(text) or text[col + 1] in _WS)

    # ---- document
    def document(self):
        row = self.next_row(0)
        if row is not None and self.rows[row].startswith("%"):
            self.fail("directives (%) are not supported", row)
        if row is not None and self.rows[row].rstrip(_WS) == "---":
            row = self.next_row(row + 1)
        elif row is not None and self.rows[row].startswith("--- "):
            self.fail("content on the '---' line is not supported, start it on the next line", row)
        if row is None:
            return None, {}
        col = self.indent(row)
        self.lines[()] = row + 1
        value, row = self.block_node(row, col, ())
        row = self.next_row(row)
        if row is not None:
            text = self.rows[row].rstrip(_WS)
            if text == "...":
                row = self.next_row(row + 1)
                if row is None:
                    return value, self.lines
            if text.startswith("---"):
                self.fail("several documents in one file are not supported", row)
            self.fail("unexpected content (check the indentation)", row)
        return value, self.lines

    # ---- block context
    def block_node(self, row: int, col: int, path):
        """The node starting at (row, col); returns (value, first row after it)."""
        if self.is_dash(row, col):
            return self.block_sequence(row, col, path)
        if self.split_key(row, col) is not None:
            return self.block_mapping(row, col, path)
        return self.inline_value(row, col, path)

    def block_sequence(self, row: int, col: int, path):
        items = []
        while True:
            item_path = path + (len(items),)
            start = col + 1
            while start < len(self.rows[row]) and self.rows[row][start] in _WS:
                start += 1
            if self.rest_is_blank(row, start):
                nxt = self.next_row(row + 1)
                if nxt is not None and self.indent(nxt) > col:
                    self.lines[item_path] = nxt + 1
                    value, row = self.block_node(nxt, self.indent(nxt), item_path)
                else:
                    self.lines[item_path] = row + 1
                    value, row = None, row + 1
            else:
                self.lines[item_path] = row + 1
                value, row = self.block_node(row, start, item_path)
            items.append(value)
            nxt = self.next_row(row)
            if nxt is None:
                return items, row
            ind = self.indent(nxt)
            if ind > col:
                self.fail("unexpected indentation (multi-line values are not supported)", nxt)
            if ind < col or not self.is_dash(nxt, col):
                return items, row
            row = nxt

    def split_key(self, row: int, col: int):
        """If (row, col) starts 'key: ...', return (key, column after the ':'), else None."""
        text = self.rows[row]
        if col >= len(text):
            return None
        if text[col] in "'\"":
            key, end = self.quoted(row, col)
            while end < len(text) and text[end] in _WS:
                end += 1
            if end < len(text) and text[end] == ":" and (end + 1 == len(text) or text[end + 1] in _WS):
                return key, end + 1
            return None
        if not self.plain_can_start(text, col, flow=False):
            return None
        i = col
        while i < len(text):
            ch = text[i]
            if ch == "#" and text[i - 1] in _WS:
                return None
            if ch == ":" and (i + 1 == len(text) or text[i + 1] in _WS):
                return resolve_plain(text[col:i].rstrip(_WS), row + 1), i + 1
            i += 1
        return None

    def block_mapping(self, row: int, col: int, path):
        mapping = {}
        while True:
            found = self.split_key(row, col)
            if found is None:
                text = self.rows[row].strip()
                if text in ("---", "..."):
                    self.fail("several documents in one file are not supported", row)
                self.fail(f"expected 'key: value', got {text!r}", row)
            key, vcol = found
            self.check_key(key, path, row)
            key_path = path + (key,)
            self.lines[key_path] = row + 1
            while vcol < len(self.rows[row]) and self.rows[row][vcol] in _WS:
                vcol += 1
            if self.rest_is_blank(row, vcol):
                nxt = self.next_row(row + 1)
                if nxt is not None and (self.indent(nxt) > col or
                                        (self.indent(nxt) == col and self.is_dash(nxt, col))):
                    value, row = self.block_node(nxt, self.indent(nxt), key_path)
                else:
                    value, row = None, row + 1
            else:
                if self.is_dash(row, vcol):
                    self.fail("a block sequence cannot start on the key's line, start it on the next line", row)
                if self.split_key(row, vcol) is not None:
                    self.fail("mapping values are not allowed here (nested mapping on one line: "
                              "put it on the next line, indented, or use {a: 1})", row)
                value, row = self.inline_value(row, vcol, key_path)
            mapping[key] = value
            nxt = self.next_row(row)
            if nxt is None:
                return mapping, row
            ind = self.indent(nxt)
            if ind > col:
                self.fail("unexpected indentation (multi-line values are not supported)", nxt)
            if ind < col or self.rows[nxt].rstrip(_WS) in ("---", "..."):
                return mapping, row
            if self.is_dash(nxt, col):
                return mapping, row  # e.g. the next item of a sequence at the same indentation
            row = nxt

    def check_key(self, key, path, row: int):
        if isinstance(key, (list, dict)):
            self.fail("complex (collection) keys are not supported", row)
        parent = self.keys_seen.setdefault(path, {})
        if key in parent:
            self.fail(f"duplicate key {key!r} (first given on line {parent[key]})", row)
        parent[key] = row + 1

    def inline_value(self, row: int, col: int, path):
        """A scalar or a flow collection starting at (row, col) in block context."""
        text = self.rows[row]
        ch = text[col]
        if ch in "[{":
            value, row, col = self.flow_node(row, col, path)
            self.expect_end(row, col, "the flow collection")
            return value, row + 1
        if ch in "'\"":
            value, end = self.quoted(row, col)
            self.expect_end(row, end, "the quoted string")
            return value, row + 1
        if not self.plain_can_start(text, col, flow=False):
            self.fail(self.cannot_start(text, col), row)
        end = col
        while end < len(text):
            if text[end] == "#" and text[end - 1] in _WS:
                break
            if text[end] == ":" and (end + 1 == len(text) or text[end + 1] in _WS):
                self.fail("mapping values are not allowed here", row)
            end += 1
        return resolve_plain(text[col:end].rstrip(_WS), row + 1), row + 1

    # ---- scalars
    @staticmethod
    def plain_can_start(text: str, col: int, flow: bool) -> bool:
        ch = text[col]
        nxt = text[col + 1] if col + 1 < len(text) else ""
        if ch in "-?:":  # in flow context PyYAML reads '?' and ':' as indicators
            return nxt != "" and nxt not in _WS and (ch == "-" or not flow)
        return ch not in "#,[]{}&*!|>'\"%@`" and ch not in _WS

    @staticmethod
    def cannot_start(text: str, col: int) -> str:
        ch = text[col]
        if ch == "\t":
            return _TAB
        if ch in _UNSUPPORTED_START:
            return _UNSUPPORTED_START[ch]
        if ch == "?":
            return "complex keys (?) are not supported"
        if ch == "-":
            return "block sequence entries are not allowed here"
        return f"unexpected character {ch!r}"

    def quoted(self, row: int, col: int):
        """A quoted scalar at (row, col); returns (string, column after the closing quote)."""
        text, quote = self.rows[row], self.rows[row][col]
        out, i = [], col + 1
        while i < len(text):
            ch = text[i]
            if quote == "'" and ch == "'":
                if text[i + 1: i + 2] == "'":
                    out.append("'")
                    i += 2
                    continue
                return "".join(out), i + 1
            if quote == '"' and ch == '"':
                return "".join(out), i + 1
            if quote == '"' and ch == "\\":
                code = text[i + 1: i + 2]
                if code in _ESCAPES:
                    out.append(_ESCAPES[code])
                    i += 2
                    continue
                if code in _HEX_ESCAPES:
                    digits = text[i + 2: i + 2 + _HEX_ESCAPES[code]]
                    if len(digits) == _HEX_ESCAPES[code] and all(c in "0123456789abcdefABCDEF" for c in digits):
                        out.append(chr(int(digits, 16)))
                        i += 2 + len(digits)
                        continue
                if code == "":
                    self.fail("multi-line quoted strings are not supported", row)
                self.fail(f"unknown escape '\\{code}' in a double-quoted string", row)
            out.append(ch)
            i += 1
        self.fail(f"missing closing {quote} (multi-line quoted strings are not supported)", row)

    # ---- flow context
    def skip(self, row: int, col: int, opener: int):
        """Skip spaces, comments and line ends inside a flow collection opened on row ``opener``."""
        while True:
            text = self.rows[row]
            while col < len(text) and text[col] in _WS:
                col += 1
            if col < len(text) and text[col] != "#":
                return row, col
            row, col = row + 1, 0
            if row >= len(self.rows):
                self.fail("unclosed flow collection (missing ']' or '}')", opener)
            if self.rows[row][:3] in ("---", "...") and self.rows[row][3:4] in ("", " ", "\t"):
                self.fail("unclosed flow collection before a document marker", row)

    def flow_node(self, row: int, col: int, path):
        text = self.rows[row]
        ch = text[col]
        if ch == "[":
            return self.flow_sequence(row, col, path)
        if ch == "{":
            return self.flow_mapping(row, col, path)
        if ch in "'\"":
            value, end = self.quoted(row, col)
            return value, row, end
        if not self.plain_can_start(text, col, flow=True):
            self.fail(self.cannot_start(text, col) if ch not in ",]}" else f"missing value before {ch!r}", row)
        end = self.flow_plain_end(text, col)
        return resolve_plain(text[col:end].rstrip(_WS), row + 1), row, end

    @staticmethod
    def flow_plain_end(text: str, col: int) -> int:
        end = col
        while end < len(text):
            ch = text[end]
            if ch in _FLOW_STOP or ch == "?":
                break
            if ch == "#" and text[end - 1] in _WS:
                break
            if ch == ":" and (end + 1 == len(text) or text[end + 1] in _WS + _FLOW_STOP):
                break
            end += 1
        return end

    def flow_sequence(self, row: int, col: int, path):
        opener, items = row, []
        row, col = self.skip(row, col + 1, opener)
        while True:
            if self.rows[row][col] == "]":
                return items, row, col + 1
            item_path = path + (len(items),)
            self.lines[item_path] = row + 1
            value, row, col = self.flow_node(row, col, item_path)
            items.append(value)
            row, col = self.skip(row, col, opener)
            ch = self.rows[row][col]
            if ch == ",":
                row, col = self.skip(row, col + 1, opener)
            elif ch == ":":
                self.fail("'key: value' pairs inside a flow sequence are not supported, use {key: value}", row)
            elif ch != "]":
                self.fail(f"expected ',' or ']' in the flow sequence, got {self.rows[row][col:].strip()!r} "
                          "(multi-line plain values are not supported)", row)

    def flow_mapping(self, row: int, col: int, path):
        opener, mapping = row, {}
        row, col = self.skip(row, col + 1, opener)
        while True:
            text = self.rows[row]
            if text[col] == "}":
                return mapping, row, col + 1
            if text[col] in "'\"":
                key, end = self.quoted(row, col)
            elif text[col] in "[{":
                self.fail("complex (collection) keys are not supported", row)
            elif self.plain_can_start(text, col, flow=True):
                end = self.flow_plain_end(text, col)
                key = resolve_plain(text[col:end].rstrip(_WS), row + 1)
            else:
                self.fail(self.cannot_start(text, col) if text[col] not in ",]" else "expected a key", row)
            self.check_key(key, path, row)
            key_path = path + (key,)
            self.lines[key_path] = row + 1
            while end < len(text) and text[end] in _WS:
                end += 1
            if end >= len(text) or text[end] != ":":
                self.fail(f"expected ': ' after the key {key!r} in the flow mapping", row)
            row, col = self.skip(row, end + 1, opener)
            if self.rows[row][col] in ",}":
                value = None
            else:
                value, row, col = self.flow_node(row, col, key_path)
                row, col = self.skip(row, col, opener)
            mapping[key] = value
            ch = self.rows[row][col]
            if ch == ",":
                row, col = self.skip(row, col + 1, opener)
            elif ch != "}":
                self.fail(f"expected ',' or '}}' in the flow mapping, got {self.rows[row][col:].strip()!r}", row)


def parse(text: str):
    """Parse a YAML-subset document: returns (data, lines); raises YAMLSubsetError."""
    return _Parser(text).document()
