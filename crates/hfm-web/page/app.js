// The page: panels -> a scenario file (as the CLI reads it) -> the engine ->
// the view. Every number shown comes from the engine (hfm-core in wasm);
// every default from its `defaults` answer.
import { Engine } from './engine.js';
import { View } from './view.js';
import { drawTorqueChart } from './chart.js';
import { fillPanels, numbers, readPanels, readTarget } from './panels.js';
import { download, readLink, shareLink } from './share.js';

const $ = (id) => document.getElementById(id);
const engine = new Engine();
const view = new View($('canvas'));

let defaults = null;
let setup = null; // {scenario, starts_deg, torque_range}
let solutions = [];
let chosen = null;
let coverageRun = 0;

// --- panels -----------------------------------------------------------------

function status(text, { error = false, ms = null } = {}) {
  const s = $('status');
  s.textContent = text;
  s.classList.toggle('error', error);
  if (ms !== null) s.dataset.ms = ms.toFixed(2);
}

const fmt = (v, d = 4) => Number(v).toFixed(d);

// --- the engine's jobs ------------------------------------------------------

async function applySetup() {
  let next;
  try {
    next = readPanels();
  } catch (e) {
    status(e.message, { error: true });
    return false;
  }
  try {
    const { value } = await engine.call({ op: 'scenario', scenario: next.scenario, starts_deg: next.starts_deg });
    setup = next;
    view.setScene(value);
  } catch (e) {
    status(e.message, { error: true });
    return false;
  }
  clearSolutions();
  view.clearCoverage();
  view.draw();
  refreshCoverage();
  status(`Chain of ${next.scenario.chain.links} links, reach ${view.scene.reach.toPrecision(4)} m, ` +
    `${next.starts_deg.length} start${next.starts_deg.length > 1 ? 's' : ''}.`);
  return true;
}

// The coverage of the start set, refined progressively up to the page's grid.
async function refreshCoverage() {
  const run = ++coverageRun;
  const [lo, hi] = setup.torque_range;
  // A coarse picture first (about 0.1 s), then the page's grid (about 0.4 s more).
  const grids = [50, defaults.page_grid].filter((g) => g <= defaults.page_grid);
  const shown = $('coverage');
  shown.textContent = '...';
  delete shown.dataset.grid;
  delete shown.dataset.value;
  shown.dataset.run = String(run);
  if (setup.scenario.obstacle) {
    // Among pegs every start and sign is traced, paths rest against pegs or run
    // to the 30 s cap: minutes, not a live picture (docs/obstacles.md).
    shown.textContent = 'not mapped';
    shown.dataset.grid = 'none';
    $('coverage-note').textContent = '(among pegs the map takes minutes: ' +
      `hfm workspace --starts ${setup.starts_deg.join(',')} ` +
      setup.scenario.obstacle.map((g) => `--obstacle ${g.x},${g.y},${g.radius}`).join(' ') + ')';
    return;
  }
  for (const grid of grids) {
    let answer;
    try {
      answer = await engine.call({
        op: 'coverage',
        scenario: setup.scenario,
        spec: { start_sets_deg: [setup.starts_deg], torques: { range: { lo, hi } }, grid },
      });
    } catch (e) {
      if (run === coverageRun) $('coverage-note').textContent = `(${e.message})`;
      return;
    }
    if (run !== coverageRun) return; // superseded by a newer setup
    const { value, ms } = answer;
    const set = value.figures.sets[0];
    const el = $('coverage');
    el.textContent = (100 * set.coverage).toFixed(2);
    el.dataset.value = String(set.coverage);
    el.dataset.grid = String(grid);
    el.dataset.ms = ms.toFixed(2);
    $('coverage-note').textContent =
      `(grid ${grid}, ${value.figures.torques_evaluated} paths, ${ms.toFixed(0)} ms` +
      (grid < defaults.page_grid ? ', refining...)' : ')');
    view.setCoverage(value);
    view.draw();
  }
}

