// The 3D view shared by the replay and the live page (rcf-lab, src/view). World axes are the
// simulator's: z up, x forward at the start. A sample is a run of f32s laid out as scene.layout.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const COLORS = {
  sky: 0xdde6ee, ground: 0xc9d2c0, box: 0x9c8d78, trunk: 0x8a8f98, left: 0x3f6fb5, right: 0xb5543f,
  foot: 0x202020, force: 0x2e9e44, push: 0xd03030, path: 0x3050c0, foothold: 0xc020c0, nose: 0xf0c000,
};
const FORCE_SCALE = 0.0015; // m per N of foot force
const PUSH_SCALE = 0.004; // m per N of push

// World position of a point `p` fixed on body `b` in sample `f` at offset `o`.
function bodyPoint(layout, f, o, b, p) {
  const k = o + layout.bodies + 7 * b;
  const v = new THREE.Vector3(p[0], p[1], p[2]);
  v.applyQuaternion(new THREE.Quaternion(f[k + 3], f[k + 4], f[k + 5], f[k + 6]));
  return v.add(new THREE.Vector3(f[k], f[k + 1], f[k + 2]));
}

// The side of a body from its name (`lf_…`, `rh_…`): 'left', 'right' or 'trunk'.
function sideOf(name) {
  if (/^l[fh]_/.test(name)) return 'left';
  if (/^r[fh]_/.test(name)) return 'right';
  return 'trunk';
}

// The primitive of a scene shape as a mesh in its body frame.
function shapeMesh(s, color) {
  let g;
  if (s.kind === 'box') g = new THREE.BoxGeometry(s.size[0], s.size[1], s.size[2]);
  else if (s.kind === 'sphere') g = new THREE.SphereGeometry(s.size[0], 20, 14);
  else if (s.kind === 'cylinder') g = new THREE.CylinderGeometry(s.size[0], s.size[0], s.size[1], 20).rotateX(Math.PI / 2);
  else g = new THREE.CapsuleGeometry(s.size[0], s.size[1], 4, 16).rotateX(Math.PI / 2);
  const m = new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color, roughness: 0.6, metalness: 0.1 }));
  m.position.set(s.pos[0], s.pos[1], s.pos[2]);
  m.quaternion.set(s.quat[0], s.quat[1], s.quat[2], s.quat[3]);
  return m;
}

// A cylinder from the origin to `to` (a bone), with a ball at each end.
function boneMesh(to, color) {
  const group = new THREE.Group();
  const d = new THREE.Vector3(to[0], to[1], to[2]);
  const len = d.length();
  const mat = new THREE.MeshStandardMaterial({ color, roughness: 0.6 });
  if (len > 1e-6) {
    const c = new THREE.Mesh(new THREE.CylinderGeometry(0.022, 0.022, len, 16), mat);
    c.position.copy(d.clone().multiplyScalar(0.5));
    c.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.clone().normalize());
    group.add(c);
  }
  for (const p of [new THREE.Vector3(), d]) {
    const ball = new THREE.Mesh(new THREE.SphereGeometry(0.032, 16, 12), mat);
    ball.position.copy(p);
    group.add(ball);
  }
  return group;
}

