#!/usr/bin/env python3
"""The episode viewer in a real browser: Debian's chromium, headless, driven through the
DevTools protocol over a pipe (--remote-debugging-pipe), with nothing but Python's standard
library.

Test (ctest viewer_browser_tests):
    viewer_test.py --tactex build/apps/tactex/tactex [--chromium /usr/bin/chromium]
runs a geometric-world episode with --record-view, writes its page with `tactex view`, opens
it from file:// and checks that it loads with no console error and no request beyond the page
itself, that the 3D canvas and the plots are not blank (their pixels, from screenshots), and
that moving the slider with the mouse changes the step shown (its label, the hand in the 3D
scene, the belief plots). Then it writes `tactex report` of a small run and checks that
report.html loads the same way and that a click on a failed episode's link opens its viewer
page, which renders and says it reproduces its results line.

Screenshots (docs/viewer.md):
    viewer_test.py --screenshot OUT.png --page PAGE.html [--step K]
opens a page already written, at step K (default: the one it opens at), and saves the window.
"""
import argparse
import base64
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

WINDOW = (1400, 860)


class Browser:
    """Headless chromium with the DevTools protocol on file descriptors 3 (commands) and 4
    (replies and events): NUL-terminated JSON messages."""

    def __init__(self, chromium, profile):
        to_browser_r, to_browser_w = os.pipe()
        from_browser_r, from_browser_w = os.pipe()
        # Above the child's 3 and 4, so that the dup2s below cannot overwrite one another.
        hi_r = os.dup2(to_browser_r, 63)
        hi_w = os.dup2(from_browser_w, 64)
        for fd in (to_browser_r, from_browser_w):
            os.close(fd)

        def child_fds():
            os.dup2(hi_r, 3)
            os.dup2(hi_w, 4)

        args = [
            chromium, '--headless', '--remote-debugging-pipe', '--no-sandbox',
            '--no-first-run', '--no-default-browser-check', '--disable-extensions',
            '--disable-background-networking', '--disable-component-update', '--disable-sync',
            '--disable-dev-shm-usage', '--mute-audio', '--hide-scrollbars',
            # WebGL through SwiftShader on the CPU: there is no GPU.
            '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
            '--user-data-dir=' + profile, '--window-size=%d,%d' % WINDOW, 'about:blank',
        ]
        self.process = subprocess.Popen(args, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        pass_fds=(3, 4), preexec_fn=child_fds)
        os.close(hi_r)
        os.close(hi_w)
        self.out = os.fdopen(to_browser_w, 'wb', buffering=0)
        self.inp = os.fdopen(from_browser_r, 'rb', buffering=0)
        self.buffer = b''
        self.next_id = 0
        self.events = []
        self.session = None

    def close(self):
        try:
            self.send('Browser.close', session=False, wait=False)
        except OSError:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.out.close()
        self.inp.close()

    def _read_message(self, deadline):
        while b'\0' not in self.buffer:
            if time.monotonic() > deadline:
                raise TimeoutError('chromium did not answer in time')
            chunk = self.inp.read(1 << 16)
            if not chunk:
                raise RuntimeError('chromium closed the DevTools pipe (exit %s)'
                                   % self.process.poll())
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b'\0', 1)
        return json.loads(message)

    def send(self, method, params=None, session=True, wait=True, timeout=20):
        self.next_id += 1
        message = {'id': self.next_id, 'method': method, 'params': params or {}}
        if session and self.session:
            message['sessionId'] = self.session
        self.out.write(json.dumps(message).encode() + b'\0')
        if not wait:
            return None
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get('id') == self.next_id:
                if 'error' in reply:
                    raise RuntimeError('%s: %s' % (method, reply['error']))
                return reply['result']
            self.events.append(reply)

    def wait_for_event(self, method, timeout=20):
        deadline = time.monotonic() + timeout
        for event in self.events:
            if event.get('method') == method:
                return event
        while True:
            event = self._read_message(deadline)
            self.events.append(event)
            if event.get('method') == method:
                return event

    def open_page(self, url):
        target = self.send('Target.createTarget', {'url': 'about:blank'}, session=False)
        attached = self.send('Target.attachToTarget',
                             {'targetId': target['targetId'], 'flatten': True}, session=False)
        self.session = attached['sessionId']
        for domain in ('Page', 'Runtime', 'Log', 'Network'):
            self.send(domain + '.enable')
        self.send('Emulation.setDeviceMetricsOverride',
                  {'width': WINDOW[0], 'height': WINDOW[1], 'deviceScaleFactor': 1,
                   'mobile': False})
        self.send('Page.navigate', {'url': url})
        self.wait_for_event('Page.loadEventFired', timeout=30)

    def evaluate(self, expression):
        result = self.send('Runtime.evaluate', {'expression': expression, 'returnByValue': True,
                                                'awaitPromise': True})
        if 'exceptionDetails' in result:
            raise RuntimeError('evaluating %s: %s' % (expression, result['exceptionDetails']))
        return result['result'].get('value')

    def wait_until(self, expression, timeout=20):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.evaluate(expression):
                return
            time.sleep(0.1)
        raise TimeoutError('the page never made true: ' + expression)

    def screenshot(self, clip=None):
        params = {'format': 'png'}
        if clip:
            params['clip'] = dict(clip, scale=1)
        return base64.b64decode(self.send('Page.captureScreenshot', params)['data'])

    def click(self, x, y):
        for kind in ('mousePressed', 'mouseReleased'):
            self.send('Input.dispatchMouseEvent', {'type': kind, 'x': x, 'y': y,
                                                   'button': 'left', 'clickCount': 1})


