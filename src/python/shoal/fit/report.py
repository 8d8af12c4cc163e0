"""shoal-fit's outputs in DIR: profile.yaml (a `robot:` overlay), fit.json and report.md with
its figures (PNG beside it)."""

import datetime
import json
import math
import os

import numpy as np

from . import params as parammod
from . import segments as segmod
from . import solve

# What excites each parameter: named in the report when the data left one undetermined.
MANOEUVRE = {
    'robot.fins.caudal.max_force_n': 'straight runs at several caudal frequencies, each long '
                                     'enough to reach its speed, then coasting down',
    'robot.fins.pectoral_left.max_force_n': 'turns on the spot with the left pectoral alone',
    'robot.fins.pectoral_right.max_force_n': 'turns on the spot with the right pectoral alone',
    'robot.fins.dorsal.max_force_n': 'dives: the dorsal on for several seconds from the surface',
    'robot.drag.surge_cd_forward': 'straight runs at two or more caudal frequencies and '
                                   'coasting down from speed (fins off)',
    'robot.drag.surge_cd_backward': 'swimming backwards: both pectorals on, caudal off',
    'robot.drag.sway_cd': 'sideways motion: turns on the spot (a pectoral pushes at an angle) '
                          'and circles',
    'robot.drag.sway_cd_speed_gain': 'circles at two or more caudal frequencies',
    'robot.drag.heave_cd': 'dives and rises long enough to reach a steady vertical speed',
    'robot.drag.yaw_cd': 'turns on the spot long enough to reach a steady turn rate',
    'robot.drag.yaw_cd_speed_gain': 'circles at two or more caudal frequencies',
    'robot.body.net_buoyancy_n': 'rises: the dorsal off at depth, the robot floating up',
    'robot.body.effective_mass_kg': 'none from positions alone with forces and drag fitted: '
                                    'scaling mass, forces and drag together changes no '
                                    'trajectory. Weigh the robot (dry mass, plus added mass) '
                                    'and fit forces and drag with it held',
    'robot.body.yaw_inertia_kgm2': 'none from positions alone with forces and drag fitted (as '
                                   'for the mass): compute it from the hull and hold it',
    'robot.fins.pectoral_angle_deg': 'turns on the spot with each pectoral and swimming '
                                     'backwards with both',
    'robot.fins.pectoral_lever_arm_m': 'turns on the spot with each pectoral',
}


def _num(v):
    """A float YAML (1.1 and 1.2) reads back as a float."""
    s = '%.7g' % v
    if 'e' in s and '.' not in s.split('e')[0]:
        a, b = s.split('e')
        s = a + '.0e' + b
    if 'e' not in s and '.' not in s and 'inf' not in s and 'nan' not in s:
        s += '.0'
    return s


def _leaves(tree, prefix='robot'):
    out = {}
    if isinstance(tree, dict):
        for k, v in tree.items():
            out.update(_leaves(v, prefix + '.' + str(k)))
    else:
        out[prefix] = tree
    return out


def profile_text(a, P, result, model, base_model, when):
    """A profile: the start model's differences from the scenario's robot model (what --profile
    and --set changed there), then the fitted values, each with its interval or why it was not
    determined."""
    base = _leaves(base_model)
    start = _leaves(model)
    entries = {}
    for path, v in start.items():
        if path in result.values:
            continue
        if base.get(path) != v:
            entries[path] = (v, 'from the start model (--profile/--set)')
    for path in P.paths:
        v = result.values[path]
        if result.determined[path]:
            lo, hi = result.ci95[path]
            entries[path] = (v, 'fitted, 95 %% [%s, %s] (start %s)' % (
                _num(lo), _num(hi), _num(P.start[path])))
        else:
            entries[path] = (P.start[path], 'NOT DETERMINED by these tracks: kept at its start '
                                            'value (%s)' % result.reasons[path])
    lines = [
        '# Written by shoal-fit %s: the robot model fitted to %s (fins %s) on scenario %s.' % (
            when, a.tracks, a.fins, a.scenario),
        '# Use it as --profile %s with the same scenario (or any scenario on the same robot '
        'model file).' % os.path.join(a.out, 'profile.yaml'),
        "description: %s" % json.dumps('shoal-fit: the robot model fitted to %s' % (
            os.path.basename(a.tracks))),
        'robot:',
    ]
    tree = {}
    for path in sorted(entries):
        keys = path.split('.')[1:]
        node = tree
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = entries[path]

    def emit(node, depth):
        for k in sorted(node):
            v = node[k]
            pad = '  ' * depth
            if isinstance(v, dict):
                lines.append('%s%s:' % (pad, k))
                emit(v, depth + 1)
            else:
                value, why = v
                if isinstance(value, float):
                    text = _num(value)
                elif isinstance(value, (list, tuple)):
                    text = '[%s]' % ', '.join(_num(x) if isinstance(x, float) else str(x)
                                              for x in value)
                else:
                    text = json.dumps(value) if isinstance(value, str) else str(value)
                lines.append('%s%s: %s   # %s' % (pad, k, text, why))
    emit(tree, 1)
    return '\n'.join(lines) + '\n'


