"""The one base class for errors caused by the user's input: reported as one line, no traceback."""


class UserError(Exception):
    """Bad input (recipe, dataset, library): the message names the file and what was expected."""
