"""Finds the motionedit Python client (client/python) for the add-on: already
importable (pip-installed, or on PYTHONPATH), else from the add-on's
preference "Client path", else MOTIONEDIT_PYTHONPATH, else build/python of the
checkout the add-on lives in."""

import importlib
import os
import sys


class ClientMissing(ImportError):
    pass


def _preference():
    try:
        import bpy
        addon = bpy.context.preferences.addons.get(__package__)
        return addon.preferences.client_path if addon else ""
    except (ImportError, AttributeError):
        return ""


def _candidates():
    if _preference():
        yield bpy_path(_preference())
    env = os.environ.get("MOTIONEDIT_PYTHONPATH")
    if env:
        yield from env.split(os.pathsep)
    here = os.path.dirname(os.path.abspath(__file__))
    yield os.path.normpath(os.path.join(here, "..", "..", "..", "build", "python"))


def bpy_path(path):
    """A path as Blender writes it ('//' = relative to the .blend file) made absolute."""
    try:
        import bpy
        return bpy.path.abspath(path)
    except ImportError:
        return path


def load_client():
    """The `motionedit` module; ClientMissing saying how to get it otherwise."""
    try:
        return importlib.import_module("motionedit")
    except ImportError:
        pass
    for path in _candidates():
        if os.path.isfile(os.path.join(path, "motionedit", "__init__.py")) and path not in sys.path:
            sys.path.append(path)
            try:
                return importlib.import_module("motionedit")
            except ImportError as e:
                raise ClientMissing("the motionedit Python client at %s does not import: %s (Blender's Python "
                                    "needs grpcio, protobuf and numpy)" % (path, e)) from None
    raise ClientMissing("the motionedit Python client is not importable: set the add-on's Client path (or "
                        "MOTIONEDIT_PYTHONPATH) to a build's build/python, or pip install client/python "
                        "into Blender's Python")