def _rms(v):
    v = np.asarray(v)
    return float(math.sqrt(np.mean(v * v))) if v.size else None


def errors(P, sims):
    """Per segment: the horizontal position errors (per sample) and the depth errors."""
    out = []
    for seg, s in zip(P.segments, sims):
        dxy = np.hypot(*(s[seg.ixy, :2] - seg.xy).T)
        dz = s[seg.iz, 2] - seg.z
        out.append((dxy, dz))
    return out


def write(a, P, result, model, base_model, tracks, fit_s, wall_s):
    when = datetime.datetime.now().strftime('%Y-%m-%d %H:%M')
    before_values = dict(P.start)
    after_values = dict(result.values)
    sims_before = solve.predict(P, before_values, result.states_before)
    sims_after = solve.predict(P, after_values, result.states)
    eb, ea = errors(P, sims_before), errors(P, sims_after)
    all_xy_a = np.concatenate([e[0] for e in ea])
    all_xy_b = np.concatenate([e[0] for e in eb])
    all_z_a = np.concatenate([e[1] for e in ea])
    all_z_b = np.concatenate([e[1] for e in eb])
    with open(os.path.join(a.out, 'profile.yaml'), 'w') as f:
        f.write(profile_text(a, P, result, model, base_model, when))

    params = {}
    for p in P.paths:
        det = result.determined[p]
        e = {'start': P.start[p], 'value': result.values[p] if det else None,
             'ci95': list(result.ci95[p]) if det else None, 'determined': det}
        if not det:
            e['reason'] = result.reasons[p]
            e['kept'] = P.start[p]
        params[p] = e
    segs = []
    for seg, (dxy, dz), (bxy, bz), st in zip(P.segments, ea, eb, result.states):
        segs.append({
            'index': seg.index, 'robot': seg.robot, 't0_s': seg.t0, 't1_s': seg.t1,
            'tracks_lines': list(seg.lines), 'positions': len(seg.t_xy), 'depths': len(seg.t_z),
            'rms_position_m': _rms(dxy), 'rms_position_before_m': _rms(bxy),
            'rms_depth_m': _rms(dz), 'rms_depth_before_m': _rms(bz),
            'start_state': dict(zip(segmod.STATE, map(float, st)))})
    doc = {
        'parameters': params,
        'correlation': {'parameters': result.paths,
                        'matrix': [[round(float(x), 6) for x in row]
                                   for row in result.correlation]},
        'rms_position_m': _rms(all_xy_a),
        'rms_position_before_m': _rms(all_xy_b),
        'rms_depth_m': _rms(all_z_a),
        'rms_depth_before_m': _rms(all_z_b),
        'segments': segs,
        'noise': {str(r): {'position_m': n.xy_m, 'depth_m': n.z_m, 'yaw_rad': n.yaw_rad}
                  for r, n in P.noise.items()},
        'residual_variance': result.residual_variance,
        'eigenvalues': result.eigen,
        'rule': {'null_eigenvalue': solve.NULL_EIGENVALUE,
                 'null_component': solve.NULL_COMPONENT,
                 'max_correlation': solve.MAX_CORRELATION,
                 'max_relative_half_width': solve.MAX_REL_HALF_WIDTH, 'floor': solve.FLOOR},
        'rounds': result.rounds,
        'steps': result.iterations,
        'fit_wall_s': fit_s,
        'inputs': {'tracks': a.tracks, 'fins': a.fins, 'scenario': a.scenario,
                   'profile': a.profile, 'set': a.set, 'jobs': a.jobs},
    }
    with open(os.path.join(a.out, 'fit.json'), 'w') as f:
        json.dump(doc, f, indent=1)
        f.write('\n')
    figures = [] if a.no_plots else plots(a.out, P, tracks, sims_before, sims_after, eb, ea)
    with open(os.path.join(a.out, 'report.md'), 'w') as f:
        f.write(markdown(a, P, result, doc, figures, fit_s, wall_s, when))


