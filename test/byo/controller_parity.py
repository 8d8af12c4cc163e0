#!/usr/bin/env python3
"""Parity of the pure-Python controller (examples/python/follower.py) with the C++ core.

For each case, runs shoal-sim in process into a log, then replays every robot's logged inputs
(SHOAL_R<i>_DEPTH, and SHOAL_R<i>_LEADER for followers) through follower.py's controller, loaded
from the scenario and robot model texts the log's SHOAL_RUN_INFO recorded (so --profile
overrides apply), and compares its output with the logged SHOAL_R<i>_FINS of the same tick:
the largest difference over every fin and tick must not exceed 1e-9 Hz. Prints per case the
robots, the commands compared, the largest difference and the histogram of the controller's
modes and steering branches. Then checks that the comparison can fail (a perturbed parameter
must be caught) and that a bad controller key is rejected by name.

    build/venv/bin/python3 test/byo/controller_parity.py --bin build/bin \
        --python-path build/python [--keep DIR] [--only SUBSTRING] [--e2e]

Exit status 0 on success; otherwise the first difference is printed and the status is 1.
"""

import argparse
import collections
import copy
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TOLERANCE_HZ = 1e-9

FIN_NAMES = ('caudal', 'pectoral_left', 'pectoral_right', 'dorsal')
CHANNEL = re.compile(r'^SHOAL_R(\d+)_(DEPTH|LEADER|FINS)$')


Inputs = None  # shoal.node.Inputs, what the node hands a controller (imported in main)


class Case:
    def __init__(self, scenario, seed, perception=None, duration=None, profile=None, sets=(),
                 label=None):
        self.sets = list(sets)
        self.label = label
        self.scenario = scenario
        self.seed = seed
        self.perception = perception
        self.duration = duration
        self.profile = profile

    @property
    def name(self):
        s = '%s seed %d %s' % (os.path.basename(self.scenario)[:-5], self.seed,
                               self.perception or 'default-perception')
        if self.duration:
            s += ' %gs' % self.duration
        else:
            s += ' full'
        if self.profile:
            s += ' profile=' + self.profile
        if self.label:
            s += ' [%s]' % self.label
        return s

    @property
    def slug(self):
        return re.sub(r'[^A-Za-z0-9_.-]+', '_', self.name)


def cases():
    sc = lambda n: 'config/scenarios/%s.yaml' % n
    out = [
        Case(sc('5_1_outside_tanh'), 0, 'analytic'),
        Case(sc('5_1_outside_tanh'), 1, 'analytic'),
        Case(sc('5_1_inside_zones'), 0, 'analytic'),
        Case(sc('5_2_hexagon'), 0, 'rendered', 120),
        Case(sc('5_2_two_leaders'), 0, 'analytic', None, 'reference'),
        # The reference profile on a zones law: right_keep_other spot turns, back_up, constant
        # follow speed, approach to the slot, 3d slot distance, in_range hold.
        Case(sc('5_1_inside_zones'), 0, None, None, 'reference'),
        Case(sc('5_1_outside_zones'), 1, None, None, 'reference'),
    ]
    # The options no scenario uses, through --set (recorded in the log's scenario text).
    f = 'followers.*.controller.'
    out += [
        Case(sc('5_1_inside_zones'), 0, 'analytic', None, None, [
            'leaders.*.controller.script=[{at_s: 100, pectoral_left_hz: 5, caudal_hz: 2}, '
            '{at_s: 104, pectoral_left_hz: 0}, {at_s: 200, depth_m: 0.6, dorsal_hz: 1.0}, '
            '{at_s: 230, depth_m: 0.25, caudal_hz: 0.3}]',
            f + 'lost.heading_invalid=standoff', f + 'lost.distance_invalid=bearing',
            f + 'zones.dead=back_up', f + 'approach.target=in_line', f + 'approach.in_line_m=0.3',
            f + 'depth.in_range=hold', f + 'lost.hold_s=0.5'], 'script, standoff, bearing'),
        Case(sc('5_1_outside_tanh'), 0, 'analytic', None, None, [
            f + 'lost.heading_invalid=assume_away', f + 'lost.hold_s=0.3',
            f + 'steering.spot_turn=right_keep_other', f + 'steering.spot_turn_hz=7',
            f + 'slot_distance=3d', f + 'tanh.distance=leader', f + 'steering.damping_s=2.5'],
            'assume_away, 3d, tanh to leader'),
        Case(sc('5_2_hexagon'), 1, 'rendered', 120, None, [
            f + 'lost.heading_invalid=last', f + 'lost.heading_hold_s=1.0',
            f + 'lost.distance_invalid=lost', f + 'lost.search=stop', f + 'lost.hold_s=0.4',
            f + 'lost.search_dorsal=hold', f + 'avoid.escape_frac=0.9',
            f + 'avoid.front_deg=70'], 'last, lost, stop'),
        Case(sc('5_2_hexagon'), 4, 'rendered', 120, None, [
            f + 'lost.heading_resolve=none', f + 'avoid.escape_frac=0.6'], 'heading_resolve none'),
        Case(sc('5_2_hexagon'), 3, 'rendered', 120, None, [
            f + 'lost.heading_invalid=assume_away', f + 'lost.search_side=left',
            f + 'lost.hold_s=0.3', f + 'lost.search_dorsal_hz=0.1',
            f + 'steering.spot_turn=right_keep_other', f + 'steering.damping_s=2.5',
            f + 'depth.in_range=hold', f + 'depth.pitch_range_deg=[-2, 0.5]'],
            'assume_away, search left'),
        Case(sc('5_2_hexagon'), 2, 'rendered', 120, None, [
            f + 'lost.heading_invalid=leader', f + 'lost.search_side=right',
            f + 'lost.search_caudal_hz=0.5', f + 'lost.hold_s=0.2', f + 'law=zones',
            f + 'zones.approach_m=0.8', f + 'approach.target=slot',
            f + 'depth.pitch_range_deg=[-3, 2]'], 'leader, zones, search right'),
        Case(sc('4_2_circle_inside'), 0, 'analytic', None, None, [
            f + 'lost.hold_s=0.2', f + 'steering.pectoral_max_hz=8',
            f + 'steering.pectoral_full_deg=90', f + 'zones.follow_law=linear',
            f + 'avoid.radius_m=0'], 'avoid off, linear'),
    ]
    for s in sorted(glob.glob(os.path.join(ROOT, 'config/scenarios/*.yaml'))):
        out.append(Case(os.path.relpath(s, ROOT), 0, None, 60))
    return out


