"""Demonstrations: the project's file format, the VR importer, and the augmentation
that turns one demonstration into many successful episodes."""
