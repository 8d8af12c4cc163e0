"""Unit tests of shoal.node without a bus: settings from the environment, the robot buses' URLs
(as shoal::robot_bus_url and camera_bus_url compute them) and the lockstep pairing of inputs
(as shoal::controller::InputPairer). Run: build/venv/bin/python3 test/byo/node_test.py"""
import unittest

from shoal import node

MAIN = 'udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608'


class EnvTest(unittest.TestCase):
    def test_from_variables(self):
        e = node.RobotEnv.from_env(argv=[], environ={
            'SHOAL_ROBOT_ID': '3', 'SHOAL_LCM_URL': MAIN, 'SHOAL_SCENARIO': 's.yaml',
            'SHOAL_ROBOT_BUS': 'per-robot', 'SHOAL_SEED': '7'})
        self.assertEqual(e.robot_id, 3)
        self.assertEqual(e.scenario, 's.yaml')
        self.assertEqual(e.seed, 7)
        # Without SHOAL_ROBOT_BUS_URL: the main bus's port + 100 + id, + 200 + id for cameras.
        self.assertEqual(e.robot_bus_url, 'udpm://239.255.76.67:7771?ttl=0&recv_buf_size=8388608')
        self.assertEqual(e.camera_bus_url, 'udpm://239.255.76.67:7871?ttl=0&recv_buf_size=8388608')

    def test_port_read_as_lcm_reads_it(self):
        # strtol with base 0, as LCM and shoal::robot_bus_url: 0x1df4 is 7668.
        self.assertEqual(node.offset_url('udpm://239.255.76.67:0x1df4?ttl=0', 1, 100),
                         'udpm://239.255.76.67:7769?ttl=0')
        self.assertEqual(node.offset_url('udpm://239.255.76.67', 2, 200),
                         'udpm://239.255.76.67:7869')

    def test_explicit_urls_and_flags_win(self):
        e = node.RobotEnv.from_env(argv=['--robot', '2'], environ={
            'SHOAL_ROBOT_ID': '1', 'SHOAL_LCM_URL': MAIN, 'SHOAL_ROBOT_BUS_URL': 'memq://'})
        self.assertEqual(e.robot_id, 2)
        self.assertEqual(e.robot_bus_url, 'memq://')

    def test_shared(self):
        e = node.RobotEnv.from_env(argv=[], environ={
            'SHOAL_ROBOT_ID': '1', 'SHOAL_LCM_URL': MAIN, 'SHOAL_ROBOT_BUS': 'shared'})
        self.assertEqual(e.robot_bus_url, MAIN)
        self.assertEqual(e.camera_bus_url, MAIN)

    def test_missing_or_bad_id_is_named(self):
        with self.assertRaisesRegex(node.NodeError, 'SHOAL_ROBOT_ID'):
            node.RobotEnv.from_env(argv=[], environ={})
        with self.assertRaisesRegex(node.NodeError, "'x' is not a robot id"):
            node.RobotEnv.from_env(argv=[], environ={'SHOAL_ROBOT_ID': 'x'})
        with self.assertRaisesRegex(node.NodeError, 'per-robot or shared'):
            node.RobotEnv.from_env(argv=[], environ={'SHOAL_ROBOT_ID': '1',
                                                     'SHOAL_ROBOT_BUS': 'both'})

    def test_role_from_scenario(self):
        path = 'config/scenarios/5_1_outside_tanh.yaml'
        self.assertEqual(node.scenario_role(path, 0), 'leader')
        self.assertEqual(node.scenario_role(path, 1), 'follower')
        with self.assertRaisesRegex(node.NodeError, 'has no robot 2'):
            node.scenario_role(path, 2)


class PairerTest(unittest.TestCase):
    def test_follower_pairs_depth_and_estimate_of_a_tick(self):
        p = node.InputPairer(True, 1.0)
        self.assertIsNone(p.on_depth(500000, 1, 0.25, 0.0))
        c = p.on_estimate(500000, 1, 0.01)
        self.assertEqual(c, (500000, 1, True, True, 0.25))
        # The estimate first, then the depth: the same cycle.
        self.assertIsNone(p.on_estimate(1000000, 2, 0.02))
        self.assertEqual(p.on_depth(1000000, 2, 0.26, 0.03), (1000000, 2, True, True, 0.26))
        # A duplicate or older input is dropped.
        self.assertIsNone(p.on_depth(1000000, 2, 0.26, 0.04))
        self.assertIsNone(p.on_estimate(500000, 1, 0.04))
        self.assertEqual(p.dropped, 2)

    def test_follower_steps_without_an_estimate_after_the_timeout(self):
        p = node.InputPairer(True, 1.0)
        self.assertIsNone(p.on_depth(500000, 1, 0.25, 10.0))
        self.assertIsNone(p.on_wall(10.9))
        self.assertEqual(p.on_wall(11.1), (500000, 1, False, True, 0.25))
        self.assertEqual(p.timeouts, 1)
        # The late estimate of that tick is dropped.
        self.assertIsNone(p.on_estimate(500000, 1, 11.2))

    def test_waiting_is_a_depth_without_its_estimate(self):
        p = node.InputPairer(True, 1.0)
        self.assertFalse(p.waiting)
        self.assertIsNone(p.on_estimate(0, 0, 0.0))  # an estimate alone
        self.assertFalse(p.waiting)
        p.on_depth(0, 0, 0.3, 0.1)
        self.assertFalse(p.waiting)
        self.assertIsNone(p.on_depth(500000, 1, 0.3, 0.2))
        self.assertTrue(p.waiting)
        p.on_estimate(500000, 1, 0.3)
        self.assertFalse(p.waiting)
        self.assertIsNone(p.on_depth(1000000, 2, 0.3, 0.4))
        p.on_wall(1.5)  # timed out into a lost cycle
        self.assertFalse(p.waiting)
        leader = node.InputPairer(False, 1.0)
        leader.on_depth(0, 0, 0.3, 0.0)
        self.assertFalse(leader.waiting)

    def test_leader_steps_on_each_depth(self):
        p = node.InputPairer(False, 1.0)
        self.assertEqual(p.on_depth(0, 0, 0.1, 0.0), (0, 0, False, True, 0.1))
        self.assertEqual(p.on_depth(500000, 1, 0.2, 0.1), (500000, 1, False, True, 0.2))

    def test_hardware_follower_steps_on_each_estimate(self):
        p = node.InputPairer(True, 1.0)
        self.assertIsNone(p.on_depth(10, -1, 0.3, 0.0))
        self.assertEqual(p.on_estimate(20, -1, 0.1), (20, -1, True, True, 0.3))
        # No estimate for longer than the timeout: each depth steps without one.
        self.assertEqual(p.on_depth(30, -1, 0.31, 1.2), (30, -1, False, True, 0.31))


if __name__ == '__main__':
    unittest.main()
