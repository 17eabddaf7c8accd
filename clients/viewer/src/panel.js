// One trajectory's 3D view: the volume, the obstacles, the vehicles with
// their trails, the sonar fans and hits, the capture ring and bearing gaps.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import {
  captureRule, captureStatus, movingObstacles, obstacleBoxes, readFrames, sonarConfig, sonarHits,
} from './scene_data.js';

// The plotting tool's colours (clients/plot/auvhunt_plot.py).
// Hunters are named A, B, C, ... as `auvhunt plot` names them.
export function hunterName(i) {
  return i < 26 ? String.fromCharCode(65 + i) : `H${i + 1}`;
}

const HUNTER_COLOURS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#17becf', '#8c564b',
  '#e377c2', '#bcbd22', '#7f7f7f', '#393b79', '#637939', '#8c6d31'];
const EVADER_COLOUR = '#d62728';

// How large the vehicles are drawn, in units of the volume's extent / 120
// (at least 1.5 m; 4.2 m in a 500 m volume): a hunter's cone is 3.5 units
// long and 2 wide, the evader's sphere 2.8 units across. The default stands
// out at the starting camera; "small" crowds less where they gather, as at
// a capture.
export const VEHICLE_SIZES = Object.freeze({ small: 1, medium: 2.5, large: 4 });
export const DEFAULT_VEHICLE_SIZE = 'medium';

// The world frame is x east, y north, z depth down; three.js draws y up, so
// east stays +x, up is -depth and north is -z (what the eye expects).
function toView(p) { return new THREE.Vector3(p[0], -p[2], -p[1]); }
function fromView(v) { return [v.x, -v.z, -v.y]; }

function lineOf(points, colour, opacity = 1) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  const material = new THREE.LineBasicMaterial({ color: colour, transparent: opacity < 1, opacity });
  return new THREE.Line(geometry, material);
}

function fanGeometry(range, halfFov) {
  const points = [new THREE.Vector3(0, 0, 0)];
  const segments = 24;
  for (let k = 0; k <= segments; ++k) {
    const a = -halfFov + (2 * halfFov * k) / segments;
    points.push(new THREE.Vector3(range * Math.cos(a), 0, -range * Math.sin(a)));
  }
  const index = [];
  for (let k = 1; k <= segments; ++k) index.push(0, k, k + 1);
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  geometry.setIndex(index);
  return geometry;
}