def plots(out, P, tracks, sims_before, sims_after, eb, ea):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    names = []
    for r in sorted(tracks):
        idx = [k for k, s in enumerate(P.segments) if s.robot == r]
        fig, ax = plt.subplots(figsize=(7, 7))
        tr = tracks[r]
        ax.plot(tr.x, tr.y, '.', ms=1.5, color='0.6', label='tracked')
        for n, k in enumerate(idx):
            s = P.segments[k]
            ax.plot(sims_before[k][:, 0], sims_before[k][:, 1], '--', lw=0.8, color='tab:red',
                    label='start model' if n == 0 else None)
            ax.plot(sims_after[k][:, 0], sims_after[k][:, 1], '-', lw=0.8, color='tab:blue',
                    label='fitted model' if n == 0 else None)
            ax.plot(*s.xy[0], 'k+', ms=5)
        ax.set_aspect('equal')
        ax.set_xlabel('x (m)')
        ax.set_ylabel('y (m)')
        ax.set_title('robot %d: tracked and simulated paths (+: segment starts)' % r)
        ax.legend(loc='best', fontsize=8)
        name = 'paths_r%d.png' % r
        fig.savefig(os.path.join(out, name), dpi=110, bbox_inches='tight')
        plt.close(fig)
        names.append((name, 'Robot %d: the tracked path and each segment simulated from its '
                      'fitted start, under the start model and under the fitted one' % r))

        fig, axs = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
        for n, k in enumerate(idx):
            s = P.segments[k]
            axs[0].plot(s.t_xy, 1e3 * eb[k][0], lw=0.6, color='tab:red',
                        label='start model' if n == 0 else None)
            axs[0].plot(s.t_xy, 1e3 * ea[k][0], lw=0.6, color='tab:blue',
                        label='fitted model' if n == 0 else None)
            if len(s.t_z):
                axs[1].plot(s.t_z, 1e3 * eb[k][1], lw=0.6, color='tab:red')
                axs[1].plot(s.t_z, 1e3 * ea[k][1], lw=0.6, color='tab:blue')
            axs[0].axvline(s.t0, color='0.85', lw=0.5)
            axs[1].axvline(s.t0, color='0.85', lw=0.5)
        axs[0].set_ylabel('position error (mm)')
        axs[1].set_ylabel('depth error, sim - tracked (mm)')
        axs[1].set_xlabel('t (s)')
        axs[0].legend(loc='upper right', fontsize=8)
        axs[0].set_title('robot %d: residuals against time (grey: segment starts)' % r)
        name = 'residuals_r%d.png' % r
        fig.savefig(os.path.join(out, name), dpi=110, bbox_inches='tight')
        plt.close(fig)
        names.append((name, 'Robot %d: the horizontal position error and the depth error of '
                      'every sample, start model and fitted model' % r))

        if any(len(P.segments[k].t_z) for k in idx):
            fig, ax = plt.subplots(figsize=(10, 3.5))
            for n, k in enumerate(idx):
                s = P.segments[k]
                ax.plot(s.t_z, s.z, '.', ms=1.5, color='0.6', label='tracked' if n == 0 else None)
                ax.plot(s.sample_t, sims_after[k][:, 2], '-', lw=0.8, color='tab:blue',
                        label='fitted model' if n == 0 else None)
            ax.invert_yaxis()
            ax.set_xlabel('t (s)')
            ax.set_ylabel('depth (m)')
            ax.legend(loc='best', fontsize=8)
            name = 'depth_r%d.png' % r
            fig.savefig(os.path.join(out, name), dpi=110, bbox_inches='tight')
            plt.close(fig)
            names.append((name, 'Robot %d: depth, tracked and simulated' % r))
    return names


