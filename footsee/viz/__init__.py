"""footsee.viz: the workbench's views.

* :mod:`~footsee.viz.pressure` -- pad frames in the paper's colours with a data range and a colour bar in
  levels and kPa, labelled feet; :mod:`~footsee.viz.pad_raster` the same as fast numpy pixels
* :mod:`~footsee.viz.curves` -- joint-angle curves of steps, the activity timeline (§5);
  :mod:`~footsee.viz.timeline` a recognized take's timeline and the player's lanes
* :mod:`~footsee.viz.stick` -- 2D stick figures (no VTK needed)
* :mod:`~footsee.viz.avatar` -- the 3D avatar with pyvista; :mod:`~footsee.viz.scene` the player's two bodies
* :mod:`~footsee.viz.panels` -- the Fig. 6 panel, pressure beside pose
* the paper's figures on any data: :mod:`~footsee.viz.fig3`, :mod:`~footsee.viz.fig4`,
  :mod:`~footsee.viz.fig5`, :mod:`~footsee.viz.fig6`, :mod:`~footsee.viz.confusion`,
  :mod:`~footsee.viz.sweeps` (accuracy against latency, the sweeps)
* :mod:`~footsee.viz.animation` -- GIF/MP4 of a session excerpt
* the interactive tools: :mod:`~footsee.viz.explorer` (notebook 06), :mod:`~footsee.viz.labeller`
  (notebook 08), :mod:`~footsee.viz.player` (notebook 09; :mod:`~footsee.viz.controller_log` is its one
  adapter to the controller, :mod:`~footsee.viz.player_export` its MP4), sharing :mod:`~footsee.viz.scrub`

matplotlib and pyvista are imported only when a function draws, so importing
this package stays cheap.
"""

from .animation import animate_session, frame_schedule
from .curves import event_correct, plot_activity_timeline, plot_step_angles, step_angle_curves
from .panels import draw_pose, fig6_panel, pressure_beside_pose
from .pressure import draw_feet, draw_pressure, level_colors, pressure_cmap, pressure_rgba
from .stick import draw_stick, joint_sides, stick_bounds, stick_projection, update_stick, view_axes

__all__ = [
    "animate_session", "frame_schedule",
    "event_correct", "plot_activity_timeline", "plot_step_angles", "step_angle_curves",
    "draw_pose", "fig6_panel", "pressure_beside_pose",
    "draw_feet", "draw_pressure", "level_colors", "pressure_cmap", "pressure_rgba",
    "draw_stick", "joint_sides", "stick_bounds", "stick_projection", "update_stick", "view_axes",
]
