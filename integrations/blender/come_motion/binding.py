"""The `come` binding: the copy inside the add-on's zip, else one on Blender's Python path; and
the one model the add-on keeps loaded."""

import os

try:
    from .vendor import come  # noqa: F401  (the packaged add-on)
except ImportError:  # running from the repository, or the binding installed for Blender
    import come  # noqa: F401

_model = None
_model_dir = None


def addon_preferences(context):
    return context.preferences.addons[__package__].preferences


def library(context):
    """libcome as the preferences say (their path, else the binding's own search)."""
    prefs = addon_preferences(context)
    return come.load_library(bpy_abspath(prefs.library_path) or None)


def model(context):
    """The model of the add-on's preferences (or $COME_MODEL), loaded once per folder."""
    global _model, _model_dir
    prefs = addon_preferences(context)
    library(context)
    folder = bpy_abspath(prefs.model_dir) or os.environ.get("COME_MODEL", "")
    if not folder:
        raise RuntimeError("set the model folder in the COME Motion add-on's preferences")
    if _model is None or _model_dir != folder:
        come.set_num_threads(prefs.threads)
        _model = come.Model(folder)
        _model_dir = folder
    return _model


def bpy_abspath(path):
    import bpy

    return bpy.path.abspath(path) if path else ""
