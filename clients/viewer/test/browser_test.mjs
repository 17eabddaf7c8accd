// The viewer in a real browser: records two episodes with `auvhunt run`,
// writes one page of them and an older trajectory file with `auvhunt view`,
// opens it from disk in Debian's Chromium (headless, through puppeteer-core)
// and checks what the page draws, that the vehicles are large enough to see
// at the starting camera, that the per-hunter tables fit a 1280 px window,
// that the slider and the play button move the vehicles, that panels run
// under different reward presets are flagged, and that a page whose WebGL
// fails says why. Saves a screenshot and checks it is not blank.
//
//   node browser_test.mjs --auvhunt BUILD/bin/auvhunt --work DIR [--chromium PATH]
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { PNG } from 'pngjs';
import puppeteer from 'puppeteer-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../../..');

function flag(name, fallback) {
  const i = process.argv.indexOf(name);
  if (i >= 0 && i + 1 < process.argv.length) return process.argv[i + 1];
  if (fallback === undefined) throw new Error(`missing ${name}`);
  return fallback;
}

const auvhunt = flag('--auvhunt');
const work = flag('--work');
const chromium = flag('--chromium', process.env.AUVHUNT_CHROMIUM || '/usr/bin/chromium');
fs.mkdirSync(work, { recursive: true });
assert.ok(fs.existsSync(chromium), `no browser at ${chromium} (scripts/setup.sh installs Debian's chromium)`);

