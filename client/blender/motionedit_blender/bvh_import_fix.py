"""Blender 3.4's bundled BVH importer opens files with mode 'rU', which Python
3.11 removed (Debian 12's Blender runs on its Python 3.11, so File > Import >
BVH fails with "invalid mode: 'rU'"). While the add-on is enabled, that
module's `open` drops the 'U'. Does nothing where the importer is fine."""

import builtins
import sys

_patched = None


def _open(file, mode="r", *args, **kwargs):
    return builtins.open(file, mode.replace("U", ""), *args, **kwargs)


def apply():
    global _patched
    if sys.version_info < (3, 11):
        return
    try:
        from io_anim_bvh import import_bvh
    except ImportError:
        return
    try:
        with open(import_bvh.__file__, encoding="utf-8") as f:
            if "'rU'" not in f.read():
                return
    except OSError:
        return
    import_bvh.open = _open
    _patched = import_bvh


def revert():
    global _patched
    if _patched is not None and getattr(_patched, "open", None) is _open:
        del _patched.open
    _patched = None
