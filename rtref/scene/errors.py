"""The one exception of the scene package, :class:`SceneError` (also ``rtref.SceneError``)."""


class SceneError(ValueError):
    """A scene file or dict, or a render setting, is invalid.

    The message is one line: ``FILE: KEY.PATH: what was expected, got what was given``.
    """