function run(args) {
  return execFileSync(auvhunt, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}

// Two methods on the same episode seed (the second on test-a with two
// obstacles moving), and a file from before sonar readings were recorded
// (another layout).
const a = path.join(work, 'scripted-v2.json');
const b = path.join(work, 'scripted.json');
const old = path.join(root, 'clients/plot/sample_trajectory.json');
run(['run', '--policy', 'scripted-v2', '--scenario', 'test-a', '--episodes', '1', '--trajectory-out', a]);
run(['run', '--policy', 'scripted', '--scenario', 'test-a-moving', '--episodes', '1', '--trajectory-out', b]);
const pagePath = path.join(work, 'episode.html');
run(['view', a, b, old, '--label', 'scripted-v2', '--label', 'scripted', '--label', 'sample (old file)',
  '--title', 'test-a, episode 0', '--out', pagePath]);
const files = [a, b, old].map((f) => JSON.parse(fs.readFileSync(f, 'utf8')));

// The same two episodes in files that name their reward preset ("reward"):
// one page where the presets differ, one where they agree.
const withReward = (t, reward, name) => {
  const file = path.join(work, name);
  fs.writeFileSync(file, JSON.stringify({ ...t, reward }));
  return file;
};
const rewardsPage = path.join(work, 'rewards.html');
run(['view', withReward(files[0], 'paper', 'v2-paper.json'), withReward(files[1], 'shaped', 'scripted-shaped.json'),
  '--label', 'scripted-v2', '--label', 'scripted', '--out', rewardsPage]);
const sameRewardPage = path.join(work, 'same-reward.html');
run(['view', path.join(work, 'v2-paper.json'), withReward(files[1], 'paper', 'scripted-paper.json'),
  '--label', 'scripted-v2', '--label', 'scripted', '--out', sameRewardPage]);

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--window-size=1500,1000', '--allow-file-access-from-files'],
  defaultViewport: { width: 1500, height: 1000 },
});
const close = async () => { await browser.close(); };
try {
  const page = await browser.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  await page.goto(pathToFileURL(pagePath).href, { waitUntil: 'load' });
  await page.waitForFunction(() => window.auvhuntViewer &&
    (window.auvhuntViewer.state().ready || window.auvhuntViewer.state().error),
  { polling: 100, timeout: 60000 });
  const state = () => page.evaluate(() => window.auvhuntViewer.state());
  let s = await state();
  assert.equal(s.error, null, `the viewer failed: ${s.error}`);
  assert.deepEqual(pageErrors, []);
  assert.equal(s.panels.length, 3);
  s.panels.forEach((p, i) => {
    const t = files[i];
    assert.equal(p.hunters, t.frames[0].hunters.length, `panel ${i} hunters`);
    assert.equal(p.obstacles, t.layout.obstacles.length, `panel ${i} obstacles`);
    assert.equal(p.outcome, t.outcome);
    assert.equal(p.frames, t.frames.length);
  });
  assert.equal(s.panels[0].sonarFansShown, 6, 'new files carry sonar readings');
  assert.equal(s.panels[2].sonarFansShown, 0, 'the old file has none');
  const headerNotes = (p) => p.$$eval('header .note', (els) => els.map((e) => e.textContent));
  const notes = await headerNotes(page);
  assert.ok(notes.some((n) => n.includes('different layouts')), `notes: ${notes}`);
  assert.ok(!notes.some((n) => /reward/.test(n)), `no file names its reward preset, yet: ${notes}`);
  const near = (p, q) => p.every((v, k) => Math.abs(v - q[k]) < 1e-3);
  const expectFrame = (panelState, t, k) => {
    const frame = t.frames[Math.min(k, t.frames.length - 1)];
    panelState.hunterPositions.forEach((p, i) => assert.ok(near(p, frame.hunters[i]),
      `hunter ${i} at ${p}, file says ${frame.hunters[i].slice(0, 3)} (frame ${k})`));
    assert.ok(near(panelState.evader, frame.evader), 'evader');
    // Moving obstacles where the frame has them (centres of its boxes).
    assert.equal(panelState.movingObstacleCentres.length, (t.moving_obstacles || []).length);
    panelState.movingObstacleCentres.forEach((c, j) => {
      const box = frame.moving_boxes[j];
      const centre = [0, 1, 2].map((a) => 0.5 * (box[a] + box[a + 3]));
      assert.ok(near(c, centre), `moving obstacle ${j} at ${c}, file says ${centre} (frame ${k})`);
    });
  };
  expectFrame(s.panels[0], files[0], 0);
  // Hunters are named A-F in the panel's table, as `auvhunt plot` names them.
  const names = await page.$$eval('.panel-info table tr td:first-child', (tds) => tds.map((td) => td.textContent));
  assert.deepEqual(names.slice(0, 6), ['A', 'B', 'C', 'D', 'E', 'F']);
  assert.equal(s.panels[1].movingObstacleCentres.length, 2, 'test-a-moving moves two obstacles');
  const moved = s.panels[1].movingObstacleCentres[0];

  // The vehicles stand out at the starting camera (the smallest hunter's
  // outline on screen, in pixels), and the size list draws them smaller.
  assert.equal(s.vehicleSize, 'medium');
  s.panels.forEach((p, i) => {
    assert.ok(p.vehicleSpanPx.hunter >= 15, `panel ${i}: a hunter spans ${p.vehicleSpanPx.hunter} px`);
    assert.ok(p.vehicleSpanPx.evader >= 25, `panel ${i}: the evader spans ${p.vehicleSpanPx.evader} px`);
  });
  await page.select('#vehicle-size', 'small');
  const small = await state();
  assert.equal(small.vehicleSize, 'small');
  small.panels.forEach((p, i) => {
    const ratio = p.vehicleSpanPx.hunter / s.panels[i].vehicleSpanPx.hunter;
    assert.ok(Math.abs(ratio - 0.4) < 0.02, `panel ${i}: small hunters ${ratio} times the default`);
    assert.ok(p.vehicleSpanPx.evader < 0.45 * s.panels[i].vehicleSpanPx.evader, `panel ${i}: small evader`);
  });
  await page.select('#vehicle-size', 'medium');
  assert.equal((await state()).vehicleSize, 'medium');

  // In a 1280 px window every panel's table fits inside its panel, at every
  // tenth step and the last (the widest figures, the final rewards, are there).
  await page.setViewport({ width: 1280, height: 800 });
  for (let k = 0; ; k = Math.min(k + 10, s.maxStep)) {
    await page.evaluate((step) => { window.location.hash = `step=${step}`; }, k);
    await page.waitForFunction((step) => window.auvhuntViewer.state().step === step,
      { polling: 50, timeout: 10000 }, k);
    const fits = await page.$$eval('.panel', (panels) => panels.map((p) => {
      const info = p.querySelector('.panel-info');
      const table = info.querySelector('table').getBoundingClientRect();
      return { scroll: info.scrollWidth, width: info.clientWidth, right: table.right,
        panelRight: p.getBoundingClientRect().right };
    }));
    fits.forEach((f, i) => {
      assert.ok(f.scroll <= f.width, `panel ${i}'s table needs ${f.scroll} px of ${f.width} at step ${k}`);
      assert.ok(f.right <= f.panelRight, `panel ${i}'s table ends at ${f.right}, the panel at ${f.panelRight}`);
    });
    if (k === s.maxStep) break;
  }
  await page.setViewport({ width: 1500, height: 1000 });
  await page.evaluate(() => { window.location.hash = 'step=0'; });
  await page.waitForFunction(() => window.auvhuntViewer.state().step === 0, { polling: 50, timeout: 10000 });

  // The slider, driven by the keyboard as a user would.
  await page.focus('#step');
  for (let k = 0; k < 20; ++k) await page.keyboard.press('ArrowRight');
  s = await state();
  assert.equal(s.step, 20);
  s.panels.forEach((p, i) => expectFrame(p, files[i], 20));
  assert.ok(Math.abs(s.panels[1].movingObstacleCentres[0][0] - moved[0] - 20) < 1e-6,
    'obstacle 0 of test-a-moving has gone 20 m east in 20 s');
  assert.notDeepEqual(s.panels[0].hunterPositions, files[0].frames[0].hunters.map((h) => h.slice(0, 3)));
  await page.keyboard.press('End');
  s = await state();
  assert.equal(s.step, s.maxStep);
  assert.equal(s.maxStep, Math.max(...files.map((t) => t.frames.length - 1)));
  s.panels.forEach((p, i) => expectFrame(p, files[i], s.maxStep));
  await page.keyboard.press('Home');

  // The address names a step: #step=N (clamped to the episode) or #end.
  await page.evaluate(() => { window.location.hash = 'step=7'; });
  await page.waitForFunction(() => window.auvhuntViewer.state().step === 7,
    { polling: 50, timeout: 10000 });
  s = await state();
  s.panels.forEach((p, i) => expectFrame(p, files[i], 7));
  await page.evaluate(() => { window.location.hash = 'end'; });
  await page.waitForFunction(() => {
    const v = window.auvhuntViewer.state();
    return v.step === v.maxStep;
  }, { polling: 50, timeout: 10000 });
  await page.evaluate(() => { window.location.hash = 'step=999999'; });
  await page.waitForFunction(() => window.auvhuntViewer.state().step === window.auvhuntViewer.state().maxStep,
    { polling: 50, timeout: 10000 });
  await page.keyboard.press('Home');

  // Play, then pause.
  await page.click('#play');
  await page.waitForFunction(() => window.auvhuntViewer.state().step > 0,
    { polling: 100, timeout: 60000 });
  await page.click('#play');
  s = await state();
  assert.equal(s.playing, false);
  assert.ok(s.step > 0, `play moved to step ${s.step}`);

  // The top view, then a screenshot of a mid-episode step.
  await page.click('#view-toggle');
  s = await state();
  assert.equal(s.topView, true);
  await page.click('#view-toggle');
  // The render count before the step changes (a frame may be drawn as soon
  // as the input event is handled), then the frame that shows the new step.
  const renders = (await state()).renders;
  await page.$eval('#step', (el, v) => {
    el.value = String(v);
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, Math.floor(files[0].frames.length * 0.6));
  await page.waitForFunction((n) => window.auvhuntViewer.state().renders > n,
    { polling: 100, timeout: 60000 }, renders);
  assert.deepEqual(pageErrors, []);
  const shot = path.join(work, 'viewer.png');
  await page.screenshot({ path: shot });
  const png = PNG.sync.read(fs.readFileSync(shot));
  const colours = new Map();
  for (let i = 0; i < png.data.length; i += 4) {
    const key = (png.data[i] << 16) | (png.data[i + 1] << 8) | png.data[i + 2];
    colours.set(key, (colours.get(key) || 0) + 1);
  }
  const pixels = png.width * png.height;
  const commonest = Math.max(...colours.values());
  assert.ok(colours.size > 200, `only ${colours.size} colours: a blank screenshot?`);
  assert.ok(commonest < 0.8 * pixels, 'one colour covers most of the screenshot');
  // The canvases themselves hold a drawing, not just the page around them.
  const drawn = await page.$$eval('canvas', (canvases) => canvases.map((c) => {
    const probe = document.createElement('canvas');
    probe.width = 64;
    probe.height = 64;
    const g = probe.getContext('2d');
    g.drawImage(c, 0, 0, 64, 64);
    const d = g.getImageData(0, 0, 64, 64).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 4) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    return seen.size;
  }));
  assert.equal(drawn.length, 3);
  drawn.forEach((n, i) => assert.ok(n > 8, `canvas ${i} holds ${n} colours`));

  // Opened at #end, the page starts at the last step.
  const atEnd = await browser.newPage();
  await atEnd.goto(`${pathToFileURL(pagePath).href}#end`, { waitUntil: 'load' });
  await atEnd.waitForFunction(() => window.auvhuntViewer && window.auvhuntViewer.state().ready,
    { polling: 100, timeout: 60000 });
  const end = await atEnd.evaluate(() => window.auvhuntViewer.state());
  assert.equal(end.step, end.maxStep, 'opened at #end');
  await atEnd.close();

  // Panels run under different reward presets are flagged, naming each
  // panel's; panels under the same preset are not.
  const openPage = async (file) => {
    const p = await browser.newPage();
    await p.goto(pathToFileURL(file).href, { waitUntil: 'load' });
    await p.waitForFunction(() => window.auvhuntViewer && window.auvhuntViewer.state().ready,
      { polling: 100, timeout: 60000 });
    return p;
  };
  const rewards = await openPage(rewardsPage);
  const rewardNotes = (await headerNotes(rewards)).filter((n) => /reward/.test(n));
  assert.equal(rewardNotes.length, 1, `notes: ${rewardNotes}`);
  assert.match(rewardNotes[0], /different reward presets/);
  assert.match(rewardNotes[0], /scripted-v2 under paper; scripted under shaped/);
  assert.match(rewardNotes[0], /reward columns are not comparable/);
  await rewards.close();
  const sameReward = await openPage(sameRewardPage);
  const sameNotes = await headerNotes(sameReward);
  assert.ok(!sameNotes.some((n) => /reward/.test(n)), `one preset, yet: ${sameNotes}`);
  await sameReward.close();

  // Without WebGL the page explains itself instead of staying blank.
  const noGl = await browser.newPage();
  await noGl.evaluateOnNewDocument(() => {
    const original = HTMLCanvasElement.prototype.getContext;
    HTMLCanvasElement.prototype.getContext = function getContext(kind, ...rest) {
      return /webgl/i.test(kind) ? null : original.call(this, kind, ...rest);
    };
  });
  await noGl.goto(pathToFileURL(pagePath).href, { waitUntil: 'load' });
  await noGl.waitForFunction(() => window.auvhuntViewer && window.auvhuntViewer.state().error,
    { polling: 100, timeout: 60000 });
  const message = await noGl.$eval('#message', (e) => (e.hidden ? '' : e.textContent));
  assert.match(message, /could not start/);
  assert.match(message, /WebGL/);
  console.log(`browser test passed: 3 panels, ${s.maxStep + 1} steps, screenshot ${shot} (${colours.size} colours)`);
} finally {
  await close();
}
