// The episode viewer of `tactex view` (docs/viewer.md): one episode, step by step. Step 0 is
// the prior; step s (1..N) is the world and the belief after the episode's s-th action.
// Reads the episode JSON from the page's <script id="episode">; three.js (r111, global THREE)
// and its OrbitControls are inlined before this script. Nothing is fetched.
(function() {
'use strict';

const EPISODE = JSON.parse(document.getElementById('episode').textContent);
const VIEW = EPISODE.view;
const STEPS = EPISODE.steps;
const NUM_STEPS = STEPS.length;
const DEG = Math.PI / 180;

// Colours: one per sensor (by its index), the objects, the paths.
const SENSOR_COLOURS = [
  '#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#42d4f4', '#f032e6', '#9a6324', '#469990',
  '#800000', '#808000', '#000075'
];
const TRUTH_COLOUR = '#d9a441';
const ESTIMATE_COLOUR = '#1e8449';
const ARM_PATH_COLOUR = '#2c3e50';
const FINGER_PATH_COLOUR = '#7b8a8b';
const RISK_COLOUR = '#c0392b';
const ENTROPY_COLOUR = '#2e6fb7';
const HAND_OPACITY = 0.45;

function sensorColour(index) {
  return SENSOR_COLOURS[index % SENSOR_COLOURS.length];
}

function escapeHtml(text) {
  return String(text).replace(
      /[&<>"']/g,
      (c) => ({'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', '\'': '&#39;'}[c]));
}

// θ in degrees, moved by whole turns to lie within 180° of `reference`.
function unwrapDeg(theta, reference) {
  return reference + ((((theta - reference) % 360) + 540) % 360) - 180;
}

function poseText(pose) {
  return '(' + (100 * pose.x).toFixed(1) + ' cm, ' + (100 * pose.y).toFixed(1) + ' cm, ' +
      pose.theta_deg.toFixed(1) + '°)';
}

// What step s shows.
function truthAt(s) {
  return s === 0 ? EPISODE.true_pose : STEPS[s - 1].object_after;
}
function estimateAt(s) {
  return s === 0 ? EPISODE.prior.mean : STEPS[s - 1].map;
}
function beliefAt(s) {
  return s === 0 ? VIEW.prior : VIEW.steps[s - 1].belief;
}
function motionsAt(s) {
  return s === 0 ? [] : VIEW.steps[s - 1].motions;
}

// ---- The 3D scene ------------------------------------------------------------------------

const sceneElement = document.getElementById('scene');
const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setClearColor(new THREE.Color('#e9edf2'));
sceneElement.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 0.75));
const sun = new THREE.DirectionalLight(0xffffff, 0.6);
sun.position.set(0.6, -0.9, 1.6);
scene.add(sun);

// The object's mesh, in its own frame (z up, resting on z = 0).
const meshGeometry = new THREE.BufferGeometry();
meshGeometry.setAttribute(
    'position', new THREE.Float32BufferAttribute(VIEW.object_mesh.vertices, 3));
meshGeometry.setIndex(VIEW.object_mesh.triangles);
meshGeometry.computeVertexNormals();
meshGeometry.computeBoundingBox();
const bounds = meshGeometry.boundingBox;
const objectSize =
    Math.max(bounds.max.x - bounds.min.x, bounds.max.y - bounds.min.y, bounds.max.z - bounds.min.z);

const truthObject = new THREE.Mesh(meshGeometry, new THREE.MeshStandardMaterial({
  color: TRUTH_COLOUR,
  flatShading: true,
  roughness: 0.75,
  metalness: 0.0,
  polygonOffset: true,
  polygonOffsetFactor: 1,
  polygonOffsetUnits: 1
}));
scene.add(truthObject);
const estimateObject = new THREE.Group();
estimateObject.add(new THREE.Mesh(
    meshGeometry,
    new THREE.MeshBasicMaterial(
        {color: ESTIMATE_COLOUR, transparent: true, opacity: 0.18, depthWrite: false})));
estimateObject.add(new THREE.LineSegments(
    // Its edges only where faces meet at 20° or more: the outline, not every triangle.
    new THREE.EdgesGeometry(meshGeometry, 20),
    new THREE.LineBasicMaterial({color: ESTIMATE_COLOUR, transparent: true, opacity: 0.8})));
scene.add(estimateObject);

function placeOnTable(object, pose) {
  object.position.set(pose.x, pose.y, 0);
  object.rotation.set(0, 0, pose.theta_deg * DEG);
}

// The table: its top is z = 0, around the prior's mean, with a 5 cm grid.
const centre = EPISODE.prior.mean;
const table = new THREE.Mesh(
    new THREE.BoxBufferGeometry(1.2, 1.2, 0.02), new THREE.MeshLambertMaterial({color: '#eef0f3'}));
table.position.set(centre.x, centre.y, -0.0101);
scene.add(table);
const grid = new THREE.GridHelper(1.2, 24, 0xaab1ba, 0xc9ced5);
grid.rotation.x = Math.PI / 2;
grid.position.set(centre.x, centre.y, 0.0003);
scene.add(grid);

// The hand: one group per link, holding that link's geoms in the link's frame.
function poseOf(object, pose) {
  object.position.set(pose[0], pose[1], pose[2]);
  object.quaternion.set(pose[4], pose[5], pose[6], pose[3]);
}

function geomMesh(geom, material) {
  const s = geom.size;
  let geometry;
  if (geom.shape === 'box') {
    geometry = new THREE.BoxBufferGeometry(2 * s[0], 2 * s[1], 2 * s[2]);
  } else if (geom.shape === 'sphere') {
    geometry = new THREE.SphereBufferGeometry(s[0], 20, 14);
  } else if (geom.shape === 'cylinder') {
    // three.js cylinders lie along y; MuJoCo's along z.
    geometry = new THREE.CylinderBufferGeometry(s[0], s[0], 2 * s[1], 28);
    geometry.rotateX(Math.PI / 2);
  } else {  // capsule
    const group = new THREE.Group();
    const tube = new THREE.CylinderBufferGeometry(s[0], s[0], 2 * s[1], 28);
    tube.rotateX(Math.PI / 2);
    group.add(new THREE.Mesh(tube, material));
    for (const z of [-s[1], s[1]]) {
      const cap = new THREE.Mesh(new THREE.SphereBufferGeometry(s[0], 20, 14), material);
      cap.position.z = z;
      group.add(cap);
    }
    poseOf(group, geom.pose);
    return group;
  }
  const mesh = new THREE.Mesh(geometry, material);
  poseOf(mesh, geom.pose);
  return mesh;
}

const hand = new THREE.Group();
const linkGroups = VIEW.hand.links.map(() => {
  const group = new THREE.Group();
  hand.add(group);
  return group;
});
for (const geom of VIEW.hand.geoms) {
  const rgba = geom.rgba;
  // See-through, so that the object and the contacts behind the hand stay in view.
  const material = new THREE.MeshStandardMaterial({
    color: new THREE.Color(rgba[0], rgba[1], rgba[2]),
    roughness: 0.6,
    metalness: 0.1,
    transparent: true,
    opacity: HAND_OPACITY * rgba[3],
    depthWrite: false
  });
  linkGroups[geom.link].add(geomMesh(geom, material));
}
scene.add(hand);

// What changes with the step: swept paths, contact points and normals.
let stepObjects = new THREE.Group();
scene.add(stepObjects);

function disposeTree(object) {
  object.traverse((child) => {
    if (child.geometry) child.geometry.dispose();
    if (child.material) child.material.dispose();
  });
}

function pathLine(points, colour) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(points.flat(), 3));
  return new THREE.Line(geometry, new THREE.LineBasicMaterial({color: colour}));
}

