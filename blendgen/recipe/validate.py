"""A small declarative validation engine: specs check a value and return the resolved value.

A spec knows its type, range or choices, whether it is required, its default and whether ``null``
is a value of its own (``nullable``, e.g. a stereo baseline: null is mono). Elsewhere a key written
as ``null`` (or with no value) is a key not written: it gets its default. :class:`Map` adds unknown
keys (with did-you-mean), mutually exclusive keys, keys that need each other, "one of these is
required", and an optional ``finish(out, given, path, ctx)`` hook for cross-field resolution. The
first error raises a one-line :class:`RecipeError` naming file, line and key path.
"""

from __future__ import annotations

import copy
import difflib
import math
import os
import re

from .errors import RecipeError, format_path, short_repr


class Context:
    """Where values come from: the file shown in errors, its line map and its directory."""

    def __init__(self, file, lines: dict, base_dir: str, load_yaml=None, note: str | None = None):
        self.file, self.lines, self.base_dir = file, lines, base_dir
        self.load_yaml, self.note = load_yaml, note

    def line(self, path):
        path = tuple(path)
        while path and path not in self.lines:
            path = path[:-1]
        return self.lines.get(path)

    def fail(self, path, message: str) -> RecipeError:
        return RecipeError(message, file=self.file, line=self.line(path), keypath=path, note=self.note)

    def expected(self, path, what: str, got, hint: str = "") -> RecipeError:
        return self.fail(path, f"expected {what}, got {short_repr(got)}{hint}")

    def referenced(self, via) -> str:
        """The note of errors in a file that key path ``via`` of this one names: where it was referenced
        from (and this file's own note)."""
        here = f"referenced from {self.file}" + (f":{self.line(via)}" if self.line(via) else "")
        return here + f" {format_path(via)}" + (f"; {self.note}" if self.note else "")

    def load_document(self, abs_path: str, spec, via):
        """Validate another YAML file (e.g. a trajectory) against ``spec``; errors point into it
        and mention where it was referenced from."""
        here = self.referenced(via)
        try:
            data, lines = self.load_yaml(abs_path)
        except RecipeError as e:
            e.note = here
            raise
        sub = Context(abs_path, lines, os.path.dirname(abs_path), self.load_yaml, note=here)
        return check(spec, data, (), sub)


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _num(x) -> str:
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e16:
        return str(int(x))
    return f"{x:g}" if isinstance(x, float) else str(x)


# Every number lies in [-LIMIT, LIMIT] unless its spec says otherwise, and is 0 or at least 1 / LIMIT in
# size: Blender (float32) and every geometric computation (the flight dynamics divide by fps, speeds,
# radii, rates) stay well away from overflow and from subnormals, and no range check can be skipped.
LIMIT = 1e6


def check(spec, value, path, ctx: Context):
    """Validate ``value`` (possibly None) against ``spec``; returns the resolved value."""
    if value is None:
        if spec.nullable:
            return None
        raise ctx.expected(path, spec.expected(), value)
    return spec.check(value, tuple(path), ctx)


class Spec:
    plural = "values"

    def __init__(self, *, default=None, required: bool = False, nullable: bool = False,
                 doc: str = ""):
        self.default, self.required, self.nullable, self.doc = default, required, nullable, doc

    def replace(self, **changes):
        new = copy.copy(self)
        new.__dict__.update(changes)
        return new

    def expected(self) -> str:
        raise NotImplementedError

    def check(self, value, path, ctx):
        raise NotImplementedError


class Bool(Spec):
    plural = "booleans"

    def expected(self):
        return "true or false"

    def check(self, value, path, ctx):
        if not isinstance(value, bool):
            raise ctx.expected(path, self.expected(), value)
        return value


class Num(Spec):
    """A real number (int or float, finite) with optional bounds; ``lo_open``: lo excluded."""

    noun, plural = "a number", "numbers"

    def __init__(self, lo=-LIMIT, hi=LIMIT, *, lo_open: bool = False, **kw):
        super().__init__(**kw)
        self.lo, self.hi, self.lo_open = lo, hi, lo_open

    def type_ok(self, value) -> bool:
        return isinstance(value, (int, float)) and not isinstance(value, bool)

    def expected(self):
        return f"{self.noun} in {'(' if self.lo_open else '['}{_num(self.lo)}, {_num(self.hi)}]"

    def check(self, value, path, ctx):
        if not self.type_ok(value):
            hint = ""
            if isinstance(value, str) and _looks_numeric(value):
                hint = " (YAML 1.1 reads this as text: write e.g. 1000 or 1.0e+3)"
            raise ctx.expected(path, self.expected(), value, hint)
        if isinstance(value, float) and not math.isfinite(value):
            raise ctx.expected(path, f"a finite {self.noun[2:]}", value)
        if value < self.lo or (self.lo_open and value == self.lo) or value > self.hi:
            raise ctx.expected(path, self.expected(), value)
        if value and abs(value) < 1 / LIMIT:
            raise ctx.expected(path, f"{self.expected()}, 0 or at least {_num(1 / LIMIT)} in size", value)
        return self.convert(value)

    convert = staticmethod(float)  # resolved numbers are floats (integers stay ints)