def decode_png(data):
    """(width, height, rows of RGBA bytes) of an 8-bit RGB or RGBA PNG, not interlaced."""
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError('not a PNG')
    pos = 8
    idat = b''
    while pos < len(data):
        length, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b'IHDR':
            width, height, depth, colour, _, _, interlace = struct.unpack('>IIBBBBB', body)
            if depth != 8 or colour not in (2, 6) or interlace:
                raise ValueError('unsupported PNG: depth %d colour %d' % (depth, colour))
        elif kind == b'IDAT':
            idat += body
        pos += 12 + length
    channels = 4 if colour == 6 else 3
    raw = zlib.decompress(idat)
    stride = width * channels
    rows = []
    previous = bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind = raw[start]
        row = bytearray(raw[start + 1:start + 1 + stride])
        if kind == 1:
            for i in range(channels, stride):
                row[i] = (row[i] + row[i - channels]) & 255
        elif kind == 2:
            for i in range(stride):
                row[i] = (row[i] + previous[i]) & 255
        elif kind == 3:
            for i in range(stride):
                left = row[i - channels] if i >= channels else 0
                row[i] = (row[i] + ((left + previous[i]) >> 1)) & 255
        elif kind == 4:
            for i in range(stride):
                a = row[i - channels] if i >= channels else 0
                b = previous[i]
                c = previous[i - channels] if i >= channels else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                predictor = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                row[i] = (row[i] + predictor) & 255
        rows.append(bytes(row))
        previous = row
    if channels == 3:
        rows = [b''.join(r[i:i + 3] + b'\xff' for i in range(0, len(r), 3)) for r in rows]
    return width, height, rows


def pixel_stats(png):
    """(distinct colours, share of the most common colour, the pixels) of a screenshot."""
    width, height, rows = decode_png(png)
    pixels = [row[i:i + 3] for row in rows for i in range(0, len(row), 4)]
    counts = {}
    for p in pixels:
        counts[p] = counts.get(p, 0) + 1
    return len(counts), max(counts.values()) / len(pixels), pixels


def changed_share(a, b):
    """The share of pixels that differ between two screenshots of the same region."""
    if len(a) != len(b):
        return 1.0
    return sum(1 for p, q in zip(a, b) if p != q) / len(a)


def rect_of(browser, selector):
    return browser.evaluate(
        'JSON.parse(JSON.stringify(document.querySelector(%s).getBoundingClientRect()))'
        % json.dumps(selector))


def clip_of(rect, scale=1.0):
    return {'x': rect['x'], 'y': rect['y'], 'width': rect['width'] * scale,
            'height': rect['height'] * scale}


class Checks:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, ok, what):
        if ok:
            self.passed += 1
            print('ok:', what)
        else:
            self.failed += 1
            print('FAIL:', what)


def page_problems(events, page_url):
    """Console errors, uncaught exceptions and requests for anything but the page itself."""
    problems = []
    for event in events:
        method = event.get('method')
        params = event.get('params', {})
        if method == 'Runtime.exceptionThrown':
            details = params.get('exceptionDetails', {})
            problems.append('exception: %s %s' % (
                details.get('text'), details.get('exception', {}).get('description', '')))
        elif method == 'Runtime.consoleAPICalled' and params.get('type') in ('error', 'assert'):
            problems.append('console.%s: %s' % (params['type'], ' '.join(
                str(a.get('value', a.get('description', ''))) for a in params.get('args', []))))
        elif method == 'Log.entryAdded' and params.get('entry', {}).get('level') == 'error':
            problems.append('log error: ' + params['entry'].get('text', ''))
        elif method == 'Network.requestWillBeSent':
            url = params.get('request', {}).get('url', '')
            if url != page_url.split('#')[0] and not url.startswith(('data:', 'blob:', 'about:')):
                problems.append('request: ' + url)
    return problems


