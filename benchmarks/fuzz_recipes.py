"""The hostile-input fuzz of tests/test_hostile.py, larger and slower: N generated recipes (and the listed
cases) through ``blendgen validate``/``render``/``batch`` in this process, each checked for a clean end
(exit 0, or exit 2 with one ``blendgen: error:`` line), no file created, and a time limit. Prints a
summary and the first problems; exits 1 if there are any.

    .venv/bin/python benchmarks/fuzz_recipes.py [--count 5000] [--seed 1]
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

from hostile import generated_cases, listed_cases  # noqa: E402
from test_hostile import Timeout, one_error_line, run_case  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    outcomes, problems, slowest = Counter(), [], (0.0, "")
    tic = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="blendgen-fuzz-") as work:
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