class Int(Num):
    noun, plural = "an integer", "integers"

    convert = staticmethod(int)

    def type_ok(self, value) -> bool:
        return isinstance(value, int) and not isinstance(value, bool)


class Str(Spec):
    """A string, optionally matching ``pattern`` or one of ``choices`` (with did-you-mean)."""

    plural = "strings"

    def __init__(self, *, pattern: str | None = None, choices=None, what: str | None = None, **kw):
        super().__init__(**kw)
        self.pattern, self.choices, self.what = pattern, choices, what

    def expected(self):
        if self.what:
            return self.what
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.pattern:
            return f"a string matching {self.pattern}"
        return "a string"

    def check(self, value, path, ctx):
        if not isinstance(value, str):
            raise ctx.expected(path, self.expected(), value)
        if self.choices is not None and value not in self.choices:
            close = difflib.get_close_matches(value, self.choices, n=1)
            err = ctx.expected(path, self.expected(), value)
            if close:
                err.message += f" (did you mean {close[0]!r}?)"
            raise err
        if self.pattern is not None and not re.fullmatch(self.pattern, value):
            raise ctx.expected(path, self.expected(), value)
        return value


class File(Str):
    """A path, relative to the file it is written in; must name an existing, readable file (starting
    with one of ``magic``, when given: the signatures of its format). Resolves to an absolute path."""

    def __init__(self, *, suffixes=(), magic=(), **kw):
        super().__init__(**kw)
        self.suffixes, self.magic = tuple(suffixes), tuple(magic)

    def expected(self):
        kind = " or ".join(self.suffixes)
        return f"the path of an existing {kind + ' ' if kind else ''}file"

    def check(self, value, path, ctx):
        if not isinstance(value, str) or not value.strip():
            raise ctx.expected(path, self.expected(), value)
        if self.suffixes and not value.lower().endswith(self.suffixes):
            raise ctx.expected(path, f"a {' or '.join(self.suffixes)} file", value)
        full = os.path.abspath(os.path.join(ctx.base_dir, os.path.expanduser(value)))
        if not os.path.isfile(full):
            raise ctx.fail(path, f"expected {self.expected()}, got {value!r} (no file {full})")
        try:
            with open(full, "rb") as handle:
                head = handle.read(16)
        except OSError as e:
            raise ctx.fail(path, f"expected a readable file, got {value!r} ({e.strerror})") from None
        if self.magic and not head.startswith(self.magic):
            kind = " or ".join(self.suffixes)
            raise ctx.fail(path, f"expected a {kind} file, got {value!r}, which is "
                           f"{'empty' if not head else 'not one (it does not start like one)'}")
        return full


class FileOr(Spec):
    """A mapping checked by ``spec``, or the path of a YAML file holding one (e.g. a scene in scenes/)."""

    def __init__(self, spec: Spec, **kw):
        super().__init__(**kw)
        self.spec, self.file = spec, File(suffixes=(".yaml", ".yml"))

    def expected(self):
        return f"{self.spec.expected()} or the path of a .yaml file holding one"

    def check(self, value, path, ctx):
        if isinstance(value, str):
            return ctx.load_document(self.file.check(value, path, ctx), self.spec, via=path)
        return self.spec.check(value, path, ctx)


class Vec(Spec):
    """A list of exactly ``n`` items, each checked by ``item``."""

    def __init__(self, item: Spec, n: int, **kw):
        super().__init__(**kw)
        self.item, self.n = item, n

    def expected(self):
        return f"a list of {self.n} {self.item.plural}"

    def check(self, value, path, ctx):
        if not isinstance(value, list) or len(value) != self.n:
            raise ctx.expected(path, self.expected(), value)
        return [check(self.item, v, path + (i,), ctx) for i, v in enumerate(value)]


class List(Spec):
    """A list of ``min_len..max_len`` items; ``unique``: a key that must differ between items."""

    def __init__(self, item: Spec, *, min_len: int = 0, max_len: int | None = None,
                 unique: str | None = None, what: str = "items", **kw):
        super().__init__(**kw)
        self.item, self.min_len, self.max_len, self.unique, self.what = item, min_len, max_len, unique, what

    def expected(self):
        if self.max_len is not None:
            return f"a list of {self.min_len} to {self.max_len} {self.what}"
        return f"a list of at least {self.min_len} {self.what}" if self.min_len else f"a list of {self.what}"

    def check(self, value, path, ctx):
        if not isinstance(value, list):
            raise ctx.expected(path, self.expected(), value)
        if len(value) < self.min_len or (self.max_len is not None and len(value) > self.max_len):
            raise ctx.expected(path, self.expected(), value)
        out, seen = [], {}
        for i, v in enumerate(value):
            item = check(self.item, v, path + (i,), ctx)
            if self.unique is not None:
                key = item[self.unique]
                if key in seen:
                    raise ctx.fail(path + (i, self.unique),
                                   f"expected a unique {self.unique}, got {key!r} "
                                   f"(already used by {format_path(path + (seen[key],))})")
                seen[key] = i
            out.append(item)
        return out