def run(command, **kwargs):
    result = subprocess.run(command, capture_output=True, text=True, **kwargs)
    if result.returncode != 0:
        sys.exit('FAIL: %s exited %d: %s' % (' '.join(command), result.returncode,
                                             result.stderr.strip()))
    return result


def test_viewer(args):
    checks = Checks()
    work = tempfile.mkdtemp(prefix='tactex-viewer-test-')
    try:
        env = dict(os.environ)
        env.setdefault('TACTEX_CACHE_DIR', os.path.join(work, 'cache'))
        episode = os.path.join(work, 'episode.json')
        page = os.path.join(work, 'episode.html')
        # A box episode in the geometric world: milliseconds per action, several touches.
        run([args.tactex, 'episode', '--object', 'box', '--strategy', 'rrg-goal', '--seed', '2',
             '--world', 'geometric', '--record-view', '--json', episode], env=env, cwd=work)
        run([args.tactex, 'view', episode, '--out', page], env=env, cwd=work)
        with open(episode) as f:
            num_steps = len(json.load(f)['steps'])
        checks.check(num_steps >= 2, 'the episode has %d steps (2 or more)' % num_steps)
        with open(page, encoding='utf-8') as f:
            html = f.read()
        checks.check('<script src=' not in html and '<link' not in html,
                     'the page loads no script or style from elsewhere')

        browser = Browser(args.chromium, os.path.join(work, 'profile'))
        try:
            url = 'file://' + page
            browser.open_page(url)
            browser.wait_until('window.tactexViewer && window.tactexViewer.ready')
            shown = browser.evaluate('window.tactexViewer.step')
            checks.check(shown == num_steps, 'the page opens at the last step (%s of %d)'
                         % (shown, num_steps))

            canvas = rect_of(browser, '#scene canvas')
            checks.check(canvas['width'] > 400 and canvas['height'] > 300,
                         'the 3D canvas fills its panel (%dx%d)' % (canvas['width'],
                                                                   canvas['height']))
            colours, common, scene_before = pixel_stats(browser.screenshot(clip_of(canvas)))
            checks.check(colours >= 50 and common < 0.9,
                         'the 3D canvas is not blank: %d colours, the commonest on %.0f%%'
                         % (colours, 100 * common))
            xy_rect = rect_of(browser, '#xy')
            colours_xy, _, xy_before = pixel_stats(browser.screenshot(clip_of(xy_rect)))
            checks.check(colours_xy >= 5, 'the x-y heat map is drawn (%d colours)' % colours_xy)
            label_before = browser.evaluate("document.getElementById('step-label').textContent")

            # The slider, moved with the mouse: a click at a fifth of its track.
            slider = rect_of(browser, '#step')
            browser.click(slider['x'] + 0.2 * slider['width'],
                          slider['y'] + 0.5 * slider['height'])
            browser.wait_until('window.tactexViewer.step !== %d' % num_steps, timeout=5)
            step = browser.evaluate('window.tactexViewer.step')
            value = browser.evaluate("Number(document.getElementById('step').value)")
            label_after = browser.evaluate("document.getElementById('step-label').textContent")
            checks.check(step == value and 0 <= step < num_steps,
                         'the slider moved the page to step %s (slider value %s)' % (step, value))
            checks.check(label_after != label_before,
                         'the step label changed: %r -> %r' % (label_before, label_after))
            _, _, scene_after = pixel_stats(browser.screenshot(clip_of(canvas)))
            _, _, xy_after = pixel_stats(browser.screenshot(clip_of(xy_rect)))
            checks.check(changed_share(scene_before, scene_after) > 0.002,
                         'the 3D scene changed with the step (%.1f%% of pixels)'
                         % (100 * changed_share(scene_before, scene_after)))
            checks.check(changed_share(xy_before, xy_after) > 0.002,
                         'the belief heat map changed with the step (%.1f%% of pixels)'
                         % (100 * changed_share(xy_before, xy_after)))
            # The Home key on the focused slider: step 0, the prior, where no hand is drawn.
            for kind in ('rawKeyDown', 'keyUp'):
                browser.send('Input.dispatchKeyEvent', {'type': kind, 'key': 'Home',
                                                        'code': 'Home',
                                                        'windowsVirtualKeyCode': 36})
            try:
                browser.wait_until('window.tactexViewer.step === 0', timeout=5)
                at_prior = True
            except TimeoutError:
                at_prior = False
            checks.check(at_prior and not browser.evaluate('window.tactexViewer.handVisible'),
                         'the Home key takes the slider to the prior, without the hand')

            problems = page_problems(browser.events, url)
            checks.check(not problems, 'no console error, exception or request: %s'
                         % ('; '.join(problems) if problems else 'none'))
            test_report(args, browser, checks, work, env)
        finally:
            browser.close()
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print('%d passed, %d failed' % (checks.passed, checks.failed))
    return 0 if checks.failed == 0 else 1


