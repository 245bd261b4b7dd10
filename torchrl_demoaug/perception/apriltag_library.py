"""pupil-apriltags' detector, released safely.

pupil-apriltags 1.0.4 frees the tag families before the detector that still
points at them (its ``Detector.__del__``; pupil-labs/apriltags issue 46), which
crashes the process now and then when a detector is garbage-collected or the
interpreter exits. ``SafeDetector`` owns a ``pupil_apriltags.Detector`` and
releases it itself, detector first, then marks it released so that its own
``__del__`` does nothing.
"""

from __future__ import annotations

import weakref

import numpy as np
import pupil_apriltags


def _release(detector: pupil_apriltags.Detector) -> None:
    if detector.tag_detector_ptr is None:
        return
    library = detector.libc
    library.apriltag_detector_destroy.restype = None
    library.apriltag_detector_destroy(detector.tag_detector_ptr)
    for family, pointer in detector.tag_families.items():
        destroy = getattr(library, f"{family}_destroy")
        destroy.restype = None
        destroy(pointer)
    detector.tag_detector_ptr = None  # pupil's __del__ skips a released detector


class SafeDetector:
    def __init__(self, **detector_options):
        self._detector = pupil_apriltags.Detector(**detector_options)
        # Runs when this object goes or, at the latest, at interpreter exit (before module teardown).
        weakref.finalize(self, _release, self._detector)

    def detect(self, gray: np.ndarray, **options) -> list:
        """pupil-apriltags' ``Detector.detect`` (``options``: its pose-estimation arguments)."""
        return self._detector.detect(np.ascontiguousarray(gray), **options)