def run_sim(bin_dir, case, log_path):
    cmd = [os.path.join(bin_dir, 'shoal-sim'), '--scenario', case.scenario, '--in-process',
           '--quiet', '--seed', str(case.seed), '--log', log_path, '--no-log-images']
    if case.perception:
        cmd += ['--perception', case.perception]
    if case.duration:
        cmd += ['--duration', str(case.duration)]
    if case.profile:
        cmd += ['--profile', case.profile]
    for kv in case.sets:
        cmd += ['--set', kv]
    r = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        raise RuntimeError('%s failed (%d):\n%s' % (' '.join(cmd), r.returncode, r.stdout))


def read_log(log_path):
    """(run_info, {robot: [(kind, message), ...]} in log order)."""
    import lcm
    import shoal
    decoders = {'DEPTH': shoal.depth_t, 'LEADER': shoal.leader_estimate_t, 'FINS': shoal.fin_cmd_t}
    info = None
    per_robot = collections.defaultdict(list)
    for ev in lcm.EventLog(log_path, 'r'):
        if ev.channel == 'SHOAL_RUN_INFO':
            if info is None:
                info = shoal.run_info_t.decode(ev.data)
            continue
        m = CHANNEL.match(ev.channel)
        if not m:
            continue
        kind = m.group(2)
        per_robot[int(m.group(1))].append((kind, decoders[kind].decode(ev.data)))
    if info is None:
        raise RuntimeError('%s: no SHOAL_RUN_INFO' % log_path)
    return info, per_robot


class Mismatch(Exception):
    pass


