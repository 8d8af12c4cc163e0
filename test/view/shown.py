"""What a screenshot of the viewer's default layout shows, against what the log says it should
show at the same simulated time (run_log.RunLog):

- the tank panel: every robot's hull where SHOAL_TRUTH puts it. The tank-to-pixel mapping is the
  layout's camera (layout.py: the eye 7 m above the water's surface, on the tank's axis, looking
  down, the world's +x up the screen, so +y to the right; z down) through a pinhole whose scale
  and centre are read from the page: the surface ring (radius R, the scene's water colour) is
  R * F / 7 pixels; a point at depth z is then F / (7 + z) pixels per metre.
- each camera panel: the camera's last frame at that time, turned upright (run_log.upright),
  scaled to the panel's image rectangle.
"""
import math

import numpy as np
from PIL import Image, ImageDraw
from scipy import ndimage

EYE_ABOVE_SURFACE_M = 7.0
WHITE = 255.0

# The bounds, stated once.
HULL_MIN_PX = 25            # a hull's expected silhouette (pixel centres inside) at least this big
HULL_VISIBLE_MIN = 0.4      # of it away from any label's badge (its own label's badge begins
                            # just below the hull's centre: 0.61-0.80 of it stays clear)
HULL_COVER_MIN = 0.35       # of that visible part in the robot's colour (measured: 0.44-0.88)
HULL_COLORED_MIN_PX = 12    # and at least this many pixels of it (a 3 x 3 dot has 9)
BADGE = 239                 # a label's badge over the view's white (grey levels, all channels)
HULL_AHEAD_MAX = 0.2        # where a hull has moved to: its colour was not there before
CAM_MAD_MAX = 1.0           # grey levels: mean |panel - frame| over the image rectangle (a black
                            # panel differs by the frames' mean, about 7)
CAM_MARGIN = 2.0            # every other camera's frame differs from the panel by this many
                            # times more (measured: 0.00-0.04 for the right one, 0.08+ others)
CAM_LATER_SLACK = 0.05      # the frame before or after it may not match better by more
LABEL_LEVELS = 30           # brighter than the frame by this much: a blob's label (masked, 3 px)
EDGE_LEVELS = 3             # the frame's steps steeper than this per pixel are left out


def gray(a):
    return a[..., :3].astype(float) @ np.array([0.299, 0.587, 0.114])


# ---- the tank panel

def robot_colored(a, color, tol=30.0):
    """Pixels that are the robot's colour as the viewer draws a lit solid, k * color for a shading
    k in [0.45, 1.1], also seen through (at least 20 %) a label's translucent badge or blended
    at an edge with the view's white or the badge's grey."""
    c = np.asarray(color, float)
    px = a[..., :3].astype(float)
    best = np.full(px.shape[:2], np.inf)
    for k in np.linspace(0.45, 1.1, 8):
        for beta in np.linspace(0.2, 1.0, 9):
            for back in (255.0, 239.0):
                ref = beta * k * c + (1 - beta) * back
                best = np.minimum(best, np.linalg.norm(px - ref, axis=-1))
    return best < tol


def near_badge(a):
    """Pixels within 2 px of a label's badge: a label drawn in the robot's colour is no hull."""
    badge = np.abs(a[..., :3].astype(int) - BADGE).max(axis=-1) <= 3
    return ndimage.binary_dilation(badge, iterations=2)


def water_like(a):
    """Pixels of the surface's lines (the scene's WATER colour over the view's white)."""
    a = a[..., :3].astype(float)
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    dr, dg = WHITE - r, WHITE - g
    return (b >= 235) & (dr >= 20) & (dg >= 12) & (dr > 1.15 * dg) & (dr < 1.9 * dg)


def fit_ring(mask, x0, y0):
    """Centre and radius (px) of the outermost ring of mask: per angle the farthest pixel, then a
    least-squares circle through those, twice. (cx, cy, r, spread_px)."""
    ys, xs = np.nonzero(mask)
    if len(xs) < 200:
        raise ValueError('no tank outline in the tank panel (%d water-coloured pixels)' % len(xs))
    cx, cy = xs.mean(), ys.mean()
    for _ in range(3):
        ang = np.arctan2(ys - cy, xs - cx)
        rad = np.hypot(xs - cx, ys - cy)
        bins = ((ang + math.pi) / (2 * math.pi) * 180).astype(int) % 180
        far = np.full(180, -1.0)
        idx = np.full(180, -1)
        for i in range(len(xs)):
            if rad[i] > far[bins[i]]:
                far[bins[i]], idx[bins[i]] = rad[i], i
        sel = idx[idx >= 0]
        px, py = xs[sel].astype(float), ys[sel].astype(float)
        r_med = np.median(np.hypot(px - cx, py - cy))
        keep = np.abs(np.hypot(px - cx, py - cy) - r_med) < 4
        px, py = px[keep], py[keep]
        # x^2 + y^2 + D x + E y + F = 0
        A = np.stack([px, py, np.ones_like(px)], axis=1)
        D, E, F = np.linalg.lstsq(A, -(px ** 2 + py ** 2), rcond=None)[0]
        cx, cy = -D / 2, -E / 2
        r = math.sqrt(cx ** 2 + cy ** 2 - F)
    spread = float(np.median(np.abs(np.hypot(px - cx, py - cy) - r)))
    return cx + x0, cy + y0, r, spread, int(keep.sum())