function buildStepObjects(s) {
  scene.remove(stepObjects);
  disposeTree(stepObjects);
  stepObjects = new THREE.Group();
  const arrowLength = Math.max(0.03, 0.25 * objectSize);
  for (const motion of motionsAt(s)) {
    if (motion.path.length >= 2) {
      stepObjects.add(
          pathLine(motion.path, motion.motion === 'arm' ? ARM_PATH_COLOUR : FINGER_PATH_COLOUR));
    }
    for (const contact of motion.contacts) {
      const colour = new THREE.Color(sensorColour(contact.sensor));
      const dot = new THREE.Mesh(
          new THREE.SphereBufferGeometry(0.005, 16, 12),
          new THREE.MeshBasicMaterial({color: colour}));
      dot.position.fromArray(contact.location);
      stepObjects.add(dot);
      const normal = new THREE.Vector3().fromArray(contact.normal).normalize();
      stepObjects.add(new THREE.ArrowHelper(
          normal, dot.position, arrowLength, colour.getHex(), 0.3 * arrowLength,
          0.15 * arrowLength));
    }
  }
  scene.add(stepObjects);
}

function placeHand(s) {
  const motions = motionsAt(s);
  hand.visible = motions.length > 0;
  if (!hand.visible) return;
  // Where the action left the hand: the stop of its last motion (every finger closed).
  const links = motions[motions.length - 1].stop_links;
  links.forEach((pose, i) => poseOf(linkGroups[i], pose));
}

