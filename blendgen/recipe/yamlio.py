"""Read a YAML file into (data, lines) with PyYAML's SafeLoader.

``lines`` maps key paths (tuples like ``('drones', 1, 'flight', 'speed')``) to 1-based line
numbers: of the key for mapping entries, of the item's node for sequence items, ``()`` for the
root node. Duplicate keys, timestamps, merge keys and tags other than the plain JSON-like types are
refused.

The work is bounded whatever the file holds: at most MAX_BYTES of text, MAX_DEPTH levels of nesting
and MAX_NODES values (aliases count every time they are used, so an alias bomb stops at once);
numbers of more than MAX_DIGITS digits are refused.
"""

from __future__ import annotations

import yaml

from .errors import RecipeError

MAX_BYTES = 1 << 20  # recipes, scene and trajectory files are a few kB
MAX_DEPTH = 32  # nesting levels of mappings and lists
MAX_NODES = 200_000  # values (scalars, lists, mappings) after alias expansion
MAX_DIGITS = 30  # digits of an integer or float (Python refuses to read ints of over 4300 digits)

_TAG = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null")}
_REFUSED = {
    _TAG + "timestamp": "timestamps are not supported, quote the value",
    _TAG + "merge": "merge keys are not supported",
    _TAG + "value": "the value key is not supported, quote it",
}


def read_text(path, limit: int = MAX_BYTES) -> str:
    """A UTF-8 text file of at most ``limit`` bytes; errors are one-line RecipeErrors."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read(limit + 1)
        if len(text.encode("utf-8")) > limit:
            raise RecipeError(f"the file is larger than {limit >> 10} kB: not a recipe, scene or trajectory "
                              "file", file=path)
        return text
    except UnicodeDecodeError:
        raise RecipeError("cannot read the file: it is not UTF-8 text", file=path) from None
    except OSError as e:
        raise RecipeError(f"cannot read the file: {e.strerror or e}", file=path) from None


def load_yaml(path):
    """Parse the YAML file at ``path``; returns (data, lines). Errors are one-line RecipeErrors."""
    text = read_text(path)
    bad = next((c for c in text if c < " " and c not in "\t\n\r"), None)
    if bad is not None:
        line = text[:text.index(bad)].count("\n") + 1
        raise RecipeError(f"invalid YAML: control character {bad!r} (not allowed in YAML text)", file=path,
                          line=line)
    try:
        data, lines = _load(text, path)
    except RecursionError:
        raise RecipeError(f"invalid YAML: nested more than {MAX_DEPTH} levels deep", file=path) from None
    return data, lines


def _load(text: str, path):
    loader = yaml.SafeLoader(text)
    try:
        try:
            root = loader.get_single_node()
        except yaml.MarkedYAMLError as e:
            mark = e.problem_mark or e.context_mark
            problem = e.problem or e.context or "syntax error"
            if e.context and e.problem:
                problem = f"{problem} ({e.context})"
            raise RecipeError(f"invalid YAML: {problem}", file=path,
                              line=None if mark is None else mark.line + 1) from None
        except yaml.YAMLError as e:
            raise RecipeError(f"invalid YAML: {e}", file=path) from None
        lines: dict = {}
        if root is None:
            return None, lines
        lines[()] = root.start_mark.line + 1
        return _Converter(loader, path, lines).node(root, ()), lines
    finally:
        loader.dispose()


class _Converter:
    """Composed PyYAML nodes -> plain data, recording the line of every key and item."""

    def __init__(self, loader, path, lines):
        self.loader, self.path, self.lines = loader, path, lines
        self.active: set = set()  # node ids being converted (recursive aliases)
        self.count = 0  # values converted, aliases counted each time

    def fail(self, message, node):
        raise RecipeError(f"invalid YAML: {message}", file=self.path, line=node.start_mark.line + 1)

    def node(self, node, path):
        self.count += 1
        if self.count > MAX_NODES:
            self.fail(f"more than {MAX_NODES} values (aliases count each time they are used)", node)
        if len(path) > MAX_DEPTH:
            self.fail(f"nested more than {MAX_DEPTH} levels deep", node)
        if isinstance(node, yaml.ScalarNode):
            if node.tag in _REFUSED:
                self.fail(f"{_REFUSED[node.tag]}: {node.value!r}", node)
            if node.tag not in _SCALAR_TAGS:
                self.fail(f"the tag {node.tag!r} is not supported", node)
            if node.tag in (_TAG + "int", _TAG + "float") and sum(c.isdigit() for c in node.value) > MAX_DIGITS:
                self.fail(f"a number of more than {MAX_DIGITS} digits: {node.value[:20]!r}...", node)
            value = self.loader.construct_object(node)
            if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10 ** MAX_DIGITS:
                self.fail(f"a number of more than {MAX_DIGITS} digits: {node.value[:20]!r}...", node)  # 0x...
            return value
        if id(node) in self.active:
            self.fail("recursive aliases are not supported", node)
        self.active.add(id(node))
        try:
            if isinstance(node, yaml.SequenceNode) and node.tag == _TAG + "seq":
                out = []
                for i, item in enumerate(node.value):
                    self.lines[path + (i,)] = item.start_mark.line + 1
                    out.append(self.node(item, path + (i,)))
                return out
            if isinstance(node, yaml.MappingNode) and node.tag == _TAG + "map":
                out, first = {}, {}
                for key_node, value_node in node.value:
                    if not isinstance(key_node, yaml.ScalarNode):
                        self.fail("complex (collection) keys are not supported", key_node)
                    key = self.node(key_node, path)
                    line = key_node.start_mark.line + 1
                    if key in first:
                        self.fail(f"duplicate key {key!r} (first given on line {first[key]})", key_node)
                    first[key] = line
                    self.lines[path + (key,)] = line
                    out[key] = self.node(value_node, path + (key,))
                return out
            self.fail(f"the tag {node.tag!r} is not supported", node)
        finally:
            self.active.discard(id(node))
