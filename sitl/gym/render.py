"""The ``rgb_array`` picture: the vehicle and the rocket from the side (north-up) and from above.

Drawn with matplotlib's Agg canvas, without pyplot (no window, no global figure state), on one
figure kept between frames.  The vehicle is drawn as its two arms' line through its centre,
turned by its attitude; the setpoint as a cross; the rocket, once it flies, as a dot with its track.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sitl.core.frames import body_to_ned

#: picture size in pixels (width, height)
SIZE_PX = (640, 360)
#: half the width of the view around the setpoint (m)
VIEW_HALF_M = 6.0


class Renderer:
    """One figure, redrawn for each frame."""

    def __init__(self) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        dpi = 80
        self.fig = Figure(figsize=(SIZE_PX[0] / dpi, SIZE_PX[1] / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.side, self.top = self.fig.subplots(1, 2)
        self.track: list[tuple[float, float, float]] = []

    def draw(self, sim: Any, setpoint_ned_m: tuple[float, float, float]) -> np.ndarray:
        """The frame of ``sim`` now (H, W, 3 uint8)."""
        s = sim.state
        p = s.pos_ned_m
        arm = sim.vehicle.frame.arm_length_m
        c = arm * 0.7071067811865476  # the X frame's arms, 45° off the nose
        ends = [body_to_ned(s.q_wxyz, v) for v in ((c, c, 0.0), (-c, -c, 0.0), (c, -c, 0.0), (-c, c, 0.0))]
        up = body_to_ned(s.q_wxyz, (0.0, 0.0, -0.25))
        rocket = sim.rocket
        if rocket is None:
            self.track = []
        elif rocket.in_flight:
            self.track.append(rocket.pos_ned_m)
        sp = setpoint_ned_m
        for ax, (i, j), (xl, yl) in ((self.side, (0, 2), ("north (m)", "height (m)")),
                                     (self.top, (1, 0), ("east (m)", "north (m)"))):
            ax.clear()
            sign = -1.0 if j == 2 else 1.0  # the side view shows height (up), NED's z is down

            cx, cy = p[i], sign * p[j]
            for a, b in ((ends[0], ends[1]), (ends[2], ends[3])):
                ax.plot([cx + a[i], cx + b[i]], [cy + sign * a[j], cy + sign * b[j]], color="black", lw=2)
            ax.plot([cx, cx + up[i]], [cy, cy + sign * up[j]], color="tab:red", lw=1.5)
            sx, sy = sp[i], sign * sp[j]
            ax.plot([sx], [sy], marker="+", color="tab:green", markersize=12)
            if self.track:
                t = np.array(self.track)
                ax.plot(t[:, i], sign * t[:, j], color="tab:orange", lw=1)
                ax.plot([t[-1, i]], [sign * t[-1, j]], marker="o", color="tab:orange")
            ax.set_xlim(sx - VIEW_HALF_M, sx + VIEW_HALF_M)
            ax.set_ylim(sy - VIEW_HALF_M, sy + VIEW_HALF_M)
            ax.set_aspect("equal")
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
        self.side.set_title(f"t = {sim.t_us * 1e-6:5.2f} s" + ("   rocket loaded" if sim.rocket_loaded else ""))
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        self.fig.clear()
