"""Rerun's own server (`rerun --serve-web`, from the venv's wheel): the web viewer over HTTP and
a gRPC server for the data, both bound to 127.0.0.1, its analytics off (scripts/install-venv.sh
disabled them in the venv's own Rerun configuration)."""
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.parse
import urllib.request


class ServerError(RuntimeError):
    pass


def rerun_env():
    env = dict(os.environ)
    env['XDG_CONFIG_HOME'] = os.path.join(sys.prefix, 'rerun-config')
    env['XDG_DATA_HOME'] = os.path.join(sys.prefix, 'rerun-data')
    env['RERUN_TELEMETRY_ENABLED'] = 'false'
    return env


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def port_free(port):
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # a port in TIME_WAIT is free
        try:
            s.bind(('127.0.0.1', port))
            return True
        except OSError:
            return False


class Server:
    """`rerun --serve-web` serving FILE.rrd, or, without one, a proxy that an SDK connects to."""

    def __init__(self, web_port=None, rrd=None, log_path=None):
        self.web_port = web_port or 9090
        if not port_free(self.web_port):
            raise ServerError('port %d on 127.0.0.1 is taken: choose another with --port' % self.web_port)
        self.grpc_port = self.web_port + 1 if port_free(self.web_port + 1) else free_port()
        exe = os.path.join(os.path.dirname(sys.executable), 'rerun')
        if not os.access(exe, os.X_OK):
            raise ServerError('no %s: make the venv with `make venv`' % exe)
        cmd = [exe, '--serve-web', '--bind', '127.0.0.1', '--web-viewer-port', str(self.web_port),
               '--port', str(self.grpc_port), '--server-memory-limit', '4GiB']
        if rrd:
            cmd.append(rrd)
        self.out = open(log_path, 'w') if log_path else subprocess.DEVNULL
        self.proc = subprocess.Popen(cmd, stdout=self.out, stderr=subprocess.STDOUT,
                                     env=rerun_env(), start_new_session=True)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise ServerError('rerun --serve-web exited with status %d%s' % (
                    self.proc.returncode, ' (see %s)' % log_path if log_path else ''))
            try:
                urllib.request.urlopen('http://127.0.0.1:%d/' % self.web_port, timeout=1).read(1)
                return
            except OSError:
                time.sleep(0.1)
        self.stop()
        raise ServerError('rerun --serve-web did not answer on port %d within 30 s' % self.web_port)

    @property
    def grpc_url(self):
        return 'rerun+http://127.0.0.1:%d/proxy' % self.grpc_port

    @property
    def url(self):
        return 'http://127.0.0.1:%d/?url=%s' % (self.web_port,
                                                 urllib.parse.quote(self.grpc_url, safe=''))

    def wait(self):
        return self.proc.wait()

    def stop(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
