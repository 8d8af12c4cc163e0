"""A real browser: shoal-view serves a recorded hexagon run, headless Chromium shows it, and the
screenshot must show the tank view with the 7 robots (each robot's hull colour in the tank's
panel) and 12 non-blank camera panels. The screenshot is kept (--artifact).

Run: build/venv/bin/python3 test/view/browser_test.py --bin build/bin --artifact FILE.png"""
import argparse
import io
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'scripts'))
from screenshot import Browser  # noqa: E402
from shoal_view.scene import PALETTE  # noqa: E402

W, H = 1600, 1000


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


def check(png, robots, cams):
    """(ok, what): the tank panel (left 3/5, top 4/7 of the layout) holds every robot's colour,
    and each camera panel (right 2/5, a 4 x 3 grid) shows an image."""
    a = np.asarray(Image.open(io.BytesIO(png)).convert('RGB')).astype(int)
    tank = a[40:int(0.56 * H), :int(0.59 * W)]
    found = []
    for rid in range(robots):
        c = np.array(PALETTE[rid])
        n = int((np.abs(tank - c).sum(axis=2) < 45).sum())
        found.append(n)
    panels = a[40:H - 40, int(0.61 * W):]
    ph, pw = panels.shape[0] // 3, panels.shape[1] // 4
    shown = 0
    for r in range(3):
        for c in range(4):
            cell = panels[r * ph:(r + 1) * ph, c * pw:(c + 1) * pw].mean(axis=2)
            dark = (cell < 40).mean()        # the fisheye image's dark water
            if dark > 0.2 and cell.std() > 20:
                shown += 1
    ok = all(n >= 6 for n in found) and shown >= cams
    return ok, 'robot colour pixels in the tank view %s; camera panels with an image %d/%d' % (
        found, shown, cams)


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--bin', required=True)
    p.add_argument('--artifact', required=True)
    p.add_argument('--log', default=None, help='a recorded run to show (default: record one)')
    p.add_argument('--wait-s', type=float, default=150)
    p.add_argument('--duration', type=float, default=60, help='simulated s of the recorded run')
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
        rrd = os.path.join(work, 'hexagon.rrd')
        # Played fast (20x): the page reaches the run's end soon after it has loaded.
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
        t0 = time.monotonic()
        browser.open(url)
        ok, what, png = False, '', b''
        while time.monotonic() - t0 < a.wait_s:
            time.sleep(5)
            png = browser.capture()
            ok, what = check(png, 7, 12)
            print('%3.0f s: %s' % (time.monotonic() - t0, what), flush=True)
            if ok:
                time.sleep(max(5.0, (a.duration - a.from_s) / a.speed - (time.monotonic() - t0) + 10))
                png = browser.capture()
                break
        os.makedirs(os.path.dirname(os.path.abspath(a.artifact)), exist_ok=True)
        with open(a.artifact, 'wb') as f:
            f.write(png)
        print('screenshot: %s' % a.artifact)
        if not ok:
            sys.exit('FAIL: %s' % what)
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
