#!/usr/bin/python3
"""Unit tests of shoal.validation.formation (src/python/shoal/validation/formation.py) against
numbers derived by hand."""
import math
import os
import sys
import unittest

import numpy as np

# The build tree's package: PYTHONPATH (ctest sets it), else build/python.
sys.path.append(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'build',
                             'python'))
from shoal.validation import formation  # noqa: E402

DT = 0.5
T = np.arange(0.0, 500.0 + 1e-9, DT)


def circling_leader(radius=0.97, period=130.0, centre=(0.3, -0.4), depth=0.3):
    """A leader on a clockwise-from-above circle (yaw increasing, z down): position and the
    tangent heading."""
    w = 2 * math.pi / period
    th = w * T
    xyz = np.stack([centre[0] + radius * np.sin(th), centre[1] - radius * np.cos(th),
                    np.full_like(T, depth)], axis=1)
    # velocity (r w cos th, r w sin th): heading angle th, increasing.
    return xyz, th.copy()


def at_slot(leader_xyz, leader_yaw, alpha, lateral, dz=0.0):
    a = leader_yaw + alpha
    xyz = leader_xyz.copy()
    xyz[:, 0] += lateral * np.cos(a)
    xyz[:, 1] += lateral * np.sin(a)
    xyz[:, 2] += dz
    return xyz


