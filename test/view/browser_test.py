"""A real browser: shoal-view serves a recorded hexagon run, headless Chromium shows it, and two
screenshots, each at a simulated time read from the viewer (its control API, viewer_page.py),
must show what the log says at that time (shown.py):

- the tank panel: every robot's hull over the pixels where SHOAL_TRUTH puts its hull box,
  through the layout's camera (the mapping's scale and centre read from the tank's outline),
  in the robot's colour; a label (drawn in the same colour, on a grey badge) does not count;
- each of the 12 camera panels: that camera's last image_t frame, turned upright and scaled to
  the panel, closer to it than any other camera's frame, and not better matched by the frame
  before or after.

The first is taken paused mid-run (at a time no frame is about to change), the second after
playing on to the run's end; where a robot's hull is at the end and was not at the first, the
first must not show its colour. Both screenshots are kept (--artifact, and beside it _first).

Run: build/venv/bin/python3 test/view/browser_test.py --bin build/bin --artifact FILE.png"""
import argparse
import io
import math
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np
import yaml
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import shown  # noqa: E402
from run_log import RunLog, upright  # noqa: E402
from screenshot import Browser  # noqa: E402
from shoal.view.scene import PALETTE  # noqa: E402
from viewer_page import PageError, ViewerPage  # noqa: E402

W, H = 1600, 1000
TANK_PANEL = (0, 60, int(0.59 * W), int(0.56 * H))   # the layout's left 3/5, top 4/7
CAM_AREA = (int(0.6 * W), 40, W, H - 40)             # its right 2/5: the cameras, 4 x 3
FRAME_MARGIN_S = 0.02   # the first screenshot's time is this far from any frame's


def free_port():
    for _ in range(50):
        with socket.socket() as s:
            s.bind(('127.0.0.1', 0))
            p = s.getsockname()[1]
        with socket.socket() as s:
            try:
                s.bind(('127.0.0.1', p + 1))
                return p
            except OSError:
                continue
    raise RuntimeError('no two free ports')


def quiet_time(run, near):
    """A simulated time from `near` on, FRAME_MARGIN_S away from every camera frame."""
    t = near
    while t < run.t_end:
        if all(min(abs(x - t) for x in ts) >= FRAME_MARGIN_S for ts, _ in run.frames.values()):
            return round(t, 3)
        t += 0.005
    raise RuntimeError('no time after %.2f s away from every frame' % near)


def check_tank(a, run, t):
    """[failure], [summary], {robot: silhouette mask} of the tank panel at simulated time t."""
    bad, lines, masks = [], [], {}
    tank = run_tank_radius(run)
    try:
        tv = shown.TankView(a, TANK_PANEL, tank)
    except ValueError as e:
        return ['tank panel: %s' % e], [], {}
    lines.append(tv.describe())
    if tv.spread > 1.5:
        bad.append('tank panel: the outline is no circle (%s)' % tv.describe())
    cover = []
    labels = shown.near_badge(a)
    for rid, (pos, yaw) in sorted(run.pose_at(t).items()):
        poly = tv.hull_polygon(pos, yaw, run.hull_size_m, run.hull_center_m)
        m = shown.polygon_mask(a.shape, poly)
        masks[rid] = m
        n = int(m.sum())
        if n < shown.HULL_MIN_PX:
            bad.append('R%d: its hull would cover only %d px' % (rid, n))
            continue
        ys, xs = np.nonzero(m)
        where = 'at (%.0f, %.0f) (truth x %.3f y %.3f z %.3f m, yaw %.1f deg)' % (
            xs.mean(), ys.mean(), pos[0], pos[1], pos[2], math.degrees(yaw))
        vis = m & ~labels
        nv = int(vis.sum())
        if nv < shown.HULL_VISIBLE_MIN * n:
            bad.append('R%d: a label\'s badge, not a hull, covers its hull\'s place '
                       '(%d of %d px clear) %s' % (rid, nv, n, where))
            continue
        y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
        col = shown.robot_colored(a[y0:y1, x0:x1], PALETTE[rid]) & vis[y0:y1, x0:x1]
        k = int(col.sum())
        cover.append('R%d %d of %d clear px of %d' % (rid, k, nv, n))
        if k < shown.HULL_COVER_MIN * nv or k < shown.HULL_COLORED_MIN_PX:
            bad.append('R%d: its colour covers %d of its hull\'s %d clear px %s (at least %.2f of them '
                       'and %d px)' % (rid, k, nv, where, shown.HULL_COVER_MIN, shown.HULL_COLORED_MIN_PX))
    lines.append('hulls covered: ' + ', '.join(cover))
    return bad, lines, masks