function clearSolutions() {
  solutions = [];
  chosen = null;
  stop();
  view.path = null;
  view.nearest = null;
  clearLoop();
  $('bands').disabled = true;
  $('solutions').querySelector('tbody').replaceChildren();
  $('torque').textContent = '-';
  $('play').disabled = true;
  $('time').disabled = true;
  $('export-csv').disabled = true;
}

async function solve() {
  let x;
  let y;
  try {
    [x, y] = readTarget();
  } catch (e) {
    status(e.message, { error: true });
    return;
  }
  if (!setup && !(await applySetup())) return;
  clearSolutions();
  view.target = [x, y];
  view.draw();
  status(`Solving for (${x}, ${y}) m...`);
  const [lo, hi] = setup.torque_range;
  let answer;
  try {
    answer = await engine.call({
      op: 'reach',
      scenario: setup.scenario,
      starts_deg: setup.starts_deg,
      spec: { target: [x, y], options: { torque_range: [lo, hi] } },
    });
  } catch (e) {
    status(e.message, { error: true, ms: e.ms || 0 });
    return;
  }
  const { value: run, ms } = answer;
  if (run.result.Unreachable) {
    const { reason, nearest } = run.result.Unreachable;
    let text = `Unreachable: ${reason}.`;
    if (nearest) {
      view.nearest = nearest.point;
      text += ` Nearest point found: (${fmt(nearest.point[0])}, ${fmt(nearest.point[1])}) m, ` +
        `${(1000 * nearest.distance).toFixed(1)} mm away, torque ${nearest.torque.toPrecision(6)} N m.`;
    }
    status(`${text} A torque plan may reach it (Plan, above the chain's panel).`, { error: true, ms });
    view.draw();
    return;
  }
  solutions = run.result.Reached;
  const body = $('solutions').querySelector('tbody');
  solutions.forEach((s, i) => {
    const row = document.createElement('tr');
    row.dataset.testid = `solution-${i}`;
    row.innerHTML = `<td>${i + 1}</td><td>${setup.starts_deg[s.start]}</td>` +
      `<td>${s.torque.toPrecision(6)}</td><td>${s.time.toFixed(3)}</td>`;
    row.onclick = () => choose(i);
    body.appendChild(row);
  });
  status(`${solutions.length} torque${solutions.length > 1 ? 's' : ''} reach (${x}, ${y}) m ` +
    `(solved in ${ms.toFixed(1)} ms); the earliest is chosen, click a row for another.`, { ms });
  await choose(run.chosen);
}

async function choose(i) {
  chosen = solutions[i];
  [...$('solutions').querySelectorAll('tbody tr')].forEach((r, k) => r.classList.toggle('chosen', k === i));
  $('torque').textContent = String(chosen.torque);
  let answer;
  try {
    answer = await engine.call({
      op: 'path',
      scenario: setup.scenario,
      starts_deg: setup.starts_deg,
      start: chosen.start,
      torque: chosen.torque,
    });
  } catch (e) {
    status(e.message, { error: true });
    return;
  }
  showPath({ ...answer.value, rate: defaults.frame_rate }, chosen.time);
  $('export-csv').disabled = false;
  $('bands').disabled = false;
  clearLoop();
  if ($('closed').checked) runLoop();
}

// --- torque plans -----------------------------------------------------------

// Plans take seconds: they run on an engine of their own.
let planner = null;
let planRun = 0;

async function findPlan() {
  let target;
  try {
    target = readTarget();
  } catch (e) {
    $('plan-status').textContent = e.message;
    return;
  }
  if (!setup && !(await applySetup())) return;
  planner = planner || new Engine();
  const run = ++planRun;
  const shape = $('plan-shape').value === 'full' ? defaults.plan : defaults.quick_plan;
  const options = {
    ...shape,
    segments: Number($('segments').value),
    objective: $('objective').value,
    reach: { ...shape.reach, torque_range: setup.torque_range },
  };
  view.target = target;
  view.draw();
  $('plan-status').textContent = `Searching ${options.segments}-segment plans from the start at ` +
    `${setup.starts_deg[0]} deg...`;
  $('plan').disabled = true;
  let answer;
  try {
    answer = await planner.call({ op: 'plan', scenario: setup.scenario, starts_deg: setup.starts_deg, start: 0, target, options });
  } catch (e) {
    if (run === planRun) $('plan-status').textContent = e.message;
    return;
  } finally {
    $('plan').disabled = false;
  }
  if (run !== planRun) return;
  showPlan(answer.value, answer.ms);
}

