"""shoal-view record: the .rrd holds every robot and the log's time span, and its values match an
independent computation from the log (a pose, a distance, an image's pixels turned upright, the
blob marks on its bright pixels).
Also: a truncated log converts up to where it breaks, with exit status 3.

Run: build/venv/bin/python3 test/view/convert_test.py --bin build/bin"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile

import lcm
import numpy as np
import rerun as rr

from shoal import image_t, run_info_t, truth_t, vision_blobs_t


def fail(msg):
    sys.exit('FAIL: ' + msg)


def read_log(path):
    log = lcm.EventLog(path, 'r')
    out = []
    for ev in log:
        out.append((ev.channel, ev.data))
    return out


def rrd_columns(path):
    """entity path -> list of (sim s, {component: value}) rows, from every chunk."""
    out = {}
    for chunk in rr.chunk.RrdReader(path).stream():
        rb = chunk.to_record_batch()
        names = rb.schema.names
        sim = rb.column(names.index('sim')).to_pylist() if 'sim' in names else [None] * rb.num_rows
        cols = {n: rb.column(i).to_pylist() for i, n in enumerate(names) if ':' in n}
        rows = out.setdefault(chunk.entity_path, [])
        for k in range(rb.num_rows):
            t = sim[k].total_seconds() if sim[k] is not None else None
            rows.append((t, {n: v[k] for n, v in cols.items()}))
    for rows in out.values():
        rows.sort(key=lambda r: -1 if r[0] is None else r[0])
    return out


def at(rows, t, component):
    """The value of `component` logged at exactly sim time t."""
    for rt, vals in rows:
        if rt is not None and abs(rt - t) < 1e-9 and vals.get(component) is not None:
            v = vals[component]
            # A batch of one instance (a translation, a scalar, an image buffer): that instance.
            return v[0] if isinstance(v, list) and len(v) == 1 and component != 'Points2D:positions' else v
    return None


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--bin', required=True)
    a = p.parse_args()
    work = tempfile.mkdtemp(prefix='shoal-view-test.')
    try:
        log = os.path.join(work, 'hexagon.lcmlog')
        subprocess.run([os.path.join(a.bin, 'shoal-sim'), '--scenario',
                        'config/scenarios/5_2_hexagon.yaml', '--in-process', '--quiet',
                        '--duration', '20', '--seed', '3', '--log', log], check=True,
                       stdout=subprocess.DEVNULL)
        rrd = os.path.join(work, 'hexagon.rrd')
        subprocess.run([os.path.join(a.bin, 'shoal-view'), 'record', log, '-o', rrd], check=True)
        msgs = read_log(log)
        cols = rrd_columns(rrd)

        info = run_info_t.decode(next(d for c, d in msgs if c == 'SHOAL_RUN_INFO'))
        truths = [truth_t.decode(d) for c, d in msgs if c == 'SHOAL_TRUTH']
        n = truths[0].num_robots
        print('log: %s, %d robots, %d truth messages, %.1f-%.1f s' % (
            info.scenario_name, n, len(truths), truths[0].utime * 1e-6, truths[-1].utime * 1e-6))

        # Every robot, and every camera of every follower.
        for i in range(n):
            for path in ('/tank/robots/R%d' % i, '/tank/robots/R%d/hull' % i,
                         '/plots/depth/R%d' % i, '/plots/fins/R%d/caudal' % i):
                if path not in cols:
                    fail('%s missing from the .rrd' % path)
        for i in range(1, n):
            for path in ('/cams/R%d/left' % i, '/cams/R%d/right' % i, '/cams/R%d/left/blobs' % i,
                         '/plots/dist_leader/R%d' % i, '/plots/dist_slot/R%d' % i,
                         '/tank/slots/R%d' % i, '/plots/estimate/R%d/bearing_deg/truth' % i):
                if path not in cols:
                    fail('%s missing from the .rrd' % path)

        # The log's time span, on the simulation time line.
        times = [t for rows in cols.values() for t, _ in rows if t is not None]
        lo, hi = min(times), max(times)
        first = min(m.utime for m in truths) * 1e-6
        last = max(m.utime for m in truths) * 1e-6
        if abs(lo - first) > 1e-9 or abs(hi - last) > 0.5:
            fail('time span %.3f-%.3f s, the log has %.3f-%.3f s' % (lo, hi, first, last))
        print('rrd: %d entities, time span %.3f-%.3f s' % (len(cols), lo, hi))

        # A pose: robot 4's transform at the 100th truth sample is its LED1 position and yaw.
        m = truths[100]
        t = m.utime * 1e-6
        r4 = next(r for r in m.robots if r.id == 4)
        tr = at(cols['/tank/robots/R4'], t, 'Transform3D:translation')
        if tr is None or max(abs(u - v) for u, v in zip(tr, r4.position)) > 1e-5:
            fail('R4 at %.2f s: translation %s, truth %s' % (t, tr, list(r4.position)))
        ax = at(cols['/tank/robots/R4'], t, 'Transform3D:rotation_axis_angle')
        print('pose: R4 at %.2f s: %s (truth %s), yaw %s' % (t, tr, list(r4.position), ax))

        # A distance: follower 2 to the leader (robot 0), LED1 to LED1 in 3D.
        errs = []
        for m in truths[::25]:
            t = m.utime * 1e-6
            p = {r.id: r.position for r in m.robots}
            want = math.sqrt(sum((p[2][k] - p[0][k]) ** 2 for k in range(3)))
            got = at(cols['/plots/dist_leader/R2'], t, 'Scalars:scalars')
            if got is None:
                fail('no distance of R2 at %.2f s' % t)
            errs.append(abs(got - want))
        if max(errs) > 1e-9:
            fail('R2 distance to the leader differs by %.3g m' % max(errs))
        print('distance: R2 to the leader at %d times, largest difference %.2g m' % (len(errs), max(errs)))

        # An image, byte for byte, and its blob marks: one point per blob the vision reported
        # for that image, at its centroid. The first follower whose left camera saw blobs.
        found = None
        for rid in range(1, n):
            blobs = {b.tick: b for b in (vision_blobs_t.decode(d) for c, d in msgs
                                         if c == 'SHOAL_R%d_BLOBS' % rid)}
            imgs = [i for i in (image_t.decode(d) for c, d in msgs
                                if c == 'SHOAL_R%d_CAM_LEFT' % rid)
                    if i.tick in blobs and any(x.camera == 0 for x in blobs[i.tick].blobs)]
            if imgs:
                found = rid, imgs[len(imgs) // 2], blobs
                break
        if found is None:
            fail('no follower saw a blob in 20 s')
        rid, img, blobs = found
        # The log holds the raw frame, as the upside-down camera delivers it; the panel shows it
        # turned upright by 180 degrees.
        raw = np.frombuffer(bytes(img.data), np.uint8).reshape(img.height, img.width)
        shown = np.rot90(raw, 2)
        buf = at(cols['/cams/R%d/left' % rid], img.utime * 1e-6, 'Image:buffer')
        if buf is None or bytes(buf) != shown.tobytes():
            fail('R%d left image at %.2f s is not the logged frame turned upright' % (
                rid, img.utime * 1e-6))
        print('image: R%d left at %.2f s, %d bytes equal to the logged frame turned by 180 degrees, '
              'mean %.1f' % (rid, img.utime * 1e-6, len(img.data), raw.mean()))
        b = blobs[img.tick]
        pts = at(cols['/cams/R%d/left/blobs' % rid], b.utime * 1e-6, 'Points2D:positions') or []
        want = [(x.u_px, x.v_px) for x in b.blobs if x.camera == 0]
        if len(pts) != len(want) or any(abs(u - w) > 1e-4 for pu, pw in zip(pts, want)
                                        for u, w in zip(pu, pw)):
            fail('blob marks %s, the log has %s' % (pts, want))
        # The marks (upright pixels) sit on bright pixels of the panel: each blob is a group of
        # pixels above the vision's threshold (40), its centroid among them.
        for u, v in want:
            r, c = int(round(v)), int(round(u))
            near = shown[max(0, r - 1):r + 2, max(0, c - 1):c + 2]
            if near.size == 0 or near.max() <= 40:
                fail('blob mark (%.1f, %.1f) on no bright pixel of the upright panel' % (u, v))
        print('blobs: R%d left at %.2f s: %d marks at the logged centroids %s, on bright pixels' % (
            rid, b.utime * 1e-6, len(want), [(round(u, 1), round(v, 1)) for u, v in want]))

        # A truncated log: converted up to the break, exit status 3, and said so.
        cut = os.path.join(work, 'cut.lcmlog')
        with open(log, 'rb') as f, open(cut, 'wb') as g:
            g.write(f.read(os.path.getsize(log) // 2 + 7))
        r = subprocess.run([os.path.join(a.bin, 'shoal-view'), 'record', cut, '-o',
                            os.path.join(work, 'cut.rrd')], capture_output=True, text=True)
        print(r.stdout.strip(), r.stderr.strip())
        if r.returncode != 3 or 'breaks after' not in r.stderr:
            fail('truncated log: exit %d, %s' % (r.returncode, r.stderr))
        r = subprocess.run([os.path.join(a.bin, 'shoal-view'), 'record', os.path.join(work, 'none'),
                            '-o', os.path.join(work, 'x.rrd')], capture_output=True, text=True)
        if r.returncode != 2 or 'cannot read the log' not in r.stderr:
            fail('missing log: exit %d, %s' % (r.returncode, r.stderr))
        print('PASS')
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == '__main__':
    main()
