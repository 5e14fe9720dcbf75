"""Looking at results.

Nothing here is imported by ``import scara_pin``, and each module imports its optional
dependency when first used (a missing one raises
:class:`~scara_pin.exceptions.MissingDependencyError` naming the extra to install):

- :mod:`~scara_pin.viz.plots`: matplotlib plots of simulation results (extra ``plots``);
- :mod:`~scara_pin.viz.paper_figures`: the paper's Figs. 4–15 from a reproduction (``plots``);
- :mod:`~scara_pin.viz.between_ticks`: the torque at the ticks and the error between them,
  explicit against implicit sliding control (``plots``);
- :mod:`~scara_pin.viz.viewer`: the robot in meshcat (``RobotViewer``), live or as a
  self-contained HTML file (extra ``viz``), built on :mod:`~scara_pin.viz.server` (the meshcat
  server process: 127.0.0.1 only by default, isolated, dying with its parent),
  :mod:`~scara_pin.viz.recording` (the recorded scene and the static page),
  :mod:`~scara_pin.viz.meshes` (meshes only from the robot's own directories),
  :mod:`~scara_pin.viz.limits` (600 s of playback, 100 MB pages), :mod:`~scara_pin.viz.camera`
  (framing) and :mod:`~scara_pin.viz.motion` (paths, animations);
- :mod:`~scara_pin.viz.demo`: a demo motion for the viewer.
"""
