"""The exceptions tilelight raises. Each carries the message the command line prints."""


class TilelightError(Exception):
    """The base of every error tilelight raises."""


class SceneError(TilelightError, ValueError):
    """A scene is wrong: a file (which file, which line or field, what is allowed), or a
    mesh's arrays, a material, a light or a texture built in Python."""


class UsageError(TilelightError, ValueError):
    """An argument is wrong: a camera, an image size, an output's name or ``out=`` array, a
    setting the backend does not have."""


class DeviceError(TilelightError, RuntimeError):
    """The Vulkan side failed: no loader or device, a lost device, a frame past its timeout,
    out of memory, or (with ``validation=True``) a validation layer's message."""
