"""``blendgen setup-blender BLENDER``: give an official Blender's bundled Python the PyYAML that
``blender -b -P blendgen/blender/entry.py`` reads recipes with.

That Python has the standard library and numpy. PyYAML goes into its own site-packages with its own pip
(bootstrapped by ensurepip where missing): Blender ignores the user's site-packages and PYTHONPATH, so
pip runs isolated (``-I``) and cannot fall back to a user install. Nothing is done when PyYAML imports
already. Runs outside Blender and imports no bpy.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

from blendgen.errors import UserError

PYYAML = "pyyaml>=6"  # the requirement of pyproject.toml
ENTRY = Path(__file__).with_name("entry.py")
_MARK = "blendgen-setup:"
_ASK = ("import importlib.util, sys; "
        f"print({_MARK!r}, importlib.util.find_spec('yaml') is not None, sys.executable)")
TIMEOUT = 600  # seconds for one step (pip downloads)


class SetupError(UserError):
    """A Blender or Python that cannot be asked or set up."""


def set_up(blender=None, python=None) -> str:
    """Install PyYAML into the bundled Python of the Blender binary ``blender``, or into the Python
    ``python``; returns the line to print. Raises SetupError."""
    if python is None:
        python, ready = ask_blender(blender)
    else:
        python, ready = str(python), imports_yaml(python)
    if ready:
        return f"{python}: PyYAML imports already; nothing to do"
    if _run(python, "-I", "-m", "pip", "--version", check=False).returncode != 0:
        _run(python, "-I", "-m", "ensurepip")
    _run(python, "-I", "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-input", PYYAML)
    if not (ask_blender(blender)[1] if blender is not None else imports_yaml(python)):
        raise SetupError(f"{python}: PyYAML was installed but does not import; install it there by hand")
    return f"{python}: PyYAML installed; render with: blender -b -P {ENTRY} -- RECIPE -o DIR"


def ask_blender(blender) -> tuple[str, bool]:
    """(the Python executable the Blender binary runs scripts with, whether it imports PyYAML)."""
    result = _run(blender, "-b", "--factory-startup", "--python-expr", _ASK, check=False)
    answers = [line.split(maxsplit=2)[1:] for line in result.stdout.splitlines() if line.startswith(_MARK)]
    if not answers:
        raise SetupError(f"{blender}: not a Blender that runs Python scripts (exit status {result.returncode}"
                         f"{_last_line(result)})")
    found, python = answers[-1]
    return python, found == "True"


def imports_yaml(python) -> bool:
    return _run(python, "-I", "-c", "import yaml", check=False).returncode == 0


def _run(*command, check=True):
    command = [str(part) for part in command]
    try:
        result = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT,
                                stdin=subprocess.DEVNULL)
    except OSError as e:
        raise SetupError(f"{command[0]}: cannot run it: {e.strerror or e}") from None
    except subprocess.TimeoutExpired:
        raise SetupError(f"{command[0]}: `{' '.join(command[1:])}` did not finish in {TIMEOUT} s") from None
    if check and result.returncode != 0:
        raise SetupError(f"{command[0]}: `{' '.join(command[1:])}` failed (exit status {result.returncode}"
                         f"{_last_line(result)})")
    return result


def _last_line(result) -> str:
    """': <the error line>' of a failed command's output (pip's 'ERROR:' line where it has one), or ''."""
    lines = [line.strip() for line in (result.stderr + "\n" + result.stdout).splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("ERROR:")]
    return f": {(errors or lines)[-1]}" if lines else ""
