"""shoal-fit: the robot model fitted to a lab's tracked runs. See the README's "Calibration"
section and `shoal-fit -h`."""

import argparse
import math
import os
import sys
import time

import numpy as np

from . import data as datamod
from . import params as parammod
from . import segments as segmod

USAGE = """shoal-fit --tracks FILE --fins FILE|LOG --scenario FILE [--profile NAME|FILE]
                 [--set PATH=VALUE ...] [--fit PATH,PATH,...] [--robot ID] [--jobs N] --out DIR
Fits the robot model (config/bluebot.yaml's parameters, by their override paths) to tracked runs:
the robot simulated in shoal's own physics under its recorded fin commands, the tracks cut into
segments each with its own start, robust least squares on the position (and depth) error.
Writes DIR/profile.yaml (a `robot:` overlay for --profile), DIR/fit.json and DIR/report.md."""


WALL_CLEARANCE_M = 0.2   # LED1 this near the wall: the hull (0.125 m ahead of it) may touch


class ArgParser(argparse.ArgumentParser):
    def error(self, message):
        sys.stderr.write('shoal-fit: error: %s (see shoal-fit -h)\n' % message)
        sys.exit(2)


def parse_args(argv):
    ap = ArgParser(prog='shoal-fit', usage=USAGE, description=None)
    ap.add_argument('--tracks', required=True, help='CSV t_s,robot,x_m,y_m[,z_m][,yaw_rad] '
                    '(tank frame: origin at the tank centre on the surface, z down)')
    ap.add_argument('--fins', required=True, help='CSV t_s,robot,caudal_hz,pectoral_left_hz,'
                    'pectoral_right_hz,dorsal_hz (each holds until the next), or the robot '
                    "bus's LCM log (SHOAL_R<id>_FINS, SHOAL_R<id>_DEPTH)")
    ap.add_argument('--scenario', required=True, help='the tank and the starting robot model')
    ap.add_argument('--profile', help='NAME or FILE, as for every program')
    ap.add_argument('--set', action='append', default=[], metavar='PATH=VALUE',
                    help='an override of the scenario or the robot model (repeatable)')
    ap.add_argument('--fit', help='the parameters to fit, by override path, comma separated '
                    '(default: %s)' % ','.join(parammod.DEFAULT_PARAMETERS))
    ap.add_argument('--robot', type=int, help='fit this tracked robot only (default: every '
                    'robot in the tracks, one model for all)')
    ap.add_argument('--out', required=True, metavar='DIR')
    ap.add_argument('--segment-s', type=float, default=25.0,
                    help='length of the segments the tracks are cut into (default 25 s)')
    ap.add_argument('--jobs', type=int, default=None,
                    help='worker processes (default: the cores this process may use)')
    ap.add_argument('--pos-noise-m', type=float, help="the tracker's position noise (default: "
                    'estimated from the tracks)')
    ap.add_argument('--depth-noise-m', type=float, help='the depth noise (default: estimated)')
    ap.add_argument('--yaw-noise-rad', type=float, help='the yaw noise (default: estimated)')
    ap.add_argument('--no-plots', action='store_true', help='report.md without figures')
    return ap.parse_args(argv)


def fit_paths(text):
    if text is None:
        return list(parammod.DEFAULT_PARAMETERS)
    paths = [p.strip() for p in text.split(',') if p.strip()]
    if not paths:
        raise datamod.InputError('--fit: no parameter named')
    for p in paths:
        if p not in parammod.FITTABLE:
            raise datamod.InputError(
                '--fit: %s is not a parameter shoal-fit can fit; the parameters are: %s' % (
                    p, ', '.join(parammod.FITTABLE)))
    if len(set(paths)) != len(paths):
        raise datamod.InputError('--fit: a parameter is named twice')
    return paths


def model_value(tree, path):
    node = tree
    for k in path.split('.')[1:]:
        node = node[k]
    return float(node)


def bounds(path, start):
    """SI bounds the robot model's own validation holds the parameter to."""
    if path == 'robot.body.net_buoyancy_n':
        return -math.inf, math.inf
    if path == 'robot.fins.pectoral_angle_deg':
        return 0.0, 90.0
    if path in parammod.MASS_PARAMETERS:
        return 1e-3 * abs(start), math.inf
    return 0.0, math.inf


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        return run(a)
    except datamod.InputError as e:
        sys.stderr.write('shoal-fit: error: %s\n' % e)
        return 2
    except KeyboardInterrupt:
        sys.stderr.write('shoal-fit: interrupted\n')
        return 130