let planToml = null;

function showPlan(p, ms) {
  const r = p.run;
  planToml = p.toml || null;
  $('export-plan').disabled = !planToml;
  const el = $('plan-status');
  const body = $('plan-segments').querySelector('tbody');
  body.replaceChildren();
  if (!r.reachable) {
    el.textContent = `No plan found (${(ms / 1000).toFixed(1)} s): ${r.unreachable}.` +
      (r.nearest ? ` Nearest passage ${(1000 * r.nearest[2]).toFixed(1)} mm away.` : '');
    delete el.dataset.passage;
    return;
  }
  clearSolutions();
  for (const seg of r.segments) {
    const row = document.createElement('tr');
    row.innerHTML = `<td>${seg.start.toFixed(3)}</td><td>${Number.isFinite(seg.end) ? seg.end.toFixed(3) : '-'}</td>` +
      `<td>${seg.torque.toPrecision(6)}</td>`;
    body.appendChild(row);
  }
  const within = r.horizon == null ? '' : ` passing within ${r.horizon} s`;
  el.textContent = `${r.plans.length} plans found${within} in ${(ms / 1000).toFixed(1)} s; the chosen one passes ` +
    `at ${r.passage_time.toFixed(4)} s, ${r.miss_distance.toExponential(1)} m from the target ` +
    '(re-simulated at rtol 1e-12).';
  el.dataset.passage = String(r.passage_time);
  el.dataset.ms = ms.toFixed(0);
  const f = p.frames;
  const [pathT, pathX, pathY] = p.path;
  showPath({ t: f.t, joints: f.joints, rate: defaults.frame_rate, path_t: pathT, path_x: pathX, path_y: pathY },
    r.passage_time);
}

// --- closed loop and Monte Carlo --------------------------------------------

function clearLoop() {
  view.loop = null;
  view.bands = null;
  $('loop-status').textContent = '';
  $('torque-chart').classList.remove('shown');
}

// The control spec of the panel for the chosen torque: the defaults, the
// torque, its arrival angle watched, the uncertainty and the seed.
function controlSpec() {
  const d = defaults.control;
  const pct = (id, name) => {
    const v = numbers($(id).value, name)[0];
    return v / 100;
  };
  const noise = pct('noise', 'noise');
  return {
    ...d,
    feed_forward: { torque: chosen.torque },
    watch_angle: Math.abs(chosen.phi),
    reach_range: setup.torque_range,
    seed: numbers($('seed').value, 'seed')[0],
    uncertainty: { ...d.uncertainty, param_error: pct('param-error', 'parameter error'), torque_noise: noise, measurement_noise: noise },
  };
}

const mm = (v) => (v === null || v === undefined ? '-' : (1000 * v).toFixed(2));

async function runLoop() {
  if (!chosen) return;
  const asked = chosen;
  let answer;
  try {
    $('loop-status').textContent = 'Running the closed loop...';
    answer = await engine.call({
      op: 'control', scenario: setup.scenario, starts_deg: setup.starts_deg,
      start: chosen.start, spec: controlSpec(),
    });
  } catch (e) {
    $('loop-status').textContent = e.message;
    return;
  }
  if (asked !== chosen) return;
  const { value: c, ms } = answer;
  view.loop = { desired: c.desired, closed: c.closed.path, open: c.open.path };
  const el = $('loop-status');
  el.textContent = `Radial error where the nominal path meets the target: closed loop ${mm(c.closed.figures.error_at_watch)} mm, ` +
    `open loop ${mm(c.open.figures.error_at_watch)} mm; the closed loop converged at ` +
    `${c.closed.figures.convergence_angle_deg ?? '-'} deg (${ms.toFixed(0)} ms).`;
  el.dataset.closed = String(c.closed.figures.error_at_watch);
  el.dataset.open = String(c.open.figures.error_at_watch);
  drawTorqueChart(c);
  view.draw();
}

