"""docs/recipe.md stays true: every key of its reference block validates as written, every `key: null`
that the page shows validates, and so does every other YAML snippet and `blendgen` command it shows."""

import copy
import re
import shlex

import pytest
import yaml

from blendgen.cli import build_parser
from blendgen.recipe import RecipeError, aircraft, birds, family, resolve_recipe
from blendgen.recipe.schema import FLIGHT_SOURCES, SCENE_KINDS
from conftest import REPO

DOC = REPO / "docs" / "recipe.md"
KEY = re.compile(r"(?P<indent> *)(?P<item>- )?(?P<key>\w+):(?P<value>[^#]*?)\s*(#.*)?")
SECTION = re.compile(r" *# (?P<kinds>[a-z]+(?: and [a-z]+)*):")  # e.g. "# field and urban:" in scene
BASE = {"name": "doc", "frames": 4, "drones": [{"name": "alpha", "flight": {"points": [[0, 4, 1.5], [1, 3, 1.5]]}}],
        "birds": [{"name": "gull", "flight": {"points": [[0, 5, 2.5], [2, 5, 2.5]]}}],
        "aircraft": [{"name": "cessna", "flight": {"points": [[0, 80, 30], [40, 80, 30]]}}]}
# the design key blocks of "Drone models", "Birds" and "Aircraft": (spec of the block's keys, where a value goes, the model)
# (a glider's block, whose keys a fixed-wing's and a bird's share, first)
DESIGNS = [(aircraft.GLIDER, "aircraft", "glider"), (family.MULTIROTOR, "drones", "large_quad"),
           (family.FIXED_WING, "drones", "fixed_wing"), (birds.DESIGN, "birds", "pigeon"),
           (aircraft.AIRPLANE, "aircraft", "light_aircraft"), (aircraft.HELICOPTER, "aircraft", "helicopter"),
           (aircraft.BALLOON, "aircraft", "balloon"), (aircraft.KITE, "aircraft", "kite")]


def code_blocks(text: str) -> list[list[str]]:
    """The page's indented code blocks (paragraphs all of whose lines are indented), without the indent."""
    paragraphs = [p.splitlines() for p in re.split(r"\n[ \t]*\n", text)]
    return [[line[4:] for line in p] for p in paragraphs if all(line.startswith("    ") for line in p)]


def reference_rows(block: list[str]) -> list[tuple]:
    """(key path, value as written, scene kinds it is shown for) of every key line of the reference."""
    rows, stack, kinds = [], [], None  # stack: (indent, key path) of the open keys
    for line in block:
        section = SECTION.fullmatch(line)
        if section:
            kinds = section["kinds"].split(" and ")
            continue
        match = KEY.fullmatch(line)
        if not match:
            continue  # comments continuing a key's
        indent = len(match["indent"])
        if match["item"]:  # "- key: value": the first item of the list above
            while stack[-1][0] >= indent:
                stack.pop()
            stack.append((indent, stack[-1][1] + (0,)))
            indent += 2
        while stack and stack[-1][0] >= indent:
            stack.pop()
        path = (stack[-1][1] if stack else ()) + (match["key"],)
        stack.append((indent, path))
        if path[0] != "scene":
            kinds = None
        scene_key = path[0] == "scene" and path != ("scene", "kind")  # a key of the kinds shown (default: all)
        rows.append((path, match["value"], (kinds or SCENE_KINDS) if scene_key else [None]))
    # a key with nothing after it opens the keys below it (scene:, drones:, ...): nothing to validate itself
    return [(path, value, kinds) for i, (path, value, kinds) in enumerate(rows)
            if value or not (i + 1 < len(rows) and rows[i + 1][0][:len(path)] == path)]