def load_model(a):
    """The scenario with the overrides: tank, robots, and the start robot model's tree."""
    import yaml
    import shoal.sim
    try:
        sim = shoal.sim.Sim(a.scenario, perception='analytic', profile=a.profile, set=a.set)
        replay = shoal.sim.Replay(a.scenario, a.profile, a.set, 0)
        base = shoal.sim.Replay(a.scenario, None, [], 0)
    except Exception as e:  # the engine's configuration errors name the file and line
        raise datamod.InputError(str(e)) from None
    return (sim.tank, sim.robots, yaml.safe_load(replay.robot_model_text),
            yaml.safe_load(base.robot_model_text))


def run(a):
    wall0 = time.monotonic()
    jobs = a.jobs if a.jobs is not None else len(os.sched_getaffinity(0))
    P, guesses, tracks, model, base_model = prepare(a)
    from . import solve, report
    t_fit = time.monotonic()
    result = solve.fit(P, guesses, jobs)
    fit_s = time.monotonic() - t_fit
    print('shoal-fit: fit took %.1f s (wall, %d processes)' % (fit_s, jobs))
    os.makedirs(a.out, exist_ok=True)
    report.write(a, P, result, model, base_model, tracks, fit_s, time.monotonic() - wall0)
    for p in P.paths:
        v, ci = result.values[p], result.ci95[p]
        if result.determined[p]:
            print('  %-40s %-12.6g 95 %% [%.6g, %.6g]  (start %.6g)' % (p, v, ci[0], ci[1],
                                                                     P.start[p]))
        else:
            print('  %-40s not determined: %s (kept at the start %.6g)' % (
                p, result.reasons[p], P.start[p]))
    print('shoal-fit: wrote %s' % ', '.join(os.path.join(a.out, f) for f in
                                            ('profile.yaml', 'fit.json', 'report.md')))
    return 0