def run_tank_radius(run):
    tank = (yaml.safe_load(run.info.scenario_yaml) or {}).get('tank') or {}
    if tank.get('type', 'cylinder') != 'cylinder':
        raise RuntimeError('the test reads a cylinder tank\'s outline; this one is %s' % tank.get('type'))
    return 0.5 * float(tank['diameter_m'])


def check_cams(a, run, t):
    """[failure], [summary] of the 12 camera panels at simulated time t."""
    bad, lines = [], []
    cams = run.cameras
    rects = shown.image_rects(a, CAM_AREA, 4, 3)
    g = shown.gray(a)
    for cam, rc in zip(cams, rects):
        name = 'R%d %s' % (cam[0], 'left' if cam[1] == 0 else 'right')
        if rc is None:
            bad.append('%s: no image in its panel' % name)
            continue
        x0, y0, x1, y1 = rc
        if abs((x1 - x0) / (y1 - y0) - 4 / 3) > 0.05:
            bad.append('%s: the image in its panel is %d x %d px, not 4:3' % (name, x1 - x0, y1 - y0))
            continue
        panel = g[y0:y1, x0:x1]
        want = upright(run.frame_at(cam, t))
        mask = shown.label_mask(panel, want)
        if mask.mean() > 0.5:
            bad.append('%s: %.0f %% of its panel is far brighter than the frame' % (name, 100 * mask.mean()))
            continue
        mask |= shown.edge_mask(want, x1 - x0, y1 - y0)
        d = shown.mad(panel, want, mask)
        others = sorted((shown.mad(panel, upright(run.frame_at(c, t)), mask), c) for c in cams if c != cam)
        near = [shown.mad(panel, upright(f), mask) for f in
                (run.frame_at(cam, t, back=1), run.frame_at(cam, t, back=-1)) if f is not None]
        lines.append('%s %.2f (other cameras %.2f+, frames before/after %s)' % (
            name, d, others[0][0], '/'.join('%.2f' % x for x in near)))
        if d > shown.CAM_MAD_MAX:
            bad.append('%s: differs from its frame at %.3f s by %.2f grey levels (at most %.1f)' % (
                name, t, d, shown.CAM_MAD_MAX))
        elif others[0][0] < shown.CAM_MARGIN * d:
            c = others[0][1]
            bad.append('%s: R%d %s\'s frame matches it as well (%.2f vs %.2f)' % (
                name, c[0], 'left' if c[1] == 0 else 'right', others[0][0], d))
        elif near and min(near) + shown.CAM_LATER_SLACK < d:
            bad.append('%s: a frame before or after %.3f s matches it better (%.2f vs %.2f)' % (
                name, t, min(near), d))
    return bad, lines


def check(png, run, t):
    a = np.asarray(Image.open(io.BytesIO(png)).convert('RGB'))
    bad, lines, masks = check_tank(a, run, t)
    b2, l2 = check_cams(a, run, t)
    return a, bad + b2, lines + ['camera panels vs frames (grey levels): ' + '; '.join(l2)], masks