async function runBands() {
  if (!chosen) return;
  const asked = chosen;
  const closed = $('closed').checked;
  let answer;
  try {
    $('loop-status').textContent = 'Running the Monte-Carlo study...';
    answer = await engine.call({
      op: 'bands', scenario: setup.scenario, starts_deg: setup.starts_deg, start: chosen.start,
      spec: controlSpec(),
      monte_carlo: { ...defaults.monte_carlo, runs: numbers($('runs').value, 'runs')[0], closed },
    });
  } catch (e) {
    $('loop-status').textContent = e.message;
    return;
  }
  if (asked !== chosen) return;
  const { value: b, ms } = answer;
  view.bands = b;
  const el = $('loop-status');
  const runs = `${$('runs').value} runs, ${closed ? 'closed' : 'open'} loop`;
  el.textContent = b.figures.angles === 0
    ? `${runs}: no swept angle was reached by every run, so there is no band (${ms.toFixed(0)} ms).`
    : `${runs}: spread of the TCP up to ${mm(b.figures.max)} mm (at ${b.figures.max_at_deg} deg), ` +
      `${mm(b.figures.mean)} mm on average over the ${b.figures.angles} angles every run reached (${ms.toFixed(0)} ms).`;
  el.dataset.spread = String(b.figures.max);
  view.draw();
}

// --- playback ---------------------------------------------------------------

// Animate `path` (frames and the TCP path), shown at time `at` (s).
function showPath(path, at) {
  view.path = path;
  const slider = $('time');
  slider.max = String(view.duration());
  slider.disabled = false;
  $('play').disabled = false;
  setTime(Math.min(at, view.duration()));
}

let playing = false;
let lastFrame = null;
const frameTimes = [];

function setTime(t) {
  view.t = t;
  $('time').value = String(t);
  $('clock').textContent = `${t.toFixed(3)} s`;
  view.draw();
}

function stop() {
  playing = false;
  $('play').textContent = 'Play';
}

function tick(now) {
  if (!playing) return;
  frameTimes.push(now);
  while (frameTimes.length > 61) frameTimes.shift();
  if (frameTimes.length > 1) {
    const span = (frameTimes[frameTimes.length - 1] - frameTimes[0]) / 1000;
    view.canvas.dataset.fps = ((frameTimes.length - 1) / span).toFixed(1);
  }
  const speed = Number($('speed').value);
  let t = view.t + (lastFrame === null ? 0 : ((now - lastFrame) / 1000) * speed);
  lastFrame = now;
  if (t >= view.duration()) {
    t = view.duration();
    stop();
  }
  setTime(t);
  if (playing) requestAnimationFrame(tick);
}

function play() {
  if (playing) {
    stop();
    return;
  }
  if (view.t >= view.duration()) view.t = 0;
  playing = true;
  lastFrame = null;
  frameTimes.length = 0;
  $('play').textContent = 'Pause';
  requestAnimationFrame(tick);
}

// --- export and sharing -----------------------------------------------------

async function exportToml() {
  if (!setup) return;
  const request = { op: 'scenario', scenario: setup.scenario, starts_deg: setup.starts_deg };
  if (chosen) request.chosen = [chosen.torque, chosen.start];
  try {
    const { value } = await engine.call(request);
    download('hfm-scenario.toml', 'application/toml', value.toml);
  } catch (e) {
    status(e.message, { error: true });
  }
}