def test_report(args, browser, checks, work, env):
    """report.html of a small geometric-world run: it loads with no console error and no
    request but the page, its figure (inlined) decodes, and a click on a failed episode's link
    opens that episode's viewer page, which renders and says it reproduces its results line."""
    results = os.path.join(work, 'results')
    run([args.tactex, 'experiment', '--suite', 'fig5', '--objects', 'box', '--strategies',
         'open-loop', '--trials', '2', '--world', 'geometric', '--seed', '1', '--out', results],
        env=env, cwd=work)
    figures = [] if shutil.which('gnuplot', path=env.get('PATH')) else ['--no-figures']
    run([args.tactex, 'report', results, '--views', '1'] + figures, env=env, cwd=work)
    url = 'file://' + os.path.join(results, 'report', 'report.html')
    browser.events = []
    browser.open_page(url)
    if not figures:
        loaded = browser.evaluate(
            "Array.from(document.images).every(i => i.complete && i.naturalWidth > 0) && "
            "document.images.length")
        checks.check(loaded, 'report.html: its %s inlined figure(s) decode' % loaded)
    problems = page_problems(browser.events, url)
    checks.check(not problems, 'report.html: no console error, exception or request: %s'
                 % ('; '.join(problems) if problems else 'none'))

    link = 'a[href^="views/"]'
    href = browser.evaluate('(document.querySelector(%s) || {}).href || ""' % json.dumps(link))
    checks.check(href.endswith('.html'), 'report.html links a viewer page: %s' % href)
    if not href:
        return
    browser.evaluate('document.querySelector(%s).scrollIntoView({block: "center"})'
                     % json.dumps(link))
    rect = rect_of(browser, link)
    browser.events = []
    browser.click(rect['x'] + rect['width'] / 2, rect['y'] + rect['height'] / 2)
    browser.wait_for_event('Page.loadEventFired', timeout=30)
    browser.wait_until('window.tactexViewer && window.tactexViewer.ready')
    checks.check(browser.evaluate('location.href') == href,
                 'the click opened %s' % browser.evaluate('location.href'))
    banner = browser.evaluate("(document.getElementById('rerun') || {}).textContent || ''")
    checks.check('reproduces its results line' in banner, 'the view page says: %s' % banner[:120])
    canvas = rect_of(browser, '#scene canvas')
    colours, common, _ = pixel_stats(browser.screenshot(clip_of(canvas)))
    checks.check(colours >= 50 and common < 0.9,
                 'the linked page draws its 3D scene: %d colours, the commonest on %.0f%%'
                 % (colours, 100 * common))
    problems = [p for p in page_problems(browser.events, href) if p != 'request: ' + href]
    checks.check(not problems, 'the linked page: no console error, exception or request: %s'
                 % ('; '.join(problems) if problems else 'none'))


def take_screenshot(args):
    work = tempfile.mkdtemp(prefix='tactex-viewer-shot-')
    try:
        browser = Browser(args.chromium, os.path.join(work, 'profile'))
        try:
            url = 'file://' + os.path.abspath(args.page)
            if args.step is not None:
                url += '#step=%d' % args.step
            browser.open_page(url)
            browser.wait_until('window.tactexViewer && window.tactexViewer.ready')
            problems = page_problems(browser.events, url)
            if problems:
                sys.exit('FAIL: ' + '; '.join(problems))
            with open(args.screenshot, 'wb') as f:
                f.write(browser.screenshot())
        finally:
            browser.close()
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--tactex', help='the tactex binary (the test)')
    parser.add_argument('--chromium', default='/usr/bin/chromium')
    parser.add_argument('--screenshot', help='save a screenshot of --page here instead')
    parser.add_argument('--page', help='the viewer page to screenshot')
    parser.add_argument('--step', type=int, help='the step to screenshot')
    args = parser.parse_args()
    if not os.access(args.chromium, os.X_OK):
        sys.exit('FAIL: no browser at %s (bash scripts/install-deps.sh installs chromium)'
                 % args.chromium)
    if args.screenshot:
        if not args.page:
            parser.error('--screenshot needs --page')
        return take_screenshot(args)
    if not args.tactex:
        parser.error('--tactex is required')
    args.tactex = os.path.abspath(args.tactex)
    return test_viewer(args)


if __name__ == '__main__':
    sys.exit(main())
