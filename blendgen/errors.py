"""The one base class for errors caused by the user's input (reported as one line, no traceback), and
the one warning class for what a user should know while things go on."""

import warnings
from contextlib import contextmanager


class UserError(Exception):
    """Bad input (recipe, dataset, library): the message names the file and what was expected."""


class BlendgenWarning(UserWarning):
    """Something the user should know, e.g. a GPU request that renders on the CPU."""


def report_warnings(write) -> None:
    """Show every BlendgenWarning as one line ``blendgen: warning: ...`` through ``write``."""
    shown = warnings.showwarning

    def show(message, category, *rest, **kw):
        if issubclass(category, BlendgenWarning):
            write(f"blendgen: warning: {message}")
        else:
            shown(message, category, *rest, **kw)

    warnings.simplefilter("always", BlendgenWarning)
    warnings.showwarning = show


@contextmanager
def recipe_key(path: str):
    """Name the recipe key (e.g. ``drones[0]``) that the block builds from on any exception leaving it (the
    innermost name wins): a worker reports a failure that validation should have prevented with it."""
    try:
        yield
    except Exception as error:
        if not hasattr(error, "recipe_key"):
            error.recipe_key = path
        raise