def check_moved(a1, masks1, masks2, run, t1, t2):
    """Where a robot's hull is at t2 and was not at t1 (1 px around): its colour must be missing
    from the first screenshot (its trail is behind it, not ahead) and is there in the second
    (check_tank)."""
    bad, moved = [], []
    p1, p2 = run.pose_at(t1), run.pose_at(t2)
    for rid in sorted(masks1):
        if rid not in masks2 or math.dist(p1[rid][0][:2], p2[rid][0][:2]) < 0.1:
            continue
        ahead = masks2[rid] & ~shown.ndimage.binary_dilation(masks1[rid], iterations=1)
        n = int(ahead.sum())
        if n < 10:
            continue
        ys, xs = np.nonzero(ahead)
        y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
        f = float((shown.robot_colored(a1[y0:y1, x0:x1], PALETTE[rid]) & ahead[y0:y1, x0:x1]).sum()) / n
        moved.append('R%d %.2f of %d px' % (rid, f, n))
        if f > shown.HULL_AHEAD_MAX:
            bad.append('R%d moved %.2f m, but where its hull is at the end, %.2f of %d px had its '
                       'colour already' % (rid, math.dist(p1[rid][0][:2], p2[rid][0][:2]), f, n))
    if len(moved) < 2:
        bad.append('only %d robots moved 0.1 m between the screenshots: %s' % (len(moved), moved))
    return bad, 'where hulls moved to, their colour in the first screenshot: ' + ', '.join(moved)


