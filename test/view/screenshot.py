"""Screenshots of a page in Debian's headless Chromium, through the DevTools protocol
(python3-websocket). Chromium is started here and stopped by pid; it gets a fresh profile and
no network beyond what the page asks for on 127.0.0.1.

  shot = Browser(width, height); shot.open(url); png = shot.capture(); shot.close()
"""
import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request

import websocket

FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--disable-default-apps', '--disable-extensions', '--mute-audio',
         # WebGL by SwiftShader, Chromium's software renderer: this machine has no GPU.
         '--enable-unsafe-swiftshader', '--use-angle=swiftshader']


class Browser:
    def __init__(self, width=1600, height=1000, exe='chromium'):
        self.profile = tempfile.mkdtemp(prefix='shoal-chromium.')
        self.proc = subprocess.Popen(
            [exe] + FLAGS + ['--user-data-dir=' + self.profile, '--window-size=%d,%d' % (width, height),
                             '--remote-debugging-port=0', 'about:blank'],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = os.path.join(self.profile, 'DevToolsActivePort')
        deadline = time.monotonic() + 30
        while not (os.path.exists(port_file) and open(port_file).read().strip()):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.close()
                raise RuntimeError('chromium did not start (exit %s)' % self.proc.returncode)
            time.sleep(0.1)
        port = int(open(port_file).read().split()[0])
        tabs = json.load(urllib.request.urlopen('http://127.0.0.1:%d/json' % port))
        page = next(t for t in tabs if t['type'] == 'page')
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=600)
        self.n = 0
        self.call('Emulation.setDeviceMetricsOverride', width=width, height=height,
                  deviceScaleFactor=1, mobile=False)

    def call(self, method, **params):
        self.n += 1
        self.ws.send(json.dumps({'id': self.n, 'method': method, 'params': params}))
        while True:
            m = json.loads(self.ws.recv())
            if m.get('id') == self.n:
                if 'error' in m:
                    raise RuntimeError('%s: %s' % (method, m['error']))
                return m.get('result', {})

    def open(self, url):
        self.call('Page.navigate', url=url)

    def capture(self):
        return base64.b64decode(self.call('Page.captureScreenshot', format='png')['data'])

    def close(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)
