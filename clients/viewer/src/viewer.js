// The page of `auvhunt view`: reads the trajectories embedded in the page
// (<script id="auvhunt-data">), draws one panel per trajectory and plays
// them in sync under one timeline. `window.auvhuntViewer.state()` returns a
// frozen snapshot of what is shown (for tests and for the curious).
import { DEFAULT_VEHICLE_SIZE, Panel, VEHICLE_SIZES } from './panel.js';
import { rewardPreset } from './scene_data.js';
import css from './viewer.css';

const SPEEDS = [1, 2, 5, 10, 20, 50];  // steps per second
const DEFAULT_SPEED = 10;

function showMessage(text, isError) {
  let box = document.getElementById('message');
  if (!box) {
    box = document.createElement('div');
    box.id = 'message';
    document.body.prepend(box);
  }
  box.textContent = text;
  box.className = isError ? 'error' : 'note';
  box.hidden = false;
}

function deepFreeze(value) {
  if (value && typeof value === 'object') {
    Object.values(value).forEach(deepFreeze);
    Object.freeze(value);
  }
  return value;
}

// A note when the panels ran under different reward presets: their reward
// columns are then on different scales and not comparable.
function rewardNote(panels) {
  const presets = panels.map((p) => rewardPreset(p.trajectory));
  if (new Set(presets.filter((r) => r !== null)).size < 2) return null;
  const each = panels.map((p, i) => `${p.label} under ${presets[i] || 'a preset its file does not name'}`);
  return `These trajectories ran under different reward presets: ${each.join('; ')}. ` +
    'Their reward columns are not comparable.';
}

function button(text, title, onClick) {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = text;
  b.title = title;
  b.addEventListener('click', onClick);
  return b;
}

class Viewer {
  constructor(data) {
    this.data = data;
    this.step = 0;
    this.playing = false;
    this.speed = DEFAULT_SPEED;
    this.vehicleSize = DEFAULT_VEHICLE_SIZE;
    this.topView = false;
    this.dirty = true;
    this.lastTick = null;
    this.syncing = false;

    document.title = data.title || 'auvhunt episode viewer';
    const header = document.createElement('header');
    const h1 = document.createElement('h1');
    h1.textContent = data.title || 'auvhunt episode viewer';
    header.appendChild(h1);
    const notes = [...(data.notes || []), rewardNote(data.panels)].filter(Boolean);
    for (const note of notes) {
      const p = document.createElement('p');
      p.className = 'note';
      p.textContent = note;
      header.appendChild(p);
    }
    const legend = document.createElement('p');
    legend.className = 'legend';
    legend.textContent = 'Cones: hunters, with their sonar fans shaded and the sonar hits as dots · ' +
      'red sphere: the evader · ring: the capture radius around the evader (green when every ' +
      'hunter is inside it) · arc: the largest bearing gap between hunters around the evader ' +
      '(green when within the capture limit). x east, y north, depth drawn downwards.';
    header.appendChild(legend);
    document.body.appendChild(header);
    this.buildTimeline();
    const grid = document.createElement('main');
    grid.id = 'panels';
    grid.style.setProperty('--columns', String(Math.min(data.panels.length, data.panels.length > 4 ? 3 : 2)));
    if (data.panels.length === 1) grid.style.setProperty('--columns', '1');
    document.body.appendChild(grid);
    this.panels = data.panels.map((entry) => new Panel(entry, grid));
    this.maxStep = Math.max(...this.panels.map((p) => p.frames.length - 1));
    this.slider.max = String(this.maxStep);
    this.panels.forEach((p) => p.controls.addEventListener('change', () => this.cameraMoved(p)));
    window.addEventListener('resize', () => { this.resize(); this.dirty = true; });
    window.addEventListener('keydown', (e) => this.key(e));
    // The page opens at the step its address names: #step=N or #end.
    window.addEventListener('hashchange', () => this.setStep(this.stepOfHash()));
    this.resize();
    this.setStep(this.stepOfHash());
    requestAnimationFrame((t) => this.tick(t));
  }