// The ground of `t` (scene.terrain) as a group of meshes.
function terrainGroup(t) {
  const group = new THREE.Group();
  const mat = new THREE.MeshStandardMaterial({ color: COLORS.ground, roughness: 0.95 });
  // A 0.5 m checkerboard on the planes, so that motion over the ground reads.
  const c = document.createElement('canvas');
  c.width = c.height = 64;
  const g2 = c.getContext('2d');
  g2.fillStyle = '#ffffff'; g2.fillRect(0, 0, 64, 64);
  g2.fillStyle = '#d4d9cc'; g2.fillRect(0, 0, 32, 32); g2.fillRect(32, 32, 32, 32);
  const tex = new THREE.CanvasTexture(c);
  tex.wrapS = tex.wrapT = THREE.RepeatWrapping;
  tex.repeat.set(60, 60);
  tex.colorSpace = THREE.SRGBColorSpace;
  const checker = new THREE.MeshStandardMaterial({ color: COLORS.ground, map: tex, roughness: 0.95 });
  const plane = (h) => {
    const m = new THREE.Mesh(new THREE.PlaneGeometry(60, 60), checker);
    m.position.z = h;
    return m;
  };
  if (t.kind === 'flat') {
    group.add(plane(t.height));
  } else if (t.kind === 'incline') {
    const n = new THREE.Vector3(t.normal[0], t.normal[1], t.normal[2]).normalize();
    const tilt = new THREE.Group();
    tilt.add(plane(0));
    tilt.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), n);
    // The plane through (0, 0, height) with normal n: n·(p - (0,0,h)) = 0.
    tilt.position.set(0, 0, t.height);
    group.add(tilt);
  } else if (t.kind === 'boxes') {
    group.add(plane(t.base));
    const bm = new THREE.MeshStandardMaterial({ color: COLORS.box, roughness: 0.8 });
    for (const [a, b] of t.boxes) {
      const m = new THREE.Mesh(new THREE.BoxGeometry(b[0] - a[0], b[1] - a[1], b[2] - a[2]), bm);
      m.position.set((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2);
      group.add(m);
    }
  } else if (t.kind === 'heightfield') {
    const g = new THREE.BufferGeometry();
    const pos = new Float32Array(3 * t.nx * t.ny);
    for (let iy = 0; iy < t.ny; iy++) for (let ix = 0; ix < t.nx; ix++) {
      const k = ix + t.nx * iy;
      pos.set([t.x0 + ix * t.cell, t.y0 + iy * t.cell, t.heights[k]], 3 * k);
    }
    const idx = [];
    for (let iy = 0; iy + 1 < t.ny; iy++) for (let ix = 0; ix + 1 < t.nx; ix++) {
      const a = ix + t.nx * iy, b = a + 1, c = a + t.nx, d = c + 1;
      idx.push(a, b, d, a, d, c);
    }
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setIndex(idx);
    g.computeVertexNormals();
    group.add(new THREE.Mesh(g, mat));
  }
  return group;
}

// An arrow with its tip at `tip` coming from direction `dir` (pushes), or from `base` along `dir`.
function setArrow(arrow, base, dir, len) {
  if (!(len > 1e-3)) { arrow.visible = false; return; }
  arrow.visible = true;
  arrow.position.copy(base);
  arrow.setDirection(dir);
  arrow.setLength(len, Math.min(0.08, 0.3 * len), Math.min(0.045, 0.17 * len));
}

