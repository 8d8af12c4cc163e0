"""Robot-side processes that misbehave, for test/byo/faults.sh. Usage: fault_node.py MODE
  wrong-tick: announces itself, then answers every tick with the previous tick's stamp
  crash-at-N: a controller (shoal.node) that raises an exception at its N-th cycle
  swim:       a controller (shoal.node) that swims straight at 1.2 Hz (a sanity check)
"""
import sys
import time

from shoal import node


def wrong_tick(env):
    # The protocol by hand, with one mistake: the reply carries tick - 1.
    n = node._Node(env, node.hello_t.ROLE_CONTROLLER, env.robot_bus_url)

    def on_depth(data):
        d = node.depth_t.decode(data)
        m = node.fin_cmd_t()
        m.utime, m.tick, m.robot_id = d.utime, d.tick - 1, env.robot_id
        m.caudal_hz, m.pectoral_left_hz, m.pectoral_right_hz, m.dorsal_hz = 1.2, 0.0, 0.0, 0.0
        n.main.publish(node.fins(env.robot_id), m.encode())

    n.subscribe(node.depth(env.robot_id), on_depth)
    n.say_hello()
    while n.final_tick < 0:
        n.handle(0.05)
    return 0


def main():
    mode = sys.argv[1]
    env = node.RobotEnv.from_env(argv=[])
    if mode == 'wrong-tick':
        return wrong_tick(env)
    if mode.startswith('crash-at-'):
        at = int(mode[len('crash-at-'):])
        count = [0]

        def step(inputs):
            count[0] += 1
            if count[0] >= at:
                raise RuntimeError('fault_node: crashing on purpose at cycle %d (t = %.1f s)'
                                   % (count[0], inputs.utime * 1e-6))
            return (1.2, 0.0, 0.0, 0.0)
        return node.run_controller(step, env)
    if mode == 'swim':
        return node.run_controller(lambda inputs: (1.2, 0.0, 0.0, 0.0), env)
    sys.exit('fault_node.py: unknown mode %r' % mode)


if __name__ == '__main__':
    sys.exit(node.main_guard(main))
