"""Plots.  matplotlib is imported only in this package; each function takes a result object and returns
a ``matplotlib.figure.Figure``.  :func:`save_figure` writes PNG and SVG atomically.

- :mod:`.modal`: gearing deformation per mode (Fig. 6).
- :mod:`.response`: gear-force amplitudes per harmonic grouped by creepage (Fig. 7), time course
  (Fig. 8), frequency response with harmonics and natural frequencies marked.
"""