def replay(follower, info, per_robot, perturb=None):
    """Replays every robot. Returns (robots, commands, max_diff, first_diff, histogram)."""
    num_robots = None
    max_diff = 0.0
    first = None
    commands = 0
    hist = collections.Counter()
    branches = collections.Counter()
    robot_ids = sorted(per_robot)
    for rid in robot_ids:
        ctrl = follower.load_controller_text(info.scenario_yaml, info.scenario_path, rid,
                                             info.robot_model_yaml, info.scenario_path + ':robot')
        if perturb:
            perturb(rid, ctrl)
        is_follower = ctrl.role == follower.FOLLOWER
        depth = None
        estimate = None
        for kind, m in per_robot[rid]:
            if kind == 'DEPTH':
                if depth is not None:
                    raise Mismatch('robot %d tick %d: a depth without fins' % (rid, depth.tick))
                depth = m
                estimate = None
            elif kind == 'LEADER':
                if depth is None or m.tick != depth.tick:
                    raise Mismatch('robot %d: an estimate (tick %d) before its depth' % (rid, m.tick))
                estimate = m
            else:
                if depth is None or m.tick != depth.tick:
                    raise Mismatch('robot %d: fins (tick %d) without a depth' % (rid, m.tick))
                if is_follower and estimate is None:
                    raise Mismatch('robot %d tick %d: a follower without an estimate' % (rid, m.tick))
                got = ctrl.step(Inputs(depth.utime, depth.tick, estimate if is_follower else None,
                                       True, depth.depth_m))
                want = (m.caudal_hz, m.pectoral_left_hz, m.pectoral_right_hz, m.dorsal_hz)
                commands += 1
                hist['%s%s' % (ctrl.mode, '' if ctrl.steer == 'none' else '/' + ctrl.steer)] += 1
                for i in range(4):
                    diff = abs(got[i] - want[i])
                    if not diff <= max_diff:  # also NaN
                        max_diff = diff if diff == diff else float('inf')
                    if first is None and not diff <= TOLERANCE_HZ:
                        first = ('robot %d tick %d utime %d: %s: logged %.17g, python %.17g '
                                 '(mode %s, steer %s); logged (%s), python (%s)'
                                 % (rid, m.tick, m.utime, FIN_NAMES[i], want[i], got[i],
                                    ctrl.mode, ctrl.steer,
                                    ', '.join('%.12g' % v for v in want),
                                    ', '.join('%.12g' % v for v in got)))
                depth = None
                estimate = None
        branches.update(ctrl.branches)
    return len(robot_ids), commands, max_diff, first, hist, branches


def check_config_errors(follower):
    """A bad key or enum in a controller block is named with the file and key path."""
    import yaml
    path = 'config/scenarios/5_1_inside_zones.yaml'
    with open(os.path.join(ROOT, path)) as f:
        tree = yaml.safe_load(f)
    model = open(os.path.join(ROOT, 'config/bluebot.yaml')).read()
    problems = []
    for where, mutate, expect in (
            ('unknown key',
             lambda t: t['followers'][0]['controller'].setdefault('steering', {}).update(bogus=1),
             'followers[0].controller.steering.bogus: unknown key'),
            ('wrong enum',
             lambda t: t['followers'][0]['controller'].update(law='fast'),
             "followers[0].controller.law: unknown value 'fast'"),
            ('unknown leader key',
             lambda t: t['leaders'][0].setdefault('controller', {}).update(speed=1),
             'leaders[0].controller.speed: unknown key')):
        t = copy.deepcopy(tree)
        mutate(t)
        text = yaml.safe_dump(t, sort_keys=False)
        rid = 0 if where.startswith('unknown leader') else 1
        try:
            follower.load_controller_text(text, path, rid, model, 'config/bluebot.yaml')
            problems.append('%s: accepted' % where)
        except follower.ConfigError as e:
            if path not in str(e) or expect not in str(e):
                problems.append('%s: unexpected message: %s' % (where, e))
            else:
                print('  config check (%s): %s' % (where, e))
    # The public entry point adds the program's name.
    try:
        follower.load_controller(os.path.join(ROOT, path), 99)
        problems.append('robot 99: accepted')
    except follower.ConfigError as e:
        if not str(e).startswith('follower.py: '):
            problems.append('load_controller: message without the program name: %s' % e)
    return problems


