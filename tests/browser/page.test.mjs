// The interactive page in a real browser: `hfm serve` in Debian's chromium,
// driven headless by Playwright (playwright-core with the system browser,
// never a downloaded build). Every number the page shows is checked against
// the CLI on the same input.
//
//   HFM_BIN=target/release/hfm node --test tests/browser/page.test.mjs
//
// Screenshots of each state go to $SCREENSHOTS (default target/web-screenshots);
// the speeds measured in the page are printed (no test asserts on time).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { chromium } from 'playwright-core';

const root = resolve(import.meta.dirname, '../..');
const hfm = resolve(root, process.env.HFM_BIN || 'target/release/hfm');
const shots = resolve(root, process.env.SCREENSHOTS || 'target/web-screenshots');
mkdirSync(shots, { recursive: true });

let server;
let url;
let browser;
let page;
let downloaded = 0;
const speeds = {};

// The CLI's JSON answer (exit code 0 or 3).
function cli(args) {
  try {
    return JSON.parse(execFileSync(hfm, [...args, '--json'], { stdio: ['ignore', 'pipe', 'ignore'] }));
  } catch (e) {
    if (e.status === 3) return JSON.parse(e.stdout);
    throw e;
  }
}

before(async () => {
  server = spawn(hfm, ['serve', '--port', '0'], { stdio: ['ignore', 'ignore', 'pipe'] });
  url = await new Promise((ok, fail) => {
    let text = '';
    server.stderr.on('data', (d) => {
      text += d;
      const m = text.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) ok(m[0]);
    });
    server.on('exit', (code) => fail(new Error(`hfm serve exited (${code}): ${text}`)));
  });
  // A browser that cannot load the page says what it saw (requests, console,
  // crashes) and what Chromium alone makes of the address.
  const log = [];
  try {
    await open(log);
  } catch (e) {
    console.log(`# the page did not load (${e.message.split('\n')[0]}); what the browser saw:`);
    for (const line of log.slice(-60)) console.log(`#   ${line}`);
    console.log(`# chromium --dump-dom of the same address: ${dumpDom(url)}`);
    throw e;
  }
});

