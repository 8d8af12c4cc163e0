#!/usr/bin/python3
"""CI guard on the shipped rendered hexagon (config/scenarios/5_2_hexagon.yaml, 500 s): on the
seeds nearest the edge in docs/VALIDATION.md's 60 trials, the five non-front slots must hold
(validate.py's hexagon_holds: steady mean 380-680 mm, sd <= 50 mm) and no follower may touch
the leader for longer than 2 s. A change to the hull, the renderer, the vision or the controller
that tips the hexagon over fails here, where it is made, not in the next `make validate`.

  hexagon_guard.py BIN_DIR

The two seeds on which the slots do not hold today (the front follower, its leader in the blind
strip behind it, loses the leader's heading and drifts into its neighbours) are run too: their
contacts are held to 2 s, and a trial of theirs that starts to hold is reported, not failed.
A negative check (one slot moved to 0.9 m) proves the check can fail."""
import multiprocessing
import os
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
sys.path.insert(0, os.path.join(ROOT, 'scripts'))
import validate  # noqa: E402

# Seeds that hold with the least margin (docs/VALIDATION.md, column (d)): 36 (a 1.98 s contact
# with the leader), 28 (1.08 s), 48 (slot 180's sd 48 mm), 17 (0.6 s), 2 (a 6.2 s contact before
# shoal::hypot's last-bit change), 0.
MUST_HOLD = [36, 28, 48, 17, 2, 0]
KNOWN_NOT_HOLDING = [21, 49]
CONTACT_MAX_S = 2.0


def main():
    bin_dir = os.path.abspath(sys.argv[1])
    work = tempfile.mkdtemp(prefix='hexagon-guard-')
    job = {'exp': '5_2_hexagon', 'col': 'guard', 'bin': bin_dir,
           'scenario': validate.scenario_path('5_2_hexagon'), 'duration': 500,
           'perception': 'rendered', 'work': work}
    jobs = [dict(job, seed=s) for s in MUST_HOLD + KNOWN_NOT_HOLDING]
    jobs.append(dict(job, seed=0, col='negative',
                     sets=['followers.2.controller.slot.lateral_m=0.9']))
    with multiprocessing.Pool(2) as pool:
        runs = pool.map(validate.run_shoal, jobs)
    failures = []
    for r in runs:
        what = 'seed %d%s' % (r['seed'], ' (negative check)' if r['col'] == 'negative' else '')
        if 'metrics' not in r:
            failures.append('%s: the run failed: %s' % (what, r.get('error')))
            continue
        m = r['metrics']
        holds = validate.hexagon_holds(m)
        contact = m['longest_contact_with_leader_s']
        slots = ', '.join('%d: %.0f mm sd %.0f mm' % (
            validate.alpha_key(f['alpha_deg']), f['dist_leader_mean_m'] * 1000,
            f['dist_leader_sd_m'] * 1000) for f in m['followers'])
        print('%s: slots %s; longest contact with the leader %.2f s; %s' % (
            what, 'hold' if holds else 'do not hold', contact, slots))
        if r['col'] == 'negative':
            if holds:
                failures.append('negative check: a slot at 0.9 m was taken for holding')
            continue
        if contact > CONTACT_MAX_S:
            failures.append('%s: a follower touched the leader for %.2f s (> %.1f s)'
                            % (what, contact, CONTACT_MAX_S))
        if r['seed'] in MUST_HOLD and not holds:
            failures.append('%s: the five non-front slots no longer hold (%s)' % (what, slots))
        if r['seed'] in KNOWN_NOT_HOLDING and holds:
            print('NOTE: %s now holds: move it to MUST_HOLD' % what)
    for f in failures:
        print('FAIL: ' + f)
    if failures:
        sys.exit(1)
    print('PASS: %d seeds, slots held on %s, no contact with the leader over %.1f s'
          % (len(MUST_HOLD + KNOWN_NOT_HOLDING), MUST_HOLD, CONTACT_MAX_S))


if __name__ == '__main__':
    main()
