"""skisnow analysis: geometry, cameras, point-mass friction, material tests, diagnosis.

This package never imports Exudyn; everything above it (``exudyn_models``,
``fmu_wrappers``, ``skisnow``) may import it.
"""
