"""Rerun's web viewer in a page of the headless Chromium (screenshot.Browser): what it shows and
where its time cursor is, through the viewer's own control API (the page's `window._handle`, the
WebHandle of Rerun's index.html: `viewer_state()` and `viewer_control(request)`, protobuf messages
of rerun.viewer_control.v1alpha1, encoded and decoded here: the venv has no protobuf module).

  page = ViewerPage(browser); st = page.state(); page.seek('sim', 12.3); page.play()
"""
import json
import struct

# Field numbers of rerun/v1alpha1/viewer_control.proto and common.proto (Rerun 0.46).
REQ_GET_STATE, REQ_SET_TIME_CURSOR = 3, 6
PLAY_STATE = {0: 'unspecified', 1: 'paused', 2: 'playing', 3: 'following'}
PAUSED, PLAYING = 1, 2


class PageError(RuntimeError):
    pass


def varint(n):
    out = bytearray()
    n &= (1 << 64) - 1
    while True:
        b = n & 0x7f
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def field(number, value):
    """One field: an int (varint), bytes or str (length-delimited; a nested message is bytes)."""
    if isinstance(value, int):
        return varint(number << 3) + varint(value)
    if isinstance(value, str):
        value = value.encode()
    return varint(number << 3 | 2) + varint(len(value)) + value


def fields(buf):
    """[(number, value)] of a message: ints for varints, bytes for length-delimited fields."""
    out, i = [], 0
    while i < len(buf):
        key, i = read_varint(buf, i)
        number, kind = key >> 3, key & 7
        if kind == 0:
            value, i = read_varint(buf, i)
        elif kind == 2:
            n, i = read_varint(buf, i)
            value, i = bytes(buf[i:i + n]), i + n
        elif kind == 1:
            value, i = struct.unpack('<q', bytes(buf[i:i + 8]))[0], i + 8
        elif kind == 5:
            value, i = struct.unpack('<i', bytes(buf[i:i + 4]))[0], i + 4
        else:
            raise PageError('viewer state: wire type %d at byte %d' % (kind, i))
        out.append((number, value))
    return out


def read_varint(buf, i):
    n = shift = 0
    while True:
        if i >= len(buf):
            raise PageError('viewer state: truncated message')
        b = buf[i]
        i += 1
        n |= (b & 0x7f) << shift
        shift += 7
        if b < 0x80:
            return n, i


def first(fs, number, default=None):
    return next((v for n, v in fs if n == number), default)


def signed(n):
    return n - (1 << 64) if n >= 1 << 63 else n


def timeline_time(buf):  # TimelineTime {int64 time = 1}
    return signed(first(fields(buf), 1, 0))


def parse_state(buf):
    """GetStateResponse -> {'recordings': [{'store_id', 'play_state', 'timeline', 'time_ns',
    'timelines': {name: (start_ns, end_ns)}}], 'views': [{'name', 'origin', 'class', 'visible'}],
    'loading': [status]}."""
    st = {'recordings': [], 'views': [], 'loading': []}
    for n, v in fields(buf):
        if n == 3:  # ViewerRecording
            rec = {'timelines': {}, 'timeline': None, 'time_ns': None, 'play_state': 'unspecified'}
            for rn, rv in fields(v):
                if rn == 1:
                    rec['store_id'] = rv.decode()
                elif rn == 2:  # ViewerTimeline {Timeline timeline = 1; TimeRange time_range = 3}
                    tf = fields(rv)
                    name = first(fields(first(tf, 1, b'')), 1, b'').decode()
                    span = first(tf, 3)
                    if span is not None:
                        sf = fields(span)
                        rec['timelines'][name] = (signed(first(sf, 1, 0)), signed(first(sf, 2, 0)))
                elif rn == 3:  # TimeCursor {Timeline timeline = 1; TimelineTime time = 3}
                    cf = fields(rv)
                    rec['timeline'] = first(fields(first(cf, 1, b'')), 1, b'').decode()
                    t = first(cf, 3)
                    rec['time_ns'] = timeline_time(t) if t is not None else None
                elif rn == 5:
                    rec['play_state'] = PLAY_STATE.get(rv, str(rv))
            st['recordings'].append(rec)
        elif n == 5:  # ViewerView
            vf = fields(v)
            st['views'].append({'name': first(vf, 3, b'').decode(), 'origin': first(vf, 4, b'').decode(),
                                'class': first(vf, 2, b'').decode(), 'visible': bool(first(vf, 5, 0))})
        elif n == 7:  # ViewerLoadingSource {name = 1; status = 2}
            st['loading'].append(first(fields(v), 2, b'').decode())
    return st


class ViewerPage:
    def __init__(self, browser):
        self.browser = browser

    def evaluate(self, expression, await_promise=False):
        r = self.browser.call('Runtime.evaluate', expression=expression, returnByValue=True,
                              awaitPromise=await_promise)
        if 'exceptionDetails' in r:
            d = r['exceptionDetails']
            raise PageError('the page: %s' % (d.get('exception', {}).get('description') or d.get('text')))
        return r.get('result', {}).get('value')

    def ready(self):
        return bool(self.evaluate('!!(window._handle && window._handle.viewer_state)'))

    def state(self):
        raw = self.evaluate('Array.from(window._handle.viewer_state())')
        if raw is None:
            raise PageError('the page has no viewer (window._handle) yet')
        return parse_state(bytes(raw))

    def control(self, request):
        expr = ('window._handle.viewer_control(new Uint8Array(%s)).then(r => Array.from(r))'
                % json.dumps(list(request)))
        return bytes(self.evaluate(expr, await_promise=True) or [])

    def seek(self, timeline, t_s, play_state=PAUSED):
        """Puts the time cursor on `timeline` at t_s (simulated s, duration timeline) and pauses."""
        req = (field(2, field(1, timeline)) + field(3, field(1, int(round(t_s * 1e9))))
               + field(5, play_state))
        self.control(field(REQ_SET_TIME_CURSOR, req))

    def play(self, timeline):
        self.control(field(REQ_SET_TIME_CURSOR, field(2, field(1, timeline)) + field(5, PLAYING)))
