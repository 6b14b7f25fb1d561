"""Read a YAML file into (data, lines): PyYAML's SafeLoader when importable, else miniyaml.

``lines`` maps key paths (tuples like ``('drones', 1, 'flight', 'speed')``) to 1-based line
numbers: of the key for mapping entries, of the item's node for sequence items, ``()`` for the
root node. Both back-ends give the same data and lines for the subset miniyaml reads; both refuse
duplicate keys, timestamps, merge keys and tags other than the plain JSON-like types.
"""

from __future__ import annotations

from . import miniyaml
from .errors import RecipeError

try:
    import yaml as _yaml
except ImportError:  # e.g. the Python bundled with an official Blender build
    _yaml = None

BACKEND = "pyyaml" if _yaml is not None else "miniyaml"

_TAG = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null")}
_REFUSED = {  # the same messages as miniyaml's
    _TAG + "timestamp": "timestamps are not supported, quote the value",
    _TAG + "merge": "merge keys are not supported",
    _TAG + "value": "the value key is not supported, quote it",
}


def read_text(path) -> str:
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except UnicodeDecodeError:
        raise RecipeError("cannot read the file: it is not UTF-8 text", file=path) from None
    except OSError as e:
        raise RecipeError(f"cannot read the file: {e.strerror or e}", file=path) from None


def load_yaml(path, backend: str | None = None):
    """Parse the YAML file at ``path``; returns (data, lines). Errors are one-line RecipeErrors.

    ``backend``: None (PyYAML if importable, else miniyaml), "pyyaml" or "miniyaml".
    """
    text = read_text(path)
    backend = backend or BACKEND
    if backend == "pyyaml":
        if _yaml is None:
            raise RuntimeError("PyYAML is not importable")
        return _load_pyyaml(text, path)
    if backend != "miniyaml":
        raise ValueError(f"unknown YAML backend {backend!r}")
    try:
        return miniyaml.parse(text)
    except miniyaml.YAMLSubsetError as e:
        raise RecipeError(f"invalid YAML: {e.message}", file=path, line=e.line) from None


def _load_pyyaml(text: str, path):
    loader = _yaml.SafeLoader(text)
    try:
        try:
            root = loader.get_single_node()
        except _yaml.MarkedYAMLError as e:
            mark = e.problem_mark or e.context_mark
            problem = e.problem or e.context or "syntax error"
            if e.context and e.problem:
                problem = f"{problem} ({e.context})"
            raise RecipeError(f"invalid YAML: {problem}", file=path,
                              line=None if mark is None else mark.line + 1) from None
        except _yaml.YAMLError as e:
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

    def fail(self, message, node):
        raise RecipeError(f"invalid YAML: {message}", file=self.path, line=node.start_mark.line + 1)

    def node(self, node, path):
        if isinstance(node, _yaml.ScalarNode):
            if node.tag in _REFUSED:
                self.fail(f"{_REFUSED[node.tag]}: {node.value!r}", node)
            if node.tag not in _SCALAR_TAGS:
                self.fail(f"the tag {node.tag!r} is not supported", node)
            return self.loader.construct_object(node)
        if id(node) in self.active:
            self.fail("recursive aliases are not supported", node)
        self.active.add(id(node))
        try:
            if isinstance(node, _yaml.SequenceNode) and node.tag == _TAG + "seq":
                out = []
                for i, item in enumerate(node.value):
                    self.lines[path + (i,)] = item.start_mark.line + 1
                    out.append(self.node(item, path + (i,)))
                return out
            if isinstance(node, _yaml.MappingNode) and node.tag == _TAG + "map":
                out, first = {}, {}
                for key_node, value_node in node.value:
                    if not isinstance(key_node, _yaml.ScalarNode):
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