async function exportCsv() {
  if (!chosen) return;
  try {
    const { value } = await engine.call({
      op: 'path', scenario: setup.scenario, starts_deg: setup.starts_deg,
      start: chosen.start, torque: chosen.torque, csv: true,
    });
    download('hfm-path.csv', 'text/csv', value.csv);
  } catch (e) {
    status(e.message, { error: true });
  }
}

// --- wiring -----------------------------------------------------------------

$('solve').onclick = solve;
// The target stays: solve it again on the new chain (not among pegs, where
// a search can take many seconds: press Solve).
const solveAgain = () => view.target && !setup.scenario.obstacle && solve();
$('apply').onclick = async () => {
  if (await applySetup()) solveAgain();
};
$('play').onclick = play;
// The torque limit as a slider (symmetric): the region follows it, applied
// once the slider rests for a moment.
let limitTimer = null;
$('limit').oninput = () => {
  const v = Number($('limit').value);
  $('limit-shown').textContent = String(v);
  $('torque-range').value = `${-v},${v}`;
  clearTimeout(limitTimer);
  limitTimer = setTimeout(async () => {
    if (await applySetup()) solveAgain();
  }, 150);
};
$('time').oninput = () => {
  stop();
  setTime(Number($('time').value));
};
// Pegs are dragged with the mouse; the chain is applied again when one is dropped.
let drag = null;
let swallowClick = false;
$('canvas').onmousedown = (event) => {
  const i = view.pegAt(view.toWorld(event));
  if (i < 0) return;
  drag = { i, moved: false };
  event.preventDefault();
};
window.addEventListener('mousemove', (event) => {
  if (!drag) return;
  const [x, y] = view.toWorld(event);
  Object.assign(view.scene.obstacles[drag.i], { x, y });
  drag.moved = true;
  view.draw();
});
window.addEventListener('mouseup', async () => {
  if (!drag) return;
  const { moved } = drag;
  drag = null;
  swallowClick = true;
  if (!moved) return;
  $('obstacles').value = view.scene.obstacles
    .map((g) => `${g.x.toFixed(4)},${g.y.toFixed(4)},${g.radius}`)
    .join('\n');
  if (await applySetup()) solveAgain();
});
$('canvas').onclick = (event) => {
  if (swallowClick) {
    swallowClick = false;
    return;
  }
  const [x, y] = view.toWorld(event);
  $('target-x').value = x.toFixed(4);
  $('target-y').value = y.toFixed(4);
  solve();
};
for (const id of ['target-x', 'target-y']) {
  $(id).onkeydown = (e) => {
    if (e.key === 'Enter') solve();
  };
}
$('closed').onchange = () => {
  clearLoop();
  if ($('closed').checked) runLoop();
  else view.draw();
};
$('bands').onclick = runBands;
$('plan').onclick = findPlan;
$('export-toml').onclick = exportToml;
$('export-csv').onclick = exportCsv;
$('export-plan').onclick = () => planToml && download('hfm-plan.toml', 'application/toml', planToml);
$('export-png').onclick = () => view.canvas.toBlob((b) => download('hfm-view.png', 'image/png', b));
$('export-svg').onclick = () => download('hfm-view.svg', 'image/svg+xml', view.svg());
$('share').onclick = () => status(`Link to this view: ${shareLink()}`);

async function init() {
  try {
    ({ value: defaults } = await engine.call({ op: 'defaults' }));
  } catch (e) {
    status(`The engine did not load: ${e.message}`, { error: true });
    return;
  }
  fillPanels(defaults.scenario, defaults.starts_deg, defaults.reach.torque_range);
  const u = defaults.control.uncertainty;
  $('param-error').value = 100 * u.param_error;
  $('noise').value = 100 * u.torque_noise;
  $('seed').value = defaults.control.seed;
  $('runs').value = defaults.monte_carlo.runs;
  const hasTarget = readLink();
  if (!(await applySetup())) return;
  status('Ready: click the plane or type a target and press Solve.');
  document.body.dataset.ready = 'true';
  if (hasTarget) solve();
}

init();