class RobotView {
  constructor(container, scene) {
    this.container = container;
    this.scene = scene;
    this.layout = scene.layout;
    this.base = scene.base;
    const r = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    r.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(r.domElement);
    this.renderer = r;
    const s = new THREE.Scene();
    s.background = new THREE.Color(COLORS.sky);
    this.three = s;
    const cam = new THREE.PerspectiveCamera(40, 1, 0.05, 300);
    cam.up.set(0, 0, 1);
    cam.position.set(2.0, -3.2, 1.5);
    this.camera = cam;
    this.controls = new OrbitControls(cam, r.domElement);
    this.controls.target.set(0, 0, 0.45);
    this.controls.update();
    const hemi = new THREE.HemisphereLight(0xffffff, 0x667766, 1.8);
    hemi.position.set(0, 0, 1);
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, -2, 6);
    s.add(hemi, sun, terrainGroup(scene.terrain));
    this.bodies = scene.bodies.map(() => { const g = new THREE.Group(); s.add(g); return g; });
    this.meshes = 0;
    const colorOf = (b) => COLORS[sideOf(scene.bodies[b])];
    for (const sh of scene.shapes) {
      const color = sh.kind === 'sphere' ? COLORS.foot : colorOf(sh.body);
      this.bodies[sh.body].add(shapeMesh(sh, color));
      this.meshes++;
      if (sh.body === this.base && sh.kind === 'box') this.addNose(sh);
    }
    for (const bone of scene.bones) {
      this.bodies[bone.body].add(boneMesh(bone.to, colorOf(bone.body)));
      this.meshes++;
    }
    this.forces = scene.feet.map(() => { const a = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, COLORS.force); s.add(a); return a; });
    this.push = new THREE.ArrowHelper(new THREE.Vector3(0, 1, 0), new THREE.Vector3(), 0.1, COLORS.push);
    s.add(this.push);
    const ringMat = new THREE.MeshBasicMaterial({ color: COLORS.push });
    this.ring = new THREE.Group();
    this.ring.add(new THREE.Mesh(new THREE.TorusGeometry(0.6, 0.014, 8, 64, 1.5 * Math.PI), ringMat));
    const head = new THREE.Mesh(new THREE.ConeGeometry(0.045, 0.12, 16), ringMat);
    head.position.set(0, -0.6, 0); // the arc ends at angle 1.5π: (0, -r); counter-clockwise tangent +x
    head.rotation.z = -Math.PI / 2;
    this.ring.add(head);
    s.add(this.ring);
    this.maxPath = 20000;
    const pg = new THREE.BufferGeometry();
    pg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * this.maxPath), 3));
    pg.setDrawRange(0, 0);
    this.path = new THREE.Line(pg, new THREE.LineBasicMaterial({ color: COLORS.path }));
    this.path.frustumCulled = false;
    s.add(this.path);
    this.maxFootholds = 1024;
    this.footholds = new THREE.InstancedMesh(new THREE.CylinderGeometry(0.045, 0.045, 0.006, 20).rotateX(Math.PI / 2),
      new THREE.MeshBasicMaterial({ color: COLORS.foothold }), this.maxFootholds);
    this.footholds.count = 0;
    this.footholds.frustumCulled = false;
    s.add(this.footholds);
    this.follow = true;
    this.lastBase = null;
    this.trunk = new THREE.Vector3();
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  // A yellow marker on the trunk's front top edge, so that heading reads at a glance.
  addNose(box) {
    const m = new THREE.Mesh(new THREE.BoxGeometry(0.06, box.size[1] * 0.8, 0.02), new THREE.MeshStandardMaterial({ color: COLORS.nose }));
    m.position.set(box.pos[0] + box.size[0] / 2 - 0.03, box.pos[1], box.pos[2] + box.size[2] / 2 + 0.01);
    this.bodies[this.base].add(m);
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  // Poses every body, arrow and the camera (when following) from sample `f` at offset `o`.
  apply(f, o) {
    const L = this.layout;
    this.bodies.forEach((g, b) => {
      const k = o + L.bodies + 7 * b;
      g.position.set(f[k], f[k + 1], f[k + 2]);
      g.quaternion.set(f[k + 3], f[k + 4], f[k + 5], f[k + 6]);
    });
    this.scene.feet.forEach((foot, i) => {
      const k = o + L.foot_force + 3 * i;
      const force = new THREE.Vector3(f[k], f[k + 1], f[k + 2]);
      const len = force.length() * FORCE_SCALE;
      setArrow(this.forces[i], bodyPoint(L, f, o, foot.body, foot.pos), force.normalize(), len);
    });
    const kb = o + L.bodies + 7 * this.base;
    const trunk = new THREE.Vector3(f[kb], f[kb + 1], f[kb + 2]);
    const pf = new THREE.Vector3(f[o + L.push_force], f[o + L.push_force + 1], f[o + L.push_force + 2]);
    // The push arrow points at the trunk's side (outside its box) from where the push comes.
    const plen = pf.length() * PUSH_SCALE;
    const dir = pf.clone().normalize();
    const tip = trunk.clone().sub(dir.clone().multiplyScalar(0.22));
    setArrow(this.push, tip.sub(dir.clone().multiplyScalar(plen)), dir, plen);
    const tz = f[o + L.push_torque + 2];
    this.ring.visible = Math.abs(tz) > 0.5;
    this.ring.position.copy(trunk);
    this.ring.scale.set(1, tz >= 0 ? 1 : -1, 1);
    if (this.follow && this.lastBase) {
      const d = trunk.clone().sub(this.lastBase);
      this.camera.position.add(d);
      this.controls.target.add(d);
      this.controls.update();
    }
    this.lastBase = trunk.clone();
    this.trunk.copy(trunk);
  }

  // The trunk path: points `pts` (flat xyz array) of which the first `n` are drawn.
  setPath(pts, n) {
    const a = this.path.geometry.attributes.position;
    a.array.set(pts.subarray(0, Math.min(pts.length, a.array.length)));
    a.needsUpdate = true;
    this.path.geometry.setDrawRange(0, Math.min(n, this.maxPath));
  }

  // The capture-point footholds: world points of which the first `n` are shown.
  setFootholds(points, n) {
    const m = new THREE.Matrix4();
    const count = Math.min(n, points.length, this.maxFootholds);
    for (let i = 0; i < count; i++) {
      m.makeTranslation(points[i].x, points[i].y, points[i].z + 0.003);
      this.footholds.setMatrixAt(i, m);
    }
    this.footholds.count = count;
    this.footholds.instanceMatrix.needsUpdate = true;
  }

  render() {
    this.renderer.render(this.three, this.camera);
  }

  // For tests: counts, the trunk's world position, and the colour of the pixel where it is drawn.
  stats() {
    this.render();
    const gl = this.renderer.getContext();
    const p = this.trunk.clone().project(this.camera);
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const x = Math.round((p.x + 1) / 2 * w), y = Math.round((p.y + 1) / 2 * h);
    const px = new Uint8Array(4);
    gl.readPixels(x, y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const sky = new THREE.Color(COLORS.sky);
    return {
      bodies: this.bodies.length, meshes: this.meshes, drawCalls: this.renderer.info.render.calls,
      triangles: this.renderer.info.render.triangles, trunk: this.trunk.toArray(),
      trunkPixel: Array.from(px), sky: [sky.r, sky.g, sky.b].map((c) => Math.round(c * 255)),
    };
  }
}

// Small time-series plots on 2D canvases, with a cursor.
class Plot {
  constructor(canvas, title, unit, colors) {
    this.canvas = canvas; this.title = title; this.unit = unit; this.colors = colors;
    this.t = []; this.ys = colors.map(() => []);
  }
  set(t, ys) { this.t = t; this.ys = ys; }
  draw(cursor, tmin, tmax) {
    const c = this.canvas, dpr = window.devicePixelRatio || 1;
    const W = Math.max(1, c.clientWidth), H = Math.max(1, c.clientHeight);
    if (c.width !== W * dpr || c.height !== H * dpr) { c.width = W * dpr; c.height = H * dpr; }
    const g = c.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, W, H);
    const t = this.t;
    if (t.length === 0) return;
    const t0 = tmin ?? t[0], t1 = tmax ?? t[t.length - 1];
    let lo = Infinity, hi = -Infinity;
    for (const y of this.ys) for (let i = 0; i < y.length; i++) if (t[i] >= t0 && Number.isFinite(y[i])) { lo = Math.min(lo, y[i]); hi = Math.max(hi, y[i]); }
    if (!Number.isFinite(lo)) { lo = -1; hi = 1; }
    if (hi - lo < 1e-6) { lo -= 0.5; hi += 0.5; }
    const pad = 0.08 * (hi - lo); lo -= pad; hi += pad;
    const X = (x) => 44 + (W - 50) * (x - t0) / Math.max(1e-9, t1 - t0);
    const Y = (y) => 14 + (H - 28) * (hi - y) / (hi - lo);
    g.strokeStyle = '#ccd'; g.lineWidth = 1; g.strokeRect(44, 14, W - 50, H - 28);
    g.fillStyle = '#333'; g.font = '11px system-ui, sans-serif';
    g.fillText(`${this.title} (${this.unit})`, 46, 11);
    g.fillText(hi.toPrecision(3), 2, 22); g.fillText(lo.toPrecision(3), 2, H - 14);
    g.fillText(`${t0.toFixed(1)} s`, 44, H - 2); g.fillText(`${t1.toFixed(1)} s`, W - 44, H - 2);
    this.ys.forEach((y, s) => {
      g.strokeStyle = this.colors[s]; g.lineWidth = 1.4; g.beginPath();
      let first = true;
      for (let i = 0; i < y.length; i++) {
        if (t[i] < t0 || !Number.isFinite(y[i])) continue;
        if (first) { g.moveTo(X(t[i]), Y(y[i])); first = false; } else g.lineTo(X(t[i]), Y(y[i]));
      }
      g.stroke();
    });
    if (cursor !== undefined) {
      g.strokeStyle = '#e03030'; g.beginPath(); g.moveTo(X(cursor), 14); g.lineTo(X(cursor), H - 14); g.stroke();
    }
  }
}

