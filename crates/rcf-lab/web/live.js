// The live page: the scene and the samples come over the WebSocket; the controls send JSON
// requests (src/serve/protocol.rs), each answered with an ack or an error.
const STEP = { vx: 0.05, vy: 0.05, yaw_rate: 0.1 };
const LIMIT = { vx: 0.6, vy: 0.3, yaw_rate: 0.6 };
const WINDOW = 10; // s of live plots
const $ = (id) => document.getElementById(id);
const live = {
  connected: false, view: null, scene: null, layout: null, last: null, samples: 0,
  settings: null, replies: [], errors: [], drive: { vx: 0, vy: 0, yaw_rate: 0 },
};
window.rcf = live;
const ws = new WebSocket(`ws://${location.host}/ws`);
ws.binaryType = 'arraybuffer';
const plots = makePlots();
const series = { t: [], roll: [], pitch: [], height: [], speed: [], command: [] };

function send(msg) {
  if (ws.readyState === WebSocket.OPEN) ws.send(typeof msg === 'string' ? msg : JSON.stringify(msg));
}
live.send = send;

function showSettings(s) {
  live.settings = s;
  live.drive = { vx: s.drive[0], vy: s.drive[1], yaw_rate: s.drive[2] };
  $('gait').value = s.gait;
  for (const k of ['push_recovery', 'kinematic_adjustment', 'adaptive_step_depth']) $(`sw-${k}`).checked = s[k];
}

function note(text, isError) {
  const line = `${new Date().toLocaleTimeString()} ${text}`;
  if (isError) { live.errors.push(text); $('errors').textContent = [line, ...$('errors').textContent.split('\n')].slice(0, 6).join('\n'); }
  $('conn').textContent = isError ? `error: ${text}` : text;
}

ws.addEventListener('open', () => { live.connected = true; $('conn').textContent = 'connected'; });
ws.addEventListener('close', () => { live.connected = false; $('conn').textContent = 'disconnected (reload to reconnect)'; });
ws.addEventListener('message', (ev) => {
  if (typeof ev.data !== 'string') { onSample(new Float32Array(ev.data)); return; }
  const m = JSON.parse(ev.data);
  live.replies.push(m);
  if (m.type === 'scene') {
    live.scene = m.scene; live.layout = m.scene.layout;
    live.view = new RobotView($('view'), m.scene);
    showSettings(m.settings);
  } else if (m.type === 'ack') { showSettings(m.settings); note(m.message, false); } else if (m.type === 'error') note(m.message, true);
});

function onSample(f) {
  if (!live.view) return;
  const L = live.layout;
  live.last = f; live.samples++;
  live.view.apply(f, 0);
  const t = f[L.time];
  if (series.t.length && t < series.t[series.t.length - 1]) for (const k in series) series[k].length = 0; // reset
  const v = plotValues(L, live.scene, f, 0);
  series.t.push(t);
  for (const k of ['roll', 'pitch', 'height', 'speed', 'command']) series[k].push(v[k]);
  while (series.t.length && series.t[0] < t - WINDOW) for (const k in series) series[k].shift();
  const kb = L.bodies + 7 * live.scene.base;
  trail.push(f[kb], f[kb + 1], f[kb + 2]);
  if (trail.length > 3 * 1500) trail.splice(0, 3);
  live.view.setPath(Float32Array.from(trail), trail.length / 3);
}
const trail = [];

// Keyboard driving: W/S forward, A/D sideways, Q/E yaw rate, space stop.
const KEYS = { w: ['vx', 1], s: ['vx', -1], a: ['vy', 1], d: ['vy', -1], q: ['yaw_rate', 1], e: ['yaw_rate', -1] };
function drive(d) {
  live.drive = d;
  send({ type: 'drive', vx: d.vx, vy: d.vy, yaw_rate: d.yaw_rate });
}
window.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
  const k = e.key.toLowerCase();
  if (k === ' ') { drive({ vx: 0, vy: 0, yaw_rate: 0 }); e.preventDefault(); return; }
  const m = KEYS[k];
  if (!m) return;
  const [axis, sign] = m;
  const d = { ...live.drive };
  d[axis] = Math.max(-LIMIT[axis], Math.min(LIMIT[axis], Math.round((d[axis] + sign * STEP[axis]) * 100) / 100));
  drive(d);
});

// A gamepad (Gamepad API): left stick forward/sideways, right stick yaw; sent at most 10 times a
// second and only when it changes.
let padSent = 0, padLast = '';
function pollPad(now) {
  const pads = navigator.getGamepads ? Array.from(navigator.getGamepads()).filter(Boolean) : [];
  if (pads.length && now - padSent > 100) {
    const p = pads[0], dz = (x) => (Math.abs(x) < 0.12 ? 0 : x);
    const d = {
      vx: Math.round(-dz(p.axes[1] ?? 0) * LIMIT.vx * 100) / 100,
      vy: Math.round(-dz(p.axes[0] ?? 0) * LIMIT.vy * 100) / 100,
      yaw_rate: Math.round(-dz(p.axes[2] ?? 0) * LIMIT.yaw_rate * 100) / 100,
    };
    const key = JSON.stringify(d);
    if (key !== padLast) { padLast = key; padSent = now; drive(d); }
    $('pad').textContent = `gamepad: ${p.id.slice(0, 30)}`;
  }
}

$('gait').addEventListener('change', (e) => send({ type: 'gait', name: e.target.value }));
$('walk').addEventListener('click', () => send({ type: 'walk', on: true }));
$('stand').addEventListener('click', () => send({ type: 'walk', on: false }));
$('reset').addEventListener('click', () => { trail.length = 0; send({ type: 'reset' }); });
for (const k of ['push_recovery', 'kinematic_adjustment', 'adaptive_step_depth']) {
  $(`sw-${k}`).addEventListener('change', (e) => send({ type: 'switch', name: k, on: e.target.checked }));
}
const push = (kind, sign) => {
  const magnitude = sign * Number($(kind === 'lateral' ? 'push-force' : 'push-torque').value);
  send({ type: 'push', kind, magnitude, duration: Number($('push-duration').value) });
};
$('push-left').addEventListener('click', () => push('lateral', 1));
$('push-right').addEventListener('click', () => push('lateral', -1));
$('push-yaw-left').addEventListener('click', () => push('yaw', 1));
$('push-yaw-right').addEventListener('click', () => push('yaw', -1));
$('follow').addEventListener('change', (e) => { if (live.view) live.view.follow = e.target.checked; });

function frame(now) {
  pollPad(now);
  if (live.view && live.last) {
    live.view.render();
    const t = live.last[live.layout.time];
    plots.roll.set(series.t, [series.roll]);
    plots.pitch.set(series.t, [series.pitch]);
    plots.height.set(series.t, [series.height]);
    plots.speed.set(series.t, [series.speed, series.command]);
    for (const p of Object.values(plots)) p.draw(t, Math.max(series.t[0], t - WINDOW), Math.max(t, series.t[0] + 1));
    $('status').textContent = describe(live.layout, live.scene, live.last, 0);
    $('overlay').textContent = `t = ${t.toFixed(2)} s  command vx ${live.drive.vx.toFixed(2)} vy ${live.drive.vy.toFixed(2)} yaw ${live.drive.yaw_rate.toFixed(2)}`;
  }
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);
live.stats = () => (live.view ? live.view.stats() : null);
