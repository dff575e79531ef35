// The lfd viewer (docs/api.md): lists displays and scenes, starts a render job, polls it, and
// shows the emulated view for the eye the sliders and arrow keys set, beside the ray-traced truth.
'use strict';
const $ = (id) => document.getElementById(id);
let job = null, displays = [], pending = 0;

function showError(text) { $('error').textContent = text || ''; }

async function api(path, options) {
  const r = await fetch(path, options);
  const type = r.headers.get('content-type') || '';
  if (!r.ok) {
    const body = type.includes('json') ? await r.json() : { error: await r.text() };
    throw new Error(body.error + (body.parameter ? ' (parameter ' + body.parameter + ')' : ''));
  }
  return type.includes('json') ? r.json() : r;
}

function eye() { return { x: +$('eye-x').value, y: 0, z: +$('eye-z').value }; }
function eyeQuery() { const e = eye(); return 'x=' + e.x + '&y=' + e.y + '&z=' + e.z; }

function drawTop() {
  const c = $('top'), g = c.getContext('2d'), d = displays.find((x) => x.name === $('display').value);
  g.clearRect(0, 0, c.width, c.height);
  if (!d) return;
  const w = d.screen_mm[0], near = d.module_z_mm * 1.1, far = +$('eye-z').max, s = c.width / (2.2 * w), cx = c.width / 2;
  const zy = (z) => c.height - 20 - (z - near) * (c.height - 40) / (far - near);
  g.strokeStyle = '#8cf'; g.lineWidth = 3;
  g.beginPath(); g.moveTo(cx - s * w / 2, zy(0)); g.lineTo(cx + s * w / 2, zy(0)); g.stroke();
  g.strokeStyle = '#556'; g.lineWidth = 1;
  g.beginPath(); g.moveTo(cx - s * w / 2, zy(0)); g.lineTo(cx - s * w / 2, zy(d.module_z_mm)); g.moveTo(cx + s * w / 2, zy(0)); g.lineTo(cx + s * w / 2, zy(d.module_z_mm)); g.stroke();
  g.fillStyle = '#fc6';
  for (let i = 0; i < d.modules; ++i) g.fillRect(cx - s * w / 2 + (i + 0.5) * s * w / d.modules - 1, zy(d.module_z_mm) - 1, 2, 2);
  g.strokeStyle = '#667'; g.setLineDash([4, 4]);
  g.beginPath(); g.moveTo(0, zy(d.observer_mm[2])); g.lineTo(c.width, zy(d.observer_mm[2])); g.stroke(); g.setLineDash([]);
  const e = eye();
  g.fillStyle = '#f55'; g.beginPath(); g.arc(cx + s * e.x, zy(e.z), 5, 0, 7); g.fill();
}

// The eye's range for the display: sideways over the screen's width, from half to 1.6 times the observer's distance.
function fitEye() {
  const d = displays.find((x) => x.name === $('display').value);
  if (!d) return;
  const x = $('eye-x'), z = $('eye-z'), w = Math.round(d.screen_mm[0]);
  x.min = -w; x.max = w; x.step = Math.max(1, Math.round(w / 80)); x.value = Math.round(d.observer_mm[0]);
  z.min = Math.round(d.observer_mm[2] / 2); z.max = Math.round(1.6 * d.observer_mm[2]); z.step = Math.max(1, Math.round(d.observer_mm[2] / 50));
  z.value = Math.round(d.observer_mm[2]);
  $('eye-x-value').textContent = x.value; $('eye-z-value').textContent = z.value;
  drawTop();
}

async function showView() {
  drawTop();
  if (!job || job.state !== 'done') return;
  const mine = ++pending;
  try {
    const r = await api('/api/jobs/' + job.job + '/view.png?' + eyeQuery());
    const ms = r.headers.get('x-lfd-view-ms');
    const blob = await r.blob();
    if (mine !== pending) return;  // a newer eye is on its way
    $('view').src = URL.createObjectURL(blob);
    $('latency').textContent = ms ? '(' + ms + ' ms)' : '';
    $('truth').src = '/api/jobs/' + job.job + '/truth.png?' + eyeQuery();
    await new Promise((r) => { $('truth').onload = r; $('truth').onerror = r; });
    const m = await api('/api/jobs/' + job.job + '/metrics?' + eyeQuery());
    if (mine === pending) $('metrics').textContent = 'PSNR ' + m.psnr_db.toFixed(2) + ' dB, SSIM ' + m.ssim.toFixed(3);
    showError('');
  } catch (e) { showError(e.message); }
}

function showThumbs() {
  const t = $('thumbs'); t.innerHTML = '';
  if (!job) return;
  const n = job.modules, kind = $('depth').checked ? 'depth' : 'modules';
  for (const m of [0, Math.floor(n / 4), Math.floor(n / 2), Math.floor(3 * n / 4), n - 1]) {
    const img = document.createElement('img');
    img.src = '/api/jobs/' + job.job + '/' + kind + '/' + m + '.png';
    img.title = 'module ' + m;
    t.appendChild(img);
  }
}

async function render() {
  showError('');
  try {
    job = await api('/api/jobs?display=' + encodeURIComponent($('display').value) + '&scene=' + encodeURIComponent($('scene').value), { method: 'POST' });
    while (job.state === 'running') {
      $('progress').max = job.modules; $('progress').value = job.modules_done;
      $('status').textContent = 'rendering ' + job.modules_done + ' / ' + job.modules + ' modules';
      await new Promise((r) => setTimeout(r, 300));
      job = await api('/api/jobs/' + job.job);
    }
    $('progress').value = $('progress').max;
    if (job.state === 'failed') throw new Error(job.error);
    $('status').textContent = job.scene + ' on ' + job.display;
    showThumbs();
    await showView();
  } catch (e) { showError(e.message); }
}

async function start() {
  try {
    displays = await api('/api/displays');
    for (const d of displays) $('display').add(new Option(d.name + ' — ' + d.description, d.name, false, d.name === 'lfd72'));
    for (const s of await api('/api/scenes')) $('scene').add(new Option(s, s, false, s === 'default'));
    fitEye();
  } catch (e) { showError(e.message); }
}

for (const id of ['eye-x', 'eye-z']) {
  $(id).addEventListener('input', () => { $(id + '-value').textContent = $(id).value; showView(); });
}
document.addEventListener('keydown', (ev) => {
  const step = { ArrowLeft: ['eye-x', -1], ArrowRight: ['eye-x', 1], ArrowUp: ['eye-z', -1], ArrowDown: ['eye-z', 1] }[ev.key];
  if (!step || ev.target.tagName === 'SELECT') return;
  const s = $(step[0]); s.value = +s.value + step[1] * +s.step; s.dispatchEvent(new Event('input')); ev.preventDefault();
});
$('render').addEventListener('click', render);
$('display').addEventListener('change', fitEye);
$('depth').addEventListener('change', showThumbs);
start();
