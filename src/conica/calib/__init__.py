"""Calibration from board images or corner files (paper section IV).

``calibrate`` is the one-call pipeline; the pieces (corner extraction,
corner files, the initial approximation) are usable on their own.
See docs/calibration.md.
"""
