"""Looking at results: matplotlib plots (:mod:`~scara_pin.viz.plots`) and the meshcat viewer
(:mod:`~scara_pin.viz.viewer`). Nothing here is imported by ``import scara_pin``; each module
imports its optional dependency (matplotlib, meshcat) when first used.
"""