class TankView:
    """The tank-to-pixel mapping read from a screenshot's tank panel."""

    def __init__(self, a, panel, tank_radius_m):
        x0, y0, x1, y1 = panel
        self.cx, self.cy, self.r_px, self.spread, self.n = fit_ring(water_like(a[y0:y1, x0:x1]), x0, y0)
        self.f = self.r_px * EYE_ABOVE_SURFACE_M / tank_radius_m

    def pixel(self, x, y, z):
        s = self.f / (EYE_ABOVE_SURFACE_M + z)
        return self.cx + s * y, self.cy - s * x

    def hull_polygon(self, pos, yaw, size, center):
        """The hull box's silhouette: the convex hull of its 8 corners' pixels."""
        (px, py, pz), (l, w, h) = pos, size
        c, s = math.cos(yaw), math.sin(yaw)
        pts = []
        for dx in (-l / 2, l / 2):
            for dy in (-w / 2, w / 2):
                for dz in (-h / 2, h / 2):
                    bx, by, bz = center[0] + dx, center[1] + dy, center[2] + dz
                    pts.append(self.pixel(px + c * bx - s * by, py + s * bx + c * by, pz + bz))
        return convex_hull(pts)

    def describe(self):
        return 'tank ring centre (%.1f, %.1f) px, radius %.1f px (spread %.2f px, %d points)' % (
            self.cx, self.cy, self.r_px, self.spread, self.n)


def convex_hull(pts):
    pts = sorted(set(pts))
    if len(pts) < 3:
        return pts

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out
    lower, upper = half(pts), half(reversed(pts))
    return lower[:-1] + upper[:-1]


def polygon_mask(shape, poly, grow=0.0):
    """Pixels whose centres lie inside the polygon (grown outward by `grow` px)."""
    if grow:
        cx = sum(p[0] for p in poly) / len(poly)
        cy = sum(p[1] for p in poly) / len(poly)
        poly = [(cx + (x - cx) * (1 + grow / max(1e-6, math.hypot(x - cx, y - cy))),
                 cy + (y - cy) * (1 + grow / max(1e-6, math.hypot(x - cx, y - cy)))) for x, y in poly]
    img = Image.new('1', (shape[1], shape[0]), 0)
    # PIL fills pixel (i, j) when its top-left corner is inside; shift by half a pixel.
    ImageDraw.Draw(img).polygon([(x - 0.5, y - 0.5) for x, y in poly], fill=1)
    return np.asarray(img, bool)


# ---- the camera panels

def image_rects(a, area, cols, rows):
    """The dark image rectangle in each cell of the area's cols x rows grid (reading order):
    the rows and columns of the cell that are mostly dark (the fisheye frame's black corners and
    dark water; the view's background is light)."""
    x0, y0, x1, y1 = area
    g = gray(a)
    rects = []
    for r in range(rows):
        for c in range(cols):
            cx0, cx1 = x0 + (x1 - x0) * c // cols, x0 + (x1 - x0) * (c + 1) // cols
            cy0, cy1 = y0 + (y1 - y0) * r // rows, y0 + (y1 - y0) * (r + 1) // rows
            dark = g[cy0:cy1, cx0:cx1] < 60
            rows_in = np.nonzero(dark.mean(axis=1) > 0.5)[0]
            cols_in = np.nonzero(dark[rows_in].mean(axis=0) > 0.5)[0] if len(rows_in) else rows_in
            if len(rows_in) < 20 or len(cols_in) < 20:
                rects.append(None)
                continue
            rects.append((cx0 + cols_in[0], cy0 + rows_in[0], cx0 + cols_in[-1] + 1, cy0 + rows_in[-1] + 1))
    return rects


def scaled(frame, w, h):
    return np.asarray(Image.fromarray(frame).resize((w, h), Image.BILINEAR), float)


def label_mask(panel, frame):
    """The blob labels' badges drawn over the image: pixels much brighter than the frame."""
    h, w = panel.shape
    return ndimage.binary_dilation(panel - scaled(frame, w, h) > LABEL_LEVELS, iterations=3)


def edge_mask(frame, w, h):
    """Where the scaled frame changes by more than EDGE_LEVELS within a pixel (the fisheye
    circle's rim, every camera's alike): resampling differs most there, and tells nothing."""
    e = scaled(frame, w, h)
    step = np.maximum(ndimage.maximum_filter(e, 3) - e, e - ndimage.minimum_filter(e, 3))
    return ndimage.binary_dilation(step > EDGE_LEVELS, iterations=1)


def mad(panel, frame, mask):
    h, w = panel.shape
    return float(np.abs(panel - scaled(frame, w, h))[~mask].mean())
