"""shoal-view live | record | serve: see the README's section "Viewer" and `shoal-view -h`."""
import argparse
import struct
import os
import signal
import sys
import tempfile
import threading

USAGE = """shoal-view: watch a shoal run in Rerun's web viewer (bound to 127.0.0.1)
  shoal-view live [--lcm-url URL] [--robot-bus per-robot|shared] [--port P]
      join a running bus (the main bus and each follower's camera bus) and serve the viewer
  shoal-view record LOG -o FILE.rrd
      convert a recorded log, every robot and every channel it has, on the simulation time line
  shoal-view serve LOG|FILE.rrd [--port P]
      open a recorded run in the web viewer (a log is converted first)
The web viewer is at http://127.0.0.1:P (default P = 9090; its data server takes P + 1)."""


def need_rerun():
    try:
        import rerun  # noqa: F401
        import lcm  # noqa: F401
    except ImportError as e:
        sys.stderr.write('shoal-view: error: %s: the viewer runs in the project\'s venv; make it '
                         'with `make venv` (scripts/install-venv.sh BUILD)\n' % e)
        sys.exit(2)


def recording(name):
    import rerun as rr
    rec = rr.RecordingStream('shoal', recording_id=name)
    rec.set_log_tick_enabled(False)  # only the simulation time line ("sim") and the wall clock
    return rec


def record(log_path, out, quiet=False, speed=1.0, from_s=0.0):
    """Converts LOG into FILE.rrd; returns (bridge, reader)."""
    from shoal import protocol, run_info_t

    from . import layout
    from .bridge import Bridge
    from .logread import Reader
    from .scene import Scene
    reader = Reader(log_path)
    first = reader.first(protocol.RUN_INFO)
    scene = Scene.from_run_info(run_info_t.decode(first)) if first else Scene()
    rec = recording(os.path.basename(log_path))
    rec.save(out, default_blueprint=layout.blueprint(scene, speed) if first else None)
    bridge = Bridge(rec, scene if first else None)
    if first:
        bridge.log_scene()
    for channel, data in reader:
        # Every shoal message starts with its utime (after LCM's 8-byte fingerprint); the
        # announcements' is the wall clock, and the run info is needed whenever it comes.
        if (from_s > 0 and channel not in (protocol.RUN_INFO, protocol.HELLO) and len(data) >= 16
                and struct.unpack('>q', data[8:16])[0] < from_s * 1e6):
            continue
        bridge.handle(channel, data)
    if not first:
        rec.send_blueprint(layout.blueprint(bridge.scene, speed))
    rec.flush()
    rec.disconnect()
    if not quiet:
        span = '%.1f-%.1f s' % (bridge.t_first or 0.0, bridge.t_last or 0.0)
        kinds = ', '.join('%d %s' % (n, k) for k, n in sorted(bridge.counts.items()))
        print('shoal-view: %s -> %s: %d robots, %s simulated; %s; %d bad, %d foreign messages'
              % (log_path, out, len(bridge.scene.robots), span, kinds, bridge.bad, bridge.foreign))
    if reader.error:
        sys.stderr.write('shoal-view: %s; everything before it was converted\n' % reader.error)
    return bridge, reader


def wait_for_signal(seconds=None):
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    done.wait(seconds)


def cmd_record(a):
    _, reader = record(a.log, a.output, speed=a.speed, from_s=a.from_s)
    return 3 if reader.error else 0


def cmd_serve(a):
    from .server import Server, ServerError
    path, tmp = a.file, None
    if not path.endswith('.rrd'):
        tmp = tempfile.mkdtemp(prefix='shoal-view.')
        rrd = os.path.join(tmp, 'run.rrd')
        record(path, rrd, speed=a.speed, from_s=a.from_s)
        path = rrd
    try:
        server = Server(a.port, rrd=path, log_path=a.server_log)
    except ServerError as e:
        sys.stderr.write('shoal-view: error: %s\n' % e)
        return 1
    print('shoal-view: serving %s at %s (Ctrl-C to stop)' % (a.file, server.url), flush=True)
    try:
        wait_for_signal(a.for_s)
    finally:
        server.stop()
        if tmp:
            import shutil
            shutil.rmtree(tmp, ignore_errors=True)
    return 0