export class Panel {
  // `entry` is {label, source, trajectory}; `host` the element to fill.
  constructor(entry, host, rendererOptions = {}) {
    this.label = entry.label;
    this.source = entry.source;
    this.trajectory = entry.trajectory;
    this.frames = readFrames(entry.trajectory);
    this.rule = captureRule(entry.trajectory);
    this.sonar = sonarConfig(entry.trajectory);
    this.boxes = obstacleBoxes(entry.trajectory);
    this.moving = movingObstacles(entry.trajectory);
    this.numHunters = this.frames[0].hunters.length;
    this.frameIndex = 0;

    this.element = document.createElement('div');
    this.element.className = 'panel';
    host.appendChild(this.element);
    this.title = document.createElement('div');
    this.title.className = 'panel-title';
    this.element.appendChild(this.title);
    this.canvasHost = document.createElement('div');
    this.canvasHost.className = 'canvas-host';
    this.element.appendChild(this.canvasHost);
    this.info = document.createElement('div');
    this.info.className = 'panel-info';
    this.element.appendChild(this.info);

    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true, ...rendererOptions });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.canvasHost.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color('#f4f7fb');
    this.camera = new THREE.PerspectiveCamera(45, 1, 1, 20000);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.buildScene();
    this.setVehicleSize(DEFAULT_VEHICLE_SIZE);
    this.resetCamera(false);
    this.writeTitle();
  }

  buildScene() {
    const volume = (this.trajectory.layout && this.trajectory.layout.volume) ||
      { min: [0, 0, 0], max: [500, 500, 200] };
    this.volume = volume;
    this.scene.add(new THREE.AmbientLight('#ffffff', 1.6));
    const sun = new THREE.DirectionalLight('#ffffff', 1.4);
    sun.position.set(0.3, 1, 0.5);
    this.scene.add(sun);

    const lo = toView(volume.min);
    const hi = toView(volume.max);
    const size = new THREE.Vector3().subVectors(hi, lo);
    const box = new THREE.Box3().setFromPoints([lo, hi]);
    this.centre = box.getCenter(new THREE.Vector3());
    this.extent = Math.max(Math.abs(size.x), Math.abs(size.y), Math.abs(size.z));
    const edges = new THREE.LineSegments(
      new THREE.EdgesGeometry(new THREE.BoxGeometry(Math.abs(size.x), Math.abs(size.y), Math.abs(size.z))),
      new THREE.LineBasicMaterial({ color: '#7a8799' }));
    edges.position.copy(this.centre);
    edges.userData.kind = 'volume';
    this.scene.add(edges);
    const seabed = new THREE.GridHelper(Math.max(Math.abs(size.x), Math.abs(size.z)), 10, '#b8c2cf', '#d8dee6');
    seabed.position.set(this.centre.x, box.min.y, this.centre.z);
    this.scene.add(seabed);

    const obstacleMaterial = new THREE.MeshStandardMaterial({
      color: '#8a96a8', transparent: true, opacity: 0.45, depthWrite: false });
    const obstacleEdges = new THREE.LineBasicMaterial({ color: '#4b5563' });
    const movingMaterial = new THREE.MeshStandardMaterial({
      color: '#c2410c', transparent: true, opacity: 0.45, depthWrite: false });
    this.obstacleMeshes = [];
    this.boxes.forEach((b, index) => {
      const moves = this.moving.includes(index);
      const a = toView(b.slice(0, 3));
      const c = toView(b.slice(3, 6));
      const bb = new THREE.Box3().setFromPoints([a, c]);
      const dims = bb.getSize(new THREE.Vector3());
      const geometry = new THREE.BoxGeometry(dims.x, dims.y, dims.z);
      const mesh = new THREE.Mesh(geometry, moves ? movingMaterial : obstacleMaterial);
      mesh.position.copy(bb.getCenter(new THREE.Vector3()));
      mesh.userData.kind = 'obstacle';
      mesh.userData.moving = moves;
      this.scene.add(mesh);
      const outline = new THREE.LineSegments(new THREE.EdgesGeometry(geometry), obstacleEdges);
      outline.position.copy(mesh.position);
      this.scene.add(outline);
      this.obstacleMeshes.push({ mesh, outline });
    });

    const scale = Math.max(this.extent / 120, 1.5);
    this.vehicleUnit = scale;
    this.hunterMeshes = [];
    this.trails = [];
    this.fans = [];
    const fan = fanGeometry(this.sonar.range, (this.sonar.halfFovDeg * Math.PI) / 180);
    for (let i = 0; i < this.numHunters; ++i) {
      const colour = HUNTER_COLOURS[i % HUNTER_COLOURS.length];
      const body = new THREE.Mesh(new THREE.ConeGeometry(1, 3.5, 12),
        new THREE.MeshStandardMaterial({ color: colour }));
      body.rotation.z = -Math.PI / 2;  // the cone points along local +x, the heading
      const hunter = new THREE.Group();
      hunter.add(body);
      hunter.userData.kind = 'hunter';
      this.scene.add(hunter);
      this.hunterMeshes.push(hunter);
      this.trails.push(this.trailOf((f) => f.hunters[i].position, colour));
      const fanMesh = new THREE.Mesh(fan, new THREE.MeshBasicMaterial({
        color: colour, transparent: true, opacity: 0.13, side: THREE.DoubleSide, depthWrite: false }));
      fanMesh.userData.kind = 'sonar-fan';
      fanMesh.visible = false;
      this.scene.add(fanMesh);
      this.fans.push(fanMesh);
    }
    this.evaderMesh = new THREE.Mesh(new THREE.SphereGeometry(1.4, 16, 12),
      new THREE.MeshStandardMaterial({ color: EVADER_COLOUR }));
    this.evaderMesh.userData.kind = 'evader';
    this.scene.add(this.evaderMesh);
    this.evaderTrail = this.trailOf((f) => f.evader, EVADER_COLOUR);

    const hitCapacity = this.numHunters * 6;
    const hitGeometry = new THREE.BufferGeometry();
    hitGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * hitCapacity), 3));
    this.hitPoints = new THREE.Points(hitGeometry, new THREE.PointsMaterial({ color: '#111827', size: 1.6 * scale }));
    this.hitPoints.userData.kind = 'sonar-hits';
    this.hitPoints.frustumCulled = false;
    this.scene.add(this.hitPoints);

    const ring = [];
    for (let k = 0; k <= 64; ++k) {
      const a = (2 * Math.PI * k) / 64;
      ring.push(new THREE.Vector3(this.rule.radius * Math.cos(a), 0, -this.rule.radius * Math.sin(a)));
    }
    this.ring = lineOf(ring, '#16a34a');
    this.ring.userData.kind = 'capture-ring';
    this.scene.add(this.ring);
    const spokes = new THREE.BufferGeometry();
    spokes.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6 * this.numHunters), 3));
    this.spokes = new THREE.LineSegments(spokes, new THREE.LineBasicMaterial({ color: '#64748b' }));
    this.spokes.frustumCulled = false;
    this.scene.add(this.spokes);
    const gap = new THREE.BufferGeometry();
    gap.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * 34), 3));
    this.gapArc = new THREE.Line(gap, new THREE.LineBasicMaterial({ color: '#dc2626' }));
    this.gapArc.frustumCulled = false;
    this.scene.add(this.gapArc);
  }

  trailOf(pick, colour) {
    const positions = new Float32Array(3 * this.frames.length);
    this.frames.forEach((f, k) => toView(pick(f)).toArray(positions, 3 * k));
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colour }));
    line.frustumCulled = false;
    line.userData.kind = 'trail';
    this.scene.add(line);
    return line;
  }

  writeTitle() {
    const t = this.trajectory;
    const outcome = t.outcome || 'unknown';
    this.title.innerHTML = '';
    const name = document.createElement('strong');
    name.textContent = this.label;
    const details = document.createElement('span');
    details.textContent = ` — ${t.scenario || 'unnamed layout'}, seed ${t.seed ?? '?'}: ` +
      `${outcome} after ${t.steps ?? this.frames.length - 1} steps`;
    details.className = outcome === 'capture' ? 'outcome-capture' : 'outcome-other';
    this.title.append(name, details);
  }

  // Draws the vehicles at one of VEHICLE_SIZES.
  setVehicleSize(name) {
    const size = this.vehicleUnit * VEHICLE_SIZES[name];
    this.vehicleSize = name;
    this.hunterMeshes.forEach((m) => m.scale.setScalar(size));
    this.evaderMesh.scale.setScalar(size);
  }

  // How many pixels of the canvas an object spans at the current camera
  // (the larger side of its bounding box's outline on screen).
  spanOnScreen(object) {
    this.camera.updateMatrixWorld();
    object.updateMatrixWorld(true);
    const box = new THREE.Box3().setFromObject(object);
    const lo = new THREE.Vector2(Infinity, Infinity);
    const hi = new THREE.Vector2(-Infinity, -Infinity);
    for (let k = 0; k < 8; ++k) {
      const corner = new THREE.Vector3(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y,
        k & 4 ? box.max.z : box.min.z).project(this.camera);
      lo.min(new THREE.Vector2(corner.x, corner.y));
      hi.max(new THREE.Vector2(corner.x, corner.y));
    }
    const w = this.canvasHost.clientWidth;
    const h = this.canvasHost.clientHeight;
    return Math.max(((hi.x - lo.x) * w) / 2, ((hi.y - lo.y) * h) / 2);
  }

  // Shows frame `step` (clamped to this trajectory's last frame).
  show(step) {
    const k = Math.max(0, Math.min(step, this.frames.length - 1));
    this.frameIndex = k;
    const frame = this.frames[k];
    frame.hunters.forEach((h, i) => {
      const mesh = this.hunterMeshes[i];
      mesh.position.copy(toView(h.position));
      mesh.rotation.y = h.heading;
      const fan = this.fans[i];
      fan.visible = frame.sonar !== null;
      fan.position.copy(mesh.position);
      fan.rotation.y = h.heading;
    });
    this.trails.forEach((t) => t.geometry.setDrawRange(0, k + 1));
    this.evaderTrail.geometry.setDrawRange(0, k + 1);
    this.evaderMesh.position.copy(toView(frame.evader));
    if (frame.movingBoxes) this.moveObstacles(frame.movingBoxes);

    const hits = sonarHits(frame);
    const hitArray = this.hitPoints.geometry.attributes.position;
    hits.slice(0, hitArray.count).forEach((p, j) => toView(p).toArray(hitArray.array, 3 * j));
    hitArray.needsUpdate = true;
    this.hitPoints.geometry.setDrawRange(0, Math.min(hits.length, hitArray.count));
    this.hitCount = Math.min(hits.length, hitArray.count);

    const positions = frame.hunters.map((h) => h.position);
    const status = captureStatus(this.rule, positions, frame.evader);
    this.status = status;
    this.drawCaptureGeometry(frame, status);
    this.writeInfo(frame, status);
  }

  // Puts each moving obstacle where the frame has it.
  moveObstacles(boxes) {
    this.moving.forEach((index, j) => {
      const b = boxes[j];
      const meshes = this.obstacleMeshes[index];
      if (!meshes || !Array.isArray(b) || b.length < 6) return;
      const centre = new THREE.Box3()
        .setFromPoints([toView(b.slice(0, 3)), toView(b.slice(3, 6))])
        .getCenter(new THREE.Vector3());
      meshes.mesh.position.copy(centre);
      meshes.outline.position.copy(centre);
    });
  }

  drawCaptureGeometry(frame, status) {
    const e = frame.evader;
    this.ring.position.copy(toView(e));
    this.ring.material.color.set(status.inRadius ? '#16a34a' : '#94a3b8');
    const spokes = this.spokes.geometry.attributes.position;
    frame.hunters.forEach((h, i) => {
      toView(e).toArray(spokes.array, 6 * i);
      toView([h.position[0], h.position[1], e[2]]).toArray(spokes.array, 6 * i + 3);
    });
    spokes.needsUpdate = true;
    const arc = this.gapArc.geometry.attributes.position;
    const { from, to } = status.gaps;
    const r = 0.6 * this.rule.radius;
    for (let k = 0; k <= 31; ++k) {
      const a = from + ((to - from) * k) / 31;
      toView([e[0] + r * Math.cos(a), e[1] + r * Math.sin(a), e[2]]).toArray(arc.array, 3 * (k + 1));
    }
    toView(e).toArray(arc.array, 0);
    toView(e).toArray(arc.array, 3 * 33);
    arc.needsUpdate = true;
    this.gapArc.material.color.set(status.gapOk ? '#16a34a' : '#dc2626');
  }

  writeInfo(frame, status) {
    const t = this.trajectory;
    const dt = Number.isFinite(t.dt) ? t.dt : 1;
    const last = this.frames.length - 1;
    const lines = [];
    lines.push(`step ${frame.t} of ${this.frames[last].t} (t = ${(frame.t * dt).toFixed(1)} s)` +
      (this.frameIndex === last ? ` — ${t.outcome || 'ended'}` : ''));
    lines.push(`farthest hunter ${status.farthest.toFixed(1)} m (capture radius ${this.rule.radius} m), ` +
      `largest bearing gap ${status.gaps.largestDeg.toFixed(0)}° (limit ${this.rule.maxGapDeg}°)` +
      `${status.inDepth ? '' : ', evader outside the depth band'}`);
    const names = t.reward_term_names || [];
    let table = '<table><tr><th>hunter</th><th>to evader (m)</th><th>sonar nearest (m)</th><th>news age (steps)</th>';
    for (const n of names) table += `<th>${n}</th>`;
    table += '</tr>';
    frame.hunters.forEach((h, i) => {
      const d = Math.hypot(h.position[0] - frame.evader[0], h.position[1] - frame.evader[1],
        h.position[2] - frame.evader[2]);
      let nearest = '–';
      if (frame.sonar && Array.isArray(frame.sonar[i])) {
        nearest = Math.min(...frame.sonar[i].map((z) => z[1])).toFixed(1);
      }
      const ages = frame.ages && Array.isArray(frame.ages[i]) ? frame.ages[i].join(' ') : '–';
      const colour = HUNTER_COLOURS[i % HUNTER_COLOURS.length];
      table += `<tr><td><span class="swatch" style="background:${colour}"></span>${hunterName(i)}</td>` +
        `<td>${d.toFixed(1)}</td><td>${nearest}</td><td>${ages}</td>`;
      for (let k = 0; k < names.length; ++k) {
        const v = frame.rewardTerms && Array.isArray(frame.rewardTerms[i]) ? frame.rewardTerms[i][k] : null;
        table += `<td>${Number.isFinite(v) ? v.toFixed(3) : '–'}</td>`;
      }
      table += '</tr>';
    });
    table += '</table>';
    const text = lines.map((l) => `<div>${l.replace(/</g, '&lt;')}</div>`).join('');
    this.info.innerHTML = text + table +
      (frame.sonar === null ? '<div class="note">This file carries no sonar readings (written before they were recorded).</div>' : '');
  }

  // Camera: the 3D view from the south-east, or straight down with north up.
  resetCamera(topView) {
    const c = this.centre;
    const d = this.extent;
    if (topView) this.camera.position.set(c.x, c.y + 1.9 * d, c.z + 0.001 * d);
    else this.camera.position.set(c.x + 0.5 * d, c.y + 0.7 * d, c.z + 1.15 * d);
    this.controls.target.copy(c);
    this.controls.update();
  }

  resize() {
    const w = Math.max(this.canvasHost.clientWidth, 50);
    const h = Math.max(this.canvasHost.clientHeight, 50);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  render() { this.renderer.render(this.scene, this.camera); }

  // Copies another panel's camera (panels move together).
  followCamera(other) {
    this.camera.position.copy(other.camera.position);
    this.camera.quaternion.copy(other.camera.quaternion);
    this.controls.target.copy(other.controls.target);
  }

  // What the page's read-only state reports of this panel, read off the scene.
  snapshot() {
    const count = (kind) => this.scene.children.filter((o) => o.userData.kind === kind).length;
    return {
      label: this.label,
      source: this.source,
      scenario: this.trajectory.scenario || null,
      outcome: this.trajectory.outcome || null,
      frames: this.frames.length,
      frame: this.frameIndex,
      hunters: count('hunter'),
      obstacles: count('obstacle'),
      movingObstacleCentres: this.moving.map((i) => fromView(this.obstacleMeshes[i].mesh.position)),
      sonarFansShown: this.fans.filter((f) => f.visible).length,
      sonarHits: this.hitCount,
      hunterPositions: this.hunterMeshes.map((m) => fromView(m.position)),
      evader: fromView(this.evaderMesh.position),
      farthestHunter: this.status.farthest,
      largestGapDeg: this.status.gaps.largestDeg,
      captureTestPasses: this.status.captured,
      vehicleSize: this.vehicleSize,
      // On screen, in pixels: the smallest hunter and the evader.
      vehicleSpanPx: {
        hunter: Math.min(...this.hunterMeshes.map((m) => this.spanOnScreen(m))),
        evader: this.spanOnScreen(this.evaderMesh),
      },
    };
  }
}