def prepare(a):
    """The inputs read and checked, the tracks cut: (Problem, the first guesses at the windows'
    starts, tracks, start model tree, scenario's model tree)."""
    if not (a.segment_s > 0):
        raise datamod.InputError('--segment-s must be > 0')
    if a.jobs is not None and a.jobs < 1:
        raise datamod.InputError('--jobs must be >= 1')
    paths = fit_paths(a.fit)
    sets = list(a.set)
    if not any(x.split('=')[0].strip() == 'sim.physics.cylinder_wall_segments' for x in sets):
        # Half the cost of a short simulation is building its world, most of that the round
        # tank's wall mesh: the fit takes the coarsest (its panels touch the same circle, their
        # corners up to 2 % of the radius outside it). With the tracks at least
        # WALL_CLEARANCE_M from the wall the robot never comes near either, and its physics
        # (free flight, the same as Bullet's to the bit) is the same.
        sets.insert(0, 'sim.physics.cylinder_wall_segments=16')
    tank, robots, model, base_model = load_model(a)
    tracks = datamod.read_tracks(a.tracks)
    if a.robot is not None:
        if a.robot not in tracks:
            raise datamod.InputError('%s: no robot %d in the tracks (robots in them: %s)' % (
                a.tracks, a.robot, ', '.join(map(str, sorted(tracks)))))
        tracks = {a.robot: tracks[a.robot]}
    fins = datamod.read_fins(a.fins)
    for r, tr in sorted(tracks.items()):
        if r not in fins:
            raise datamod.InputError(
                '%s: no fin commands for robot %d, which the tracks have from line %d (%s has '
                'commands for robot %s)' % (a.fins, r, tr.line[0], a.tracks,
                                           ', '.join(map(str, sorted(fins))) or 'none'))
        datamod.check_motion(a.tracks, tr, tank)
        datamod.check_gaps(a.tracks, tr, a.segment_s)
        near = datamod.wall_distance(tr, tank) < WALL_CLEARANCE_M
        if near.any():
            # A touch of the wall is a contact in the physics: its response jumps with the
            # parameters, and the fit's finite differences with it.
            print('shoal-fit: robot %d: %d samples within %g m of the tank wall left out '
                  '(from line %d)' % (r, int(near.sum()), WALL_CLEARANCE_M,
                                      tr.line[np.nonzero(near)[0][0]]))
            _keep(tr, ~near)
        first = fins[r].t[0]
        early = tr.t < first
        if early.any():
            k = int(np.nonzero(~early)[0][0]) if (~early).any() else len(tr.t)
            print('shoal-fit: robot %d: %d samples before its first fin command (t_s = %g, %s) '
                  'left out: the commands in force then are unknown' % (
                      r, k, first, fins[r].where[0]))
            _keep(tr, ~early)
            if len(tr.t) == 0:
                raise datamod.InputError('%s: robot %d: every sample precedes its first fin '
                                         'command (%s): are the two on one clock?' % (
                                             a.tracks, r, fins[r].where[0]))
    segs = segmod.cut(tracks, fins, a.segment_s)
    if not segs:
        raise datamod.InputError('%s: no stretch of tracks of %g s or more to fit' % (
            a.tracks, segmod.MIN_SEGMENT_S))

    from . import solve
    noise = {}
    for r, tr in tracks.items():
        rs = [s for s in segs if s.robot == r]
        nxy = a.pos_noise_m or _pooled([segmod.interpolation_noise(s.t_xy, s.xy[:, k])
                                        for s in rs for k in (0, 1)], 0.005)
        nz = a.depth_noise_m or _pooled([segmod.interpolation_noise(s.t_z, s.z) for s in rs],
                                        0.005)
        nyaw = a.yaw_noise_rad or _pooled([segmod.interpolation_noise(s.t_yaw, s.yaw, wrap=True)
                                           for s in rs], 0.05)
        # A floor: a tracker quantised to the pixel would otherwise weigh a sample infinitely.
        noise[r] = solve.Noise(max(nxy, 1e-4), max(nz, 1e-4), max(nyaw, 1e-3))
    ids = [r['id'] for r in robots]
    world_robot = {r: (r if r in ids else 0) for r in tracks}
    start = {p: model_value(model, p) for p in paths}
    lower = {p: bounds(p, start[p])[0] for p in paths}
    upper = {p: bounds(p, start[p])[1] for p in paths}
    default_z = 0.5 * tank['depth_m']

    def start_of(s):
        """A segment's (or window's) first guess at its start, and its free components."""
        g, _ = segmod.initial_guess(s, tank['depth_m'] - solve.Z_MARGIN_M, default_z)
        free = [0, 1, 3, 4, 5, 7]
        if segmod.at_surface(s, noise[s.robot].z_m):
            # Floating at the surface: its depth and vertical speed are known (0), and a free
            # depth would sit on the surface's kink (above it the start is held at it).
            g[2] = g[6] = 0.0
        elif len(s.t_z):
            free += [2, 6]
        s.free = np.array(sorted(free))
        return g
    for s in segs:
        start_of(s)
    windows = []
    for s in segs:
        windows.extend(s.windows(solve.WINDOW_S, len(windows)))
    guesses = [start_of(w) for w in windows]
    P = solve.Problem(a.scenario, a.profile, sets, paths, start, segs, windows, world_robot,
                      noise, tank, lower, upper)
    n_xy = sum(len(s.t_xy) for s in segs)
    n_z = sum(len(s.t_z) for s in segs)
    span = sum(s.t1 - s.t0 for s in segs)
    print('shoal-fit: %d segments, %.0f s of tracks (%d positions, %d depths) of robot %s; '
          'fitting %s' % (len(segs), span, n_xy, n_z, ', '.join(map(str, sorted(tracks))),
                          ', '.join(paths)))
    for r, n in sorted(noise.items()):
        print('shoal-fit: robot %d noise: position %.2g m, depth %.2g m' % (r, n.xy_m, n.z_m))
    return P, guesses, tracks, model, base_model


def _keep(track, mask):
    for f in ('t', 'x', 'y', 'z', 'yaw', 'line'):
        setattr(track, f, getattr(track, f)[mask])


def _pooled(values, default):
    v = [x for x in values if x is not None and x > 0]
    return float(np.median(v)) if v else default
