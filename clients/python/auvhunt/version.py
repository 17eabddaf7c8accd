"""The package's version: the installed distribution's (the project's, as
``auvhunt --version`` prints it), or ``"0+source"`` in the source tree."""

import os
from importlib import metadata

__all__ = ["__version__"]


def _version():
    """The version of the distribution this file belongs to, or
    ``"0+source"`` when it belongs to none (the source tree)."""
    try:
        distribution = metadata.distribution("auvhunt")
    except metadata.PackageNotFoundError:
        return "0+source"
    installed = os.path.realpath(
        str(distribution.locate_file(os.path.join("auvhunt", "version.py"))))
    if installed != os.path.realpath(__file__):
        return "0+source"  # another copy is installed; this is not it
    return distribution.version


__version__ = _version()
