"""Unit tests of shoal-sweep's sweep files: expansion, stable run ids, typed errors with lines."""
import os
import sys
import tempfile
import textwrap
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# The build tree's package: PYTHONPATH (ctest sets it), else build/python.
sys.path.append(os.path.join(ROOT, 'build', 'python'))
os.environ.setdefault('SHOAL_SWEEP_SOURCE_DIR', ROOT)
from shoal.sweep import results, runner, spec  # noqa: E402

SCEN = os.path.join(ROOT, 'config', 'scenarios')


class SweepFiles(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def write(self, text, name='s.yaml'):
        p = os.path.join(self.dir.name, name)
        with open(p, 'w') as f:
            f.write(textwrap.dedent(text))
        return p

    def error(self, text):
        p = self.write(text)
        with self.assertRaises(spec.SweepError) as cm:
            spec.load_sweep(p)
        return str(cm.exception).replace(p, 'FILE')

    def test_shipped_sweeps(self):
        for name, n in (('paper_5_1', 120), ('paper_5_2', 60)):
            sw = spec.load_sweep(os.path.join(ROOT, 'config', 'sweeps', name + '.yaml'))
            runs = spec.expand(sw)
            self.assertEqual(len(runs), n)
            self.assertEqual(len({r['run_id'] for r in runs}), n)
            self.assertTrue(all(os.path.isfile(r['scenario']) for r in runs))

    def sweep(self):
        return self.write('''\
            name: t
            scenarios: [%s/5_1_inside_tanh.yaml, %s/5_1_outside_tanh.yaml]
            seeds: {count: 3, first: 10}
            set:
              followers.*.controller.slot.lateral_m: [0.15, 0.3]
              followers.*.controller.law: [tanh, zones]
            duration_s: 20
            ''' % (SCEN, SCEN))

    def test_expansion_order_and_values(self):
        runs = spec.expand(spec.load_sweep(self.sweep()))
        self.assertEqual(len(runs), 2 * 2 * 2 * 3)
        self.assertEqual([r['seed'] for r in runs[:3]], [10, 11, 12])
        self.assertEqual(runs[0]['set'], {'followers.*.controller.slot.lateral_m': 0.15,
                                          'followers.*.controller.law': 'tanh'})
        self.assertEqual([r['index'] for r in runs], list(range(24)))
        self.assertEqual(runs[0]['mode'], 'in-process')
        self.assertEqual(runs[0]['log'], 'truth')
        self.assertIsNone(runs[0]['perception'])

    def test_ids_stable_readable_and_distinct(self):
        a = spec.expand(spec.load_sweep(self.sweep()))
        b = spec.expand(spec.load_sweep(self.sweep()))
        self.assertEqual([r['run_id'] for r in a], [r['run_id'] for r in b])
        self.assertTrue(a[0]['run_id'].startswith('5_1_inside_tanh-lateral_m0.15-lawtanh-s10-'))
        # The id follows what shapes the results, not where the files are or what is logged.
        r = dict(a[0])
        self.assertEqual(spec.run_id(dict(r, log='all')), r['run_id'])
        self.assertNotEqual(spec.run_id(dict(r, seed=99)), r['run_id'])
        self.assertNotEqual(spec.run_id(dict(r, duration_s=21.0)), r['run_id'])
        self.assertNotEqual(spec.run_id(dict(r, perception='rendered')), r['run_id'])

    def test_errors_name_file_line_and_key(self):
        head = 'name: t\nscenarios: [%s/5_1_inside_tanh.yaml]\n' % SCEN
        self.assertEqual(self.error(head + 'seeds: {count: 0}\n'),
                         'FILE:3: seeds.count: 0 must be >= 1')
        self.assertEqual(self.error(head + 'seeds: {count: 2, last: 3}\n'),
                         'FILE:3: seeds.last: unknown key (known: count, first)')
        self.assertEqual(self.error(head + 'seeds: [1]\nperception: fancy\n'),
                         "FILE:4: perception: expected one of analytic, rendered, got 'fancy'")
        self.assertEqual(self.error(head + 'seeds: [1]\nmetrics_from_s: x\n'),
                         "FILE:4: metrics_from_s: expected a number, got 'x'")
        self.assertEqual(self.error(head + 'seeds: [1]\nduration_s: 10\nmetrics_from_s: 10\n'),
                         'FILE:5: metrics_from_s: must be less than duration_s (10)')
        self.assertEqual(self.error(head + 'seeds: [1, 1]\n'),
                         'FILE:3: seeds: a seed is listed twice')
        self.assertEqual(self.error(head + 'seeds: [1]\nset:\n  a.b: []\n'),
                         'FILE:5: set.a.b: expected a non-empty list')
        self.assertEqual(self.error(head + 'seeds: [1]\nset:\n  a..b: [1]\n'),
                         'FILE:5: set.a..b: not a scenario key path (e.g. '
                         'followers.*.controller.slot.lateral_m)')
        self.assertEqual(self.error(head + 'seeds: [1]\nname: u\n'),
                         'FILE:4: name: duplicate key')
        self.assertEqual(self.error('name: t\nseeds: [1]\n'),
                         "FILE:1: scenarios: missing required key 'scenarios'")
        self.assertIn('FILE:2: YAML syntax error', self.error('name: t\n  x: [\n'))

    def test_set_paths_as_set_takes_them(self):
        p = self.write('name: t\nscenarios: [%s/5_1_inside_tanh.yaml]\nseeds: [1]\nset:\n'
                       '  followers.0.controller.slot.lateral_m: [0.2]\n'
                       '  leaders.0.start.position_m.2: [0]\n  robot.drag.heave_cd: [10]\n' % SCEN)
        self.assertEqual([k for k, _ in spec.load_sweep(p).sets],
                         ['followers.0.controller.slot.lateral_m', 'leaders.0.start.position_m.2',
                          'robot.drag.heave_cd'])

    def test_exponents_are_numbers(self):
        p = self.write('name: t\nscenarios: [%s/5_1_inside_tanh.yaml]\nseeds: [1]\n'
                       'duration_s: 1e2\nset:\n  a.b: [1e-3, "1e-3"]\n' % SCEN)
        sw = spec.load_sweep(p)
        self.assertEqual(sw.duration_s, 100.0)
        self.assertEqual(sw.sets, [('a.b', [0.001, '1e-3'])])


class Pieces(unittest.TestCase):
    def test_flatten(self):
        m = {'seed': 3, 'real_time_factor': 10.0, 'mode': 'in-process', 'followers': [
            {'id': 1, 'name': 'a', 'dist_leader_mean_m': 0.3, 'converged': True, 'collisions': 2},
            {'id': 2, 'name': 'b', 'dist_leader_mean_m': 0.4, 'converged': False, 'collisions': 1}],
            'vision': [{'id': 1, 'seen_ratio': 0.9}]}
        f = results.flatten(m)
        self.assertEqual(f, {'real_time_factor': 10.0, 'f1.dist_leader_mean_m': 0.3,
                             'f1.converged': 1, 'f1.collisions': 2, 'f2.dist_leader_mean_m': 0.4,
                             'f2.converged': 0, 'f2.collisions': 1, 'f1.vision.seen_ratio': 0.9,
                             'collisions': 3})

    def test_faults(self):
        os.environ[runner.FAULTS_ENV] = 'a-*:fail-once,b-?:hang-once'
        try:
            self.assertEqual(runner.fault_for('a-1', 1), runner.Fault.FAIL_ONCE)
            self.assertIsNone(runner.fault_for('a-1', 2))
            self.assertEqual(runner.fault_for('b-2', 1), runner.Fault.HANG_ONCE)
            self.assertIsNone(runner.fault_for('c', 1))
            os.environ[runner.FAULTS_ENV] = 'x:explode'
            with self.assertRaises(ValueError):
                runner.fault_for('x', 1)
        finally:
            del os.environ[runner.FAULTS_ENV]

    def test_lockstep_runs_in_a_private_namespace(self):
        run = {'scenario': 's.yaml', 'seed': 1, 'profile': 'default', 'set': {},
               'duration_s': None, 'perception': None, 'log': 'truth', 'mode': 'lockstep'}
        cmd = runner.sim_command(run, 'log', 'procs')
        # shoal-netns: the one namespace helper (test/launch/netns_test.sh checks what it makes).
        self.assertTrue(cmd[0].endswith('/shoal-netns'))
        self.assertTrue(cmd[1].endswith('/shoal-run'))
        self.assertIn('--no-log-images', cmd)
        run['mode'] = 'in-process'
        run['log'] = 'all'
        cmd = runner.sim_command(run, 'log', 'procs')
        self.assertTrue(cmd[0].endswith('shoal-sim'))
        self.assertNotIn('--no-log-images', cmd)


if __name__ == '__main__':
    unittest.main()
