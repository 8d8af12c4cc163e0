"""Camera frames in shared memory (shoal-sim --image-transport shm), read as shoal-vision reads them.

A follower's camera bus then carries a small shm_images_t naming a segment, a slot and the slot's
sequence number instead of the two image_t messages; the layout is documented in
src/common/shoal/shm_images.h. The frames are copied out at once, on the receiving thread (the
sim reuses a slot four perception cycles later), and handed on as the two image_t messages the
viewer would have had over UDP.
"""
import mmap
import os
import struct

from shoal import protocol

HEADER_BYTES = 64
SLOT_HEADER_BYTES = 64
MAGIC = b'SHOALIMG'
VERSION = 1
HEADER = struct.Struct('=8sIIIIiIQQ')   # magic, version, slots, width, height, robot, -, stride, total
SEQUENCE = struct.Struct('=Q')


class ShmError(Exception):
    def __init__(self, text, gone=False):
        super().__init__(text)
        self.gone = gone        # the segment's sim no longer runs


def sim_ended(name):
    """True if `name` (/shoal-PID-RUN-RID) is a segment of a process that no longer runs."""
    try:
        pid = int(name.split('-')[1])
        os.kill(pid, 0)
    except (IndexError, ValueError):
        return False
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return False


class Segment:
    """One mapped segment, read-only."""

    def __init__(self, name):
        if not name.startswith('/') or '/' in name[1:]:
            raise ShmError("'%s' is not a segment name" % name)
        path = '/dev/shm' + name
        try:
            fd = os.open(path, os.O_RDONLY)
        except OSError as e:
            raise ShmError('cannot open the shared-memory segment %s: %s (the viewer must run on '
                           "the sim's host)" % (name, e.strerror),
                           gone=isinstance(e, FileNotFoundError) and sim_ended(name))
        try:
            size = os.fstat(fd).st_size
            if size < HEADER_BYTES:
                raise ShmError('the shared-memory segment %s is too short' % name)
            self.map = mmap.mmap(fd, size, prot=mmap.PROT_READ)
        finally:
            os.close(fd)
        magic, version, slots, w, h, robot, _, stride, total = HEADER.unpack_from(self.map, 0)
        if magic != MAGIC or version != VERSION or total > size or \
                total != HEADER_BYTES + slots * stride or stride < SLOT_HEADER_BYTES + 2 * w * h:
            raise ShmError('the shared-memory segment %s is not one this viewer reads' % name)
        self.name, self.slots, self.width, self.height = name, slots, w, h
        self.robot, self.stride = robot, stride

    def frames(self, slot, sequence):
        """(left, right) as bytes, or None if the slot no longer holds that sequence number."""
        if not 0 <= slot < self.slots:
            raise ShmError('slot %d of the segment %s does not exist' % (slot, self.name))
        at = HEADER_BYTES + slot * self.stride
        if SEQUENCE.unpack_from(self.map, at)[0] != sequence:
            return None
        n = self.width * self.height
        px = at + SLOT_HEADER_BYTES
        left, right = bytes(self.map[px:px + n]), bytes(self.map[px + n:px + 2 * n])
        if SEQUENCE.unpack_from(self.map, at)[0] != sequence:
            return None  # written again while copied
        return left, right


class Frames:
    """shm_images_t references -> encoded image_t pairs, one segment mapped per robot."""

    def __init__(self, shm_images_t, image_t):
        self.shm_images_t, self.image_t = shm_images_t, image_t
        self.segments = {}
        self.stale = 0
        self.errors = {}        # segment -> the error, reported once

    def images(self, data):
        """[(channel, encoded image_t)] for one encoded shm_images_t; [] when gone or unreadable."""
        ref = self.shm_images_t.decode(data)
        seg = self.segments.get(ref.robot_id)
        try:
            if seg is None or seg.name != ref.segment:
                seg = self.segments[ref.robot_id] = Segment(ref.segment)
            got = seg.frames(ref.slot, ref.sequence)
        except ShmError as e:
            if e.gone:
                self.stale += 1  # its sim has ended and removed it: the last frames are lost
            else:
                self.errors.setdefault(ref.segment, str(e))
            return []
        if got is None:
            self.stale += 1
            return []
        out = []
        for cam, px in enumerate(got):
            m = self.image_t()
            m.utime, m.tick, m.robot_id, m.camera = ref.utime, ref.tick, ref.robot_id, cam
            m.width, m.height, m.pixel_format = ref.width, ref.height, ref.pixel_format
            m.size, m.data = len(px), px
            out.append((protocol.camera_channel(ref.robot_id, cam),
                        m.encode()))
        return out
