#!/usr/bin/python3
"""Unit tests of validate.py --check's comparison of shoal's column (b) with the reference:
it holds for samples drawn alike and fails when the reference's figures are moved by 20 %."""
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..',
                                'scripts'))
import validate  # noqa: E402


def trial(mean_m, sd_m, t_last_s=45.0, converged=True):
    """A reduced run of one follower, as run_shoal and the reference loader give it."""
    f = {'id': 1, 'leader_id': 0, 'alpha_deg': -90.0, 'lateral_m': 0.2,
         'dist_leader_mean_m': mean_m, 'dist_leader_sd_m': sd_m, 'dist_slot_mean_m': 0.05,
         't_last_s': t_last_s, 'converged': converged}
    return {'metrics': {'followers': [f], 'leader_radius_m': {'0': 0.97}, 'turn': {'0': 'right'},
                        'contact_episodes': 0, 'longest_contact_with_leader_s': 0.0}}


def sample(n, mean_m, spread_m, sd_m, seed, scale=1.0, t_last_s=45.0):
    rng = np.random.default_rng(seed)
    return [trial(scale * (mean_m + spread_m * rng.standard_normal()), scale * sd_m,
                  t_last_s=t_last_s) for _ in range(n)]


class CheckAgainstReferenceTest(unittest.TestCase):
    def setUp(self):
        # Figures of the order of 5_1_outside_tanh's: 212 mm, 5 mm between trials, sd 8 mm.
        self.ref = sample(30, 0.212, 0.005, 0.008, seed=1)

    def test_a_like_sample_holds(self):
        problems, held = validate.check_against_reference(
            'x', self.ref, sample(2, 0.212, 0.005, 0.006, seed=2))
        self.assertEqual(problems, [])
        self.assertEqual(len(held), 4)

    def test_reference_moved_by_20_percent_fails(self):
        moved = sample(30, 0.212, 0.005, 0.008, seed=1, scale=1.2)
        problems, _ = validate.check_against_reference(
            'x', moved, sample(2, 0.212, 0.005, 0.006, seed=2))
        self.assertTrue(any('mean of trial means' in p for p in problems), problems)

    def test_shoal_moved_by_20_percent_fails(self):
        problems, _ = validate.check_against_reference(
            'x', self.ref, sample(2, 0.212, 0.005, 0.006, seed=2, scale=1.2))
        self.assertTrue(any('mean of trial means' in p for p in problems), problems)

    def test_bound_widens_with_the_spread_between_trials(self):
        # 25 mm off: outside 10 mm + 3 se with 5 mm between trials, inside with 15 mm.
        b = sample(2, 0.237, 0.0, 0.006, seed=2)
        tight, _ = validate.check_against_reference('x', self.ref, b)
        loose, _ = validate.check_against_reference(
            'x', sample(30, 0.212, 0.015, 0.008, seed=1), b)
        self.assertTrue(tight)
        self.assertFalse([p for p in loose if 'mean of trial means' in p], loose)

    def test_a_follower_that_does_not_converge_fails(self):
        b = sample(2, 0.212, 0.005, 0.006, seed=2)
        b[1]['metrics']['followers'][0]['converged'] = False
        problems, _ = validate.check_against_reference('x', self.ref, b)
        self.assertTrue(any('converges' in p for p in problems), problems)

    def test_slow_convergence_fails(self):
        problems, _ = validate.check_against_reference(
            'x', self.ref, sample(2, 0.212, 0.005, 0.006, seed=2, t_last_s=80.0))
        self.assertTrue(any('convergence time' in p for p in problems), problems)

    def test_no_shoal_results_is_a_problem(self):
        problems, _ = validate.check_against_reference('x', self.ref, [{'error': 'crashed'}])
        self.assertTrue(problems)


if __name__ == '__main__':
    unittest.main()