// The four standard plots: roll, pitch (deg), trunk height (m), forward speed (m/s, with the
// commanded one).
function makePlots() {
  return {
    roll: new Plot(document.getElementById('plot-roll'), 'roll', 'deg', ['#c03030']),
    pitch: new Plot(document.getElementById('plot-pitch'), 'pitch', 'deg', ['#3050c0']),
    height: new Plot(document.getElementById('plot-height'), 'trunk height', 'm', ['#2e9e44']),
    speed: new Plot(document.getElementById('plot-speed'), 'forward speed: measured, commanded', 'm/s', ['#333', '#e0a000']),
  };
}

// The plotted quantities of sample `f` at `o`: roll and pitch (deg), trunk height (m), forward
// speed in the heading frame and the commanded one (m/s).
function plotValues(L, scene, f, o) {
  const yaw = f[o + L.rpy + 2];
  const vx = f[o + L.velocity], vy = f[o + L.velocity + 1];
  const kb = o + L.bodies + 7 * scene.base;
  return {
    roll: f[o + L.rpy] * 180 / Math.PI, pitch: f[o + L.rpy + 1] * 180 / Math.PI, height: f[kb + 2],
    speed: Math.cos(yaw) * vx + Math.sin(yaw) * vy, command: f[o + L.command],
  };
}