const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 20);
camera.up.set(0, 0, 1);
const target = new THREE.Vector3(centre.x, centre.y, 0.5 * (bounds.max.z + bounds.min.z));
const reach = Math.max(objectSize, 0.2);
// From the robot's right (+x) and a little in front, so that the hand, which comes from the
// robot's side (-y), hides the object less.
camera.position.set(target.x + 2.1 * reach, target.y - 1.2 * reach, target.z + 1.5 * reach);
const controls = new THREE.OrbitControls(camera, renderer.domElement);
controls.target.copy(target);
controls.update();

function render() {
  renderer.render(scene, camera);
}
controls.addEventListener('change', render);

function resize() {
  const width = Math.max(1, sceneElement.clientWidth);
  const height = Math.max(1, sceneElement.clientHeight);
  renderer.setSize(width, height);
  camera.aspect = width / height;
  camera.updateProjectionMatrix();
  render();
}
window.addEventListener('resize', resize);

// ---- The plots ---------------------------------------------------------------------------

// A colour ramp from pale to dark (ColorBrewer's YlGnBu): little mass all but white.
const RAMP = [[255, 255, 217], [199, 233, 180], [65, 182, 196], [34, 94, 168], [8, 29, 88]];
function rampColour(t) {
  const x = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const f = x - i;
  const c = RAMP[i].map((v, k) => Math.round(v + f * (RAMP[i + 1][k] - v)));
  return 'rgb(' + c.join(',') + ')';
}

// A tick spacing of 1, 2 or 5 times a power of ten giving about `count` ticks over `span`.
function tickStep(span, count) {
  const raw = span / count;
  const power = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10])
    if (m * power >= raw) return m * power;
  return 10 * power;
}

function setupCanvas(id) {
  const canvas = document.getElementById(id);
  const ratio = window.devicePixelRatio || 1;
  const width = canvas.width;
  const height = canvas.height;
  canvas.style.width = width + 'px';
  canvas.style.height = height + 'px';
  canvas.width = width * ratio;
  canvas.height = height * ratio;
  const context = canvas.getContext('2d');
  context.scale(ratio, ratio);
  return {context, width, height};
}

const xyPlot = setupCanvas('xy');
const thetaPlot = setupCanvas('theta');
const curvesPlot = setupCanvas('curves');

// The extent of every belief of the episode: the plots keep one frame across the steps.
const allBeliefs = [VIEW.prior].concat(VIEW.steps.map((step) => step.belief));
function axisExtent(axis, key) {
  let low = Infinity;
  let high = -Infinity;
  for (const b of allBeliefs) {
    const half = 0.5 * b.grid.counts[axis] * b.grid.cells[axis];
    const c = axis === 2 ? unwrapDeg(b.grid.centre[key], centre.theta_deg) : b.grid.centre[key];
    low = Math.min(low, c - half);
    high = Math.max(high, c + half);
  }
  return [low, high];
}
const xExtent = axisExtent(0, 'x');
const yExtent = axisExtent(1, 'y');
const thetaExtent = axisExtent(2, 'theta_deg');
const tolerance = VIEW.object.goal.tolerance;