async function open(log) {
  const t0 = Date.now();
  const note = (s) => log.push(`${((Date.now() - t0) / 1e3).toFixed(2)} s ${s}`);
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    // No proxy: an http_proxy in the environment would otherwise be asked for 127.0.0.1.
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--no-proxy-server',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  note(`launched ${browser.version()}`);
  page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
  downloaded = 0;
  page.on('request', (r) => note(`request ${r.method()} ${r.url()}`));
  page.on('requestfailed', (r) => note(`failed ${r.url()}: ${r.failure()?.errorText}`));
  page.on('console', (m) => note(`console ${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => note(`page error: ${e.message}`));
  page.on('crash', () => note('the page crashed'));
  page.on('response', async (r) => {
    const body = await r.body().catch(() => Buffer.alloc(0));
    downloaded += body.length;
    note(`response ${r.status()} ${r.url()} (${body.length} B)`);
  });
  await page.goto(url, { waitUntil: 'commit', timeout: 60000 });
  note('navigation committed');
  await page.waitForSelector('body[data-ready="true"]', { timeout: 60000 });
}

// What Chromium alone makes of the page (stderr included), for a diagnosis.
function dumpDom(address) {
  try {
    const out = execFileSync(process.env.CHROMIUM || '/usr/bin/chromium',
      ['--headless', '--no-sandbox', '--disable-gpu', '--no-proxy-server', '--dump-dom', address],
      { timeout: 30000, stdio: ['ignore', 'pipe', 'pipe'] });
    return `${out.length} B of DOM`;
  } catch (e) {
    return `failed (${e.message.split('\n')[0]}); stderr: ${String(e.stderr || '').slice(-1500)}`;
  }
}

after(async () => {
  console.log(`speeds measured in headless chromium: ${JSON.stringify(speeds)}`);
  await browser?.close();
  server?.kill();
});

const byId = (id) => page.getByTestId(id);

// Do `action` and wait for the coverage map it starts, refined to grid 200.
async function applied(action) {
  const before = Number((await byId('coverage').getAttribute('data-run')) || 0);
  await action();
  await page.waitForFunction((n) => {
    const e = document.querySelector('[data-testid="coverage"]');
    return Number(e.dataset.run) > n && e.dataset.grid === '200';
  }, before, { timeout: 60000 });
}

test('the coverage shown is the one of hfm workspace', async () => {
  await page.waitForSelector('[data-testid="coverage"][data-grid="200"]', { timeout: 60000 });
  const shown = await byId('coverage').evaluate((e) => ({ text: e.textContent, value: Number(e.dataset.value), ms: Number(e.dataset.ms) }));
  const expected = cli(['workspace', '--starts', '0', '--grid', '200']).sets[0].coverage;
  assert.ok(Math.abs(shown.value - expected) < 1e-12, `page ${shown.value}, CLI ${expected}`);
  assert.equal(shown.text, (100 * expected).toFixed(2));
  speeds.coverage_grid200_ms = shown.ms;
  await page.screenshot({ path: join(shots, '1-coverage.png'), fullPage: true });
});

test('the torque shown is the one of hfm reach', async () => {
  await byId('target-x').fill('0.05');
  await byId('target-y').fill('-0.1');
  await byId('solve').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="torque"]').textContent !== '-');
  const torque = Number(await byId('torque').textContent());
  const expected = cli(['reach', '--target', '0.05,-0.1']).chosen.torque;
  assert.ok(Math.abs(torque - expected) <= 1e-9 * Math.abs(expected), `page ${torque}, CLI ${expected}`);
  speeds.first_reach_ms = Number(await byId('status').getAttribute('data-ms'));
  await page.screenshot({ path: join(shots, '2-solved.png'), fullPage: true });
});

test('every solution of a target with several is listed as hfm reach lists them', async () => {
  await byId('target-x').fill('0.1');
  await byId('target-y').fill('0');
  await byId('solve').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="torque"]').textContent !== '-');
  const rows = await page.locator('[data-testid^="solution-"]').count();
  const expected = cli(['reach', '--target', '0.1,0']);
  assert.equal(rows, expected.solutions.length);
  speeds.second_reach_ms = Number(await byId('status').getAttribute('data-ms'));
  const torque = Number(await byId('torque').textContent());
  assert.ok(Math.abs(torque - expected.chosen.torque) <= 1e-9 * Math.abs(expected.chosen.torque));
});

test('a click on the canvas sets the target inputs to the point clicked', async () => {
  const box = await byId('canvas').boundingBox();
  const reach = 0.18; // the paper's rig: 3 x 0.06 m
  const scale = (0.5 * 640 - 16) / reach; // px per m, as view.js draws
  const [dx, dy] = [60, -90]; // px from the motor axis
  await byId('canvas').click({ position: { x: box.width / 2 + dx, y: box.height / 2 + dy } });
  const x = Number(await byId('target-x').inputValue());
  const y = Number(await byId('target-y').inputValue());
  // Mouse events land on whole pixels: within 1.5 px of the point clicked.
  const px = 1.5 / scale;
  assert.ok(Math.abs(x - dx / scale) < px, `x = ${x}, expected ${dx / scale}`);
  assert.ok(Math.abs(y + dy / scale) < px, `y = ${y}, expected ${-dy / scale}`);
  await page.waitForFunction(() => document.querySelector('[data-testid="status"]').textContent.match(/reach|Unreachable/));
});

test('the animation plays: the canvas changes between frames', async () => {
  await byId('target-x').fill('0.05');
  await byId('target-y').fill('-0.1');
  await byId('solve').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="torque"]').textContent !== '-');
  await page.waitForFunction(() => !document.querySelector('[data-testid="play"]').disabled);
  await byId('speed').selectOption('0.02');
  await byId('time').fill('0');
  await byId('play').click();
  const frame = () => byId('canvas').evaluate((c) => c.toDataURL());
  await page.waitForTimeout(300);
  const a = await frame();
  await page.waitForTimeout(300);
  const b = await frame();
  assert.notEqual(a, b);
  await page.waitForTimeout(1000);
  speeds.animation_fps = Number(await byId('canvas').getAttribute('data-fps'));
  await page.screenshot({ path: join(shots, '3-playing.png'), fullPage: true });
  await byId('play').click(); // pause
});

test('the closed loop and the Monte-Carlo bands are those of hfm control and hfm montecarlo', async () => {
  await byId('target-x').fill('0.1');
  await byId('target-y').fill('0');
  await byId('solve').click();
  await page.waitForFunction(() => !document.querySelector('[data-testid="bands"]').disabled);
  const torque = await byId('torque').textContent();
  const reach = cli(['reach', '--target', '0.1,0']).chosen;
  assert.equal(reach.start, 0);
  const watch = String((Math.abs(reach.phi) * 180) / Math.PI);
  await byId('closed').check();
  await page.waitForFunction(() => document.querySelector('[data-testid="loop-status"]').dataset.closed);
  const closed = Number(await byId('loop-status').getAttribute('data-closed'));
  const open = Number(await byId('loop-status').getAttribute('data-open'));
  const args = ['--torque', torque, '--param-error', '0.05', '--noise', '0.02', '--seed', '0', '--watch-deg', watch];
  const c = cli(['control', ...args]);
  const near = (a, b) => Math.abs(a - b) <= 1e-6 * Math.abs(b);
  assert.ok(near(closed, c.closed.error_at_watch), `page ${closed}, CLI ${c.closed.error_at_watch}`);
  assert.ok(near(open, c.open.error_at_watch), `page ${open}, CLI ${c.open.error_at_watch}`);
  await page.screenshot({ path: join(shots, '6-closed-loop.png'), fullPage: true });
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: join(shots, 'readme.png') }); // docs/img/page.png
  await byId('runs').fill('20');
  await byId('bands').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="loop-status"]').dataset.spread);
  const spread = Number(await byId('loop-status').getAttribute('data-spread'));
  const mc = cli(['montecarlo', ...args, '--runs', '20', '--mode', 'closed']);
  assert.ok(mc.spread.angles > 0 && near(spread, mc.spread.max), `page ${spread}, CLI ${JSON.stringify(mc.spread)}`);
  await page.screenshot({ path: join(shots, '7-bands.png'), fullPage: true });
  await byId('closed').uncheck();
});

test('an unreachable target says why and shows the nearest point', async () => {
  await byId('target-x').fill('0');
  await byId('target-y').fill('0.01');
  await byId('solve').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="status"]').textContent.startsWith('Unreachable'));
  const text = await byId('status').textContent();
  const expected = cli(['reach', '--target', '0,0.01']);
  assert.equal(expected.reachable, false);
  assert.match(text, /Nearest point found/);
  assert.equal(await byId('torque').textContent(), '-');
  await page.screenshot({ path: join(shots, '4-unreachable.png'), fullPage: true });
});

test('a torque plan reaches a target of the core, as hfm plan finds it', async () => {
  // (0, 0.01) m, unreachable by a constant torque (previous test): two segments.
  const t0 = Date.now();
  await byId('plan').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="plan-status"]').dataset.passage,
    null, { timeout: 120000 });
  speeds.plan_ms = Date.now() - t0;
  const passage = Number(await byId('plan-status').getAttribute('data-passage'));
  const expected = cli(['plan', '--target', '0,0.01']);
  assert.equal(expected.reachable, true);
  assert.ok(Math.abs(passage - expected.passage_time) <= 1e-9 * expected.passage_time,
    `page ${passage}, CLI ${expected.passage_time}`);
  const rows = await page.locator('[data-testid="plan-segments"] tbody tr').count();
  assert.equal(rows, expected.segments.length);
  await page.screenshot({ path: join(shots, '5-plan.png'), fullPage: true });
  // The plan file: hfm simulate --plan plays it, and it holds the plan shown.
  const [download] = await Promise.all([page.waitForEvent('download'), byId('export-plan').click()]);
  const dir = mkdtempSync(join(tmpdir(), 'hfm-plan-'));
  const file = join(dir, 'plan.toml');
  await download.saveAs(file);
  const run = cli(['simulate', '--plan', file, '--duration', '0.2', '-o', join(dir, 'run.csv')]);
  assert.ok(run.scenario, JSON.stringify(run).slice(0, 200));
  const text = await (await import('node:fs/promises')).readFile(file, 'utf8');
  const torques = [...text.matchAll(/^torque = (\S+)/gm)].map((m) => Number(m[1]));
  // The page's numbers are the wasm engine's: the CLI's to 1e-9 relative, as the passage.
  assert.equal(torques.length, expected.segments.length);
  torques.forEach((tau, i) => {
    const want = expected.segments[i].torque;
    assert.ok(Math.abs(tau - want) <= 1e-9 * Math.abs(want), `segment ${i}: ${tau} vs ${want}`);
  });
});

test('bad input is named, not computed', async () => {
  await byId('target-x').fill('');
  await byId('solve').click();
  assert.match(await byId('status').textContent(), /target/);
  await page.locator('#links').fill('3');
  await page.locator('#length').fill('0.06,oops');
  await byId('apply').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="status"]').textContent.includes('oops'));
  await page.locator('#length').fill('0.06');
  await applied(() => byId('apply').click());
});

test('the torque-limit slider moves the region as hfm workspace --torque-range does', async () => {
  await applied(() => byId('limit').fill('0.1'));
  assert.equal(await byId('torque-range').inputValue(), '-0.1,0.1');
  const shown = Number(await byId('coverage').getAttribute('data-value'));
  const expected = cli(['workspace', '--starts', '0', '--grid', '200', '--torque-range', '-0.1,0.1']).sets[0].coverage;
  assert.ok(Math.abs(shown - expected) < 1e-12, `page ${shown}, CLI ${expected}`);
  await applied(() => byId('limit').fill('0.3'));
});

test('the exported scenario runs in hfm simulate and the starts change the coverage', async () => {
  await byId('target-x').fill('0.05');
  await byId('target-y').fill('-0.1');
  await byId('solve').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="torque"]').textContent !== '-');
  const [download] = await Promise.all([page.waitForEvent('download'), byId('export-toml').click()]);
  const dir = mkdtempSync(join(tmpdir(), 'hfm-page-'));
  const file = join(dir, 'scenario.toml');
  await download.saveAs(file);
  const run = cli(['simulate', '--scenario', file, '-o', join(dir, 'run.csv')]);
  assert.equal(run.summary?.end_reason ?? run.end_reason, 'first-cycle');
  await byId('starts').fill('0,180');
  await applied(() => byId('apply').click());
  const shown = Number(await byId('coverage').getAttribute('data-value'));
  const expected = cli(['workspace', '--starts', '0,180', '--grid', '200']).sets[0].coverage;
  assert.ok(Math.abs(shown - expected) < 1e-12, `page ${shown}, CLI ${expected}`);
  writeFileSync(join(shots, 'scenario.toml'), await (await import('node:fs/promises')).readFile(file));
  await page.screenshot({ path: join(shots, '5-two-starts.png'), fullPage: true });
});

test('a peg is dragged with the mouse into the scenario', async () => {
  await page.locator('#obstacles').fill('-0.05,-0.1,0.01');
  await byId('apply').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="coverage"]').dataset.grid === 'none');
  const box = await byId('canvas').boundingBox();
  const scale = (0.5 * 640 - 16) / 0.18;
  const at = (x, y) => [box.x + 1 + 320 + x * scale, box.y + 1 + 320 - y * scale];
  const before = Number(await byId('coverage').getAttribute('data-run'));
  await page.mouse.move(...at(-0.05, -0.1));
  await page.mouse.down();
  await page.mouse.move(...at(-0.02, -0.1), { steps: 5 });
  await page.mouse.up();
  await page.waitForFunction((n) => Number(document.querySelector('[data-testid="coverage"]').dataset.run) > n, before);
  const [x, y, r] = (await page.locator('#obstacles').inputValue()).split(',').map(Number);
  // Mouse events land on whole pixels (0.6 mm here).
  assert.ok(Math.abs(x + 0.02) < 1e-3 && Math.abs(y + 0.1) < 1e-3 && r === 0.01, `peg at ${x},${y},${r}`);
  const [download] = await Promise.all([page.waitForEvent('download'), byId('export-toml').click()]);
  const text = await (await import('node:fs/promises')).readFile(await download.path(), 'utf8');
  assert.match(text, /\[\[obstacle\]\]/);
  assert.ok(text.includes(`x = ${x}`) && text.includes(`y = ${y}`), text);
  await page.screenshot({ path: join(shots, '8-peg.png'), fullPage: true });
  await page.locator('#obstacles').fill('');
  await applied(() => byId('apply').click());
});

test('the page downloads less than 2 MB', () => {
  speeds.download_bytes = downloaded;
  assert.ok(downloaded < 2e6, `${downloaded} bytes`);
});
