// Reads auvhunt.trajectory.v1 files into what a panel draws: world-frame
// (x east, y north, z depth down) numbers only, no three.js here.

// The paper's W(X, Y, H, Θ) rectangle as a box spanning the volume's depth
// (geometry/layout.cc, RectToBox), for files written before
// "obstacle_boxes" existed.
function rectToBox(rect, volume) {
  const [x, y, diagonal, aspect] = rect;
  const length = diagonal / Math.sqrt(1 + aspect * aspect);
  const width = aspect * length;
  return [x - 0.5 * length, y - 0.5 * width, volume.min[2],
          x + 0.5 * length, y + 0.5 * width, volume.max[2]];
}

function isNumberArray(a, n) {
  return Array.isArray(a) && a.length >= n && a.slice(0, n).every(Number.isFinite);
}

// The obstacles as [minx, miny, minz, maxx, maxy, maxz] boxes.
export function obstacleBoxes(trajectory) {
  if (Array.isArray(trajectory.obstacle_boxes)) {
    return trajectory.obstacle_boxes.filter((b) => isNumberArray(b, 6));
  }
  const layout = trajectory.layout || {};
  const volume = layout.volume || { min: [0, 0, 0], max: [500, 500, 200] };
  const boxes = [];
  for (const o of layout.obstacles || []) {
    if (isNumberArray(o.rect, 4)) boxes.push(rectToBox(o.rect, volume));
    else if (o.box && isNumberArray(o.box.min, 3) && isNumberArray(o.box.max, 3)) {
      boxes.push([...o.box.min.slice(0, 3), ...o.box.max.slice(0, 3)]);
    }
  }
  return boxes;
}

// The indices (into obstacleBoxes) of the obstacles that move; each frame's
// movingBoxes holds their boxes, in this order.
export function movingObstacles(trajectory) {
  const m = trajectory.moving_obstacles;
  return Array.isArray(m) ? m.filter(Number.isInteger) : [];
}

// The capture rule (docs/model.md#capture-rule-and-termination) with the simulator's defaults.
export function captureRule(trajectory) {
  const c = (trajectory.layout && trajectory.layout.capture) || {};
  return {
    radius: Number.isFinite(c.radius_m) ? c.radius_m : 40,
    maxGapDeg: Number.isFinite(c.max_gap_deg) ? c.max_gap_deg : 120,
    depthMargin: Number.isFinite(c.depth_margin_m) ? c.depth_margin_m : 10,
    gapRule: c.gap_rule !== false,
  };
}

// The largest horizontal bearing gap (deg) of the hunters around the evader
// and the bearings themselves (rad), as sim/rules.cc's LargestBearingGap.
export function bearingGaps(hunters, evader) {
  const bearings = [];
  for (const p of hunters) {
    const dx = p[0] - evader[0];
    const dy = p[1] - evader[1];
    if (Math.hypot(dx, dy) < 1) return { largestDeg: 0, bearings: [], from: 0, to: 0 };
    bearings.push(Math.atan2(dy, dx));
  }
  if (bearings.length === 0) return { largestDeg: 360, bearings, from: 0, to: 2 * Math.PI };
  const sorted = [...bearings].sort((a, b) => a - b);
  let gap = sorted[0] + 2 * Math.PI - sorted[sorted.length - 1];
  let from = sorted[sorted.length - 1];
  for (let i = 1; i < sorted.length; ++i) {
    if (sorted[i] - sorted[i - 1] > gap) {
      gap = sorted[i] - sorted[i - 1];
      from = sorted[i - 1];
    }
  }
  return { largestDeg: (gap * 180) / Math.PI, bearings, from, to: from + gap };
}

// What the capture test sees at one frame.
export function captureStatus(rule, hunters, evader) {
  let farthest = 0;
  let zMin = Infinity;
  let zMax = -Infinity;
  for (const p of hunters) {
    farthest = Math.max(farthest, Math.hypot(p[0] - evader[0], p[1] - evader[1], p[2] - evader[2]));
    zMin = Math.min(zMin, p[2]);
    zMax = Math.max(zMax, p[2]);
  }
  const gaps = bearingGaps(hunters, evader);
  const inRadius = farthest <= rule.radius;
  const inDepth = evader[2] >= zMin - rule.depthMargin && evader[2] <= zMax + rule.depthMargin;
  const gapOk = !rule.gapRule || gaps.largestDeg <= rule.maxGapDeg + 1e-7;
  return { farthest, gaps, inRadius, inDepth, gapOk, captured: inRadius && inDepth && gapOk };
}

// One panel's frames as plain arrays; `frames[k].sonar` etc. are null when
// the file does not carry them.
export function readFrames(trajectory) {
  const frames = [];
  for (const f of trajectory.frames) {
    frames.push({
      t: Number.isFinite(f.t) ? f.t : frames.length,
      hunters: f.hunters.map((h) => ({ position: h.slice(0, 3), heading: h[3] })),
      evader: f.evader.slice(0, 3),
      sonar: Array.isArray(f.sonar) ? f.sonar : null,
      ages: Array.isArray(f.information_ages) ? f.information_ages : null,
      rewardTerms: Array.isArray(f.reward_terms) ? f.reward_terms : null,
      movingBoxes: Array.isArray(f.moving_boxes) ? f.moving_boxes : null,
    });
  }
  return frames;
}

// The sonar fan's geometry, with the simulator's defaults (docs/model.md#sensing-sonar).
export function sonarConfig(trajectory) {
  const s = trajectory.sonar_config || {};
  return {
    range: Number.isFinite(s.range_m) ? s.range_m : 50,
    halfFovDeg: Number.isFinite(s.half_fov_deg) ? s.half_fov_deg : 45,
  };
}

// Where each zone's hit lies in the world frame.
export function sonarHits(frame) {
  const hits = [];
  if (!frame.sonar) return hits;
  frame.hunters.forEach((h, i) => {
    const zones = frame.sonar[i];
    if (!Array.isArray(zones)) return;
    for (const z of zones) {
      if (!isNumberArray(z, 3) || !z[2]) continue;
      const a = h.heading + z[0];
      hits.push([h.position[0] + z[1] * Math.cos(a), h.position[1] + z[1] * Math.sin(a), h.position[2]]);
    }
  });
  return hits;
}

// The reward preset a trajectory ran under ("reward": paper, shaped, ...;
// docs/model.md#rewards), or null when the file does not name it.
export function rewardPreset(trajectory) {
  const r = trajectory.reward;
  return typeof r === 'string' && r !== '' ? r : null;
}