function drawAxisLabel(context, text, x, y, align) {
  context.fillStyle = '#4a525c';
  context.font = '10px system-ui, sans-serif';
  context.textAlign = align;
  context.fillText(text, x, y);
}

function drawCross(context, x, y, size, colour) {
  context.strokeStyle = '#ffffff';
  context.lineWidth = 3.5;
  for (const pass of [0, 1]) {
    context.beginPath();
    context.moveTo(x - size, y - size);
    context.lineTo(x + size, y + size);
    context.moveTo(x - size, y + size);
    context.lineTo(x + size, y - size);
    context.stroke();
    if (pass === 0) {
      context.strokeStyle = colour;
      context.lineWidth = 1.6;
    }
  }
}

function drawXy(s) {
  const {context, width, height} = xyPlot;
  const belief = beliefAt(s);
  const margin = {left: 30, right: 6, top: 6, bottom: 22};
  const spanX = xExtent[1] - xExtent[0];
  const spanY = yExtent[1] - yExtent[0];
  const scale = Math.min(
      (width - margin.left - margin.right) / spanX, (height - margin.top - margin.bottom) / spanY);
  const left = margin.left;
  const bottom = margin.top + scale * spanY;
  const px = (x) => left + (x - xExtent[0]) * scale;
  const py = (y) => bottom - (y - yExtent[0]) * scale;
  context.clearRect(0, 0, width, height);
  context.fillStyle = '#ffffff';
  context.fillRect(left, margin.top, spanX * scale, spanY * scale);

  const [nx, ny] = belief.grid.counts;
  const [wx, wy] = belief.grid.cells;
  const x0 = belief.grid.centre.x - 0.5 * nx * wx;
  const y0 = belief.grid.centre.y - 0.5 * ny * wy;
  const peak = Math.max.apply(null, belief.xy);
  for (let j = 0; j < ny; ++j) {
    for (let i = 0; i < nx; ++i) {
      const p = belief.xy[j * nx + i];
      if (!(p > 0)) continue;
      context.fillStyle = rampColour(p / peak);
      const xa = px(x0 + i * wx);
      const ya = py(y0 + (j + 1) * wy);
      context.fillRect(xa, ya, Math.max(1, wx * scale + 0.5), Math.max(1, wy * scale + 0.5));
    }
  }
  // The grid's outline, and the goal region about the aim: the true positions whose grasp
  // error, seen from the object turned as the aim is, lies within the x and y tolerances (a
  // box turned with the aim's θ, GoalRegion::Error). The risk is the mass outside it (θ too).
  context.strokeStyle = '#9aa1ab';
  context.lineWidth = 1;
  context.strokeRect(px(x0), py(y0 + ny * wy), nx * wx * scale, ny * wy * scale);
  context.setLineDash([4, 3]);
  context.strokeStyle = '#111111';
  const turn = belief.aim.theta_deg * DEG;
  context.beginPath();
  [[-1, -1], [1, -1], [1, 1], [-1, 1]].forEach(([sx, sy], corner) => {
    const u = sx * tolerance.x;
    const v = sy * tolerance.y;
    const x = belief.aim.x + Math.cos(turn) * u - Math.sin(turn) * v;
    const y = belief.aim.y + Math.sin(turn) * u + Math.cos(turn) * v;
    if (corner === 0) {
      context.moveTo(px(x), py(y));
    } else {
      context.lineTo(px(x), py(y));
    }
  });
  context.closePath();
  context.stroke();
  context.setLineDash([]);
  // The estimate (MAP) and the truth.
  const estimate = estimateAt(s);
  context.strokeStyle = ESTIMATE_COLOUR;
  context.lineWidth = 2;
  context.beginPath();
  context.arc(px(estimate.x), py(estimate.y), 5, 0, 2 * Math.PI);
  context.stroke();
  const truth = truthAt(s);
  drawCross(context, px(truth.x), py(truth.y), 5, '#b3261e');

  // Ticks in cm from the prior's mean.
  const step = tickStep(100 * Math.max(spanX, spanY), 5);
  for (let v = Math.ceil(100 * (xExtent[0] - centre.x) / step) * step;
       v <= 100 * (xExtent[1] - centre.x) + 1e-9; v += step) {
    drawAxisLabel(
        context, String(Math.round(v * 10) / 10), px(centre.x + v / 100), bottom + 13, 'center');
  }
  for (let v = Math.ceil(100 * (yExtent[0] - centre.y) / step) * step;
       v <= 100 * (yExtent[1] - centre.y) + 1e-9; v += step) {
    drawAxisLabel(
        context, String(Math.round(v * 10) / 10), left - 4, py(centre.y + v / 100) + 3, 'right');
  }
  drawAxisLabel(context, 'x', left + spanX * scale - 4, bottom + 13, 'right');
  drawAxisLabel(context, 'y', left - 4, margin.top + 9, 'right');
}