def markdown(a, P, result, doc, figures, fit_s, wall_s, when):
    L = ['# shoal-fit report', '',
         'Written %s. Tracks `%s`, fins `%s`, scenario `%s`%s%s.' % (
             when, a.tracks, a.fins, a.scenario,
             ', profile `%s`' % a.profile if a.profile else '',
             ''.join(', `--set %s`' % s for s in a.set)), '',
         '%d segments of about %s s, each with its own fitted start (position, yaw, velocity, '
         'yaw rate), %d positions and %d depths. The fit took %.1f s (wall, %d Gauss-Newton '
         'steps on the parameters, %d round%s); shoal-fit ran %.1f s in all.' % (
             len(P.segments), _num(a.segment_s), sum(len(s.t_xy) for s in P.segments),
             sum(len(s.t_z) for s in P.segments), fit_s, result.iterations, result.rounds,
             's' if result.rounds > 1 else '', wall_s), '',
         'RMS horizontal position error: **%.1f mm** with the fitted model (%.1f mm with the '
         'start model, each segment\'s start fitted to it).%s' % (
             1e3 * doc['rms_position_m'], 1e3 * doc['rms_position_before_m'],
             ' RMS depth error: %.1f mm (%.1f mm).' % (1e3 * doc['rms_depth_m'],
                                                        1e3 * doc['rms_depth_before_m'])
             if doc['rms_depth_m'] is not None else ''), '',
         'Noise, estimated from the tracks unless given: %s.' % '; '.join(
             'robot %s position %.2g m, depth %.2g m' % (r, n['position_m'], n['depth_m'])
             for r, n in doc['noise'].items()), '',
         '## Parameters', '',
         '| parameter | start | fitted | 95 % interval | change |', '|---|---|---|---|---|']
    for p in P.paths:
        e = doc['parameters'][p]
        if e['determined']:
            L.append('| `%s` | %s | %s | [%s, %s] | %+.1f %% |' % (
                p, _num(e['start']), _num(e['value']), _num(e['ci95'][0]), _num(e['ci95'][1]),
                100 * (e['value'] - e['start']) / e['start'] if e['start'] else 0.0))
        else:
            L.append('| `%s` | %s | **not determined** | | kept at the start |' % (
                p, _num(e['start'])))
    L += ['', 'Intervals from the Jacobian at the optimum, (J^T J)^-1 with every segment\'s start '
          'eliminated, each kind of measurement scaled by its residual variance (%s). A '
          'parameter counts as determined when some sample depends on it, no singular direction '
          'of J^T J (normalised eigenvalue below %g) involves it, no other parameter correlates '
          'with it beyond %g, and its interval\'s half-width is at most %d %% of its value%s.' % (
              ', '.join('%s %.3g' % kv for kv in result.residual_variance.items()),
              solve.NULL_EIGENVALUE, solve.MAX_CORRELATION,
              round(100 * solve.MAX_REL_HALF_WIDTH),
              ''.join(' (of %s for `%s`)' % (_num(v), k) for k, v in solve.FLOOR.items())), '']
    bad = [p for p in P.paths if not result.determined[p]]
    if bad:
        L += ['## Not determined', '',
              'These kept their start values in `profile.yaml`; record the manoeuvre named to '
              'determine them (config/scenarios/calibration.yaml has them all).', '',
              '| parameter | why | manoeuvre that determines it |', '|---|---|---|']
        for p in bad:
            L.append('| `%s` | %s | %s |' % (p, result.reasons[p], MANOEUVRE.get(p, '')))
        if any(p in parammod.MASS_PARAMETERS for p in P.paths):
            L += ['', 'Mass and yaw inertia were asked for: with positions alone, scaling mass, '
                  'inertia, forces and drag together leaves every trajectory unchanged, so they '
                  'cannot all be determined together. Hold the mass and inertia at measured '
                  'values (the default) and fit the rest.']
        L.append('')
    if len(result.paths) > 1:
        L += ['## Correlation of the fitted parameters', '',
              '| | ' + ' | '.join('%d' % (k + 1) for k in range(len(result.paths))) + ' |',
              '|---' * (len(result.paths) + 1) + '|']
        for k, p in enumerate(result.paths):
            L.append('| %d `%s` | ' % (k + 1, p) + ' | '.join(
                '%.2f' % result.correlation[k, j] for j in range(len(result.paths))) + ' |')
        L.append('')
    if figures:
        L += ['## Figures', '']
        for name, caption in figures:
            L += ['![%s](%s)' % (caption, name), '', caption + '.', '']
    L += ['## Segments', '', '| # | robot | t (s) | lines | positions | RMS before (mm) | '
          'RMS after (mm) |', '|---|---|---|---|---|---|---|']
    for s in doc['segments']:
        L.append('| %d | %d | %.1f-%.1f | %d-%d | %d | %.1f | %.1f |' % (
            s['index'], s['robot'], s['t0_s'], s['t1_s'], s['tracks_lines'][0],
            s['tracks_lines'][1], s['positions'], 1e3 * s['rms_position_before_m'],
            1e3 * s['rms_position_m']))
    L.append('')
    return '\n'.join(L)
