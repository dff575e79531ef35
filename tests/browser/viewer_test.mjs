// The viewer's browser test (docs/api.md): playwright-core drives Debian's Chromium, headless,
// against `lfd serve` on 127.0.0.1 — load the page, render `layers`, move the eye slider from
// left to right, check the emulated view changes the way parallax says (its shift between the
// eyes has the sign of the ray-traced truth's), that linear retargeting shows its curve and
// histograms and plain conversion its cameras' usage masks, and that a bad parameter shows an
// error on the page. Screenshots go to OUT_DIR.
//
//   node tests/browser/viewer_test.mjs LFD_BINARY OUT_DIR
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { mkdtempSync, mkdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const [lfd, out] = process.argv.slice(2);
if (!lfd || !out) { console.error('usage: viewer_test.mjs LFD_BINARY OUT_DIR'); process.exit(2); }
mkdirSync(out, { recursive: true });
const work = mkdtempSync(join(tmpdir(), 'lfd-browser-'));
const fail = (why) => { console.error('FAILED: ' + why); process.exitCode = 1; };

const server = spawn(lfd, ['serve', '--port', '0', '--work', join(work, 'serve'), '--view-width', '400'], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let text = '';
  server.stdout.on('data', (d) => { text += d; const m = text.match(/http:\/\/127\.0\.0\.1:\d+\//); if (m) resolve(m[0]); });
  server.on('exit', (code) => reject(new Error('lfd serve exited with ' + code)));
  setTimeout(() => reject(new Error('lfd serve did not start in 20 s')), 20000);
});
const context = await chromium.launchPersistentContext(join(work, 'profile'), {
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
});
try {
  const page = context.pages()[0] || await context.newPage();
  page.setDefaultTimeout(120000);
  await page.goto(url);
  await page.waitForSelector('#scene option[value="layers"]', { state: 'attached' });
  await page.selectOption('#display', 'desk');
  await page.selectOption('#scene', 'layers');
  await page.click('#render');
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('layers on desk (ray-traced'));
  await page.waitForFunction(() => document.getElementById('metrics').textContent.startsWith('PSNR'));
  await page.screenshot({ path: join(out, 'viewer_rendered.png'), fullPage: true });

  // The eye slider from left to right: the view changes.
  const setEye = async (x) => {
    const before = await page.$eval('#view', (img) => img.src);
    await page.$eval('#eye-x', (el, v) => { el.value = v; el.dispatchEvent(new Event('input')); }, x);
    await page.waitForFunction((b) => { const img = document.getElementById('view'); return img.src !== b && img.complete && img.naturalWidth > 0; }, before);
    await page.$eval('#eye-z', () => {});  // settle
  };
  await setEye(-200);
  const left = await page.locator('#view').screenshot({ path: join(out, 'view_left.png') });
  await setEye(200);
  const right = await page.locator('#view').screenshot({ path: join(out, 'view_right.png') });
  if (left.equals(right)) fail('the emulated view did not change when the eye moved');

  // Parallax: the view's horizontal shift between the eyes has the sign of the truth's.
  const shifts = await page.evaluate(async () => {
    const job = (await (await fetch('/api/jobs')).json()).at(-1).job;
    const grey = async (path) => {
      const bitmap = await createImageBitmap(await (await fetch(path)).blob());
      const c = new OffscreenCanvas(bitmap.width, bitmap.height), g = c.getContext('2d');
      g.drawImage(bitmap, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data, v = new Float32Array(c.width * c.height);
      for (let i = 0; i < v.length; ++i) v[i] = d[4 * i] + d[4 * i + 1] + d[4 * i + 2];
      return { v, w: c.width, h: c.height };
    };
    const shift = (a, b) => {  // the s minimising |a(x) − b(x + s)| over the middle of the image
      let best = 0, bestCost = Infinity;
      for (let s = -40; s <= 40; ++s) {
        let cost = 0, n = 0;
        for (let y = Math.floor(a.h / 4); y < (3 * a.h) / 4; y += 2) {
          for (let x = 50; x < a.w - 50; x += 2) { cost += Math.abs(a.v[y * a.w + x] - b.v[y * a.w + x + s]); ++n; }
        }
        if (cost / n < bestCost) { bestCost = cost / n; best = s; }
      }
      return best;
    };
    const at = (kind, x) => grey('/api/jobs/' + job + '/' + kind + '.png?x=' + x);
    return { view: shift(await at('view', -200), await at('view', 200)), truth: shift(await at('truth', -200), await at('truth', 200)) };
  });
  console.log('shift between the eyes: emulated view ' + shifts.view + ' px, ray-traced truth ' + shifts.truth + ' px');
  if (shifts.truth === 0) fail('the truth shows no parallax to compare with');
  else if (Math.sign(shifts.view) !== Math.sign(shifts.truth)) fail('the view shifts ' + shifts.view + ' px, the truth ' + shifts.truth + ' px');

  // Retargeting: the function's curve and the depth histograms appear.
  const loaded = (id) => page.waitForFunction((i) => { const img = document.getElementById(i); return img.complete && img.naturalWidth > 0; }, id);
  await page.selectOption('#retarget', 'linear');
  await page.selectOption('#pixel-samples', '1');  // one ray a pixel: tracing through the function is the slow part
  const posted = page.waitForRequest((r) => r.method() === 'POST' && r.url().includes('/api/jobs'));
  await page.click('#render');
  if (!(await posted).url().includes('pixel_samples=1')) fail('the job was not asked for one ray a pixel');
  await page.waitForFunction(() => document.getElementById('status').textContent.includes('linear retargeting'));
  await loaded('curves');
  await loaded('histograms');
  await page.waitForFunction(() => document.getElementById('metrics').textContent.startsWith('PSNR'));
  await page.screenshot({ path: join(out, 'viewer_retargeting.png'), fullPage: true });

  // Plain conversion of the scene captured with linear18: the usage masks of its cameras.
  await page.selectOption('#method', 'plain');
  if (await page.$eval('#retarget', (s) => s.value) !== 'none') fail('plain conversion left a retargeting mode selected');
  await page.click('#render');
  await page.waitForFunction(() => document.getElementById('status').textContent.includes('(plain'));
  await page.check('#masks');
  await page.waitForFunction(() => { const m = [...document.querySelectorAll('#thumbs img.masks')]; return m.length === 18 && m.every((i) => i.complete && i.naturalWidth > 0); });
  await page.screenshot({ path: join(out, 'viewer_masks.png'), fullPage: true });
  console.log('retargeting plots and 18 usage masks shown');

  // A bad parameter: the page says what is wrong.
  await page.$eval('#display', (s) => s.add(new Option('no-such-display', 'no-such-display', false, true)));
  await page.click('#render');
  await page.waitForFunction(() => document.getElementById('error').textContent.includes('no-such-display'));
  const error = await page.$eval('#error', (e) => e.textContent);
  await page.screenshot({ path: join(out, 'viewer_error.png'), fullPage: true });
  if (!error.includes('parameter display')) fail('the error does not name the parameter: ' + error);
  console.log('error shown: ' + error);
} catch (e) {
  fail(e.message);
} finally {
  await context.close();
  server.kill('SIGTERM');
  await new Promise((r) => server.on('exit', r));
  rmSync(work, { recursive: true, force: true });
}
if (!process.exitCode) console.log('viewer browser test passed; screenshots in ' + out);