function drawTheta(s) {
  const {context, width, height} = thetaPlot;
  const belief = beliefAt(s);
  const margin = {left: 8, right: 8, top: 6, bottom: 22};
  const span = thetaExtent[1] - thetaExtent[0];
  const scale = (width - margin.left - margin.right) / span;
  const bottom = height - margin.bottom;
  const plotHeight = bottom - margin.top;
  const px = (theta) => margin.left + (unwrapDeg(theta, centre.theta_deg) - thetaExtent[0]) * scale;
  context.clearRect(0, 0, width, height);
  context.fillStyle = '#ffffff';
  context.fillRect(margin.left, margin.top, span * scale, plotHeight);
  const n = belief.grid.counts[2];
  const w = belief.grid.cells[2];
  const peak = Math.max.apply(null, belief.theta);
  const first = unwrapDeg(belief.grid.centre.theta_deg, centre.theta_deg) - 0.5 * n * w;
  for (let k = 0; k < n; ++k) {
    const p = belief.theta[k];
    if (!(p > 0)) continue;
    const h = (p / peak) * plotHeight;
    context.fillStyle = rampColour(0.35 + 0.65 * p / peak);
    const cellStart = unwrapDeg(first + k * w, centre.theta_deg);
    context.fillRect(
        margin.left + (cellStart - thetaExtent[0]) * scale, bottom - h,
        Math.max(1, w * scale - 0.5), h);
  }
  const mark = (theta, colour, dashed) => {
    context.strokeStyle = colour;
    context.lineWidth = 2;
    context.setLineDash(dashed ? [3, 2] : []);
    context.beginPath();
    context.moveTo(px(theta), margin.top);
    context.lineTo(px(theta), bottom);
    context.stroke();
    context.setLineDash([]);
  };
  mark(estimateAt(s).theta_deg, ESTIMATE_COLOUR, true);
  mark(truthAt(s).theta_deg, '#b3261e', false);
  const step = tickStep(span, 6);
  for (let v = Math.ceil(thetaExtent[0] / step) * step; v <= thetaExtent[1] + 1e-9; v += step) {
    drawAxisLabel(
        context, String(Math.round(v)), margin.left + (v - thetaExtent[0]) * scale, bottom + 13,
        'center');
  }
}

const risks = allBeliefs.map((b) => b.risk);
const entropies = allBeliefs.map((b) => b.entropy);
const maxEntropy = Math.max(1e-9, Math.max.apply(null, entropies));
const riskThreshold = 1 - EPISODE.target_success;

