"""Reading a recorded LCM log (lcm.EventLog), keeping what comes before a corrupt or truncated
end."""
import lcm


class LogError(Exception):
    pass


def events(path):
    """Yields (channel, data) in log order. A broken tail stops the iteration: the caller learns
    of it from the returned iterator's `error` after the loop (see Reader)."""
    return Reader(path)


class Reader:
    def __init__(self, path):
        try:
            self.log = lcm.EventLog(path, 'r')
        except (IOError, OSError, ValueError) as e:
            raise LogError('cannot read the log %s: %s' % (path, e)) from None
        self.path = path
        self.error = None
        self.count = 0
        self.good_end = 0  # byte offset just past the last whole event read

    def __iter__(self):
        while True:
            try:
                ev = self.log.read_next_event()
            except (IOError, OSError, ValueError) as e:
                self.error = 'the log %s breaks after %d events: %s' % (self.path, self.count, e)
                return
            if ev is None:
                # The reader stops quietly at a partial event: a log whose last whole event ends
                # before its size is cut (or corrupt) there.
                size = self.log.size()
                if self.good_end < size:
                    self.error = ('the log %s breaks after %d events, at byte %d of %d'
                                  % (self.path, self.count, self.good_end, size))
                return
            self.good_end = self.log.tell()
            self.count += 1
            yield ev.channel, ev.data

    def first(self, channel):
        """The first message on `channel` (the log is read again from the start afterwards)."""
        for ch, data in self:
            if ch == channel:
                self.rewind()
                return data
        self.rewind()
        return None

    def rewind(self):
        self.log.seek(0)
        self.count = 0
        self.good_end = 0
        self.error = None
