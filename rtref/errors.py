"""The errors rtref raises at its public edges."""


class SceneError(ValueError):
    """A scene file or dict is invalid.

    The message is one line: ``FILE: KEY.PATH: what was expected, got what was given``.
    """