def _unset(spec, value) -> bool:
    """Whether a key written with ``value`` counts as not written (null where null is not a value)."""
    return value is None and not spec.nullable and not spec.required


class Map(Spec):
    """A mapping with known ``fields`` (name -> spec, in output order).

    ``exclusive``: pairs of keys that cannot both be given. ``one_of``: groups of which exactly
    one must be given. ``requires``: key -> other key that must be given with it.
    ``finish(out, given, path, ctx)``: called with the resolved dict and the set of keys given.
    Missing keys, and those written as null where null is not a value of theirs, get their default,
    resolved through the field's spec (a Map with default {} fills in its own defaults); a missing key
    whose default is None resolves to None.
    """

    def __init__(self, fields: dict, *, exclusive=(), one_of=(), requires=None, finish=None,
                 what: str = "a mapping", **kw):
        super().__init__(**kw)
        self.fields, self.exclusive, self.one_of = fields, tuple(exclusive), tuple(one_of)
        self.requires, self.finish, self.what = dict(requires or {}), finish, what

    def expected(self):
        return self.what

    def check(self, value, path, ctx):
        if not isinstance(value, dict):
            raise ctx.expected(path, self.expected(), value)
        for key in value:
            if not isinstance(key, str):
                raise ctx.fail(path + (key,), f"keys must be strings, got {key!r} (YAML 1.1 reads "
                               "yes/no/on/off/true/false and numbers as non-strings: quote the key)")
            if key not in self.fields:
                close = difflib.get_close_matches(key, list(self.fields), n=1)
                hint = f"did you mean {close[0]!r}?" if close else \
                    "expected one of " + ", ".join(self.fields)
                raise ctx.fail(path + (key,), f"unknown key {key!r} ({hint})")
        value = {k: v for k, v in value.items() if not _unset(self.fields[k], v)}
        for a, b in self.exclusive:
            if a in value and b in value:
                later = b if (ctx.line(path + (b,)) or 0) >= (ctx.line(path + (a,)) or 0) else a
                raise ctx.fail(path + (later,),
                               f"expected only one of {a!r} and {b!r}, got both")
        for group in self.one_of:
            if not any(k in value for k in group):
                raise ctx.fail(path, "expected one of " + " or ".join(repr(k) for k in group)
                               + ", got none")
        for key, other in self.requires.items():
            if key in value and other not in value:
                raise ctx.fail(path + (key,), f"expected {other!r} next to {key!r}, got no {other!r}")
        out = {}
        for name, spec in self.fields.items():
            if name in value:
                out[name] = check(spec, value[name], path + (name,), ctx)
            elif spec.required:
                raise ctx.fail(path + (name,), "required key is missing")
            elif spec.default is None:
                out[name] = None
            else:
                out[name] = check(spec, copy.deepcopy(spec.default), path + (name,), ctx)
        if self.finish is not None:
            out = self.finish(out, set(value), path, ctx)
        return out


class Variants(Spec):
    """A mapping whose ``key`` (e.g. ``kind``) picks the :class:`Map` that checks it; each variant's
    fields include ``key``; without a ``fallback`` the key is required. A key that belongs to another variant
    is named as such."""

    def __init__(self, key: str, variants: dict, *, fallback: str, what: str = "a mapping", **kw):
        super().__init__(**kw)
        self.key, self.variants, self.fallback, self.what = key, variants, fallback, what

    def expected(self):
        return self.what

    def check(self, value, path, ctx):
        if not isinstance(value, dict):
            raise ctx.expected(path, self.expected(), value)
        written = value.get(self.key)
        if written is None and self.fallback is None:
            raise ctx.fail(path + (self.key,), "required key is missing")
        choice = check(Str(choices=list(self.variants)), self.fallback if written is None else written,
                       path + (self.key,), ctx)
        spec = self.variants[choice]
        for key in value:
            owners = [name for name, other in self.variants.items() if key in other.fields]
            if key not in spec.fields and owners:
                raise ctx.fail(path + (key,), f"unknown key {key!r} for {self.key} {choice!r} "
                               f"(it belongs to {self.key} " + " or ".join(map(repr, owners)) + ")")
        return spec.check(value, path, ctx)
