// The lfd viewer (docs/api.md): lists displays, scenes, captures and rigs, starts a job (a
// method and a retargeting mode), polls it, and shows the emulated view for the eye the sliders
// and arrow keys set, beside the ray-traced truth; module images, depth maps, usage masks and
// the retargeting function's plots below.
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
    const old = $('view').src;
    $('view').src = URL.createObjectURL(blob);
    if (old.startsWith('blob:')) URL.revokeObjectURL(old);
    $('latency').textContent = ms ? '(' + ms + ' ms)' : '';
    if (!job.has_truth) { showError(''); return; }  // mine === pending here
    // The truth and its metrics (SSIM: ~0.65 s on lfd72) once the eye rests, so that a drag
    // asks the server for views only.
    await new Promise((r) => setTimeout(r, 200));
    if (mine !== pending) return;
    $('truth').src = '/api/jobs/' + job.job + '/truth.png?' + eyeQuery();
    await new Promise((r) => { $('truth').onload = r; $('truth').onerror = r; });
    const m = await api('/api/jobs/' + job.job + '/metrics?' + eyeQuery());
    // A newer eye or a new job owns the page now: nothing of this view's is shown, its
    // error or its clearing of one included.
    if (mine !== pending) return;
    $('metrics').textContent = 'PSNR ' + m.psnr_db.toFixed(2) + ' dB, SSIM ' + m.ssim.toFixed(3);
    showError('');
  } catch (e) { if (mine === pending) showError(e.message); }
}

// Five module images (or their depth maps), or the cameras' usage masks.
function showThumbs() {
  const t = $('thumbs'); t.innerHTML = '';
  if (!job) return;
  const masks = $('masks').checked && job.cameras > 0;
  const n = masks ? job.cameras : job.modules, kind = masks ? 'masks' : ($('depth').checked && job.has_depth ? 'depth' : 'modules');
  const picks = masks && n <= 18 ? [...Array(n).keys()] : [0, 1, 2, 3, 4].map((k) => Math.floor(k * (n - 1) / 4));
  for (const m of new Set(picks)) {
    const img = document.createElement('img');
    img.src = '/api/jobs/' + job.job + '/' + kind + '/' + m + '.png';
    img.title = (masks ? 'camera ' : 'module ') + m;
    img.className = kind;
    t.appendChild(img);
  }
  $('depth').disabled = !job.has_depth;
  $('masks').disabled = !(job.cameras > 0);
  const s = job.seconds || {};
  $('timings').textContent = Object.keys(s).map((k) => k.replace('_', ' ') + ' ' + s[k].toFixed(1) + ' s').join(', ');
}

function showRetargeting() {
  const on = job && job.retarget !== 'none';
  $('retargeting').hidden = !on;
  if (!on) return;
  $('curves').src = '/api/jobs/' + job.job + '/retarget/curves.png';
  $('histograms').src = '/api/jobs/' + job.job + '/retarget/histograms.png';
}

function jobQuery() {
  const q = new URLSearchParams({ display: $('display').value, method: $('method').value, retarget: $('retarget').value });
  const source = $('scene').value;
  if (source.startsWith('capture:')) q.set('capture', source.slice(8)); else q.set('scene', source);
  if ($('method').value !== 'ray-traced' && !source.startsWith('capture:')) q.set('rig', $('rig').value);
  if (!source.startsWith('capture:')) q.set('pixel_samples', $('pixel-samples').value);
  return q.toString();
}

function fitForm() {
  const capture = $('scene').value.startsWith('capture:');
  $('method').options[0].disabled = capture;
  if (capture && $('method').value === 'ray-traced') $('method').value = 'plain';
  $('retarget').disabled = $('method').value === 'plain';
  if ($('retarget').disabled) $('retarget').value = 'none';
  $('rig-label').hidden = capture || $('method').value === 'ray-traced';
  $('samples-label').hidden = capture;  // a capture folder's job ray-traces nothing
}

let renders = 0;  // the newest render() owns the page; an older one still polling stops

async function render() {
  const mine = ++renders;
  ++pending;  // the previous job's views still on their way show nothing
  job = null;  // and no eye move asks for its views while the new one starts
  showError('');
  // Nothing of the previous job stays beside the new one.
  for (const id of ['view', 'truth']) $(id).removeAttribute('src');
  $('metrics').textContent = ''; $('latency').textContent = '';
  try {
    let next = await api('/api/jobs?' + jobQuery(), { method: 'POST' });
    while (next.state === 'running') {
      if (mine !== renders) return;
      $('progress').max = next.modules; $('progress').value = next.modules_done;
      $('status').textContent = next.stage + ': ' + next.modules_done + ' / ' + next.modules + ' modules';
      await new Promise((r) => setTimeout(r, 300));
      next = await api('/api/jobs/' + next.job);
    }
    if (mine !== renders) return;
    job = next;
    $('progress').value = $('progress').max;
    if (job.state === 'failed') throw new Error(job.error);
    $('status').textContent = (job.scene || job.capture) + ' on ' + job.display + ' (' + job.method + (job.retarget !== 'none' ? ', ' + job.retarget + ' retargeting' : '') + ')';
    $('truth-figure').hidden = !job.has_truth;
    showThumbs();
    showRetargeting();
    await showView();
  } catch (e) { if (mine === renders) showError(e.message); }
}

async function start() {
  try {
    displays = await api('/api/displays');
    for (const d of displays) $('display').add(new Option(d.name + ' — ' + d.description, d.name, false, d.name === 'lfd72'));
    const scenes = document.createElement('optgroup'); scenes.label = 'built-in scenes';
    for (const s of await api('/api/scenes')) scenes.appendChild(new Option(s, s, false, s === 'default'));
    $('scene').appendChild(scenes);
    const captures = await api('/api/captures');
    if (captures.length) {
      const g = document.createElement('optgroup'); g.label = 'captures in the work folder';
      for (const c of captures) g.appendChild(new Option(c.capture + ' (' + c.cameras + ' cameras)', 'capture:' + c.capture));
      $('scene').appendChild(g);
    }
    for (const r of await api('/api/rigs')) $('rig').add(new Option(r.name + ' (' + r.cameras + ' cameras)', r.name, false, r.name === 'linear18'));
    fitEye();
    fitForm();
  } catch (e) { showError(e.message); }
}

for (const id of ['eye-x', 'eye-z']) {
  $(id).addEventListener('input', () => { $(id + '-value').textContent = $(id).value; showView(); });
}
document.addEventListener('keydown', (ev) => {
  const step = { ArrowLeft: ['eye-x', -1], ArrowRight: ['eye-x', 1], ArrowUp: ['eye-z', -1], ArrowDown: ['eye-z', 1] }[ev.key];
  if (!step || ev.target.tagName === 'SELECT' || ev.target.tagName === 'INPUT' && ev.target.type !== 'range') return;
  const s = $(step[0]); s.value = +s.value + step[1] * +s.step; s.dispatchEvent(new Event('input')); ev.preventDefault();
});
$('render').addEventListener('click', render);
$('display').addEventListener('change', fitEye);
$('depth').addEventListener('change', () => { if ($('depth').checked) $('masks').checked = false; showThumbs(); });
$('masks').addEventListener('change', () => { if ($('masks').checked) $('depth').checked = false; showThumbs(); });
$('method').addEventListener('change', fitForm);
$('scene').addEventListener('change', fitForm);
start();