def recipe_with(path: tuple, value, kind) -> dict:
    """The base recipe with ``value`` at ``path`` (the scene of ``kind``; a flight source replaces the
    base flight's points)."""
    recipe = copy.deepcopy(BASE)
    if kind is not None:
        recipe["scene"] = {"kind": kind, **({"file": "env.blend"} if kind == "blend" else {})}
    parent = recipe
    for key, below in zip(path[:-1], path[1:]):  # a list item below a key opens as a list of one (scene.trees)
        parent = parent.setdefault(key, [{}] if isinstance(below, int) else {}) if isinstance(key, str) else parent[key]
    if path[-1] in FLIGHT_SOURCES and value is not None and path[-2] == "flight":
        parent.clear()
    parent[path[-1]] = value
    return recipe


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """(the page's text, its code blocks, the reference rows, a validating function)."""
    root = tmp_path_factory.mktemp("doc")
    for folder in ("trajectories", "scenes"):  # the page's paths are relative to a recipe one folder down
        (root / folder).symlink_to(REPO / folder)
    (root / "recipes").mkdir()
    (root / "recipes" / "env.blend").write_bytes(b"BLENDER-v500")  # validation reads its signature only
    text = DOC.read_text()
    blocks = code_blocks(text)
    (reference,) = [b for b in blocks if b[0].startswith("name:")]
    rows = reference_rows(reference)

    def validate(path, value, kind):
        resolve_recipe(recipe_with(path, value, kind), root / "recipes" / "doc.yaml", {})

    return text, blocks, rows, validate


def failures(checks, validate) -> list[str]:
    found = []
    for path, value, kind in checks:
        try:
            validate(path, value, kind)
        except RecipeError as error:
            where = ".".join(map(str, path)) + (f" (scene kind {kind})" if kind else "")
            found.append(f"{where}: {value!r}: {error}")
    return found


def test_every_key_of_the_reference_validates_as_written(page):
    _, _, rows, validate = page
    assert len(rows) > 60 and ("drones", 0, "flight", "encounter") in [path for path, _, _ in rows]
    checks = [(path, yaml.safe_load(value or "null"), kind) for path, value, kinds in rows for kind in kinds]
    found = failures(checks, validate)
    assert not found, "\n".join(found)


def test_every_null_the_page_shows_validates(page):
    text, _, rows, validate = page
    shown = set(re.findall(r"\b(\w+): null\b", text))
    assert {"hdri", "time_of_day", "rotation", "flight", "library", "speed", "encounter"} <= shown
    checks, unknown = [], []
    for key in sorted(shown):
        at = [(path, kinds) for path, _, kinds in rows if path[-1] == key]
        unknown += [] if at else [key]
        checks += [(path, None, kind) for path, kinds in at for kind in kinds]
    assert not unknown, f"docs/recipe.md shows these keys as null but its reference has no such key: {unknown}"
    found = failures(checks, validate)
    assert not found, "\n".join(found)


def test_every_other_snippet_validates_and_every_command_parses(page):
    _, blocks, rows, validate = page
    paths = {path[-1]: path for path, _, _ in reversed(rows)}  # a key's first place (a drone's, not a bird's)
    checks, commands, designs = [], 0, 0
    for block in blocks:
        if block[0].startswith("name:"):
            continue
        keys = [k for line in block if not line.startswith("blendgen") for k in yaml.safe_load(line) or {}]
        design = next((d for d in DESIGNS if keys and all(k in d[0].fields for k in keys)), None)
        for line in block:
            if not (line.startswith("blendgen") or yaml.safe_load(line)):
                continue  # blank, or a comment going on from the line above
            if line.startswith("blendgen "):  # a command: its options exist and its files too
                args = build_parser().parse_args(shlex.split(line)[1:])
                assert (REPO / args.recipe).is_file()
                commands += 1
            elif not line.startswith("blendgen:"):  # not a message blendgen prints
                ((key, value),) = yaml.safe_load(line).items()
                if design is None:
                    checks.append((paths[key], value, None))
                    continue
                _, where, model = design  # a design key, in a drone or bird of a model of its kind
                checks.append(((where, 0), {**BASE[where][0], "model": model, "design": {key: value}}, None))
                designs += 1
    assert len(checks) >= 7 and commands >= 1  # the encounter examples and the batch command
    assert designs >= 15 + 8 + 5 + 7 + 6 + 3 + 3 + 2  # multirotor, fixed-wing, bird and aircraft design keys
    found = failures(checks, validate)
    assert not found, "\n".join(found)
