"""A vision of one's own that never sees anything (test/byo/own_vision.sh): shoal.node pairs the
camera images (or LED rays) of each tick and publishes "nothing seen" for each."""
import sys

from shoal import node

frames = {'images': 0, 'rays': 0}


def process(frame):
    if frame.rays is not None:
        frames['rays'] += 1
    elif frame.left is not None and frame.right is not None:
        assert len(frame.left.data) == frame.left.width * frame.left.height
        frames['images'] += 1
    return None  # nothing seen


if __name__ == '__main__':
    rc = node.main_guard(lambda: node.run_vision(process))
    sys.stderr.write('blind_vision: %d image pairs, %d ray sets\n' % (frames['images'], frames['rays']))
    sys.exit(rc)