// A text block describing sample `f` at `o`.
function describe(L, scene, f, o) {
  const kb = o + L.bodies + 7 * scene.base;
  const deg = (x) => (x * 180 / Math.PI).toFixed(1);
  const feet = scene.feet.map((ft, i) => `${ft.name.slice(0, 2)} ${f[o + L.stance + i] ? 'stance' : 'swing '} fz ${f[o + L.foot_force + 3 * i + 2].toFixed(0).padStart(4)} N dyc ${f[o + L.capture + i].toFixed(3)}`);
  return [
    `t ${f[o + L.time].toFixed(2)} s  status ${scene.statuses[f[o + L.status]] ?? '?'}`,
    `trunk ${f[kb].toFixed(2)}, ${f[kb + 1].toFixed(2)}, ${f[kb + 2].toFixed(3)} m`,
    `roll ${deg(f[o + L.rpy])}°  pitch ${deg(f[o + L.rpy + 1])}°  yaw ${deg(f[o + L.rpy + 2])}°`,
    `command vx ${f[o + L.command].toFixed(2)} vy ${f[o + L.command + 1].toFixed(2)} m/s, yaw ${f[o + L.command + 2].toFixed(2)} rad/s`,
    `push ${Math.hypot(f[o + L.push_force], f[o + L.push_force + 1], f[o + L.push_force + 2]).toFixed(0)} N, ${f[o + L.push_torque + 2].toFixed(0)} N·m`,
    ...feet,
  ].join('\n');
}