  // The step of the address's #step=N (setStep clamps it) or #end; 0 for
  // any other address.
  stepOfHash() {
    const hash = window.location.hash.replace(/^#/, '');
    if (hash === 'end') return this.maxStep;
    const match = /^step=(\d+)$/.exec(hash);
    return match ? Number(match[1]) : 0;
  }

  buildTimeline() {
    const bar = document.createElement('nav');
    bar.id = 'timeline';
    this.playButton = button('▶ play', 'play / pause (space)', () => this.setPlaying(!this.playing));
    this.playButton.id = 'play';
    const back = button('◀', 'one step back (←)', () => this.setStep(this.step - 1));
    const forward = button('▶|', 'one step forward (→)', () => this.setStep(this.step + 1));
    this.slider = document.createElement('input');
    this.slider.type = 'range';
    this.slider.id = 'step';
    this.slider.min = '0';
    this.slider.step = '1';
    this.slider.value = '0';
    this.slider.setAttribute('aria-label', 'step');
    this.slider.addEventListener('input', () => this.setStep(Number(this.slider.value)));
    this.stepLabel = document.createElement('span');
    this.stepLabel.id = 'step-label';
    const speed = document.createElement('select');
    speed.id = 'speed';
    speed.title = 'playback speed';
    for (const s of SPEEDS) {
      const o = document.createElement('option');
      o.value = String(s);
      o.textContent = `${s} steps/s`;
      o.selected = s === DEFAULT_SPEED;
      speed.appendChild(o);
    }
    speed.addEventListener('change', () => { this.speed = Number(speed.value); });
    const size = document.createElement('select');
    size.id = 'vehicle-size';
    size.title = 'how large the vehicles are drawn';
    for (const name of Object.keys(VEHICLE_SIZES)) {
      const o = document.createElement('option');
      o.value = name;
      o.textContent = `${name} vehicles`;
      o.selected = name === DEFAULT_VEHICLE_SIZE;
      size.appendChild(o);
    }
    size.addEventListener('change', () => this.setVehicleSize(size.value));
    this.viewButton = button('top view', 'switch between the 3D view and the top view (t)',
      () => this.setTopView(!this.topView));
    this.viewButton.id = 'view-toggle';
    const reset = button('reset camera', 'back to the starting camera (r)', () => this.setTopView(this.topView));
    bar.append(this.playButton, back, forward, this.slider, this.stepLabel, speed, size, this.viewButton,
      reset);
    const help = document.createElement('span');
    help.className = 'help';
    help.textContent = 'drag: orbit · right-drag: pan · wheel: zoom';
    bar.appendChild(help);
    document.body.appendChild(bar);
  }

  setStep(step) {
    this.step = Math.max(0, Math.min(Math.round(step), this.maxStep));
    this.slider.value = String(this.step);
    this.stepLabel.textContent = `step ${this.step} / ${this.maxStep}`;
    this.panels.forEach((p) => p.show(this.step));
    if (this.step >= this.maxStep && this.playing) this.setPlaying(false);
    this.dirty = true;
  }

  setVehicleSize(name) {
    this.vehicleSize = name;
    this.panels.forEach((p) => p.setVehicleSize(name));
    this.dirty = true;
  }

  setPlaying(playing) {
    if (playing && this.step >= this.maxStep) this.setStep(0);
    this.playing = playing;
    this.playButton.textContent = playing ? '❚❚ pause' : '▶ play';
    this.lastTick = null;
    this.stepCarry = 0;
  }

  setTopView(top) {
    this.topView = top;
    this.viewButton.textContent = top ? '3D view' : 'top view';
    this.syncing = true;
    this.panels.forEach((p) => p.resetCamera(top));
    this.syncing = false;
    this.dirty = true;
  }

  cameraMoved(source) {
    if (this.syncing) return;
    this.syncing = true;
    for (const p of this.panels) if (p !== source) p.followCamera(source);
    this.syncing = false;
    this.dirty = true;
  }

  key(e) {
    // The slider and the speed list handle their own keys.
    if (e.target && (e.target.tagName === 'SELECT' || e.target.tagName === 'INPUT')) return;
    if (e.key === ' ') { this.setPlaying(!this.playing); e.preventDefault(); }
    else if (e.key === 'ArrowRight') this.setStep(this.step + 1);
    else if (e.key === 'ArrowLeft') this.setStep(this.step - 1);
    else if (e.key === 't') this.setTopView(!this.topView);
    else if (e.key === 'r') this.setTopView(this.topView);
  }

  resize() { this.panels.forEach((p) => p.resize()); }

  tick(now) {
    if (this.playing) {
      if (this.lastTick !== null) {
        this.stepCarry += ((now - this.lastTick) / 1000) * this.speed;
        const whole = Math.floor(this.stepCarry);
        if (whole > 0) {
          this.stepCarry -= whole;
          this.setStep(this.step + whole);
        }
      }
      this.lastTick = now;
    }
    if (this.dirty) {
      this.panels.forEach((p) => p.render());
      this.dirty = false;
      this.renders = (this.renders || 0) + 1;
    }
    requestAnimationFrame((t) => this.tick(t));
  }

  state() {
    return deepFreeze({
      ready: true,
      error: null,
      step: this.step,
      maxStep: this.maxStep,
      playing: this.playing,
      speed: this.speed,
      vehicleSize: this.vehicleSize,
      topView: this.topView,
      renders: this.renders || 0,
      panels: this.panels.map((p) => p.snapshot()),
    });
  }
}

function start() {
  const style = document.createElement('style');
  style.textContent = css;
  document.head.appendChild(style);
  let viewer = null;
  let failure = null;
  try {
    const element = document.getElementById('auvhunt-data');
    if (!element) throw new Error('this page holds no trajectories (no auvhunt-data element)');
    const data = JSON.parse(element.textContent);
    if (!Array.isArray(data.panels) || data.panels.length === 0) {
      throw new Error('this page holds no trajectories');
    }
    viewer = new Viewer(data);
    const message = document.getElementById('message');
    if (message) message.hidden = true;
  } catch (err) {
    failure = String(err && err.message ? err.message : err);
    const webgl = /WebGL|context/i.test(failure) ? ' (this page draws with WebGL: is it enabled in this browser?)' : '';
    showMessage(`The episode viewer could not start: ${failure}${webgl}`, true);
  }
  const api = {
    state: () => (viewer ? viewer.state() : deepFreeze({ ready: false, error: failure, panels: [] })),
  };
  Object.defineProperty(window, 'auvhuntViewer', { value: Object.freeze(api), writable: false });
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