def cmd_live(a):
    from . import layout
    from .bridge import Bridge
    from .live import Live
    from .server import Server, ServerError
    from shoal import protocol
    url = a.lcm_url or os.environ.get('LCM_DEFAULT_URL') or protocol.SIM_BUS_URL
    stop = threading.Event()  # Ctrl-C or SIGTERM, from the start on: leave cleanly
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    try:
        server = Server(a.port, log_path=a.server_log)
    except ServerError as e:
        sys.stderr.write('shoal-view: error: %s\n' % e)
        return 1
    rec = recording('live')
    rec.connect_grpc(server.grpc_url)
    if a.record:
        rec.save(a.record)  # also kept in a file  # pragma: no cover
    bridge = Bridge(rec)
    live = Live(url, a.robot_bus == 'shared', bridge, rate=a.rate,
                on_scene=lambda scene: rec.send_blueprint(layout.blueprint(scene)))
    live.stopping = stop
    print('shoal-view: joined %s; viewer at %s' % (url, server.url), flush=True)
    try:
        live.run(exit_at_end=a.exit_at_end)
        if a.exit_at_end and not live.stopping.is_set():
            rec.flush()
            wait_for_signal(a.linger_s)
    finally:
        rec.flush()
        rec.disconnect()
        if a.stats:
            live.write_stats(a.stats)
        st = live.stats()
        print('shoal-view: %d messages received, %d truth shown, %d skipped (latest only), lag '
              'median %s s' % (st['received'], st['truth_logged'], st['skipped_total'],
                               '%.3f' % st['lag_median_s'] if st['lag_median_s'] is not None else '-'))
        server.stop()
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog='shoal-view', description=USAGE,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest='cmd', required=True)
    lv = sub.add_parser('live', help='join a running bus and serve the web viewer')
    lv.add_argument('--lcm-url', default=None)
    lv.add_argument('--robot-bus', choices=['per-robot', 'shared'], default='per-robot')
    lv.add_argument('--port', type=int, default=9090)
    lv.add_argument('--rate', type=float, default=1.0,
                    help='real-time runs: the rate, for the lag figures')
    lv.add_argument('--stats', default=None, help='write the viewer\'s figures (JSON) on exit')
    lv.add_argument('--exit-at-end', action='store_true',
                    help='leave after the run\'s summary (and --linger-s more seconds)')
    lv.add_argument('--linger-s', type=float, default=0.0)
    lv.add_argument('--record', default=None, help=argparse.SUPPRESS)
    lv.add_argument('--server-log', default=None, help=argparse.SUPPRESS)
    rc = sub.add_parser('record', help='convert a recorded log to a .rrd file')
    rc.add_argument('log')
    rc.add_argument('-o', '--output', required=True)
    rc.add_argument('--from', dest='from_s', type=float, default=0.0,
                    help='leave out what comes before this simulated time (s)')
    rc.add_argument('--speed', type=float, default=1.0,
                    help='playback speed of the layout (simulated s per s; default 1)')
    sv = sub.add_parser('serve', help='open a recorded run (log or .rrd) in the web viewer')
    sv.add_argument('file')
    sv.add_argument('--port', type=int, default=9090)
    sv.add_argument('--from', dest='from_s', type=float, default=0.0,
                    help='a LOG: leave out what comes before this simulated time (s)')
    sv.add_argument('--speed', type=float, default=1.0,
                    help='a LOG\'s playback speed (simulated s per s; default 1)')
    sv.add_argument('--for-s', type=float, default=None, help=argparse.SUPPRESS)
    sv.add_argument('--server-log', default=None, help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    need_rerun()
    from .logread import LogError
    try:
        return {'live': cmd_live, 'record': cmd_record, 'serve': cmd_serve}[a.cmd](a)
    except LogError as e:
        sys.stderr.write('shoal-view: error: %s\n' % e)
        return 2
