# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
A minimal Chrome DevTools Protocol client over ``--remote-debugging-pipe`` (tests only).

Headless Chromium (Debian's ``chromium`` package) is started with a new empty profile and
no network services; the protocol runs over two pipes (the browser reads commands from
its fd 3 and writes replies and events to its fd 4, each message JSON ending in a NUL),
so no port is opened and no websocket library is needed.  :func:`load_page` opens one
page and returns what the browser saw: the images with their natural sizes, the console
errors and uncaught exceptions, the page text and a full-page PNG screenshot.
"""

import base64
import json
import os
from pathlib import Path
import shutil
import subprocess
import tempfile
import time
from typing import Dict, List, Optional

FLAGS = ('--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--remote-debugging-pipe')
IMAGES = ('JSON.stringify(Array.from(document.images).map(i => ({src: i.getAttribute("src"),'
          ' complete: i.complete, naturalWidth: i.naturalWidth, '
          'naturalHeight: i.naturalHeight, width: i.width})))')


def chromium() -> Optional[str]:
    """Return the path of the chromium executable, or None when it is not installed."""
    for name in ('chromium', 'chromium-browser'):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One headless Chromium with a fresh profile, driven over the DevTools pipe."""

    def __init__(self, executable: str, timeout: float = 60.0):
        self.timeout = timeout
        self.profile = tempfile.mkdtemp(prefix='tcs-chromium-')
        to_browser, self._out = os.pipe()      # we write fd _out, the browser reads its fd 3
        self._in, from_browser = os.pipe()     # the browser writes its fd 4, we read _in

        def fds():                             # in the child: put the pipe ends on 3 and 4
            os.dup2(to_browser, 3)
            os.dup2(from_browser, 4)

        self.proc = subprocess.Popen(
            [executable, *FLAGS, '--user-data-dir=%s' % self.profile, 'about:blank'],
            # fds 3 and 4 kept open: the child's fds are closed after preexec_fn
            pass_fds=(3, 4, to_browser, from_browser), preexec_fn=fds,
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(to_browser)
        os.close(from_browser)
        self._buffer = b''
        self._id = 0
        self.events: List[dict] = []

    def send(self, method: str, params: Optional[dict] = None,
             session: Optional[str] = None) -> dict:
        """Send one command and return its result (events that arrive meanwhile are kept)."""
        self._id += 1
        msg = {'id': self._id, 'method': method, 'params': params or {}}
        if session:
            msg['sessionId'] = session
        os.write(self._out, json.dumps(msg).encode() + b'\0')
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            reply = self._read()
            if reply.get('id') == self._id:
                if 'error' in reply:
                    raise RuntimeError('%s: %s' % (method, reply['error']))
                return reply.get('result', {})
            self.events.append(reply)
        raise TimeoutError('no reply to %s in %g s' % (method, self.timeout))

    def wait_event(self, method: str) -> dict:
        """Return the first event ``method`` (kept or arriving within the timeout)."""
        deadline = time.monotonic() + self.timeout
        while True:
            for e in self.events:
                if e.get('method') == method:
                    return e
            if time.monotonic() > deadline:
                raise TimeoutError('no %s in %g s' % (method, self.timeout))
            self.events.append(self._read())

    def _read(self) -> dict:
        while b'\0' not in self._buffer:
            chunk = os.read(self._in, 1 << 20)
            if not chunk:
                raise RuntimeError('chromium closed the pipe: %s' % self.proc.stderr.read(
                    2000).decode(errors='replace'))
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b'\0', 1)
        return json.loads(raw)

    def close(self) -> None:
        """Close the browser (politely, then by its pid) and remove the profile."""
        try:
            self.send('Browser.close')
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(10)
        for fd in (self._in, self._out):
            try:
                os.close(fd)
            except OSError:
                pass
        self.proc.stderr.close()
        shutil.rmtree(self.profile, ignore_errors=True)


def load_page(executable: str, url: str, screenshot: Path, width: int = 1100) -> Dict:
    """
    Open ``url`` and return ``images``, ``errors`` (console and exceptions) and ``text``.

    A full-page screenshot is written to ``screenshot`` (PNG).
    """
    b = Browser(executable)
    try:
        target = b.send('Target.createTarget', {'url': 'about:blank'})['targetId']
        session = b.send('Target.attachToTarget', {'targetId': target,
                                                   'flatten': True})['sessionId']
        for domain in ('Page', 'Runtime', 'Log'):
            b.send(domain + '.enable', session=session)
        b.send('Emulation.setDeviceMetricsOverride', {'width': width, 'height': 900,
                                                      'deviceScaleFactor': 1,
                                                      'mobile': False}, session=session)
        b.send('Page.navigate', {'url': url}, session=session)
        b.wait_event('Page.loadEventFired')
        images = json.loads(b.send('Runtime.evaluate', {'expression': IMAGES,
                                                        'returnByValue': True},
                                   session=session)['result']['value'])
        text = b.send('Runtime.evaluate', {'expression': 'document.body.innerText',
                                           'returnByValue': True},
                      session=session)['result']['value']
        shot = b.send('Page.captureScreenshot', {'format': 'png',
                                                 'captureBeyondViewport': True},
                      session=session)
        screenshot.write_bytes(base64.b64decode(shot['data']))
        errors = []
        for e in b.events:
            m, p = e.get('method'), e.get('params', {})
            if m == 'Runtime.consoleAPICalled' and p.get('type') in ('error', 'assert'):
                errors.append('console.%s: %s' % (p['type'], p.get('args')))
            elif m == 'Runtime.exceptionThrown':
                errors.append('exception: %s' % p.get('exceptionDetails'))
            elif m == 'Log.entryAdded' and p.get('entry', {}).get('level') == 'error':
                errors.append('log: %s' % p['entry'].get('text'))
        return {'images': images, 'errors': errors, 'text': text}
    finally:
        b.close()