class FormationTest(unittest.TestCase):
    def test_circle_fit_recovers_a_known_radius(self):
        xyz, _ = circling_leader(radius=0.97)
        xc, yc, r = formation.circle_fit(xyz[:, :2])
        self.assertAlmostEqual(r, 0.97, places=9)
        self.assertAlmostEqual(xc, 0.3, places=9)
        self.assertAlmostEqual(yc, -0.4, places=9)

    def test_circle_fit_on_a_noisy_arc(self):
        rng = np.random.default_rng(0)
        th = np.linspace(0, math.pi, 400)
        xy = np.stack([2.0 * np.cos(th), 2.0 * np.sin(th)], axis=1)
        xy += rng.normal(0, 0.005, xy.shape)
        self.assertAlmostEqual(formation.circle_fit(xy)[2], 2.0, delta=0.002)

    def test_follower_fixed_at_its_slot(self):
        lx, lyaw = circling_leader()
        for alpha_deg, lateral in ((90, 0.2), (-90, 0.2), (0, 0.5), (120, 0.5)):
            fx = at_slot(lx, lyaw, math.radians(alpha_deg), lateral)
            traj = formation.Trajectories(T, {0: lx, 1: fx}, {0: lyaw, 1: lyaw})
            m = formation.follower_metrics(traj, 1, 0, math.radians(alpha_deg), lateral,
                                           200.0, 250.0)
            self.assertAlmostEqual(m['dist_leader_mean_m'], lateral, places=9)
            self.assertAlmostEqual(m['dist_leader_sd_m'], 0.0, places=9)
            self.assertAlmostEqual(m['dist_slot_mean_m'], 0.0, places=9)
            self.assertEqual(m['t_last_s'], 0.0)
            self.assertTrue(m['converged'])

    def test_slot_sign_right_is_plus_y_when_heading_plus_x(self):
        s = formation.slot_xy(np.zeros((1, 3)), np.zeros(1), math.radians(90), 0.2)
        np.testing.assert_allclose(s, [[0.0, 0.2]], atol=1e-12)

    def test_distance_is_3d(self):
        # 0.3 m beside at the slot and 0.4 m deeper: 0.5 m in 3D, slot error still 0.
        lx, lyaw = circling_leader()
        fx = at_slot(lx, lyaw, math.radians(-90), 0.3, dz=0.4)
        traj = formation.Trajectories(T, {0: lx, 1: fx}, {0: lyaw, 1: lyaw})
        m = formation.follower_metrics(traj, 1, 0, math.radians(-90), 0.3, 200.0, 250.0)
        self.assertAlmostEqual(m['dist_leader_mean_m'], 0.5, places=9)
        self.assertAlmostEqual(m['dist_slot_mean_m'], 0.0, places=9)

    def test_known_excursion_time(self):
        # At the slot except 1.0 m off (along x) from t = 100 to 300 s: t_last = 300 s, not
        # converged by 250 s; the steady window (t >= 200 s) sees 1.0 m for 200..300 s.
        lx, lyaw = circling_leader()
        fx = at_slot(lx, lyaw, math.radians(90), 0.2)
        off = (T >= 100) & (T <= 300)
        fx[off, 0] += 1.0
        traj = formation.Trajectories(T, {0: lx, 1: fx}, {0: lyaw, 1: lyaw})
        m = formation.follower_metrics(traj, 1, 0, math.radians(90), 0.2, 200.0, 250.0)
        self.assertEqual(m['t_last_s'], 300.0)
        self.assertFalse(m['converged'])
        steady = T >= 200
        frac = np.count_nonzero(off & steady) / np.count_nonzero(steady)  # 201 of 601 samples
        self.assertAlmostEqual(m['dist_slot_mean_m'], frac * 1.0, places=9)
        # Ending the excursion at 240 s instead converges.
        fx2 = at_slot(lx, lyaw, math.radians(90), 0.2)
        fx2[(T >= 100) & (T <= 240), 0] += 1.0
        traj2 = formation.Trajectories(T, {0: lx, 1: fx2}, {0: lyaw, 1: lyaw})
        m2 = formation.follower_metrics(traj2, 1, 0, math.radians(90), 0.2, 200.0, 250.0)
        self.assertEqual(m2['t_last_s'], 240.0)
        self.assertTrue(m2['converged'])

    def test_contact_episodes(self):
        # Two robots 1 m apart except 0.05 m apart for t in [10, 12] s (5 samples at 0.5 s)
        # and [50, 50] s (1 sample): two episodes of 2.5 s and 0.5 s.
        a = np.zeros((len(T), 3))
        b = np.zeros((len(T), 3))
        b[:, 0] = 1.0
        b[(T >= 10) & (T <= 12), 0] = 0.05
        b[T == 50, 0] = 0.05
        z = np.zeros(len(T))
        traj = formation.Trajectories(T, {0: a, 1: b}, {0: z, 1: z})
        eps = formation.contact_episodes(traj)
        self.assertEqual([(e['t_start_s'], e['length_s']) for e in eps], [(10.0, 2.5),
                                                                           (50.0, 0.5)])
        m = formation.run_metrics(traj, [0], [(1, 0.0, 0.2)], 200.0, 250.0)
        self.assertEqual(m['contact_episodes'], 2)
        self.assertEqual(m['longest_contact_with_leader_s'], 2.5)

    def test_nearest_leader_and_split(self):
        lx, lyaw = circling_leader()
        l2 = lx + np.array([3.0, 0.0, 0.0])
        f_near_1 = at_slot(l2, lyaw, math.radians(90), 0.3)
        f_near_0 = at_slot(lx, lyaw, math.radians(-90), 0.3)
        traj = formation.Trajectories(T, {0: lx, 1: l2, 2: f_near_1, 3: f_near_0},
                                      {i: lyaw for i in range(4)})
        m = formation.run_metrics(traj, [0, 1], [(2, math.radians(90), 0.3),
                                                 (3, math.radians(-90), 0.3)], 200.0, 250.0)
        self.assertEqual([f['leader_id'] for f in m['followers']], [1, 0])
        self.assertEqual(m['split'], {'0': 1, '1': 1})
        self.assertAlmostEqual(m['followers'][0]['dist_leader_mean_m'], 0.3, places=9)
        self.assertAlmostEqual(m['followers'][0]['dist_nearest_leader_mean_m'], 0.3, places=9)
        self.assertEqual(formation.turn_direction(traj, 0), 'right')

    def test_fastsim_loader_units_and_time(self):
        import tempfile
        row0 = [600, -1300, 0, 0.1, 1000, 0, 250, -3.0] + [0] * 8
        row1 = [610, -1300, 0, 0.2, 1000, 10, 250, -3.0] + [0] * 8
        with tempfile.NamedTemporaryFile('w', suffix='.txt', delete=False) as f:
            for r in (row0, row1):
                f.write(','.join('%.2f' % v for v in r) + '\n')
        try:
            traj = formation.load_fastsim(f.name)
        finally:
            os.unlink(f.name)
        np.testing.assert_allclose(traj.t, [0.0, 0.5])
        np.testing.assert_allclose(traj.xyz[0][1], [0.61, -1.3, 0.0])
        np.testing.assert_allclose(traj.xyz[1][0], [1.0, 0.0, 0.25])
        self.assertAlmostEqual(traj.yaw[1][0], -3.0)


if __name__ == '__main__':
    unittest.main()