def check_synthetic(follower):
    """Rules an in-process run cannot reach (its estimates are never stale, never missing,
    nearest first, finite), checked against the C++ rules by hand."""
    import shoal
    problems = []
    model = open(os.path.join(ROOT, 'config/bluebot.yaml')).read()
    scenario = ('name: t\ntank: {type: box, length_m: 4, width_m: 4, depth_m: 1}\n'
                'leaders: [{start: {position_m: [0, 0, 0.3]}}]\n'
                'followers: [{start: {position_m: [-1, 0, 0.3]}, controller: %s}]\n')

    def ctrl(block='{}', rid=1):
        return follower.load_controller_text(scenario % block, 't.yaml', rid, model, 'bluebot.yaml')

    def obs(x, y, z=0.0, heading=0.0, dv=True, hv=True, bearing=None):
        o = shoal.leader_obs_t()
        o.position_m = [x, y, z]
        o.distance_m = (x * x + y * y + z * z) ** 0.5
        o.bearing_rad = follower.math.atan2(y, x) if bearing is None else bearing
        o.pitch_rad = follower.math.atan2(z, follower.math.hypot(x, y))
        o.heading_rad = heading
        o.distance_valid, o.heading_valid, o.num_blobs = dv, hv, 3
        return o

    def est(utime, leaders, num=None):
        e = shoal.leader_estimate_t()
        e.utime, e.tick, e.robot_id, e.seen, e.num_blobs = utime, 0, 1, bool(leaders), 3
        e.leaders = leaders
        e.num_leaders = len(leaders) if num is None else num
        return e

    def expect(what, got, want):
        if got != want:
            problems.append('%s: got %r, want %r' % (what, got, want))

    c = ctrl()
    first = c.step(Inputs(0, 0, est(0, [obs(0.6, 0.0)]), True, 0.3))
    expect('leader ahead: mode', c.mode, 'follow')
    # Stale (older than stale_s = 1 s): no estimate, the last command held.
    got = c.step(Inputs(1500000, 1, est(400000, [obs(1.0, 0.0)]), True, 0.3))
    expect('stale estimate: mode', c.mode, 'hold')
    expect('stale estimate: command', got, first)
    # num_leaders that does not match the list: not an estimate.
    c.step(Inputs(1700000, 2, est(1700000, [], num=1), True, 0.3))
    expect('num_leaders mismatch: mode', c.mode, 'hold')
    # Nothing usable (NaN bearing), for longer than hold_s = 2 s: search toward the last side.
    got = c.step(Inputs(2500000, 3, est(2500000, [obs(1.0, 0.5, bearing=float('nan'))]), True, 0.3))
    expect('NaN bearing: mode', c.mode, 'search')
    last_right = follower.math.atan2(c.target_m[1], c.target_m[0]) >= 0.0
    expect('search: pectoral', got[1 if last_right else 2], 5.0)
    # The leader followed: a valid distance first, then the nearest; not the vision's first.
    c = ctrl()
    c.step(Inputs(0, 0, est(0, [obs(0.8, 0.1, dv=False), obs(2.0, 0.0), obs(1.2, -0.3)]), True, 0.3))
    expect('nearest valid distance: index', c.followed_index, 2)
    c = ctrl('{lost: {distance_invalid: lost}}')
    c.step(Inputs(0, 0, est(0, [obs(0.8, 0.1, dv=False)]), True, 0.3))
    expect('distance_invalid lost: mode', c.mode, 'hold')
    # Outputs clamped into [0, max_hz]; non-finite -> 0.
    c = ctrl('{type: leader}', 0)
    for v, want in ((float('nan'), 0.0), (-1.0, 0.0), (99.0, 3.0), (float('inf'), 0.0)):
        c.live.caudal_hz = v
        expect('clamp of %r' % v, c.step(Inputs(0, 0, None, True, 0.3))[0], want)
    return problems