function drawCurves(s) {
  const {context, width, height} = curvesPlot;
  const margin = {left: 28, right: 30, top: 8, bottom: 20};
  const plotWidth = width - margin.left - margin.right;
  const plotHeight = height - margin.top - margin.bottom;
  const bottom = margin.top + plotHeight;
  const px = (i) => margin.left + (NUM_STEPS === 0 ? 0 : (i / NUM_STEPS) * plotWidth);
  const pyRisk = (r) => bottom - r * plotHeight;
  const pyEntropy = (e) => bottom - (e / maxEntropy) * plotHeight;
  context.clearRect(0, 0, width, height);
  context.fillStyle = '#ffffff';
  context.fillRect(margin.left, margin.top, plotWidth, plotHeight);
  // The risk threshold the episode stops at.
  context.strokeStyle = RISK_COLOUR;
  context.globalAlpha = 0.5;
  context.setLineDash([4, 3]);
  context.beginPath();
  context.moveTo(margin.left, pyRisk(riskThreshold));
  context.lineTo(margin.left + plotWidth, pyRisk(riskThreshold));
  context.stroke();
  context.setLineDash([]);
  context.globalAlpha = 1;
  // The current step.
  context.fillStyle = 'rgba(80, 90, 110, 0.13)';
  context.fillRect(px(s) - 5, margin.top, 10, plotHeight);
  const line = (values, py, colour) => {
    context.strokeStyle = colour;
    context.fillStyle = colour;
    context.lineWidth = 1.8;
    context.beginPath();
    values.forEach(
        (v, i) => (i === 0 ? context.moveTo(px(i), py(v)) : context.lineTo(px(i), py(v))));
    context.stroke();
    values.forEach((v, i) => {
      context.beginPath();
      context.arc(px(i), py(v), i === s ? 4 : 2.2, 0, 2 * Math.PI);
      context.fill();
    });
  };
  line(entropies, pyEntropy, ENTROPY_COLOUR);
  line(risks, pyRisk, RISK_COLOUR);
  for (let i = 0; i <= NUM_STEPS; i += Math.max(1, Math.ceil(NUM_STEPS / 10))) {
    drawAxisLabel(context, String(i), px(i), bottom + 13, 'center');
  }
  drawAxisLabel(context, '1', margin.left - 4, margin.top + 8, 'right');
  drawAxisLabel(context, '0', margin.left - 4, bottom, 'right');
  drawAxisLabel(context, maxEntropy.toFixed(1), width - 2, margin.top + 8, 'right');
  drawAxisLabel(context, 'nats', width - 2, margin.top + 20, 'right');
}

// ---- Text: title, outcome, the step, the legend ------------------------------------------

function describeHeader() {
  const depth = EPISODE.depth === null ? '' : ' depth ' + EPISODE.depth;
  const title = EPISODE.object + ' — ' + EPISODE.strategy + depth + ', seed ' + EPISODE.seed +
      ', ' + EPISODE.world + ' world, target success ' + Math.round(100 * EPISODE.target_success) +
      '%';
  document.getElementById('title').textContent = title;
  document.title = 'tactex view: ' + title;
  const outcome = EPISODE.outcome;
  const element = document.getElementById('outcome');
  const pieces = [
    outcome.in_goal ? 'the grasp was in the goal region' : 'the grasp was outside the goal region',
    outcome.lifted ? 'lifted' : 'not lifted', outcome.actions + ' actions'
  ];
  if (outcome.diverged) pieces.push('the simulation diverged: ' + outcome.diverged);
  element.textContent = (outcome.success ? 'SUCCESS: ' : 'FAILURE: ') + pieces.join(', ');
  element.className = outcome.success ? 'success' : 'failure';
}

