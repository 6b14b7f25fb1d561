"""The hostile-input fuzz of tests/test_hostile.py, larger and slower: N generated recipes (and the listed
cases) through ``blendgen validate``/``render``/``batch`` in this process, each checked for a clean end
(exit 0, or exit 2 with one ``blendgen: error:`` line), no file created, and a time limit. Then the
extremes (tests/hostile.py ``extreme_cases``: tiny, huge, subnormal and the boundary values of every
number that feeds the flight dynamics), first: each must be refused in one line, or render (3 frames
at 32x24, in this process as a worker does) without an error and with finite poses in its metadata.
Prints a summary and the first problems; exits 1 if there are any.

    .venv/bin/python benchmarks/fuzz_recipes.py [--count 5000] [--seed 1] [--no-extremes]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "tests")]

from hostile import extreme_cases, generated_cases, listed_cases  # noqa: E402
from test_hostile import Timeout, one_error_line, run_case  # noqa: E402


def render_extremes(work: Path, problems: list[str]) -> tuple[int, int]:
    """(refused, rendered) of the extreme cases; a valid one that fails to render is a problem."""
    from blendgen.atomic import confine
    from blendgen.blender.run import render_sequence
    from blendgen.orchestrate.manifest import recipe_hash
    from blendgen.recipe import load_recipe

    refused, rendered, seen = 0, 0, set()
    for k, (name, files, argv) in enumerate(extreme_cases()):
        folder = work / f"extreme{k}"
        try:
            status, _, stderr, _ = run_case(folder, files, argv)
            if status == 2:
                one_error_line(stderr)
                refused += 1
                continue
            recipe = load_recipe(folder / "r.yaml")
            if recipe_hash(recipe) in seen:  # e.g. a tiny coordinate that resolves to 0: rendered already
                continue
            seen.add(recipe_hash(recipe))
            with confine(folder / "out"):
                render_dir = render_sequence(recipe, folder / "out", log=lambda line: None)
            text = (render_dir / "metadata.json").read_text()
            assert "NaN" not in text and "Infinity" not in text, "non-finite values in the metadata"
            rendered += 1
        except Exception as e:  # an assertion, a timeout, or the render's own exception
            problems.append(f"{name}: {type(e).__name__}: {str(e)[:300]}")
            print(problems[-1], flush=True)
    return refused, rendered


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--no-extremes", action="store_true", help="skip the extremes (they render)")
    args = parser.parse_args()
    outcomes, problems, slowest = Counter(), [], (0.0, "")
    tic = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="blendgen-fuzz-") as work:
        if not args.no_extremes:  # first: a deep-nesting case cut short by its time limit can leave Python's
            before = len(problems)  # recursion count off, and a render would then stop with RecursionError
            refused, rendered = render_extremes(Path(work), problems)
            print(f"extremes in {time.monotonic() - tic:.1f} s: {refused} refused in one line, {rendered} distinct "
                  f"valid ones rendered, {len(problems) - before} problems", flush=True)
            tic = time.monotonic()
        cases = [*listed_cases(), *generated_cases(args.count, args.seed)]
        for k, (name, files, argv) in enumerate(cases):
            try:
                status, _, stderr, seconds = run_case(Path(work) / f"case{k}", files, argv)
                if status == 2:
                    one_error_line(stderr)
                elif status != 0:
                    raise AssertionError(f"exit {status}: {stderr[-200:]}")
                outcomes[status] += 1
                slowest = max(slowest, (seconds, name))
            except (AssertionError, Timeout) as e:
                problems.append(f"{name}: {type(e).__name__}: {e}")
        print(f"{len(cases)} cases in {time.monotonic() - tic:.1f} s: {outcomes[2]} refused in one line, "
              f"{outcomes[0]} valid, {len(problems)} problems; slowest {slowest[0]:.3f} s ({slowest[1]})")
    for problem in problems[:20]:
        print("  " + problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