def check_e2e(bin_dir, python_path, work):
    """Closed loop over the bus: shoal-run with follower.py in every robot's place (through
    shoal.node) must end in the in-process run's final state hash."""
    problems = []
    script = os.path.join(ROOT, 'examples/python/follower.py')
    ctrl_cmd = 'PYTHONPATH=%s %s %s' % (python_path, sys.executable, script)
    for scenario, extra in (('config/scenarios/5_1_inside_zones.yaml',
                             ['--perception', 'analytic', '--duration', '60']),
                            ('config/scenarios/5_2_two_leaders.yaml',
                             ['--profile', 'reference', '--duration', '100'])):
        hashes = []
        for cmd in ([os.path.join(bin_dir, 'shoal-sim'), '--scenario', scenario, '--in-process',
                     '--seed', '0'] + extra,
                    [os.path.join(bin_dir, 'shoal-run'), '--scenario', scenario, '--seed', '0',
                     '--no-log-images', '--out', os.path.join(work, 'e2e'),
                     '--controller', '*=' + ctrl_cmd] + extra):
            t = time.monotonic()
            r = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, timeout=300)
            m = re.findall(r'final state hash ([0-9a-f]+)', r.stdout)
            if r.returncode != 0 or not m:
                problems.append('%s failed (%d): %s' % (os.path.basename(cmd[0]), r.returncode,
                                                         r.stdout[-2000:]))
                break
            hashes.append((m[-1], time.monotonic() - t))
        if len(hashes) == 2:
            ok = hashes[0][0] == hashes[1][0]
            print('%s e2e %s %s: in-process C++ hash %s, lockstep Python controllers hash %s '
                  '(%.1f s)' % ('PASS' if ok else 'FAIL', os.path.basename(scenario), ' '.join(extra),
                                hashes[0][0], hashes[1][0], hashes[1][1]))
            if not ok:
                problems.append('e2e %s: the final state hashes differ' % scenario)
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--bin', default=os.path.join(ROOT, 'build/bin'))
    ap.add_argument('--python-path', default=os.path.join(ROOT, 'build/python'))
    ap.add_argument('--keep', help='keep the logs in this directory')
    ap.add_argument('--only', help='run only the cases whose name contains this')
    ap.add_argument('--e2e', action='store_true',
                    help='also run follower.py over the bus (shoal-run, needs shoal.node) and '
                    'compare the final state hash with the in-process run')
    args = ap.parse_args()
    bin_dir = os.path.abspath(args.bin)
    sys.path.insert(0, os.path.abspath(args.python_path))
    sys.path.insert(0, os.path.join(ROOT, 'examples/python'))
    import follower
    global Inputs
    from shoal.node import Inputs

    t0 = time.monotonic()
    work = os.path.abspath(args.keep) if args.keep else tempfile.mkdtemp(prefix='shoal-parity-')
    os.makedirs(work, exist_ok=True)
    failures = []
    total_commands = 0
    total_hist = collections.Counter()
    total_branches = collections.Counter()
    negative_log = None
    try:
        for case in cases():
            if args.only and args.only not in case.name:
                continue
            log_path = os.path.join(work, case.slug + '.lcmlog')
            t = time.monotonic()
            run_sim(bin_dir, case, log_path)
            t_sim = time.monotonic() - t
            info, per_robot = read_log(log_path)
            try:
                robots, n, max_diff, first, hist, branches = replay(follower, info, per_robot)
            except Mismatch as e:
                robots, n, max_diff, first = 0, 0, float('inf'), str(e)
                hist, branches = collections.Counter(), collections.Counter()
            t_all = time.monotonic() - t
            ok = first is None and n > 0
            print('%s %s: %d robots, %d commands compared, max difference %.3g Hz '
                  '(sim %.1f s, total %.1f s)'
                  % ('PASS' if ok else 'FAIL', case.name, robots, n, max_diff, t_sim, t_all))
            print('  modes: ' + ', '.join('%s %d' % kv for kv in sorted(hist.items())))
            print('  rules: ' + ', '.join('%s %d' % kv for kv in sorted(branches.items())))
            total_commands += n
            total_hist.update(hist)
            total_branches.update(branches)
            if not ok:
                failures.append('%s: %s' % (case.name, first or 'no commands compared'))
                print('  first difference: ' + (first or 'no commands compared'))
            if negative_log is None and case.scenario.endswith('5_1_inside_zones.yaml'):
                negative_log = (case, info, per_robot)

        # The comparison must be able to fail: a follower's damping 0.1 s longer.
        if negative_log is not None:
            case, info, per_robot = negative_log

            def perturb(rid, ctrl):
                if ctrl.role == follower.FOLLOWER:
                    ctrl.p.follower.damping_s += 0.1

            _, n, max_diff, first, _, _ = replay(follower, info, per_robot, perturb)
            if first is None:
                failures.append('negative check: damping_s + 0.1 s went unnoticed on ' + case.name)
                print('FAIL negative check: damping_s + 0.1 s not detected (max %.3g Hz)' % max_diff)
            else:
                print('PASS negative check on %s: damping_s + 0.1 s detected, max difference '
                      '%.3g Hz; first: %s' % (case.name, max_diff, first))
        problems = check_config_errors(follower) + check_synthetic(follower)
        if args.e2e:
            problems += check_e2e(bin_dir, os.path.abspath(args.python_path), work)
        if problems:
            failures += ['check: ' + p for p in problems]
            for p in problems:
                print('FAIL check: ' + p)
        else:
            print('PASS config and synthetic checks (stale, num_leaders mismatch, NaN, the '
                  'leader followed, clamps)%s' % (' and e2e' if args.e2e else ''))
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)

    print('all cases: %d commands compared; modes: %s' % (
        total_commands, ', '.join('%s %d' % kv for kv in sorted(total_hist.items()))))
    print('all cases: rules: %s' % ', '.join('%s %d' % kv for kv in sorted(total_branches.items())))
    print('run time %.1f s' % (time.monotonic() - t0))
    if failures:
        print('FAILED: ' + failures[0])
        return 1
    print('controller parity: OK (tolerance %g Hz)' % TOLERANCE_HZ)
    return 0


if __name__ == '__main__':
    sys.exit(main())