function describeStep(s) {
  const belief = beliefAt(s);
  const tail =
      'risk ' + belief.risk.toFixed(3) + ', entropy ' + belief.entropy.toFixed(2) + ' nats';
  if (s === 0) {
    const sigma = EPISODE.prior.sigma;
    return 'The prior: a Gaussian about ' + poseText(EPISODE.prior.mean) + ' with σ ' +
        (100 * sigma.x).toFixed(1) + ' cm, ' + (100 * sigma.y).toFixed(1) + ' cm, ' +
        sigma.theta_deg.toFixed(1) + '°; the object is truly at ' + poseText(EPISODE.true_pose) +
        '. MAP ' + poseText(estimateAt(0)) + '; ' + tail + '.';
  }
  const step = STEPS[s - 1];
  let text = '<b>' + escapeHtml(step.wrt) + '</b>' +
      (step.final_grasp ? ' (the final grasp)' : '') + ' aimed at ' + poseText(step.at) + ': ';
  if (!step.feasible) {
    text += 'out of the arm\'s reach, nothing moved';
  } else {
    text += step.num_contacts + (step.num_contacts === 1 ? ' contact' : ' contacts');
    if (step.felt) text += ', and the wrist felt the arm stop';
  }
  text += '. MAP after ' + poseText(step.map) + '; ' + tail;
  if (step.predicted_risk !== null && step.predicted_risk !== undefined) {
    text += ' (the search predicted ' + step.predicted_risk.toFixed(3) + ')';
  }
  text += '. The object is truly at ' + poseText(step.object_after) + '.';
  if (step.reason) text += ' <span class="hint">' + escapeHtml(step.reason) + '</span>';
  return text;
}

function describeLegend(s) {
  const fired = new Map();
  for (const motion of motionsAt(s)) {
    for (const contact of motion.contacts) {
      fired.set(contact.sensor, (fired.get(contact.sensor) || 0) + 1);
    }
  }
  const items = [
    '<span><span class="swatch" style="background:' + TRUTH_COLOUR +
        '"></span>the object (true pose)</span>',
    '<span><span class="swatch" style="background:' + ESTIMATE_COLOUR +
        '"></span>the estimate (MAP)</span>',
    '<span><span class="swatch" style="background:' + ARM_PATH_COLOUR + '"></span>palm path</span>',
    '<span><span class="swatch" style="background:' + FINGER_PATH_COLOUR +
        '"></span>fingertip paths</span>'
  ];
  VIEW.hand.sensors.forEach((sensor, i) => {
    const count = fired.get(i);
    items.push(
        '<span class="' + (count ? 'fired' : '') +
        '"><span class="swatch" style="background:' + sensorColour(i) + '"></span>' +
        escapeHtml(sensor.name) + (count ? ' ×' + count : '') + '</span>');
  });
  return items.join('');
}

// ---- The slider --------------------------------------------------------------------------

const slider = document.getElementById('step');
slider.max = String(NUM_STEPS);

function show(s) {
  s = Math.max(0, Math.min(NUM_STEPS, Math.round(s)));
  slider.value = String(s);
  document.body.dataset.step = String(s);
  document.getElementById('step-label').textContent =
      s === 0 ? 'prior (of ' + NUM_STEPS + ' steps)' : 'after action ' + s + ' of ' + NUM_STEPS;
  placeOnTable(truthObject, truthAt(s));
  placeOnTable(estimateObject, estimateAt(s));
  placeHand(s);
  buildStepObjects(s);
  drawXy(s);
  drawTheta(s);
  drawCurves(s);
  document.getElementById('step-info').innerHTML = describeStep(s);
  document.getElementById('legend').innerHTML = describeLegend(s);
  render();
  window.tactexViewer.step = s;
  window.tactexViewer.handVisible = hand.visible;
}

window.tactexViewer = {
  ready: false,
  step: 0,
  numSteps: NUM_STEPS,
  show
};
slider.addEventListener('input', () => show(Number(slider.value)));
document.addEventListener('keydown', (event) => {
  if (event.target === slider) return;  // the slider moves itself
  if (event.key === 'ArrowRight') show(window.tactexViewer.step + 1);
  if (event.key === 'ArrowLeft') show(window.tactexViewer.step - 1);
});

describeHeader();
// #step=K opens at step K; otherwise at the last step, where the episode ended.
const match = /step=(\d+)/.exec(window.location.hash);
resize();
show(match ? Number(match[1]) : NUM_STEPS);
window.requestAnimationFrame(() => {
  window.tactexViewer.ready = true;
});
})();