def wait_state(page, until, what, deadline):
    st, said = None, time.monotonic()
    while time.monotonic() < deadline:
        try:
            st = page.state() if page.ready() else None
        except PageError:
            st = None
        rec = st and next((r for r in st['recordings'] if r.get('store_id', '').startswith('Recording:')), None)
        if rec and until(st, rec):
            return rec
        if time.monotonic() - said > 30:
            said = time.monotonic()
            span = rec and rec['timelines'].get('sim')
            print('  waiting for the viewer to %s: it holds %s, %s at %s' % (
                what, 'sim %.2f-%.2f s' % (span[0] * 1e-9, span[1] * 1e-9) if span else 'nothing yet',
                rec and rec['play_state'], rec and rec['time_ns']), flush=True)
        time.sleep(1)
    sys.exit('FAIL: the viewer did not %s in time; its last state: %s' % (what, st and st['recordings']))


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--bin', required=True)
    p.add_argument('--artifact', required=True)
    p.add_argument('--log', default=None, help='a recorded run to show (default: record one)')
    p.add_argument('--wait-s', type=float, default=420, help='for the viewer to load the run')
    p.add_argument('--duration', type=float, default=6, help='simulated s of the recorded run')
    p.add_argument('--speed', type=float, default=20, help='playback speed in the layout')
    p.add_argument('--from', dest='from_s', type=float, default=0.0,
                   help='show the run from this simulated time on')
    a = p.parse_args()
    if not shutil.which('chromium'):
        sys.exit('FAIL: no chromium: scripts/install-deps.sh installs it (package chromium)')
    work = tempfile.mkdtemp(prefix='shoal-view-browser.')
    server = browser = None
    try:
        log = a.log
        if not log:
            log = os.path.join(work, 'hexagon.lcmlog')
            subprocess.run([os.path.join(a.bin, 'shoal-sim'), '--scenario',
                            'config/scenarios/5_2_hexagon.yaml', '--in-process', '--quiet',
                            '--duration', str(a.duration), '--seed', '0', '--log', log], check=True,
                           stdout=subprocess.DEVNULL)
        run = RunLog(log)
        if run.t_end - a.from_s < 2:
            sys.exit('FAIL: --from %.1f leaves %.1f s of the run to show; 2 s at least' % (
                a.from_s, run.t_end - a.from_s))
        if len(run.robots) != 7 or len(run.cameras) != 12:
            sys.exit('FAIL: the log has %d robots and %d cameras, not 7 and 12' % (
                len(run.robots), len(run.cameras)))
        rrd = os.path.join(work, 'hexagon.rrd')
        subprocess.run([os.path.join(a.bin, 'shoal-view'), 'record', log, '-o', rrd,
                        '--speed', str(a.speed), '--from', str(a.from_s)], check=True)
        port = free_port()
        server = subprocess.Popen([os.path.join(a.bin, 'shoal-view'), 'serve', rrd, '--port',
                                   str(port)], stdout=subprocess.PIPE, text=True,
                                  start_new_session=True)
        line = server.stdout.readline()
        print(line.strip(), flush=True)
        if 'http://127.0.0.1' not in line:
            sys.exit('FAIL: shoal-view serve did not start: %r' % line)
        url = line[line.index('http://'):].split()[0]
        browser = Browser(W, H)
        # A page that is neither in front nor focused gets few frames from headless Chromium,
        # and Rerun's viewer loads its data frame by frame.
        browser.call('Page.bringToFront')
        browser.call('Emulation.setFocusEmulationEnabled', enabled=True)
        page = ViewerPage(browser)
        t0 = time.monotonic()
        browser.open(url)
        end_ns = int(round(run.t_end * 1e9))
        seen = []  # the viewer's spans, until the run's end is in and nothing more comes for 6 s

        def loaded(st, rec):
            seen.append((time.monotonic(), sorted(rec['timelines'].items())))
            settled = [s for t, s in seen if t > seen[-1][0] - 6]
            return (not st['loading'] and 'sim' in rec['timelines']
                    and abs(rec['timelines']['sim'][1] - end_ns) < 1e6
                    and seen[-1][0] - seen[0][0] > 6 and all(s == settled[0] for s in settled)
                    and any(t < seen[-1][0] - 6 for t, s in seen if s == settled[0]))
        wait_state(page, loaded, 'load the run (to %.3f s)' % run.t_end, t0 + a.wait_s)
        print('%3.0f s: the viewer holds the run, to %.3f s' % (time.monotonic() - t0, run.t_end),
              flush=True)
        t1 = quiet_time(run, a.from_s + 0.4 * (run.t_end - a.from_s))
        page.seek('sim', t1)
        wait_state(page, lambda st, rec: rec['play_state'] == 'paused'
                   and rec['time_ns'] == int(round(t1 * 1e9)), 'pause at %.3f s' % t1,
                   time.monotonic() + 60)
        time.sleep(1)
        png1 = browser.capture()
        os.makedirs(os.path.dirname(os.path.abspath(a.artifact)), exist_ok=True)
        first = os.path.splitext(a.artifact)[0] + '_first.png'
        with open(first, 'wb') as f:
            f.write(png1)
        a1, bad1, lines, masks1 = check(png1, run, t1)
        print('%3.0f s: screenshot at %.3f s (paused):\n  %s' % (
            time.monotonic() - t0, t1, '\n  '.join(lines)), flush=True)
        page.play('sim')
        rec = wait_state(page, lambda st, rec: rec['time_ns'] is not None
                         and abs(rec['time_ns'] - end_ns) < 1e6,
                         'play on to the end (%.3f s)' % run.t_end, time.monotonic() + 120)
        t2 = rec['time_ns'] * 1e-9
        time.sleep(1)
        png2 = browser.capture()
        a2, bad2, lines, masks2 = check(png2, run, t2)
        print('%3.0f s: screenshot at %.3f s (the end, %s):\n  %s' % (
            time.monotonic() - t0, t2, rec['play_state'], '\n  '.join(lines)), flush=True)
        bad3, line = check_moved(a1, masks1, masks2, run, t1, t2)
        print('  ' + line, flush=True)
        with open(a.artifact, 'wb') as f:
            f.write(png2)
        print('screenshots: %s, %s' % (first, a.artifact))
        bad = (['at %.3f s: %s' % (t1, b) for b in bad1] + ['at %.3f s: %s' % (t2, b) for b in bad2]
               + ['between them: %s' % b for b in bad3])
        if bad:
            sys.exit('FAIL:\n  ' + '\n  '.join(bad))
        print('PASS')
    finally:
        if browser:
            browser.close()
        if server and server.poll() is None:
            server.terminate()
            server.wait(10)
        shutil.rmtree(work, ignore_errors=True)


if __name__ == '__main__':
    main()
