"""What a recorded run's log says the viewer should show at a simulated time: every robot's pose
(SHOAL_TRUTH), every camera's latest frame (image_t, raw as the camera delivers it) and the robot
model's hull. Read with LCM's own EventLog, not with the viewer's reader."""
import bisect

import lcm
import numpy as np
import yaml

from shoal import image_t, protocol, run_info_t, truth_t


class RunLog:
    def __init__(self, path):
        self.truth_t = []      # simulated s, ascending
        self.truth = []        # {robot id: ((x, y, z), yaw)}
        self.frames = {}       # (robot id, camera 0 left | 1 right) -> ([t], [raw frame HxW u8])
        self.info = None
        log = lcm.EventLog(path, 'r')
        while True:
            ev = log.read_next_event()
            if ev is None:
                break
            ch = ev.channel
            if ch == protocol.TRUTH:
                m = truth_t.decode(ev.data)
                self.truth_t.append(m.utime * 1e-6)
                self.truth.append({r.id: (tuple(r.position), r.yaw) for r in m.robots})
            elif ch == protocol.RUN_INFO and self.info is None:
                self.info = run_info_t.decode(ev.data)
            else:
                hit = protocol.ROBOT_CHANNEL.match(ch)
                if hit and hit.group(2) in (protocol.CAM_LEFT, protocol.CAM_RIGHT):
                    m = image_t.decode(ev.data)
                    ts, fs = self.frames.setdefault((int(hit.group(1)), m.camera), ([], []))
                    ts.append(m.utime * 1e-6)
                    fs.append(np.frombuffer(m.data, np.uint8).reshape(m.height, m.width))
        log.close()
        if self.info is None or not self.truth:
            raise ValueError('%s holds no run info or no ground truth' % path)
        for ts, _ in list(self.frames.values()) + [(self.truth_t, None)]:
            if any(b < a for a, b in zip(ts, ts[1:])):
                raise ValueError('%s: times out of order' % path)
        body = (yaml.safe_load(self.info.robot_model_yaml) or {}).get('body') or {}
        self.hull_size_m = (body['hull_length_m'], body['hull_width_m'], body['hull_height_m'])
        self.hull_center_m = tuple(body['hull_center_m'])
        self.robots = sorted(self.truth[-1])
        self.cameras = sorted(self.frames)

    @property
    def t_end(self):
        return max([self.truth_t[-1]] + [ts[-1] for ts, _ in self.frames.values()])

    def pose_at(self, t):
        """{robot: ((x, y, z), yaw)} of the last truth at or before t (simulated s)."""
        i = bisect.bisect_right(self.truth_t, t) - 1
        if i < 0:
            raise ValueError('no truth before t = %.3f s' % t)
        return self.truth[i]

    def frame_at(self, cam, t, back=0):
        """The camera's last frame at or before t (back > 0: that many frames earlier), raw."""
        ts, fs = self.frames[cam]
        i = bisect.bisect_right(ts, t) - 1 - back
        return fs[i] if 0 <= i < len(fs) else None


def upright(raw):
    """The raw frame turned by 180 degrees (README, Channels: raw (row, col) is upright
    (height - 1 - row, width - 1 - col)), as a person sees it."""
    return raw[::-1, ::-1]
