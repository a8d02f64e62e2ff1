// The replay page: the samples are embedded in the page (base64 little-endian f32).
function decodeFrames(text) {
  const bin = atob(text.trim());
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}

const scene = JSON.parse(document.getElementById('rcf-scene').textContent);
const frames = decodeFrames(document.getElementById('rcf-frames').textContent);
const L = scene.layout;
const n = Math.floor(frames.length / L.stride);
const times = Array.from({ length: n }, (_, i) => frames[i * L.stride + L.time]);
document.getElementById('title').textContent = scene.name;
const view = new RobotView(document.getElementById('view'), scene);

// The trunk path and the capture-point footholds (touchdowns with a non-zero capture offset).
const path = new Float32Array(3 * n);
const footholds = [];
for (let i = 0; i < n; i++) {
  const o = i * L.stride, kb = o + L.bodies + 7 * scene.base;
  path.set([frames[kb], frames[kb + 1], frames[kb + 2]], 3 * i);
  if (i === 0) continue;
  scene.feet.forEach((foot, leg) => {
    const landed = frames[o + L.contact + leg] && !frames[o - L.stride + L.contact + leg];
    if (landed && Math.abs(frames[o + L.capture + leg]) > 1e-3) {
      footholds.push({ i, p: bodyPoint(L, frames, o, foot.body, foot.pos) });
    }
  });
}
const plots = makePlots();
{
  const v = times.map((_, i) => plotValues(L, scene, frames, i * L.stride));
  plots.roll.set(times, [v.map((x) => x.roll)]);
  plots.pitch.set(times, [v.map((x) => x.pitch)]);
  plots.height.set(times, [v.map((x) => x.height)]);
  plots.speed.set(times, [v.map((x) => x.speed), v.map((x) => x.command)]);
}

const slider = document.getElementById('slider');
const playBtn = document.getElementById('play');
const speed = document.getElementById('speed');
slider.max = String(Math.max(0, n - 1));
let current = 0;
let playing = false;
let simTime = times[0] ?? 0;

// Shows sample `i`: the robot, the path and footholds so far, the plots' cursor, the state.
function show(i) {
  current = Math.max(0, Math.min(n - 1, i | 0));
  const o = current * L.stride;
  view.apply(frames, o);
  view.setPath(path, current + 1);
  let k = 0;
  while (k < footholds.length && footholds[k].i <= current) k++;
  view.setFootholds(footholds.map((f) => f.p), k);
  view.render();
  slider.value = String(current);
  const t = times[current];
  document.getElementById('time').textContent = `${t.toFixed(2)} s / ${times[n - 1].toFixed(2)} s`;
  document.getElementById('overlay').textContent = `t = ${t.toFixed(2)} s`;
  for (const p of Object.values(plots)) p.draw(t);
  document.getElementById('status').textContent = describe(L, scene, frames, o);
}

// The last sample at or before simulated time `t`.
function indexAt(t) {
  let lo = 0, hi = n - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (times[mid] <= t) lo = mid; else hi = mid - 1; }
  return lo;
}

function setPlaying(p) {
  playing = p && n > 1;
  playBtn.textContent = playing ? 'Pause' : 'Play';
  if (playing && current >= n - 1) { simTime = times[0]; show(0); }
  simTime = times[current];
  last = performance.now();
}

let last = performance.now();
function tick(now) {
  const dt = Math.min(0.1, (now - last) / 1000);
  last = now;
  if (playing) {
    simTime += dt * Number(speed.value);
    const i = indexAt(simTime);
    if (i !== current) show(i);
    if (i >= n - 1) setPlaying(false);
  } else {
    view.render();
  }
  requestAnimationFrame(tick);
}

slider.addEventListener('input', () => { show(Number(slider.value)); simTime = times[current]; });
playBtn.addEventListener('click', () => setPlaying(!playing));
document.getElementById('follow').addEventListener('change', (e) => { view.follow = e.target.checked; });
window.addEventListener('keydown', (e) => {
  if (e.key === 'k' || e.key === ' ') { setPlaying(!playing); e.preventDefault(); }
  if (e.key === 'ArrowRight') show(current + 1);
  if (e.key === 'ArrowLeft') show(current - 1);
});
new ResizeObserver(() => show(current)).observe(document.getElementById('side'));

// `#t=SECONDS` in the address opens the replay at that time.
const startAt = /(?:^#|&)t=([0-9.]+)/.exec(location.hash);
if (n > 0) show(startAt ? indexAt(Number(startAt[1])) : 0);
requestAnimationFrame(tick);
// For the browser tests and for scripting from the console.
window.rcf = {
  ready: n > 0, samples: n, footholds: footholds.length, times,
  show, current: () => current, stats: () => view.stats(),
};
