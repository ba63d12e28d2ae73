"""The one error type the core raises for bad input."""


class HoldframeError(ValueError):
    """Bad input or parameters, with a one-line message that names what is wrong.

    The command line prints the message as ``holdframe: error: <message>``; the editor shows it
    in a dialog. Messages name the field (and index) at fault, e.g. ``original.t[3]: ...``.
    """
